#pragma once
// Landmarks made mesh vertices: each point is projected onto the nearest point of the surface and inserted
// there as a vertex (its face split in three, or its edge in two when it lies on one), never snapped to a far
// vertex.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "gcmap/mesh/labeled_surface.hpp"

namespace gcmap {

struct InsertOptions {
  /// A point farther than this from the surface is an error; ≤ 0: 5% of the surface's bounding-box diagonal.
  double max_distance = 0;
  /// The projected point is taken as the vertex, or as a point of the edge, when it is within this fraction
  /// of the face's longest edge from it (no sliver triangles).
  double snap_fraction = 0.02;
  /// What the points are called in messages ("landmark").
  const char* what = "landmark";
  /// Per point how the user knows it, added to messages ("landmark 18 (point 30 of f.ljson)"); may be empty.
  std::vector<std::string> labels;
};

struct PointInsertion {
  std::vector<int> vertex;       ///< per point its vertex of the surface
  std::vector<double> distance;  ///< per point the distance from the given point to that vertex
  int faces_split = 0, edges_split = 0, on_vertices = 0;
  double max_distance = 0, mean_distance = 0;
};

/// Inserts `points` (#P×3) into `s` in order. New vertices are appended, their prolongation rows the exact
/// barycentric combination of the rows around them; a split face keeps its index for its first piece, the
/// others are appended with the parent's label and origin. Throws InvalidInputError naming the point: a
/// non-finite coordinate, a point beyond max_distance (giving both distances), two points on one vertex
/// ("coincide").
PointInsertion insert_points(LabeledSurface& s, const Eigen::MatrixX3d& points,
                             const InsertOptions& options = {});

/// Closest point of triangle (a, b, c) to p, as barycentric coordinates.
Eigen::Vector3d closest_point_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace gcmap
