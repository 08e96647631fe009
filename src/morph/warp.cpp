// Inverse-mapping warps over a triangulation with bilinear sampling and cross-dissolve; fold counts.
#include "gcmap/morph/warp.hpp"

#include <algorithm>
#include <cmath>

namespace gcmap::morph {

void sample_bilinear(const RgbImage& im, double x, double y, double rgb[3]) {
  x = std::clamp(x, 0.0, double(im.width - 1));
  y = std::clamp(y, 0.0, double(im.height - 1));
  const int x0 = std::min(static_cast<int>(x), im.width - 1),
            y0 = std::min(static_cast<int>(y), im.height - 1);
  const int x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
  const double tx = x - x0, ty = y - y0;
  const std::uint8_t *a = im.at(x0, y0), *b = im.at(x1, y0), *c = im.at(x0, y1), *d = im.at(x1, y1);
  for (int k = 0; k < 3; ++k)
    rgb[k] = (1 - ty) * ((1 - tx) * a[k] + tx * b[k]) + ty * ((1 - tx) * c[k] + tx * d[k]);
}

RgbImage warp_blend(const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& at, const RgbImage& a,
                    const Eigen::MatrixX2d& pos_a, const RgbImage& b, const Eigen::MatrixX2d& pos_b, double t,
                    int out_w, int out_h, WarpStats* stats) {
  RgbImage out(out_w, out_h);
  std::vector<char> covered(static_cast<size_t>(out_w) * out_h, 0);
  int folded = 0;
  const bool use_a = t<1, use_b = t> 0;
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector2d p0 = at.row(F(f, 0)), p1 = at.row(F(f, 1)), p2 = at.row(F(f, 2));
    const double d = (p1 - p0).x() * (p2 - p0).y() - (p1 - p0).y() * (p2 - p0).x();
    if (d <= 0) ++folded;
    const double scale = std::max({(p1 - p0).squaredNorm(), (p2 - p0).squaredNorm(), 1e-300});
    if (std::fabs(d) <= 1e-14 * scale) continue;
    const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({p0.x(), p1.x(), p2.x()}) - 1e-9)));
    const int x1 =
        std::min(out_w - 1, static_cast<int>(std::floor(std::max({p0.x(), p1.x(), p2.x()}) + 1e-9)));
    const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({p0.y(), p1.y(), p2.y()}) - 1e-9)));
    const int y1 =
        std::min(out_h - 1, static_cast<int>(std::floor(std::max({p0.y(), p1.y(), p2.y()}) + 1e-9)));
    const Eigen::Vector2d a0 = pos_a.row(F(f, 0)), a1 = pos_a.row(F(f, 1)), a2 = pos_a.row(F(f, 2));
    const Eigen::Vector2d b0 = pos_b.row(F(f, 0)), b1 = pos_b.row(F(f, 1)), b2 = pos_b.row(F(f, 2));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d p(x, y);
        const double w1 = ((p - p0).x() * (p2 - p0).y() - (p - p0).y() * (p2 - p0).x()) / d;
        const double w2 = ((p1 - p0).x() * (p - p0).y() - (p1 - p0).y() * (p - p0).x()) / d;
        const double w0 = 1 - w1 - w2;
        if (w0 < -1e-9 || w1 < -1e-9 || w2 < -1e-9) continue;
        double ca[3] = {0, 0, 0}, cb[3] = {0, 0, 0};
        if (use_a) {
          const Eigen::Vector2d q = w0 * a0 + w1 * a1 + w2 * a2;
          sample_bilinear(a, q.x(), q.y(), ca);
        }
        if (use_b) {
          const Eigen::Vector2d q = w0 * b0 + w1 * b1 + w2 * b2;
          sample_bilinear(b, q.x(), q.y(), cb);
        }
        std::uint8_t* o = out.at(x, y);
        for (int k = 0; k < 3; ++k)
          o[k] = static_cast<std::uint8_t>(std::clamp(std::lround((1 - t) * ca[k] + t * cb[k]), 0L, 255L));
        covered[static_cast<size_t>(y) * out_w + x] = 1;
      }
  }
  int uncovered = 0;
  for (int y = 0; y < out_h; ++y)
    for (int x = 0; x < out_w; ++x)
      if (!covered[static_cast<size_t>(y) * out_w + x]) {
        ++uncovered;
        double c[3];
        sample_bilinear(a, x, y, c);
        for (int k = 0; k < 3; ++k) out.at(x, y)[k] = static_cast<std::uint8_t>(std::lround(c[k]));
      }
  if (stats) stats->uncovered = uncovered, stats->folded = folded;
  return out;
}

int folds_between(const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& P0, const Eigen::MatrixX2d& P1) {
  auto cr = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); };
  int folds = 0;
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector2d u0 = P0.row(F(f, 1)) - P0.row(F(f, 0)), v0 = P0.row(F(f, 2)) - P0.row(F(f, 0));
    const Eigen::Vector2d u1 = P1.row(F(f, 1)) - P1.row(F(f, 0)), v1 = P1.row(F(f, 2)) - P1.row(F(f, 0));
    // A(t) = a0 (1 − t)² + 2c t (1 − t) + a1 t².
    const double a0 = cr(u0, v0), a1 = cr(u1, v1), c = 0.5 * (cr(u0, v1) + cr(u1, v0));
    double lo = std::min(a0, a1);
    const double alpha = a0 - 2 * c + a1, beta = 2 * c - 2 * a0;
    if (alpha > 0) {
      const double ts = -beta / (2 * alpha);
      if (ts > 0 && ts < 1) lo = std::min(lo, a0 + beta * ts + alpha * ts * ts);
    }
    if (lo <= 0) ++folds;
  }
  return folds;
}

int folded_triangles(const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& P) {
  return folds_between(F, P, P);
}

}  // namespace gcmap::morph
