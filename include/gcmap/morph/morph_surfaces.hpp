#pragma once
// Graph-constrained registration and morphing of two disk-like surfaces with landmarks (faces; dissertation
// §6.4.2, §6.5.2, Algorithm 5; METHOD §8): scan preparation, landmark insertion, feature graphs built alike
// on both, the intrinsic registration f = φ2⁻¹ ∘ h ∘ φ1 through them, and frames V_t = (1 − t)·V1 + t·V1′
// with blended colour.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

#include "gcmap/mesh/correspondence.hpp"
#include "gcmap/mesh/insert_points.hpp"
#include "gcmap/morph/surface_graph.hpp"
#include "gcmap/prepare/prepare_scan.hpp"
#include "gcmap/register/register_surfaces.hpp"
#include "gcmap/render/rgb_image.hpp"

namespace gcmap::morph {

/// A scan made a disk with its landmarks inserted as vertices.
struct PreparedFace {
  PreparedScan scan;         ///< scan.surface carries the inserted landmark vertices
  PointInsertion landmarks;  ///< per landmark its vertex and projection distance
};
/// Throws as prepare_scan and insert_points, with `what` (the file) in front of the message.
PreparedFace prepare_face(const Mesh& mesh, const Eigen::MatrixX3d& landmarks, const std::string& what,
                          const InsertOptions& insert = {}, const ScanOptions& scan = {});

struct FaceRegistration {
  PreparedFace source, target;
  SurfaceGraphPair graphs;
  Registration
      registration;  ///< source.surface / target.surface: the graph surfaces as registered; its
                     ///< source.map is not computed by registration (h needs only φ2), see source_map
  SurfaceMap
      source_map;  ///< φ1, the source's own map with its graph (for pictures and checks), when asked for
  double seconds_prepare = 0, seconds_graph = 0, seconds_register = 0;
};

/// The whole registration (method: intrinsic by default; uniform and disk for the baselines, through the same
/// graphs). Throws InvalidInputError / TopologyError with one line naming the surface, landmark or edge.
FaceRegistration register_faces(PreparedFace source, PreparedFace target, const SurfaceGraphDesign& design,
                                RegistrationMethod method = RegistrationMethod::Intrinsic,
                                bool source_map = true, const std::string& source_name = "source",
                                const std::string& target_name = "target");

/// Per landmark (#landmarks) the distance from where the registration takes the source's landmark vertex to
/// the target's landmark vertex, in the source's units (the target aligned): about 0 for a landmark that is a
/// graph node, the carried error for one left out (SurfaceGraphPair::unpinned_landmarks).
Eigen::VectorXd landmark_residuals(const FaceRegistration& r);

/// V_t = (1 − t)·V1 + t·V1′ on the registered source mesh (#V × 3, registration.source.surface indexing).
Eigen::MatrixX3d morph_positions(const Registration& r, double t);

/// Per-vertex RGB (0..255, #V × 3) of the registered source surface from its input colours (#input × 3),
/// through the exact prolongation.
Eigen::MatrixXd prepared_colors(const LabeledSurface& s, const Eigen::MatrixXd& input_colors);
/// Per-vertex colours of an input surface from a texture image: (u, v) per input vertex, v up (OBJ
/// convention), bilinear. `rgb`: width × height × 3 bytes, row-major, top row first.
Eigen::MatrixXd texture_colors(const Eigen::MatrixX2d& uv, const unsigned char* rgb, int width, int height);

/// The registration as a correspondence between the input surfaces: source input vertices kept as they were
/// (not cut or filled) are mapped onto the target input face their image lies in; images on a target fill
/// face (an eye or mouth hole) or on a face made by the graph insertion inside it stay unmapped (`on_fill`
/// counts them).
Correspondence face_input_correspondence(const FaceRegistration& r, int target_input_vertices,
                                         const Mesh& target_input, int* on_fill = nullptr);

/// A similarity x ↦ scale·R·x + t (R a rotation).
struct Similarity {
  double scale = 1;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::MatrixX3d apply(const Eigen::MatrixX3d& points) const;
};
/// The least-squares similarity taking points `from` onto `to` (#P × 3 each, P ≥ 3, not collinear): how the
/// target is brought into the source's frame before morphing (a face scan in mm and a template in other
/// units). Throws InvalidInputError for different counts or a degenerate set.
Similarity fit_similarity(const Eigen::MatrixX3d& from, const Eigen::MatrixX3d& to);

/// A shaded picture of a surface with per-vertex RGB (#V × 3, 0..255), seen along `view` (from the camera
/// towards the surface) with `up` up, as an RgbImage (for frames, contact sheets and GIFs).
RgbImage render_colored(const Mesh& mesh, const Eigen::MatrixXd& colors, const Eigen::Vector3d& view,
                        const Eigen::Vector3d& up, int width = 360, int height = 400);

/// Report of a registration (graph, maps, h, timings) as JSON.
nlohmann::json face_registration_to_json(const FaceRegistration& r);

}  // namespace gcmap::morph
