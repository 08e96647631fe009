#include "gcmap/mesh/planar_geometry.hpp"

#include <algorithm>
#include <cmath>

namespace gcmap {
namespace {

// Error-free transformations (Knuth's two-sum; the product's rounding error by a fused multiply-add).
void two_sum(double a, double b, double& s, double& e) {
  s = a + b;
  const double bv = s - a;
  e = (a - (s - bv)) + (b - bv);
}

// Sign of the exact sum of `n` doubles: they are accumulated into a non-overlapping expansion (Shewchuk's
// Grow-Expansion, zero components dropped), whose largest component carries the sign.
int exact_sum_sign(const double* terms, int n) {
  double e[32];
  int m = 0;
  for (int t = 0; t < n; ++t) {
    double q = terms[t];
    int k = 0;
    for (int i = 0; i < m; ++i) {
      double s, h;
      two_sum(q, e[i], s, h);
      q = s;
      if (h != 0) e[k++] = h;
    }
    if (q != 0) e[k++] = q;
    m = k;
  }
  return m == 0 ? 0 : (e[m - 1] > 0 ? 1 : -1);
}

}  // namespace

int orientation(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const double l = (b.x() - a.x()) * (c.y() - a.y()), r = (b.y() - a.y()) * (c.x() - a.x());
  const double det = l - r;
  // Shewchuk's first error bound for orient2d: beyond it the rounded sign is the exact one.
  const double bound = 3.3306690738754716e-16 * (std::fabs(l) + std::fabs(r));
  if (det > bound) return 1;
  if (-det > bound) return -1;
  if (!std::isfinite(det) || !std::isfinite(bound)) return 0;
  // det = ax by − ax cy − ay bx + ay cx + bx cy − by cx, each product exactly as a rounded value and its
  // error.
  const double p[6][2] = {{a.x(), b.y()}, {a.x(), -c.y()}, {-a.y(), b.x()},
                          {a.y(), c.x()}, {b.x(), c.y()},  {-b.y(), c.x()}};
  double terms[12];
  for (int i = 0; i < 6; ++i) {
    terms[2 * i] = p[i][0] * p[i][1];
    terms[2 * i + 1] = std::fma(p[i][0], p[i][1], -terms[2 * i]);
  }
  return exact_sum_sign(terms, 12);
}

bool segments_intersect(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r,
                        const Eigen::Vector2d& s) {
  // c on the segment ab, given that a, b and c are collinear.
  auto on = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    return std::min(a.x(), b.x()) <= c.x() && c.x() <= std::max(a.x(), b.x()) &&
           std::min(a.y(), b.y()) <= c.y() && c.y() <= std::max(a.y(), b.y());
  };
  const int o1 = orientation(p, q, r), o2 = orientation(p, q, s), o3 = orientation(r, s, p),
            o4 = orientation(r, s, q);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && on(p, q, r)) || (o2 == 0 && on(p, q, s)) || (o3 == 0 && on(r, s, p)) ||
         (o4 == 0 && on(r, s, q));
}

int count_flipped_faces(const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& uv, int sign) {
  int n = 0;
  for (int f = 0; f < F.rows(); ++f) n += face_flipped(F, uv, f, sign);
  return n;
}

}  // namespace gcmap
