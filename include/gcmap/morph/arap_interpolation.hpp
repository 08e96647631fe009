#pragma once
// As-rigid-as-possible interpolation of two poses of one triangle mesh (Alexa, Cohen-Or & Levin 2000; Xu,
// Zhang, Tai & Shum 2005, "Poisson shape interpolation"): per face the affine map of the source triangle onto
// its deformed one (made 3×3 by carrying the unit normal onto the unit normal), split by polar decomposition
// A = R·S; the rotation is interpolated along its unwrapped angle, the stretch blended linearly with I, and
// the positions at t are the least squares fit of a piecewise-linear map to those per-face gradients (one
// Poisson solve per t, factorised once). The alternative to the linear blend V_t = (1 − t)·V1 + t·V1′ of
// morph_positions, which can pass a surface through itself where the two ends are turned against each other
// (issue 22 §3).
#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <vector>

namespace gcmap::morph {

struct ArapInterpolationStats {
  int faces = 0;
  int degenerate_faces = 0;  ///< source or deformed triangle (near) degenerate: they follow the linear blend
  int unwrapped_faces =
      0;  ///< faces whose rotation was taken the long way round to agree with their neighbours
  int linear_faces =
      0;  ///< faces turned more than max_rotation against the whole: they follow the linear blend
  int components = 0;             ///< connected pieces (each gets its centroid from the linear blend)
  double global_angle = 0;        ///< radians: the best-fit rotation of the whole mesh between the two ends
  double max_relative_angle = 0;  ///< radians: the largest per-face rotation relative to the global one
};

/// Interpolates V0 → V1 (#V×3 each) on faces F (#F×3). t = 0 and t = 1 give V0 and V1 up to the solver's
/// rounding (every face's target gradient is then its exact one and the centroid is pinned to the linear
/// blend's); in between, faces turn rather than shrink through each other. Throws InvalidInputError for sizes
/// that differ, an index out of range or a non-finite coordinate; SolverError when the Laplacian cannot be
/// factorised. Faces whose own rotation differs from the best-fit rotation of the whole by more than
/// `max_rotation` (radians) are folded or torn by the deformation rather than turned: they follow the linear
/// blend's gradient, so that a few such faces do not spin their neighbours round.
struct ArapOptions {
  double max_rotation = M_PI / 2;
};

class ArapInterpolator {
 public:
  ArapInterpolator(const Eigen::MatrixX3d& V0, const Eigen::MatrixX3d& V1, const Eigen::MatrixX3i& F,
                   const ArapOptions& options = {});
  /// Positions at t (any real t; [0, 1] between the ends), #V×3.
  Eigen::MatrixX3d positions(double t) const;
  const ArapInterpolationStats& stats() const { return stats_; }

 private:
  Eigen::MatrixX3d V0_, V1_;
  Eigen::MatrixX3i F_;
  std::vector<Eigen::Matrix3d>
      grad_;                      // per face: rows = gradients of its three hat functions (source triangle)
  std::vector<double> area_;      // per face
  std::vector<char> degenerate_;  // per face: follows the linear blend's gradient
  Eigen::Matrix3d global_R_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d global_axis_ = Eigen::Vector3d::UnitZ();
  double global_angle_ = 0;
  std::vector<Eigen::Vector3d> axis_;     // per face: relative rotation axis
  std::vector<double> angle_;             // per face: relative rotation angle, unwrapped (may exceed π)
  std::vector<Eigen::Matrix3d> stretch_;  // per face: S of A = R·S
  std::vector<int> component_;            // per vertex
  std::vector<int> pinned_;               // per component: the vertex held (removed from the system)
  std::vector<int> unknown_;              // per vertex: its row in the reduced system, −1 when pinned
  Eigen::SparseMatrix<double> L_;         // full cotangent Laplacian (G^T W G)
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver_;
  ArapInterpolationStats stats_;
};

}  // namespace gcmap::morph
