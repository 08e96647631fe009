#include "gcmap/render/render_surface.hpp"

#include <cairo.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <unordered_map>

#include "cairo_output.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/temporaries.hpp"

namespace gcmap {

Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> label_colors(const Labels& labels) {
  Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> c(labels.ids.size(), 3);
  std::unordered_map<int, const LabelEntry*> lut;
  for (const auto& e : labels.table.entries) lut[e.id] = &e;
  for (int v = 0; v < labels.ids.size(); ++v) {
    auto it = lut.find(labels.ids[v]);
    if (it == lut.end())
      c.row(v) << 160, 160, 160;
    else
      c.row(v) << it->second->r, it->second->g, it->second->b;
  }
  return c;
}

cairo_surface_t* render_surface_image(const Mesh& mesh,
                                      const Eigen::Matrix<unsigned char, Eigen::Dynamic, 3>& colors,
                                      const RenderOptions& o) {
  if (colors.rows() != mesh.num_vertices())
    throw InvalidInputError("render: " + std::to_string(colors.rows()) + " colours for " +
                            std::to_string(mesh.num_vertices()) + " vertices");
  const int W = o.width, H = o.height;
  if (W < 16 || H < 16 || W > 8000 || H > 8000) throw InvalidInputError("render: picture size out of range");
  cairo_surface_t* surf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, W, H);
  if (cairo_surface_status(surf) != CAIRO_STATUS_SUCCESS) throw IoError("cannot allocate the picture");
  unsigned char* data = cairo_image_surface_get_data(surf);
  const int stride = cairo_image_surface_get_stride(surf);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) reinterpret_cast<std::uint32_t*>(data + y * stride)[x] = 0xffffff;
  const Eigen::MatrixX3d N = vertex_normals(mesh);
  const Eigen::RowVector3d center = 0.5 * (mesh.V.colwise().minCoeff() + mesh.V.colwise().maxCoeff());
  const int nviews = static_cast<int>(o.views.size());
  const int top = o.title.empty() ? 10 : 44;
  const int vw = W / std::max(nviews, 1), vh = H - top - 30;
  double radius = 0;
  for (int v = 0; v < mesh.num_vertices(); ++v) radius = std::max(radius, (mesh.V.row(v) - center).norm());
  std::vector<float> depth(static_cast<size_t>(vw) * vh);
  std::vector<int> owner(static_cast<size_t>(vw) * vh);
  for (int iv = 0; iv < nviews; ++iv) {
    const Eigen::Vector3d d = o.views[iv].normalized();
    Eigen::Vector3d up = (o.up - o.up.dot(d) * d);
    if (up.norm() < 1e-9) up = Eigen::Vector3d::UnitY();
    up.normalize();
    const Eigen::Vector3d right = d.cross(up);
    // Orthographic camera fitted to the bounding sphere (same scale in every view).
    const double scale = 0.5 * std::min(vw, vh) / (radius > 0 ? radius : 1);
    const int ox = iv * vw;
    std::fill(depth.begin(), depth.end(), std::numeric_limits<float>::infinity());
    std::fill(owner.begin(), owner.end(), -1);
    std::vector<Eigen::Vector3d> sp(mesh.num_vertices());
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      const Eigen::Vector3d p = (mesh.V.row(v) - center).transpose();
      sp[v] = {0.5 * vw + scale * p.dot(right), 0.5 * vh - scale * p.dot(up), p.dot(d)};
    }
    std::vector<float> shade_buf(static_cast<size_t>(vw) * vh);
    std::vector<std::array<float, 3>> col_buf(static_cast<size_t>(vw) * vh);
    for (int f = 0; f < mesh.num_faces(); ++f) {
      const Eigen::Vector3d& a = sp[mesh.F(f, 0)];
      const Eigen::Vector3d& b = sp[mesh.F(f, 1)];
      const Eigen::Vector3d& c = sp[mesh.F(f, 2)];
      const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
      if (std::fabs(area) < 1e-12) continue;
      const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
      const int x1 = std::min(vw - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
      const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
      const int y1 = std::min(vh - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const double px = x + 0.5, py = y + 0.5;
          const double w0 = ((b.x() - px) * (c.y() - py) - (b.y() - py) * (c.x() - px)) / area;
          const double w1 = ((c.x() - px) * (a.y() - py) - (c.y() - py) * (a.x() - px)) / area;
          const double w2 = 1 - w0 - w1;
          if (w0 < 0 || w1 < 0 || w2 < 0) continue;
          const float z = static_cast<float>(w0 * a.z() + w1 * b.z() + w2 * c.z());
          const size_t i = static_cast<size_t>(y) * vw + x;
          if (z >= depth[i]) continue;
          depth[i] = z;
          const Eigen::Vector3d n =
              (w0 * N.row(mesh.F(f, 0)) + w1 * N.row(mesh.F(f, 1)) + w2 * N.row(mesh.F(f, 2))).normalized();
          const double lambert = std::fabs(n.dot(d));
          shade_buf[i] = static_cast<float>(0.35 + 0.65 * lambert);
          // Colour of the corner with the largest weight keeps label boundaries crisp.
          const int k = w0 >= w1 && w0 >= w2 ? 0 : (w1 >= w2 ? 1 : 2);
          const int v = mesh.F(f, k);
          col_buf[i] = {float(colors(v, 0)), float(colors(v, 1)), float(colors(v, 2))};
          owner[i] = v;
        }
    }
    for (int y = 0; y < vh; ++y)
      for (int x = 0; x < vw; ++x) {
        const size_t i = static_cast<size_t>(y) * vw + x;
        if (owner[i] < 0) continue;
        float s = shade_buf[i];
        if (o.draw_boundaries && x + 1 < vw && y + 1 < vh) {
          const auto& c0 = col_buf[i];
          for (size_t j : {i + 1, i + vw})
            if (owner[j] >= 0 && (col_buf[j] != c0) && std::fabs(depth[j] - depth[i]) < 0.02 * radius)
              s *= 0.55f;
        }
        const auto& c = col_buf[i];
        const auto r = static_cast<std::uint32_t>(std::min(255.f, c[0] * s));
        const auto g = static_cast<std::uint32_t>(std::min(255.f, c[1] * s));
        const auto b = static_cast<std::uint32_t>(std::min(255.f, c[2] * s));
        reinterpret_cast<std::uint32_t*>(data + (y + top) * stride)[x + ox] = (r << 16) | (g << 8) | b;
      }
  }
  cairo_surface_mark_dirty(surf);
  cairo_t* cr = cairo_create(surf);
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  if (!o.title.empty()) {
    cairo_set_font_size(cr, 22);
    cairo_move_to(cr, 14, 30);
    cairo_show_text(cr, o.title.c_str());
  }
  cairo_set_font_size(cr, 15);
  for (int iv = 0; iv < nviews && iv < static_cast<int>(o.view_titles.size()); ++iv) {
    cairo_move_to(cr, iv * vw + 14, H - 10);
    cairo_show_text(cr, o.view_titles[iv].c_str());
  }
  cairo_destroy(cr);
  return surf;
}

