#pragma once
// A dense correspondence between two surfaces: per source vertex, a point on the target given as a target
// face (its three corner vertices) and barycentric weights. Registration, the sphere.reg baseline, cohorts,
// morphs and Python all produce and consume this one type, and data moves along it only by its transfer
// methods.
#include <Eigen/Core>
#include <string>

#include "gcmap/mesh/index_space.hpp"

namespace gcmap {

/// Shapes: corners and weights have `source_vertices` rows. Row v is either mapped (corners: three distinct
/// target vertex indices in [0, target_vertices), the target face `target_face[v]` when known, else -1;
/// weights finite, ≥ 0, summing to 1) or unmapped (corners and target_face -1, weights 0), e.g. a medial-wall
/// vertex that was cut away before mapping. `target_faces` is the target's face count, or -1 when the
/// producer did not know it.
struct Correspondence {
  /// Input: the surfaces as the user gave them (what `gcmap register` writes); Prepared: the surfaces a
  /// registration ran on (Registration::correspondence; input_correspondence converts).
  IndexSpace space = IndexSpace::Input;
  long long source_vertices = 0;
  long long target_vertices = 0;
  long long target_faces = -1;
  Eigen::VectorXi target_face;
  Eigen::MatrixX3i corners;
  Eigen::MatrixX3d weights;

  /// An all-unmapped correspondence of the given sizes.
  static Correspondence unmapped(long long source_vertices, long long target_vertices,
                                 long long target_faces = -1, IndexSpace space = IndexSpace::Input);

  bool is_mapped(int v) const { return corners(v, 0) >= 0; }
  int mapped_count() const;
  /// The corner of row v with the largest weight (−1 when unmapped): where labels are carried from.
  int dominant_corner(int v) const;
  /// Row v: target face `f` of the target faces `F` (#F×3) with weights `w`.
  void set(int v, int f, const Eigen::MatrixX3i& F, const Eigen::Vector3d& w);
  /// Throws InvalidInputError "WHAT: row R ..." naming the first row (0-based source vertex) that breaks the
  /// invariants above; `what` names the file or producer.
  void validate(const std::string& what) const;

  /// Per-vertex target data (#target_vertices × k) carried to the source vertices (#source_vertices × k) by
  /// the barycentric weights; unmapped rows are NaN. Throws InvalidInputError when the row count is not
  /// target_vertices.
  Eigen::MatrixXd transfer_values(const Eigen::MatrixXd& target_values) const;
  /// Per-vertex target labels (#target_vertices) carried to the source vertices by the dominant corner
  /// (labels are never averaged); unmapped rows get `unmapped_label`. Throws InvalidInputError on a length
  /// mismatch.
  Eigen::VectorXi transfer_labels(const Eigen::VectorXi& target_labels, int unmapped_label = -1) const;
};

}  // namespace gcmap
