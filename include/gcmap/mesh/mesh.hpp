#pragma once
// A plain triangle mesh value: geometry and face list, nothing derived.
#include <Eigen/Core>

namespace gcmap {

using RowMatrixX3d = Eigen::Matrix<double, Eigen::Dynamic, 3>;
using RowMatrixX3i = Eigen::Matrix<int, Eigen::Dynamic, 3>;

/// V: #V×3 vertex positions; F: #F×3 vertex indices, counter-clockwise seen from outside.
struct Mesh {
  Eigen::MatrixX3d V;
  Eigen::MatrixX3i F;

  int num_vertices() const { return static_cast<int>(V.rows()); }
  int num_faces() const { return static_cast<int>(F.rows()); }
};

/// Per-face areas (#F).
Eigen::VectorXd face_areas(const Mesh& mesh);

/// Per-face unit normals (#F×3); zero rows for degenerate faces.
Eigen::MatrixX3d face_normals(const Mesh& mesh);

/// Area-weighted per-vertex unit normals (#V×3).
Eigen::MatrixX3d vertex_normals(const Mesh& mesh);

/// Interior angle of face f at its corner k (0..2), in radians.
double corner_angle(const Mesh& mesh, int f, int k);

/// Barycentric weights (of face f's corners in order) of p projected into the face's plane, clamped to the
/// triangle and renormalised: finite, ≥ 0, summing to 1. A degenerate face gives (1, 0, 0).
Eigen::Vector3d clamped_barycentric(const Mesh& mesh, int f, const Eigen::Vector3d& p);

/// Faces (#F×3) in a canonical order that depends on the faces only: each rotated (orientation kept) to start
/// at its smallest index, then sorted. For triangulations read out of CGAL, whose iteration order follows the
/// addresses of its memory blocks and so changes from run to run with the same input.
Eigen::MatrixX3i canonical_face_order(const Eigen::MatrixX3i& F);

}  // namespace gcmap
