#include "gcmap/render/render_map.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "cairo_output.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/file_names.hpp"
#include "gcmap/io/temporaries.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/render/render_surface.hpp"

namespace gcmap {
namespace {

void set_label_colour(cairo_t* cr, const LabelTable& table, int label) {
  if (const LabelEntry* e = table.find(label))
    cairo_set_source_rgb(cr, e->r / 255.0, e->g / 255.0, e->b / 255.0);
  else
    cairo_set_source_rgb(cr, 0.75, 0.75, 0.75);
}

void draw_panel(cairo_t* cr, const MapPanel& p, double x0, double y0, double size) {
  const Eigen::MatrixX2d& uv = *p.uv;
  const Eigen::Vector2d lo = uv.colwise().minCoeff(), hi = uv.colwise().maxCoeff();
  const double span = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const double margin = 0.06 * size, scale = (size - 2 * margin) / (span > 0 ? span : 1);
  const Eigen::Vector2d mid = 0.5 * (lo + hi);
  auto X = [&](int v) { return x0 + 0.5 * size + scale * (uv(v, 0) - mid.x()); };
  auto Y = [&](int v) { return y0 + 0.5 * size + 18 - scale * (uv(v, 1) - mid.y()); };
  const Mesh& m = *p.mesh;
  // Regions: their boundary cycles as filled paths (compact in SVG/PDF); fall back to triangles.
  const Topology t(m);
  AtlasGraph regions;
  bool have_regions = false;
  try {
    regions = extract_atlas_graph(m, t, *p.face_labels);
    have_regions = true;
  } catch (const Error&) {
  }
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  if (have_regions) {
    cairo_set_fill_rule(cr, CAIRO_FILL_RULE_EVEN_ODD);
    for (const auto& r : regions.regions) {
      for (const auto& cyc : r.cycles) {
        cairo_move_to(cr, X(cyc[0]), Y(cyc[0]));
        for (size_t i = 1; i < cyc.size(); ++i) cairo_line_to(cr, X(cyc[i]), Y(cyc[i]));
        cairo_close_path(cr);
      }
      set_label_colour(cr, *p.table, r.label);
      cairo_fill(cr);
    }
  } else {
    for (int f = 0; f < m.num_faces(); ++f) {
      cairo_move_to(cr, X(m.F(f, 0)), Y(m.F(f, 0)));
      cairo_line_to(cr, X(m.F(f, 1)), Y(m.F(f, 1)));
      cairo_line_to(cr, X(m.F(f, 2)), Y(m.F(f, 2)));
      cairo_close_path(cr);
      set_label_colour(cr, *p.table, (*p.face_labels)[f]);
      cairo_fill(cr);
    }
  }
  // Flipped triangles in red, so a failed map is visible.
  cairo_set_source_rgb(cr, 0.9, 0, 0);
  for (int f = 0; f < m.num_faces(); ++f) {
    const double ax = X(m.F(f, 0)), ay = Y(m.F(f, 0)), bx = X(m.F(f, 1)), by = Y(m.F(f, 1)),
                 cx = X(m.F(f, 2)), cy = Y(m.F(f, 2));
    if ((bx - ax) * (cy - ay) - (by - ay) * (cx - ax) >
        0) {  // y is flipped on screen: positive = clockwise in uv
      cairo_move_to(cr, ax, ay);
      cairo_line_to(cr, bx, by);
      cairo_line_to(cr, cx, cy);
      cairo_close_path(cr);
      cairo_fill(cr);
    }
  }
  if (p.graph) {
    cairo_set_source_rgb(cr, 0.08, 0.08, 0.08);
    cairo_set_line_width(cr, std::max(0.8, size / 520.0));
    for (const auto& e : p.graph->edges) {
      cairo_move_to(cr, X(e.vertices[0]), Y(e.vertices[0]));
      for (size_t i = 1; i < e.vertices.size(); ++i) cairo_line_to(cr, X(e.vertices[i]), Y(e.vertices[i]));
      cairo_stroke(cr);
    }
    for (const auto& n : p.graph->nodes) {
      cairo_arc(cr, X(n.vertex), Y(n.vertex), std::max(1.6, size / 260.0), 0, 2 * M_PI);
      cairo_fill(cr);
    }
  }
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 15);
  cairo_move_to(cr, x0 + 10, y0 + 20);
  cairo_show_text(cr, p.title.c_str());
}

}  // namespace

