#pragma once
// Synthetic cortex: deterministic genus-0 hemispheres with gyral folding and a Voronoi parcellation, subjects
// made from a base by a known warp, and cohorts with a planted regional effect. The project's embedded
// default data.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"

namespace gcmap {

struct SynthOptions {
  int vertices = 20000;  ///< target vertex count; the result has 6k²+2 vertices for the nearest k (1k .. 1M+)
  int regions = 34;      ///< parcels, plus one medial-wall label "unknown" (id 0)
  std::uint64_t seed = 1;
  double fold_depth = 0.08;       ///< radial folding amplitude, relative to the radius
  double fold_frequency = 9.0;    ///< spatial frequency of the folding on the unit sphere
  double medial_wall_angle = 38;  ///< angular radius (degrees) of the medial-wall cap around +x
  /// Long thin strip regions ("strip_NN", ids after the parcels): each a band along part of the boundary
  /// between two neighbouring parcels, both of which keep one piece; its half-width is 1.5 mesh spacings (at
  /// least 0.9°).
  int thin_strips = 0;
  /// Protrusions: finger-like bumps (height 0.4 of the radius, angular width 2.3°) at the centres of parcels,
  /// inside the parcel: harmonic and mean-value maps shrink their tips exponentially.
  int protrusions = 0;
};

/// A generated surface. sphere: #V×3 unit vectors, the surface's own spherical parameter (like ?h.sphere).
/// held_out: a second, finer parcellation (2 × regions cells, "parcel_NNN") for scoring registrations on
/// labels that were not constraints; in a subject it is laid out at the true base parameter, so planted flips
/// never touch it.
struct SynthSurface {
  Mesh mesh;
  Labels labels;
  Eigen::MatrixX3d sphere;
  Labels held_out;
};

/// The base hemisphere (left hemisphere convention: lateral side towards −x, medial wall at +x, millimetres).
SynthSurface synth_hemisphere(const SynthOptions& options);

struct SubjectOptions {
  int vertices = -1;  ///< resolution of the subject mesh (−1: the base's)
  std::uint64_t seed = 2;
  double warp = 0.12;             ///< amplitude of the smooth tangential warp of the sphere
  int flips = 0;                  ///< requested number of atlas-graph edge flips relative to the base
  double seed_jitter = 0.0;       ///< random angular jitter of the parcel seeds (radians)
  double fold_variation = 0.25;   ///< extra folding, relative to fold_depth
  double sphere_reg_error = 0.0;  ///< angular error (radians, amplitude) of the written ?h.sphere.reg
};

/// A subject with its ground truth. truth_sphere: per subject vertex, the base's spherical parameter of the
/// true corresponding point; truth_points: that point on the (smooth) base surface. sphere_reg: a registered
/// sphere as FreeSurfer would write it (radius 100), with the requested error. flips_measured counts region
/// adjacencies present in exactly one of base and subject, divided by two.
struct SynthSubject {
  SynthSurface surface;
  Eigen::MatrixX3d truth_sphere, truth_points, sphere_reg;
  int flips_requested = 0, flips_measured = 0;
};

SynthSubject synth_subject(const SynthOptions& base, const SubjectOptions& options);

/// A subject grown from a given base surface (e.g. fsaverage5, with its parcellation and its spherical
/// parameter `base.sphere`, unit vectors): the same mesh connectivity; each vertex v truly corresponds to the
/// base point at warp(sphere_v) (a smooth tangential warp of amplitude options.warp), sits there with extra
/// folding along the normal (±fold_variation · 4 mm) and a global 3D deformation, and carries the base's
/// label found there (dominant corner). Its own sphere is the base's. Planted flips, seed jitter and another
/// resolution need the generated base: those options throw InvalidInputError, as do a sphere or labels that
/// do not match the base mesh.
SynthSubject synth_subject_from(const SynthSurface& base, const SubjectOptions& options);

/// Region adjacencies (label pairs sharing a mesh edge, smaller id first), for flip counting.
std::vector<std::pair<int, int>> region_adjacency(const Mesh& mesh, const Eigen::VectorXi& vertex_labels);

struct CohortOptions {
  int subjects = 20;                           ///< half controls (group 0), half patients (group 1)
  double effect = 0.4;                         ///< thickness change (mm) in the effect regions for group 1
  std::vector<int> effect_regions{3, 11, 20};  ///< label ids carrying the effect
  double noise = 0.1;                          ///< per-vertex noise (mm)
  SubjectOptions subject;                      ///< template for every subject (seed is varied)
};

/// Thickness-like attribute of one subject: smooth field + planted effect on the base labels at truth_sphere.
Eigen::VectorXd synth_thickness(const SynthOptions& base, const SynthSubject& subject, int group,
                                const CohortOptions& cohort, std::uint64_t seed);

/// Check every option before any work (synth_hemisphere, synth_subject and synth_thickness call them): counts
/// in range, every real finite and in a range where the generator stays valid (fold_depth and warp in [0,
/// 0.5], angles in [0, π], medial_wall_angle in (0, 90), fold_frequency in (0, 100], effect in [-10, 10] mm,
/// noise in [0, 10] mm). Throws InvalidInputError naming the option (as its command-line flag) and the value.
void check_synth_options(const SynthOptions& options);
void check_subject_options(const SubjectOptions& options);
void check_cohort_options(const CohortOptions& options);

/// Output layout of generated subjects.
enum class SynthFormat { FreeSurfer, Gifti, Ply };

/// Writes a subject folder: surf/ with the white surface, the sphere and the registered sphere, label/ with
/// the parcellation and the held-out one (lh.heldout.*), and for subjects truth.csv (base sphere point and
/// base surface point per vertex). FreeSurfer: lh.white, lh.sphere, lh.sphere.reg, lh.aparc.annot; GIfTI: the
/// same names with .surf.gii / .label.gii; PLY: lh.white.ply with the labels as a vertex property and in
/// colour, spheres as PLY, labels also as CSV. Returns the written paths (the surface and the labels first).
std::vector<std::string> write_synth_subject(const std::string& dir, const SynthSurface& surface,
                                             const SynthSubject* subject,
                                             SynthFormat format = SynthFormat::FreeSurfer);

}  // namespace gcmap
