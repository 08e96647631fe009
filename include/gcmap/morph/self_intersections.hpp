#pragma once
// Self-intersections of a triangle mesh counted as edge–triangle crossings (issue 22 §3): how a morph frame
// is checked for passing through itself. An AABB tree over the triangles (CGAL) answers each edge's segment
// query.
#include <Eigen/Core>
#include <array>
#include <vector>

namespace gcmap::morph {

struct SelfIntersections {
  /// Pairs (mesh edge, triangle) where the edge's closed segment meets the closed triangle and the two share
  /// no vertex. A clean piercing of one triangle through another counts 2 (one edge of each crosses the
  /// other) or 1.
  int crossings = 0;
  int edges_crossing = 0;    ///< distinct edges in at least one crossing
  int faces_crossed = 0;     ///< distinct triangles crossed by at least one edge
  int degenerate_faces = 0;  ///< triangles with collinear corners, left out of the test
  /// The first crossings found (at most `max_listed` of them): edge (v0, v1) and the triangle's index.
  std::vector<std::array<int, 3>> listed;
};

struct SelfIntersectionOptions {
  int max_listed = 20;  ///< how many crossings to list in `listed`
};

/// Counts the edge–triangle crossings of a mesh (V: #V×3, F: #F×3 with indices in range). Pairs that share a
/// vertex are excluded (neighbours always touch there), so a mesh embedded without self-contact counts 0.
/// Exact predicates (CGAL Epick): touching counts as crossing. Cost O((E + F) log F) for well-spread meshes.
/// Throws InvalidInputError for a face index out of range or a non-finite coordinate.
SelfIntersections count_self_intersections(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                                           const SelfIntersectionOptions& options = {});

}  // namespace gcmap::morph