namespace {
void check_panels(const std::vector<MapPanel>& panels) {
  for (const auto& p : panels)
    if (!p.mesh || !p.uv || !p.face_labels || !p.table || p.uv->rows() != p.mesh->num_vertices() ||
        p.face_labels->size() != p.mesh->num_faces())
      throw InvalidInputError("render: a map panel is incomplete or its sizes do not match its mesh");
}
Eigen::Vector2d figure_size(const std::vector<MapPanel>& panels, const FigureOptions& o) {
  const int n = static_cast<int>(panels.size()) + (o.surface3d ? 1 : 0);
  const double top = o.title.empty() ? 0 : 36;
  return {n * o.panel_size, o.panel_size + top + 20};
}
void draw_figure(cairo_surface_t* surf, const std::vector<MapPanel>& panels, const FigureOptions& o);
}  // namespace

void render_map_figure(const std::string& path, const std::vector<MapPanel>& panels, const FigureOptions& o) {
  check_panels(panels);
  const Eigen::Vector2d size = figure_size(panels, o);
  const double W = size.x(), H = size.y();
  const std::string name = io::base_name_lower(path);
  const std::string tmp = io::temp_path_for(path);
  cairo_surface_t* surf = nullptr;
  const bool png = io::ends_with(name, ".png");
  if (png)
    surf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, static_cast<int>(W), static_cast<int>(H));
  else if (io::ends_with(name, ".svg"))
    surf = cairo_svg_surface_create(tmp.c_str(), W, H);
  else if (io::ends_with(name, ".pdf"))
    surf = cairo_pdf_surface_create(tmp.c_str(), W, H);
  else
    throw IoError(path + ": pictures are written as .png, .svg or .pdf");
  if (cairo_surface_status(surf) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surf);
    throw IoError(path + ": cannot create the picture");
  }
  draw_figure(surf, panels, o);
  detail::commit_cairo_surface(surf, tmp, path, png);
}

std::string render_map_figure_png(const std::vector<MapPanel>& panels, const FigureOptions& o) {
  check_panels(panels);
  const Eigen::Vector2d size = figure_size(panels, o);
  cairo_surface_t* surf =
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, static_cast<int>(size.x()), static_cast<int>(size.y()));
  if (cairo_surface_status(surf) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surf);
    throw IoError("render_map_figure_png: cannot create the picture");
  }
  draw_figure(surf, panels, o);
  return detail::png_bytes(surf, "render_map_figure_png");
}

namespace {
void draw_figure(cairo_surface_t* surf, const std::vector<MapPanel>& panels, const FigureOptions& o) {
  const double S = o.panel_size;
  const double top = o.title.empty() ? 0 : 36;
  cairo_t* cr = cairo_create(surf);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  if (!o.title.empty()) {
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr, 20);
    cairo_move_to(cr, 12, 26);
    cairo_show_text(cr, o.title.c_str());
  }
  int k = 0;
  if (o.surface3d) {
    RenderOptions ro;
    ro.width = static_cast<int>(S);
    ro.height = static_cast<int>(S);
    ro.views = {Eigen::Vector3d(1, 0, 0)};
    ro.view_titles = {"3D surface"};
    Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> colors =
        o.labels3d
            ? label_colors(*o.labels3d)
            : Eigen::Matrix<unsigned char, Eigen::Dynamic, 3>::Constant(o.surface3d->num_vertices(), 3, 200);
    cairo_surface_t* img = render_surface_image(*o.surface3d, colors, ro);
    cairo_set_source_surface(cr, img, 0, top);
    cairo_paint(cr);
    cairo_surface_destroy(img);
    ++k;
  }
  for (const auto& p : panels) draw_panel(cr, p, (k++) * S, top, S);
  cairo_destroy(cr);
}
}  // namespace

}  // namespace gcmap
