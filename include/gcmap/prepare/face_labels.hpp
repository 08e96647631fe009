#pragma once
// Moving labels between vertices and faces (METHOD §1.2).
#include <Eigen/Core>

#include "gcmap/mesh/mesh.hpp"

namespace gcmap {

/// Per-face labels (#F) from per-vertex labels (#V): a face takes the label held by at least two of its
/// vertices; a face with three different labels takes the label of the vertex at its largest angle (ties:
/// lowest corner).
Eigen::VectorXi face_labels_from_vertices(const Mesh& mesh, const Eigen::VectorXi& vertex_labels);

/// Per-vertex labels (#V) from per-face labels (#F): the label with the largest total corner angle at the
/// vertex (ties: smaller label id). Unreferenced vertices get kUnlabeled.
Eigen::VectorXi vertex_labels_from_faces(const Mesh& mesh, const Eigen::VectorXi& face_labels);

}  // namespace gcmap
