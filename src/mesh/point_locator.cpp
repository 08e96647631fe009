#include "gcmap/mesh/point_locator.hpp"

#include <algorithm>
#include <cmath>

namespace gcmap {

PointLocator::PointLocator(const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& uv) : F_(F), uv_(uv) {
  if (F.rows() == 0 || uv.rows() == 0) return;
  lo_ = uv.colwise().minCoeff().transpose();
  const Eigen::Vector2d hi = uv.colwise().maxCoeff().transpose();
  n_ = std::max(1, static_cast<int>(std::sqrt(F.rows() / 2.0)));
  cell_ = ((hi - lo_) / n_).cwiseMax(1e-300);
  std::vector<int> count(n_ * n_ + 1, 0);
  auto span = [&](int f, int& x0, int& x1, int& y0, int& y1) {
    Eigen::Vector2d a = uv.row(F(f, 0)), b = a;
    for (int k = 1; k < 3; ++k)
      a = a.cwiseMin(uv.row(F(f, k)).transpose()), b = b.cwiseMax(uv.row(F(f, k)).transpose());
    x0 = cell_x(a.x()), x1 = cell_x(b.x()), y0 = cell_y(a.y()), y1 = cell_y(b.y());
  };
  for (int f = 0; f < F.rows(); ++f) {
    int x0, x1, y0, y1;
    span(f, x0, x1, y0, y1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) ++count[y * n_ + x + 1];
  }
  for (size_t i = 1; i < count.size(); ++i) count[i] += count[i - 1];
  offset_ = count;
  items_.resize(count.back());
  for (int f = 0; f < F.rows(); ++f) {
    int x0, x1, y0, y1;
    span(f, x0, x1, y0, y1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) items_[count[y * n_ + x]++] = f;
  }
}

PointLocation PointLocator::locate(const Eigen::Vector2d& p) const {
  PointLocation out;
  if (offset_.empty()) return out;
  const int cx = cell_x(p.x()), cy = cell_y(p.y());
  int best = -1;
  double best_min = -1e300;
  Eigen::Vector3d best_b;
  for (int ring = 0; ring <= 2 && (best < 0 || best_min < -1e-12); ++ring)
    for (int y = std::max(0, cy - ring); y <= std::min(n_ - 1, cy + ring); ++y)
      for (int x = std::max(0, cx - ring); x <= std::min(n_ - 1, cx + ring); ++x)
        for (int i = offset_[y * n_ + x]; i < offset_[y * n_ + x + 1]; ++i) {
          const int f = items_[i];
          const Eigen::Vector3d b = barycentric(f, p);
          const double m = b.minCoeff();
          if (m > best_min) best_min = m, best = f, best_b = b;
          if (m >= -1e-12) {
            out.face = f;
            out.bary = b.cwiseMax(0.0) / b.cwiseMax(0.0).sum();
            out.exact = true;
            return out;
          }
        }
  if (best < 0) return out;
  out.face = best;
  out.outside = -best_min;
  out.bary = best_b.cwiseMax(0.0);
  out.bary /= out.bary.sum() > 0 ? out.bary.sum() : 1.0;
  return out;
}

int PointLocator::cell_x(double x) const {
  return std::clamp(static_cast<int>((x - lo_.x()) / cell_.x()), 0, n_ - 1);
}
int PointLocator::cell_y(double y) const {
  return std::clamp(static_cast<int>((y - lo_.y()) / cell_.y()), 0, n_ - 1);
}

Eigen::Vector3d PointLocator::barycentric(int f, const Eigen::Vector2d& p) const {
  const Eigen::Vector2d a = uv_.row(F_(f, 0)), b = uv_.row(F_(f, 1)), c = uv_.row(F_(f, 2));
  const double d = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  if (d == 0) return Eigen::Vector3d(-1, -1, -1);
  const double w1 = ((p - a).x() * (c - a).y() - (p - a).y() * (c - a).x()) / d;
  const double w2 = ((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x()) / d;
  return {1 - w1 - w2, w1, w2};
}

}  // namespace gcmap
