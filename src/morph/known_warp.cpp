#include "gcmap/morph/known_warp.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "gcmap/morph/warp.hpp"

namespace gcmap::morph {

SwirlWarp SwirlWarp::for_image(int width, int height, double strength) {
  SwirlWarp w;
  w.centre = Eigen::Vector2d((width - 1) / 2.0, (height - 1) / 2.0);
  w.strength = strength;
  w.sigma = 0.25 * std::min(width, height);
  return w;
}

Eigen::Vector2d SwirlWarp::apply(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d d = p - centre;
  const double a = strength * std::exp(-d.squaredNorm() / (2 * sigma * sigma));
  return centre + Eigen::Vector2d(std::cos(a) * d.x() - std::sin(a) * d.y(),
                                  std::sin(a) * d.x() + std::cos(a) * d.y());
}

Eigen::Vector2d SwirlWarp::inverse(const Eigen::Vector2d& q) const {
  const Eigen::Vector2d d = q - centre;  // the turn keeps |d|, so the angle is known from q
  const double a = -strength * std::exp(-d.squaredNorm() / (2 * sigma * sigma));
  return centre + Eigen::Vector2d(std::cos(a) * d.x() - std::sin(a) * d.y(),
                                  std::sin(a) * d.x() + std::cos(a) * d.y());
}

Eigen::MatrixX2d SwirlWarp::apply(const Eigen::MatrixX2d& pts) const {
  Eigen::MatrixX2d out(pts.rows(), 2);
  for (int i = 0; i < pts.rows(); ++i)
    out.row(i) = apply(Eigen::Vector2d(pts.row(i).transpose())).transpose();
  return out;
}

RgbImage warp_image(const RgbImage& image, const SwirlWarp& w) {
  RgbImage out(image.width, image.height);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const Eigen::Vector2d p = w.inverse(Eigen::Vector2d(x, y));
      double c[3];
      sample_bilinear(image, p.x(), p.y(), c);
      for (int k = 0; k < 3; ++k)
        out.at(x, y)[k] = static_cast<std::uint8_t>(std::clamp(std::lround(c[k]), 0L, 255L));
    }
  return out;
}

ThinPlateSpline3::ThinPlateSpline3(const Eigen::MatrixX3d& p, const Eigen::MatrixX3d& q) : from_(p) {
  const int n = static_cast<int>(p.rows());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n + 4, n + 4), b = Eigen::MatrixXd::Zero(n + 4, 3);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) A(i, j) = (p.row(i) - p.row(j)).norm();
    A(i, n) = A(n, i) = 1;
    for (int k = 0; k < 3; ++k) A(i, n + 1 + k) = A(n + 1 + k, i) = p(i, k);
    b.row(i) = q.row(i);
  }
  weights_ = A.partialPivLu().solve(b);
}

Eigen::MatrixX3d ThinPlateSpline3::operator()(const Eigen::MatrixX3d& x) const {
  const int n = static_cast<int>(from_.rows());
  const Eigen::MatrixXd& W = weights_;
  Eigen::MatrixX3d out(x.rows(), 3);
  for (int v = 0; v < x.rows(); ++v) {
    Eigen::RowVector3d s =
        W.row(n) + x(v, 0) * W.row(n + 1) + x(v, 1) * W.row(n + 2) + x(v, 2) * W.row(n + 3);
    for (int i = 0; i < n; ++i) s += (x.row(v) - from_.row(i)).norm() * W.row(i);
    out.row(v) = s;
  }
  return out;
}

}  // namespace gcmap::morph
