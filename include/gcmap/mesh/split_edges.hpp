#pragma once
// Splitting a set of mesh edges at their midpoints, with every touched triangle re-triangulated (red-green
// style).
#include <array>
#include <vector>

#include "gcmap/mesh/labeled_surface.hpp"

namespace gcmap {

struct EdgeSplit {
  std::vector<int> midpoint;     ///< per requested edge: the inserted vertex
  std::vector<int> face_parent;  ///< per appended face (index − old #F): the face it was cut from
};

/// Splits each edge {a, b} of `edges` (vertex pairs that must be edges of s.mesh; duplicates allowed) at its
/// midpoint. A triangle with 1, 2 or 3 split edges becomes 2, 3 or 4 triangles of the same orientation (with
/// 2, the quadrilateral is cut along its shorter diagonal). The first piece keeps the face index and the
/// others are appended, so any per-face array extends through `face_parent`; face_labels and face_origin are
/// extended here. Inserted vertices are appended; each one's prolongation row is the mean of its two ends'
/// rows (exact provenance). Throws InvalidInputError for a pair that is not an edge of any face.
EdgeSplit split_edges(LabeledSurface& s, const std::vector<std::array<int, 2>>& edges);

}  // namespace gcmap
