#pragma once
// A mesh with per-face labels and the bookkeeping that ties it back to the input surface.
#include <Eigen/Core>
#include <set>
#include <vector>

#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"
#include "gcmap/mesh/validate.hpp"

namespace gcmap {

/// mesh: the working surface; face_labels: #F; table: names and colours.
/// Vertex v sits at origin_weight[v]·input[origin(v,0)] + (1 − origin_weight[v])·input[origin(v,1)] of the input
/// mesh (original vertices: origin(v,0) == origin(v,1), weight 1; vertices inserted on an edge: its two ends).
/// face_origin[f]: the input face that face f lies in.
struct LabeledSurface {
  Mesh mesh;
  Eigen::VectorXi face_labels;
  LabelTable table;
  Eigen::MatrixX2i origin;
  Eigen::VectorXd origin_weight;
  std::vector<int> face_origin;

  /// Keeps rows as selected by a validation report (vertex_map / face_map index into the current arrays).
  void remap(const std::vector<int>& vertex_map, const std::vector<int>& face_map);
  /// Input vertex index nearest to vertex v (the heavier origin).
  int input_vertex(int v) const { return origin_weight[v] >= 0.5 ? origin(v, 0) : origin(v, 1); }
};

/// Total area of the faces in `faces` over the total area of the mesh.
double area_fraction(const Mesh& mesh, const std::vector<int>& faces);

}  // namespace gcmap
