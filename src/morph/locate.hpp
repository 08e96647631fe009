#pragma once
// Internal: point location in a planar triangulation over a uniform grid of cells.
#include <Eigen/Core>
#include <vector>

namespace gcmap::morph::detail {

class PlanarLocator {
 public:
  /// F: #F×3; uv: #V×2 (kept by reference: must outlive the locator).
  PlanarLocator(const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& uv);
  /// Face containing p (barycentric coordinates in bary); when p is in no face, the face nearest by barycentric
  /// coordinates, exact = false and off = how far outside (−min barycentric). −1 if the grid has no face near p.
  int locate(const Eigen::Vector2d& p, Eigen::Vector3d& bary, bool& exact, double& off) const;

 private:
  int cell_x(double x) const;
  int cell_y(double y) const;
  Eigen::Vector3d barycentric(int f, const Eigen::Vector2d& p) const;
  const Eigen::MatrixX3i& F_;
  const Eigen::MatrixX2d& uv_;
  Eigen::Vector2d lo_, cell_;
  int n_ = 1;
  std::vector<int> offset_, items_;
};

}  // namespace gcmap::morph::detail
