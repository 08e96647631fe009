#pragma once
// The report of one registration, as `gcmap register` writes it to report.json and the Python binding returns
// it: checks of h (flips, degenerate faces, spread and repaired regions), Dice on the refined and the
// original labels, the refinement, relaxation and alignment stages, and every score the caller asks for
// (held-out parcellation, truth, a sphere.reg, a reference registration, the other methods as baselines), all
// scored by the same function on the same source faces (eval/score_registration.hpp). Written once, so that
// the two front-ends cannot drift apart.
#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"
#include "gcmap/register/register_pair.hpp"

namespace gcmap {

/// What a registration is scored against besides its own constraint labels. Every member is optional.
struct RegistrationScoring {
  /// A held-out parcellation of both surfaces (input indexing; not a constraint). The target's names are
  /// matched to the source's here (exact, then normalised), ignoring the cut. Both or neither.
  std::optional<Labels> held_source, held_target;
  std::vector<std::string> held_names;  ///< what the report calls them (file names), source then target
  /// Per source *input* vertex its true image on the target (a generated pair's truth.csv); empty: none.
  Eigen::MatrixX3d truth;
  /// Two spheres whose nearest points give another correspondence (FreeSurfer's ?h.sphere.reg): scored as a
  /// baseline row named sphere_label. Same vertices as the input surfaces.
  std::optional<Mesh> sphere_source, sphere_target;
  std::string sphere_label = "sphere.reg";
  /// A reference registration as two spheres (e.g. the HCP's): the distance of ours to it on the target.
  std::optional<Mesh> reference_source, reference_target;
  bool baselines = false;  ///< also register with the other methods (no relaxation) and score them
  std::vector<std::string> feature_names;  ///< the user's own alignment maps, for the report
  /// What validate_scoring's messages call the two sphere pairs (the CLI: their file names).
  std::string sphere_names = "sphere.reg", reference_names = "the reference registration";
};

/// Checks `s` against the input surfaces' vertex counts; throws InvalidInputError naming what disagrees.
void validate_scoring(const RegistrationScoring& s, int source_vertices, int target_vertices);

/// The report of `p`, registered with `options` from input labels `source_labels` / `target_labels` (input
/// indexing; the target's table with its names matched to the source's) onto `target_input`. Keys: source,
/// target, method, seconds.total, flipped_faces, degenerate_faces, located_by_nearest, released, h_spread,
/// h_repair, dice_refined_labels, dice (and held_out_dice, truth_error, truth_error_virtual when scored),
/// refinement, without_relaxation + relaxation, without_alignment + alignment, reference(_distance),
/// sphere_reg_baseline, comparison (one row per scored correspondence), curvature_accuracy. `cut` are the
/// medial-wall names (empty: the default ones), which are never scored.
nlohmann::json registration_report(const PairRegistration& p, const PairOptions& options,
                                   const std::vector<std::string>& cut, const Labels& source_labels,
                                   const Labels& target_labels, const Mesh& target_input,
                                   const RegistrationScoring& scoring = {});

/// The same for register_inputs' result, with its label_matching and label_parts.
nlohmann::json registration_report(const InputPairRegistration& p, const InputPairOptions& options,
                                   const Labels& source_labels, const Mesh& target_input,
                                   const RegistrationScoring& scoring = {});

/// The report as a few lines of text (what `gcmap register` prints): the method, time and flips, the
/// refinement and its merged regions, the comparison table (Dice, held-out Dice, truth error per scored
/// correspondence), the alignment and the distance to a reference.
std::string registration_summary(const nlohmann::json& report);

/// How the labels were matched and split, in a few lines, when anything was renamed, left out or constrained
/// in parts (what `gcmap register` prints before its summary); empty otherwise.
std::string label_matching_summary(const InputPairRegistration& p);

/// Why the registration must be refused, in the user's words (how many source faces fold, in which regions,
/// whether they could be re-solved, what to try), or empty when h does not fold. The disk map has no
/// constraint to repair and is never refused. `source_name` names the source surface.
std::string registration_fold_error(const PairRegistration& p, RegistrationMethod method,
                                    const std::string& source_name);

}  // namespace gcmap
