#pragma once
// A mesh with per-face labels and the exact bookkeeping that ties it back to the input surface it was
// prepared from. Shared by every stage (prepare, graph, map, register), so it lives in mesh/.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "gcmap/mesh/index_space.hpp"
#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"

namespace gcmap {

/// Per-vertex data that says which indexing it is in (rows: one per vertex of that indexing).
struct VertexField {
  IndexSpace space = IndexSpace::Input;
  Eigen::MatrixXd values;
};

/// Sparse prepared × input matrix, row-major: row v holds the weights of prepared vertex v over input
/// vertices.
using Prolongation = Eigen::SparseMatrix<double, Eigen::RowMajor>;

/// mesh: the working (prepared) surface; face_labels: #F; table: names and colours.
/// prolongation (#V × #input vertices): prepared vertex v sits at Σ_i P(v, i) · input[i]. Each row is
/// non-negative and sums to 1; an input vertex kept as it was is a row with a single 1; a vertex inserted at
/// the midpoint of an edge is the mean of its two ends' rows, so after any number of rounds of splits
/// (preparation's chord splits, refinement's splits) the row is the exact affine combination of input
/// vertices (dyadic weights, exact in floating point). face_origin[f]: the input face that face f lies in.
struct LabeledSurface {
  Mesh mesh;
  Eigen::VectorXi face_labels;
  LabelTable table;
  Prolongation prolongation;
  std::vector<int> face_origin;

  /// Identity provenance for a surface that is its own input (#V × #V identity, face f from input face f).
  void set_identity_origin();
  /// Number of input vertices (the prolongation's columns).
  int input_vertices() const { return static_cast<int>(prolongation.cols()); }
  /// Keeps rows as selected by a validation report (vertex_map / face_map index into the current arrays).
  void remap(const std::vector<int>& vertex_map, const std::vector<int>& face_map);
  /// Input vertex with the largest weight in row v (ties: the smallest input index). For an original vertex,
  /// itself.
  int input_vertex(int v) const;
  /// The input vertex v is, when v is an input vertex kept as it was (a single weight 1); otherwise -1.
  int original_vertex(int v) const;

  /// Per-vertex input data (#input rows) carried to the prepared vertices (#V rows) by the prolongation
  /// (exact interpolation along split edges). Throws InvalidInputError when the row count is not
  /// input_vertices().
  Eigen::MatrixXd prolong(const Eigen::MatrixXd& input_values) const;
  /// Per-vertex prepared data (#V rows) written back to the input indexing (#input rows): rows of original
  /// vertices are copied, every other input row (cut away, or only inside split edges) is `fill`. Throws
  /// InvalidInputError when the row count is not #V.
  Eigen::MatrixXd restrict_to_input(const Eigen::MatrixXd& prepared_values,
                                    double fill = std::numeric_limits<double>::quiet_NaN()) const;
  /// `field` in the indexing `space` (prolonged or restricted as needed; NaN where an input row has no
  /// original prepared vertex). Throws InvalidInputError when its row count does not match its declared
  /// indexing.
  VertexField to_space(const VertexField& field, IndexSpace space) const;
  /// Per-vertex input labels (#input) read in the prepared indexing by each vertex's input_vertex() (labels
  /// are never averaged). Throws InvalidInputError on a length mismatch.
  Eigen::VectorXi prepared_labels(const Eigen::VectorXi& input_labels) const;
};

/// Total area of the faces in `faces` over the total area of the mesh.
double area_fraction(const Mesh& mesh, const std::vector<int>& faces);

}  // namespace gcmap
