#include "gcmap/cohort/learn/plots.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "../../render/cairo_output.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/file_names.hpp"
#include "gcmap/io/temporaries.hpp"
#include "gcmap/map/map_surface.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/render/render_map.hpp"

namespace gcmap::learn {

namespace {

void rgb_of(double u, double& r, double& g, double& b) {  // u in [-1, 1]
  u = std::clamp(u, -1.0, 1.0);
  if (u >= 0) {
    r = 1.0, g = 1.0 - 0.85 * u, b = 1.0 - 0.9 * u;
  } else {
    r = 1.0 + 0.9 * u, g = 1.0 + 0.7 * u, b = 1.0;
  }
}

const double kPalette[][3] = {{0.85, 0.2, 0.15}, {0.15, 0.4, 0.8}, {0.2, 0.6, 0.25},
                              {0.6, 0.3, 0.7},   {0.9, 0.55, 0.1}, {0.3, 0.3, 0.3}};

}  // namespace

Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> diverging_colors(const Eigen::VectorXd& values,
                                                                 double range) {
  Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> c(values.size(), 3);
  for (Eigen::Index v = 0; v < values.size(); ++v) {
    if (!std::isfinite(values(v)) || !(range > 0)) {
      c.row(v) << 170, 170, 170;
      continue;
    }
    double r, g, b;
    rgb_of(values(v) / range, r, g, b);
    c.row(v) << static_cast<unsigned char>(std::lround(255 * r)),
        static_cast<unsigned char>(std::lround(255 * g)), static_cast<unsigned char>(std::lround(255 * b));
  }
  return c;
}

void plot_lines(const std::string& path, const std::vector<Series>& series, const ChartOptions& o) {
  const std::string name = io::base_name_lower(path);
  const bool png = io::ends_with(name, ".png");
  if (!png && !io::ends_with(name, ".svg")) throw IoError(path + ": charts are written as .png or .svg");
  const std::string tmp = io::temp_path_for(path);
  // The legend's width: its widest label (in the legend's font, measured before the canvas is made), so that
  // no label runs past the picture. More than six series do not fit in the plot's lower right without
  // covering the curves: the legend then gets a column of its own to the right of the plot.
  double legend_w = 0;
  {
    cairo_surface_t* probe = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1);
    cairo_t* pc = cairo_create(probe);
    cairo_select_font_face(pc, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(pc, 12);
    for (const auto& se : series) {
      cairo_text_extents_t ext;
      cairo_text_extents(pc, se.label.c_str(), &ext);
      legend_w = std::max(legend_w, ext.x_advance);
    }
    cairo_destroy(pc);
    cairo_surface_destroy(probe);
  }
  const bool legend_aside = series.size() > 6;
  const double aside_w = legend_aside ? legend_w + 50 : 0;
  const int W = o.width + static_cast<int>(std::ceil(aside_w)), H = o.height;
  cairo_surface_t* surf = png ? cairo_image_surface_create(CAIRO_FORMAT_ARGB32, W, H)
                              : cairo_svg_surface_create(tmp.c_str(), W, H);
  cairo_t* cr = cairo_create(surf);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  const double L = 70, R = 20 + aside_w, T = 40, B = 60;
  const double pw = W - L - R, ph = H - T - B;
  auto X = [&](double x) { return L + (x - o.x0) / (o.x1 - o.x0) * pw; };
  auto Y = [&](double y) { return T + ph - (y - o.y0) / (o.y1 - o.y0) * ph; };
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  // Grid and ticks.
  cairo_set_font_size(cr, 12);
  char buf[64];
  for (int i = 0; i <= 5; ++i) {
    const double fx = o.x0 + (o.x1 - o.x0) * i / 5, fy = o.y0 + (o.y1 - o.y0) * i / 5;
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_set_line_width(cr, 1);
    cairo_move_to(cr, X(fx), T);
    cairo_line_to(cr, X(fx), T + ph);
    cairo_move_to(cr, L, Y(fy));
    cairo_line_to(cr, L + pw, Y(fy));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    std::snprintf(buf, sizeof buf, "%g", std::round(fx * 100) / 100);
    cairo_move_to(cr, X(fx) - 10, T + ph + 18);
    cairo_show_text(cr, buf);
    std::snprintf(buf, sizeof buf, "%g", std::round(fy * 100) / 100);
    cairo_move_to(cr, L - 40, Y(fy) + 4);
    cairo_show_text(cr, buf);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.5);
  cairo_rectangle(cr, L, T, pw, ph);
  cairo_stroke(cr);
  if (o.diagonal) {
    const double dashes[] = {5, 4};
    cairo_set_dash(cr, dashes, 2, 0);
    cairo_set_source_rgb(cr, 0.5, 0.5, 0.5);
    cairo_move_to(cr, X(o.x0), Y(o.y0));
    cairo_line_to(cr, X(o.x1), Y(o.y1));
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  }
  const double legend_x = legend_aside ? L + pw + 20 : std::max(L + 8.0, L + pw - legend_w - 34);
  // Rows 20 px apart, closer when many series share the column.
  const double row = legend_aside ? std::min(20.0, ph / static_cast<double>(series.size())) : 20.0;
  for (size_t s = 0; s < series.size(); ++s) {
    // Six colours; past them the same colours dashed, then dotted, then dash-dotted, so no two series look
    // alike.
    const double* c = kPalette[s % 6];
    static const double kDashes[][4] = {{0, 0, 0, 0}, {7, 4, 0, 0}, {2, 3, 0, 0}, {7, 3, 2, 3}};
    static const int kDashCount[] = {0, 2, 2, 4};
    const int style = static_cast<int>((s / 6) % 4);
    cairo_set_source_rgb(cr, c[0], c[1], c[2]);
    cairo_set_line_width(cr, 2.2);
    cairo_set_dash(cr, kDashes[style], kDashCount[style], 0);
    bool started = false;
    for (size_t i = 0; i < series[s].x.size() && i < series[s].y.size(); ++i) {
      if (!std::isfinite(series[s].y[i])) continue;
      if (!started)
        cairo_move_to(cr, X(series[s].x[i]), Y(series[s].y[i]));
      else
        cairo_line_to(cr, X(series[s].x[i]), Y(series[s].y[i]));
      started = true;
    }
    cairo_stroke(cr);
    // Legend: lower right in the plot, or top down in its own column; the swatch drawn in the series' style.
    const double ly = legend_aside ? T + row * (static_cast<double>(s) + 0.8)
                                   : T + ph - 16 - row * static_cast<double>(series.size() - 1 - s);
    cairo_move_to(cr, legend_x, ly - 7);
    cairo_line_to(cr, legend_x + 18, ly - 7);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, legend_x + 24, ly - 3);
    cairo_show_text(cr, series[s].label.c_str());
  }
  cairo_set_font_size(cr, 15);
  cairo_move_to(cr, L, 24);
  cairo_show_text(cr, o.title.c_str());
  cairo_set_font_size(cr, 13);
  cairo_move_to(cr, L + pw / 2 - 40, H - 18);
  cairo_show_text(cr, o.xlabel.c_str());
  cairo_save(cr);
  cairo_move_to(cr, 18, T + ph / 2 + 40);
  cairo_rotate(cr, -M_PI / 2);
  cairo_show_text(cr, o.ylabel.c_str());
  cairo_restore(cr);
  cairo_destroy(cr);
  detail::commit_cairo_surface(surf, tmp, path, png);
}