namespace {
void write_png_atomic(const std::string& path, cairo_surface_t* surf) {
  detail::commit_cairo_surface(surf, io::temp_path_for(path), path, true);
}
}  // namespace

void render_surface_png(const std::string& path, const Mesh& mesh,
                        const Eigen::Matrix<unsigned char, Eigen::Dynamic, 3>& colors,
                        const RenderOptions& o) {
  write_png_atomic(path, render_surface_image(mesh, colors, o));
}

std::string render_surface_png_bytes(const Mesh& mesh,
                                     const Eigen::Matrix<unsigned char, Eigen::Dynamic, 3>& colors,
                                     const RenderOptions& o) {
  return detail::png_bytes(render_surface_image(mesh, colors, o), "render_surface_png_bytes");
}

namespace {
cairo_surface_t* surfaces_image(const std::string& what, const std::vector<SurfacePanel>& panels,
                                const RenderOptions& o) {
  if (panels.empty()) throw InvalidInputError(what + ": no surfaces to draw");
  const int n = static_cast<int>(panels.size());
  cairo_surface_t* all = cairo_image_surface_create(CAIRO_FORMAT_RGB24, o.width, o.height + 34);
  cairo_t* cr = cairo_create(all);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  RenderOptions each = o;
  each.width = o.width / n;
  each.title.clear();
  for (int i = 0; i < n; ++i) {
    each.view_titles.assign(o.views.size(), "");
    if (!each.view_titles.empty()) each.view_titles[0] = panels[i].caption;
    cairo_surface_t* one = render_surface_image(*panels[i].mesh, *panels[i].colors, each);
    cairo_set_source_surface(cr, one, i * each.width, 34);
    cairo_paint(cr);
    cairo_surface_destroy(one);
  }
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_set_font_size(cr, 20);
  cairo_move_to(cr, 14, 26);
  cairo_show_text(cr, o.title.c_str());
  cairo_destroy(cr);
  return all;
}
}  // namespace

void render_surfaces_png(const std::string& path, const std::vector<SurfacePanel>& panels,
                         const RenderOptions& o) {
  write_png_atomic(path, surfaces_image(path, panels, o));
}

std::string render_surfaces_png_bytes(const std::vector<SurfacePanel>& panels, const RenderOptions& o) {
  return detail::png_bytes(surfaces_image("render_surfaces_png_bytes", panels, o),
                           "render_surfaces_png_bytes");
}

}  // namespace gcmap
