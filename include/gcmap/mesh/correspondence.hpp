#pragma once
// A dense correspondence between two surfaces in their input indexing: per source vertex, a point on the target
// given as a target face (its three corner vertices) and barycentric weights. Registration, the sphere.reg baseline
// and (later) morphing and cohorts all produce this one type, and transfer of labels and values goes through it.
#include <Eigen/Core>
#include <string>

namespace gcmap {

/// Where each source vertex lands on the target: a face of the (prepared) target mesh and barycentric
/// coordinates
/// (#V_source rows each). What registration and the sphere.reg baseline compute in the meshes they ran on;
/// see SurfaceCorrespondence for the input indexing.
struct Correspondence {
  Eigen::VectorXi face;
  Eigen::MatrixX3d bary;
};

/// Shapes: corners and weights have `source_vertices` rows. Row v is either mapped (corners: three distinct target
/// vertex indices in [0, target_vertices), the target face `target_face[v]` when known, else -1; weights finite,
/// ≥ 0, summing to 1) or unmapped (corners and target_face -1, weights 0), e.g. a medial-wall vertex that was cut
/// away before mapping. `target_faces` is the target's face count, or -1 when the producer did not know it.
struct SurfaceCorrespondence {
  long long source_vertices = 0;
  long long target_vertices = 0;
  long long target_faces = -1;
  Eigen::VectorXi target_face;
  Eigen::MatrixX3i corners;
  Eigen::MatrixX3d weights;

  /// An all-unmapped correspondence of the given sizes.
  static SurfaceCorrespondence unmapped(long long source_vertices, long long target_vertices, long long target_faces = -1);

  bool is_mapped(int v) const { return corners(v, 0) >= 0; }
  int mapped_count() const;
  /// Throws InvalidInputError "WHAT: row R ..." naming the first row (0-based source vertex) that breaks the
  /// invariants above; `what` names the file or producer.
  void validate(const std::string& what) const;
};

/// Per-vertex target data (#target_vertices × k) carried to the source vertices (#source_vertices × k) by the
/// barycentric weights; unmapped rows are NaN. Throws InvalidInputError when the row count is not target_vertices.
Eigen::MatrixXd transfer_values(const SurfaceCorrespondence& c, const Eigen::MatrixXd& target_values);

/// Per-vertex target labels (#target_vertices) carried to the source vertices by the dominant corner (labels are
/// never averaged); unmapped rows get `unmapped_label`. Throws InvalidInputError on a length mismatch.
Eigen::VectorXi transfer_labels(const SurfaceCorrespondence& c, const Eigen::VectorXi& target_labels,
                                int unmapped_label = -1);

}  // namespace gcmap
