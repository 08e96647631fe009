#pragma once
// Planar geometry every stage shares: the 2D cross product and doubled signed triangle areas (plain double
// arithmetic, for measures), an exact orientation sign (for decisions: flips, segment crossings), the closed
// segment intersection test, and flipped-face counting of a planar map.
#include <Eigen/Core>

namespace gcmap {

/// a.x b.y − a.y b.x (rounded).
inline double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// Doubled signed area of the triangle a, b, c (counter-clockwise positive), rounded: cross2(b − a, c − a).
inline double signed_area2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return cross2(b - a, c - a);
}

/// Doubled signed area of face f of F (#F×3) at the positions uv (#V×2), as signed_area2.
inline double face_signed_area2(const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& uv, int f) {
  return signed_area2(uv.row(F(f, 0)), uv.row(F(f, 1)), uv.row(F(f, 2)));
}

/// Exact sign of the orientation of a, b, c: +1 counter-clockwise, −1 clockwise, 0 collinear. Exact for
/// finite coordinates (a floating-point filter, then an exact expansion of the determinant when the filter
/// cannot decide); 0 when a coordinate is not finite.
int orientation(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c);

/// Whether the closed segments pq and rs have a point in common (crossing, touching or overlapping), decided
/// with the exact orientation.
bool segments_intersect(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r,
                        const Eigen::Vector2d& s);

/// Whether face f of F is flipped or degenerate at uv: its exact orientation times `sign` (+1 when the map
/// should be counter-clockwise, −1 clockwise) is not positive. A face with a non-finite corner counts as
/// flipped.
inline bool face_flipped(const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& uv, int f, int sign = 1) {
  return sign * orientation(uv.row(F(f, 0)), uv.row(F(f, 1)), uv.row(F(f, 2))) <= 0;
}

/// Number of faces of F flipped or degenerate at uv (face_flipped).
int count_flipped_faces(const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& uv, int sign = 1);

}  // namespace gcmap
