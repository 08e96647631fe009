#pragma once
// Point location in a planar triangulation (a map's uv with its faces): built once, then any number of
// queries. Registration composes with φ2⁻¹ through it; image warping and cohort transfer need the same query.
#include <Eigen/Core>
#include <vector>

namespace gcmap {

/// Where a point fell: the face (-1 when the triangulation is empty of candidates), barycentric coordinates
/// of the point in it (non-negative, summing to 1), `exact` false when the point lies in no face and the
/// nearest face was taken, and `outside` how far out it is then (minus the most negative barycentric
/// coordinate; 0 when inside).
struct PointLocation {
  int face = -1;
  Eigen::Vector3d bary = Eigen::Vector3d::Zero();
  bool exact = false;
  double outside = 0;
};

/// A uniform grid over the triangles of (F, uv): #F × 3 vertex indices into uv (#V × 2). Keeps its own copy
/// of both. Faces are expected counter-clockwise and non-degenerate (degenerate ones are never returned as
/// containing).
class PointLocator {
 public:
  PointLocator() = default;
  PointLocator(const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& uv);

  /// The face containing p (within 1e-12 in barycentric terms); else the face that p is least outside of
  /// among the faces in the grid cells up to two cells around p's cell.
  PointLocation locate(const Eigen::Vector2d& p) const;
  int num_faces() const { return static_cast<int>(F_.rows()); }

 private:
  int cell_x(double x) const;
  int cell_y(double y) const;
  Eigen::Vector3d barycentric(int f, const Eigen::Vector2d& p) const;
  Eigen::MatrixX3i F_;
  Eigen::MatrixX2d uv_;
  Eigen::Vector2d lo_ = Eigen::Vector2d::Zero(), cell_ = Eigen::Vector2d::Ones();
  int n_ = 1;
  std::vector<int> offset_, items_;
};

}  // namespace gcmap
