// Morph frames along the in-between meshes, the classic piecewise-affine baseline, and pictures of maps and
// meshes.
#include "gcmap/morph/morph_images.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "gcmap/errors.hpp"

namespace gcmap::morph {
namespace {

Eigen::MatrixX2d scaled_to(const Eigen::MatrixX2d& p, int from_w, int from_h, int to_w, int to_h) {
  Eigen::MatrixX2d q = p;
  q.col(0) *= double(to_w - 1) / (from_w - 1);
  q.col(1) *= double(to_h - 1) / (from_h - 1);
  return q;
}

// Blends colour c into pixel (x, y) with opacity alpha.
void blend_pixel(RgbImage& im, int x, int y, const std::array<std::uint8_t, 3>& c, double alpha) {
  if (x < 0 || y < 0 || x >= im.width || y >= im.height) return;
  std::uint8_t* p = im.at(x, y);
  for (int k = 0; k < 3; ++k)
    p[k] = static_cast<std::uint8_t>(std::lround((1 - alpha) * p[k] + alpha * c[k]));
}

void draw_disc(RgbImage& im, double cx, double cy, double r, const std::array<std::uint8_t, 3>& c,
               double alpha) {
  for (int y = static_cast<int>(std::floor(cy - r)); y <= static_cast<int>(std::ceil(cy + r)); ++y)
    for (int x = static_cast<int>(std::floor(cx - r)); x <= static_cast<int>(std::ceil(cx + r)); ++x)
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) blend_pixel(im, x, y, c, alpha);
}

// A segment `width` pixels wide: every pixel within width/2 of it.
void draw_segment(RgbImage& im, Eigen::Vector2d p, Eigen::Vector2d q, const std::array<std::uint8_t, 3>& c,
                  double alpha, double width) {
  const double r = 0.5 * width;
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min(p.x(), q.x()) - r)));
  const int x1 = std::min(im.width - 1, static_cast<int>(std::ceil(std::max(p.x(), q.x()) + r)));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min(p.y(), q.y()) - r)));
  const int y1 = std::min(im.height - 1, static_cast<int>(std::ceil(std::max(p.y(), q.y()) + r)));
  const Eigen::Vector2d d = q - p;
  const double l2 = std::max(d.squaredNorm(), 1e-300);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const Eigen::Vector2d s(x, y);
      const double t = std::clamp((s - p).dot(d) / l2, 0.0, 1.0);
      if ((s - p - t * d).squaredNorm() <= r * r) blend_pixel(im, x, y, c, alpha);
    }
}

}  // namespace

Eigen::MatrixX2d inbetween_positions(const ImageRegistration& r, double t) {
  const ImageMesh& a = r.a.image;
  const Eigen::MatrixX2d wb = scaled_to(r.warped, r.b.image.width, r.b.image.height, a.width, a.height);
  return (1 - t) * a.mesh.V.leftCols<2>() + t * wb;
}

RgbImage morph_frame(const ImageRegistration& r, const RgbImage& a, const RgbImage& b, double t,
                     WarpStats* stats) {
  if (a.width != r.a.image.width || a.height != r.a.image.height || b.width != r.b.image.width ||
      b.height != r.b.image.height)
    throw InvalidInputError("the images do not have the sizes the registration was made for");
  const Eigen::MatrixX2d at = inbetween_positions(r, t);
  const Eigen::MatrixX2d pa = r.a.image.mesh.V.leftCols<2>();
  return warp_blend(r.a.image.mesh.F, at, a, pa, b, r.warped, t, a.width, a.height, stats);
}

std::vector<RgbImage> morph_frames(const ImageRegistration& r, const RgbImage& a, const RgbImage& b,
                                   int count) {
  if (count < 2) throw InvalidInputError("a morph needs at least 2 frames");
  std::vector<RgbImage> frames;
  frames.reserve(count);
  for (int i = 0; i < count; ++i) frames.push_back(morph_frame(r, a, b, double(i) / (count - 1)));
  return frames;
}

ClassicMorph classic_morph(const FeatureGraph& a, const FeatureGraph& b) {
  if (a.points.rows() != b.points.rows()) throw InvalidInputError("the two point sets differ in size");
  ClassicMorph m;
  m.a = a.points;
  m.b = b.points;
  m.triangles = delaunay_triangles(a.points);
  m.folded = folds_between(m.triangles, m.a, scaled_to(m.b, b.width, b.height, a.width, a.height));
  return m;
}

RgbImage classic_frame(const ClassicMorph& m, const RgbImage& a, const RgbImage& b, double t,
                       WarpStats* stats) {
  const Eigen::MatrixX2d at = (1 - t) * m.a + t * scaled_to(m.b, b.width, b.height, a.width, a.height);
  return warp_blend(m.triangles, at, a, m.a, b, m.b, t, a.width, a.height, stats);
}

RgbImage draw_image_map(const ImageMap& m, const RgbImage& image, int height) {
  const double s = height - 1;
  const double aspect = m.map.uv.col(0).maxCoeff();
  const int width = std::max(2, static_cast<int>(std::lround(aspect * s)) + 1);
  const Eigen::MatrixX2d at = m.map.uv * s;
  const Eigen::MatrixX2d pos = m.image.mesh.V.leftCols<2>();
  RgbImage out = warp_blend(m.image.mesh.F, at, image, pos, image, pos, 0.0, width, height);
  const Mesh& mesh = m.image.mesh;
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int i = mesh.F(f, k), j = mesh.F(f, (k + 1) % 3);
      if (i < j) draw_segment(out, at.row(i), at.row(j), {255, 255, 255}, 0.25, 1.0);
    }
  for (const auto& e : m.graph.graph.edges)
    for (size_t k = 1; k < e.vertices.size(); ++k)
      draw_segment(out, at.row(e.vertices[k - 1]), at.row(e.vertices[k]), {230, 30, 30}, 1.0, 2.0);
  for (const auto& n : m.graph.graph.nodes)
    draw_disc(out, at(n.vertex, 0), at(n.vertex, 1), 3.0, {255, 220, 0}, 1.0);
  return out;
}

RgbImage draw_graph_over(const RgbImage& frame, const ImageMap& m, const Eigen::MatrixX2d& at) {
  RgbImage out = frame;
  for (const auto& e : m.graph.graph.edges)
    for (size_t k = 1; k < e.vertices.size(); ++k)
      draw_segment(out, at.row(e.vertices[k - 1]), at.row(e.vertices[k]), {40, 200, 255}, 1.0, 2.0);
  for (const auto& n : m.graph.graph.nodes)
    draw_disc(out, at(n.vertex, 0), at(n.vertex, 1), 2.5, {255, 220, 0}, 1.0);
  return out;
}

RgbImage draw_mesh_over(const RgbImage& frame, const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& at) {
  RgbImage out = frame;
  std::vector<int> folded;
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector2d p0 = at.row(F(f, 0)), p1 = at.row(F(f, 1)), p2 = at.row(F(f, 2));
    const double d = (p1 - p0).x() * (p2 - p0).y() - (p1 - p0).y() * (p2 - p0).x();
    if (d <= 0) folded.push_back(f);
    for (int k = 0; k < 3; ++k)
      draw_segment(out, at.row(F(f, k)), at.row(F(f, (k + 1) % 3)), {255, 255, 255}, 0.45, 1.0);
  }
  for (int f : folded)
    for (int k = 0; k < 3; ++k)
      draw_segment(out, at.row(F(f, k)), at.row(F(f, (k + 1) % 3)), {255, 0, 0}, 1.0, 2.5);
  return out;
}

}  // namespace gcmap::morph
