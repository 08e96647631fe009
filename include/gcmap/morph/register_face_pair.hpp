#pragma once
// Two face surfaces registered as `gcmap morph` does it (dissertation §6.4.2, §6.5.2, Algorithm 5), for the
// CLI and the Python module alike: the landmark counts checked, the graph design chosen, the target moved
// onto the source by the landmark similarity, both scans prepared (disk, landmarks inserted), their feature
// graphs built alike and registered, the result checked, the correspondence between the input surfaces and
// the report.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gcmap/mesh/correspondence.hpp"
#include "gcmap/mesh/mesh.hpp"
#include "gcmap/morph/morph_surfaces.hpp"
#include "gcmap/morph/remove_handles.hpp"
#include "gcmap/morph/surface_graph.hpp"
#include "gcmap/morph/target_region.hpp"
#include "gcmap/prepare/prepare_scan.hpp"
#include "gcmap/register/register_surfaces.hpp"

namespace gcmap::morph {

/// One side of the pair: a surface and its landmarks, with the names messages use.
struct FaceInput {
  Mesh mesh;
  Eigen::MatrixX3d landmarks;                ///< #L×3, corresponding row by row with the other side's
  std::string name = "surface";              ///< the surface (a file name), in messages
  std::string landmarks_name = "landmarks";  ///< the landmark file, in messages
  /// Per landmark how the user knows it (the file's row, its name), in messages; empty: "landmark i".
  std::vector<std::string> landmark_labels;
};

struct FacePairOptions {
  std::string graph;  ///< "" (ibug68 for 68 landmarks, else auto), "auto", "ibug68" or a JSON graph file
  RegistrationMethod method = RegistrationMethod::Intrinsic;
  double max_distance = 0;  ///< how far a landmark may lie from its surface; 0: 5% of the surface's size
  bool align = true;        ///< move the target onto the source by the landmark similarity
  bool source_map = true;   ///< also compute φ1 (pictures)
  /// Where on the target the source may map (target_region.hpp): by default the part the landmarks span
  /// when the target's boundary lies much farther from its landmarks than the source's (a face onto a head).
  TargetRegionOptions target_region;
  HandleOptions
      handles;  ///< topological noise: handles cut open in the scan preparation (remove_handles.hpp)
  /// Throws InvalidInputError naming the option when a value is out of range.
  void validate() const;
};

struct FacePairRegistration {
  FaceRegistration faces;     ///< the registration (graph surfaces, h, f)
  SurfaceGraphDesign design;  ///< the graph design used
  Similarity alignment;       ///< applied to the target (identity when not aligned)
  Mesh target_aligned;        ///< the target input surface after the alignment (whole)
  /// The part of target_aligned that was registered (the whole of it unless restricted); the prepared
  /// target's input vertices (faces.registration.target.surface.original_vertex) index region.mesh, and
  /// region.vertex_of takes them to the target input's.
  TargetRegion region;
  int landmarks = 0;
  /// Whether the target's triangles were turned to be wound as the source's (a scan saved the other way
  /// round), and the cosine between the two prepared disks' area-weighted mean normals (in the source's
  /// frame) before that.
  bool target_turned = false;
  double orientation_agreement = 1;
  UnfilledMesh output_mesh;       ///< the frames' mesh: the registered source without fill faces
  Correspondence correspondence;  ///< source input vertex → target input face (see face_input_correspondence)
  int on_target_fill = 0;
  /// Per drawing tried, in order: boundary_nodes, common_domain and what became of it (refused with the
  /// reason, or one_to_one, unpinned_landmarks, landmark_distance_max and _mean, seconds); report
  /// graph.tries.
  std::vector<nlohmann::json> tries;
  /// face_registration_to_json plus graph.design, landmarks {count}, alignment, registration_method,
  /// correspondence, output_mesh, target_region and seconds.prepare. Without file names, colours and frames
  /// (the front-ends add those).
  nlohmann::json report;
};

/// Registers `source` onto `target`. Throws InvalidInputError naming the file or landmark (counts that
/// differ, fewer than 3 landmarks, a graph design that does not fit), whatever prepare_face and
/// register_faces throw, and SolverError when the registration is not one-to-one, saying which faces failed
/// (flipped, degenerate) and where.
FacePairRegistration register_face_pair(const FaceInput& source, const FaceInput& target,
                                        const FacePairOptions& options = {});

/// Vertex positions of frame t ∈ [0, 1] on output_mesh: V_t = (1 − t)·V1 + t·V1′.
Eigen::MatrixX3d face_pair_frame(const FacePairRegistration& r, double t);

}  // namespace gcmap::morph
