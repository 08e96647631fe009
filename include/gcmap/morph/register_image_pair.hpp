#pragma once
// Two images registered as `gcmap morph-image` does it (dissertation §6.4.1, §6.5.1), for the CLI and the
// Python module alike: their features (landmarks, detected face landmarks, or label images) made a matched
// pair of graphs and constrained meshes, the meshes registered through their intrinsic maps, the result
// checked, and its report.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "gcmap/mesh/labels.hpp"
#include "gcmap/morph/feature_graph.hpp"
#include "gcmap/morph/label_graph.hpp"
#include "gcmap/morph/morph_images.hpp"
#include "gcmap/morph/register_images.hpp"
#include "gcmap/render/rgb_image.hpp"

namespace gcmap::morph {

/// What the graphs are built from: exactly one kind. Names are used in messages and in the report.
struct ImagePairFeatures {
  enum class Kind { Landmarks, DetectFaces, Labels };
  Kind kind = Kind::Landmarks;
  io::ImageLandmarks landmarks_a,
      landmarks_b;  ///< Kind::Landmarks: #L×2 pixels each, the same count and order
  std::string landmarks_name_a = "landmarks A", landmarks_name_b = "landmarks B";
  LabelImage labels_a, labels_b;  ///< Kind::Labels: the images' sizes, the same label set
  std::string labels_name_a = "labels A", labels_name_b = "labels B";
  std::string name_a = "A", name_b = "B";  ///< the images
};

/// How image B is brought to A's aspect ratio when the two differ (landmarks and detected faces; label images
/// are always stretched, as their label set must stay whole): framed with black bars, cut down centrally, or
/// stretched.
enum class AspectFit { Pad, Crop, Stretch };

struct ImagePairOptions {
  AspectFit fit = AspectFit::Pad;   ///< B to A's aspect ratio (frames are at A's size)
  int border_points = 3;            ///< extra graph nodes on each image side (landmarks, faces; 0..100)
  double max_edge = 0;              ///< longest mesh edge in pixels; 0: (width + height) / 80
  int edge_points = 3;              ///< label images: extra nodes on each boundary edge (0..100)
  int island_sectors = 6;           ///< label images: sectors around an enclosed label (3..64)
  double boundary_tolerance = 1.5;  ///< label images: Douglas–Peucker tolerance in pixels
  /// Largest mesh of either image, in vertices, estimated from its size and max_edge before triangulating
  /// (the estimate is refused beyond it: --max-edge 0.3 on 512² would take minutes and gigabytes).
  int max_mesh_vertices = 250000;
};

struct ImagePairRegistration {
  ImageRegistration registration;  ///< f = φ_B⁻¹ ∘ h ∘ φ_A on A's mesh
  FeatureGraphPair graphs;         ///< landmarks: the pair's graphs; label images: their nodes alone
  io::ImageLandmarks landmarks_a,
      landmarks_b;  ///< the landmarks used (the detected ones for faces; empty for labels)
  std::optional<LabelTable> label_names;  ///< label images: label k's name and colour
  int folds = 0;                          ///< triangles of A's mesh folded somewhere along t ∈ [0, 1]
  ClassicMorph classic;                   ///< the piecewise-affine baseline over the same graph points
  /// B as registered when it was padded or cropped to A's aspect (empty: B as given); the frames use it, and
  /// B's pixel coordinates in `registration` (warped, carry_points) and `landmarks_b` are this image's
  /// (report b.fit: offset).
  RgbImage b_image;
  /// The report of `gcmap morph-image` without file names, frames and total time: a, b (width, height;
  /// faces_found and face_box when detected; b.fit {mode, width, height, offset_x, offset_y}), labels,
  /// landmarks, graph, mesh, map_a, map_b, h, composed_folded_triangles, inbetween_folds_any_t,
  /// classic_piecewise_affine, seconds.registration.
  nlohmann::json report;
};

/// Registers image `a` onto `b` through the features. Throws InvalidInputError for options out of range,
/// landmark counts that differ (naming both), label images of another size than their image (naming both),
/// and whatever pair_landmark_graph, label_graph_pair, detect_face_landmarks and register_images throw, a
/// landmark that a crop leaves outside B (naming it); SolverError when the registration is not one-to-one
/// (flipped in h, or folded after composition).
ImagePairRegistration register_image_pair(const RgbImage& a, const RgbImage& b, ImagePairFeatures features,
                                          const ImagePairOptions& options = {});

/// The frame at t with the CLI's per-frame report entry {t, folded, uncovered_pixels} (morph_frame); `b` is
/// the image as given (r.b_image is used in its place when B was padded or cropped).
RgbImage image_pair_frame(const ImagePairRegistration& r, const RgbImage& a, const RgbImage& b, double t,
                          nlohmann::json* frame_report = nullptr);

}  // namespace gcmap::morph