void render_vertex_map(const std::string& path, const Mesh& mesh, const Eigen::VectorXd& values, double range,
                       const std::string& bar_label, const RenderOptions& options) {
  if (values.size() != mesh.num_vertices())
    throw InvalidInputError("vertex map: " + std::to_string(values.size()) + " values for " +
                            std::to_string(mesh.num_vertices()) + " vertices");
  if (!(range > 0)) {
    range = 0;
    for (Eigen::Index v = 0; v < values.size(); ++v)
      if (std::isfinite(values(v))) range = std::max(range, std::abs(values(v)));
    if (!(range > 0)) range = 1;
  }
  RenderOptions ro = options;
  ro.draw_boundaries = false;
  cairo_surface_t* img = render_surface_image(mesh, diverging_colors(values, range), ro);
  const int W = cairo_image_surface_get_width(img), H0 = cairo_image_surface_get_height(img), H = H0 + 70;
  cairo_surface_t* surf = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, W, H);
  cairo_t* cr = cairo_create(surf);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_source_surface(cr, img, 0, 0);
  cairo_paint(cr);
  cairo_surface_destroy(img);
  const double bw = std::min(480.0, W * 0.6), bx = (W - bw) / 2, by = H0 + 12, bh = 16;
  cairo_pattern_t* pat = cairo_pattern_create_linear(bx, 0, bx + bw, 0);
  for (int i = 0; i <= 20; ++i) {
    double r, g, b;
    rgb_of(-1 + i / 10.0, r, g, b);
    cairo_pattern_add_color_stop_rgb(pat, i / 20.0, r, g, b);
  }
  cairo_rectangle(cr, bx, by, bw, bh);
  cairo_set_source(cr, pat);
  cairo_fill_preserve(cr);
  cairo_pattern_destroy(pat);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_stroke(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 13);
  char buf[64];
  for (int i = 0; i <= 4; ++i) {
    std::snprintf(buf, sizeof buf, "%.3g", -range + range * i / 2.0);
    cairo_move_to(cr, bx + bw * i / 4.0 - 12, by + bh + 16);
    cairo_show_text(cr, buf);
  }
  cairo_move_to(cr, bx + bw + 12, by + 13);
  cairo_show_text(cr, bar_label.c_str());
  cairo_destroy(cr);
  const std::string tmp = io::temp_path_for(path);
  detail::commit_cairo_surface(surf, tmp, path, true);
}

std::string draw_on_template(const std::string& path, const Mesh& mesh, const Labels& tl, const Labels& cls,
                             const std::string& panel_title, const std::string& title) {
  try {
    const PreparedSurface ps = prepare_labeled_surface(mesh, tl);
    const SurfaceMap sm = map_labeled_surface(ps.surface, MapMethod::Intrinsic);
    Eigen::VectorXi fl(sm.surface.mesh.num_faces());
    for (int f = 0; f < fl.size(); ++f) {
      const int fo = sm.surface.face_origin[static_cast<size_t>(f)];
      int best = 0;
      for (int k = 0; k < 3; ++k) {
        const int x = cls.ids[mesh.F(fo, k)];
        if ((x == 1 || x == 2) || (x == 3 && best == 0)) best = (best == 1 || best == 2) ? best : x;
      }
      fl[f] = best;
    }
    MapPanel panel;
    panel.mesh = &sm.surface.mesh;
    panel.uv = &sm.map.uv;
    panel.face_labels = &fl;
    panel.table = &cls.table;
    panel.graph = &sm.graph.graph;
    panel.title = panel_title;
    FigureOptions fo;
    fo.surface3d = &mesh;
    fo.labels3d = &cls;
    fo.title = title;
    render_map_figure(path, {panel}, fo);
  } catch (const TopologyError& e) {
    return std::string("no planar map of the template (") + e.what() + ")";
  }
  return "";
}

}  // namespace gcmap::learn
