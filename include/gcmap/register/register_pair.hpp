#pragma once
// The whole registration of one pair, as `gcmap register`, the Python binding and the cohort run it: the
// target's label names matched to the source's, both surfaces prepared, their graphs refined to consistency
// when they differ, then registered with relaxation of the virtual curves (METHOD §5–6).
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gcmap/graph/atlas_graph.hpp"
#include "gcmap/mesh/labels.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/register/align_features.hpp"
#include "gcmap/register/label_parts.hpp"
#include "gcmap/register/match_labels.hpp"
#include "gcmap/register/refine_graphs.hpp"
#include "gcmap/register/register_surfaces.hpp"

namespace gcmap {

struct PairOptions {
  RegistrationMethod method = RegistrationMethod::Intrinsic;
  MapOptions map;
  /// Refinement when the two graphs differ or have two-edged regions (never for the disk map, which has no
  /// graph constraint). Its progress callback, if any, is called as refine_pair calls it.
  RefineOptions refine;
  int relax_range = 2;  ///< rings over which relaxation ramps up (1..3); 0: no relaxation
  bool keep_unrelaxed =
      false;  ///< also compose the registration without relaxation (Registration::unrelaxed)
  /// In-region alignment of folding features after h and the relaxation (align_features.hpp): the features
  /// computed on both prepared surfaces, in this order, followed by the columns of source_features /
  /// target_features. No feature at all: no alignment. Never for the disk method.
  std::vector<FeatureKind> align;
  /// The user's own per-vertex maps (e.g. ?h.sulc, myelin), one column per map, rows in the *input* indexing
  /// of each surface (carried to the prepared vertices by their prolongation). Both or neither; same column
  /// count.
  Eigen::MatrixXd source_features, target_features;
  AlignOptions align_options;
  /// Names of the two surfaces in error messages (file names in the CLI).
  std::string source_name = "the source", target_name = "the target";
  /// The source's atlas graph when the caller has it already (a cohort's template, extracted once); it must
  /// be the graph of the prepared source passed to register_pair. Null: extracted here.
  const AtlasGraph* source_graph = nullptr;
  /// Throws InvalidInputError for a relax_range outside 0..3 (register_pair calls it first).
  void validate() const;
};

struct PairRegistration {
  /// Both surfaces as registered: prepared, then refined in place when refinement ran (their prepare reports
  /// kept).
  PreparedSurface source, target;
  std::optional<RefineReport> refinement;  ///< set when refinement ran
  /// Vertices on the virtual curves (touched by refinement) of each surface, in its prepared indexing; empty
  /// when refinement did not run. Relaxation acts there, and the truth error is also reported there.
  std::vector<char> virtual_source, virtual_target;
  RegistrationOptions options;  ///< what register_surfaces ran with (baselines reuse it with another method)
  /// When the alignment ran, registration holds the aligned result (its h, checks, correspondence, deformed)
  /// and unaligned the same registration just before it (after relaxation); alignment has its diagnostics.
  Registration registration;
  std::optional<RegistrationStage> unaligned;
  std::optional<FeatureAlignment> alignment;
};

/// Refines prepared `source` and `target` if needed and registers them. Throws TopologyError when refinement
/// cannot make the graphs consistent (naming the unmatched edges, the attempts and the bound that stopped
/// it), and whatever refine_pair and register_surfaces throw.
PairRegistration register_pair(PreparedSurface source, PreparedSurface target,
                               const PairOptions& options = {});

/// The in-region alignment stage (align_features.hpp) on a finished registration `r`, as register_pair runs
/// it when options.align or options.source_features is set: the features computed on both registered surfaces
/// (and the user's maps, input indexing, carried by each surface's prolongation), the source's planar
/// positions aligned in the target's (relaxed) planar map with every graph and boundary vertex held, then
/// φ2⁻¹ composed again into r (h, h_checks, correspondence, deformed). `unaligned` receives r as it was,
/// `alignment` the diagnostics. Any caller with a Registration can use it — e.g. a face registration (morph)
/// with options.align = {FeatureKind::Curv}. Throws InvalidInputError on mismatched feature maps, SolverError
/// if an aligned point leaves the target domain.
void align_registration(const PairOptions& options, Registration& r,
                        std::optional<RegistrationStage>& unaligned,
                        std::optional<FeatureAlignment>& alignment);

struct InputPairOptions {
  PairOptions pair;
  PrepareOptions prepare;  ///< applied to both surfaces
  LabelMatchOptions
      labels;  ///< matching of the target's label names to the source's; ignore defaults to the cut
  /// Labels in the same number of large parts on both surfaces are constrained part by part
  /// (label_parts.hpp); parts.ignore defaults to labels.ignore.
  bool split_parts = true;
  LabelPartOptions parts;
  /// The error when no region matches names both label sets and ends with the hint (the CLI names its
  /// options).
  std::string source_labels_name = "the source labels", target_labels_name = "the target labels";
  std::string no_match_hint = "give a label map or match by label key";
};

struct InputPairRegistration : PairRegistration {
  LabelMatch label_match;  ///< how the target's labels were renamed
  Labels target_labels;    ///< the target's input labels, its table renamed after label_match (for scoring,
                           ///< transfer)
  std::vector<LabelPartSplit> split_parts;  ///< labels constrained part by part (scored as one label)
  std::vector<LabelPartChoice> kept_parts;  ///< labels in parts on one side: which part was kept
};

/// The pipeline from input meshes and per-vertex labels (input indexing): label matching (the target's table
/// renamed after it), labels split into matched parts (split_shared_label_parts), preparation of both
/// surfaces (two threads), then register_pair. Throws InvalidInputError when no region matches, and what
/// prepare_labeled_surface and register_pair throw.
InputPairRegistration register_inputs(const Mesh& source, const Labels& source_labels, const Mesh& target,
                                      Labels target_labels, const InputPairOptions& options = {});

/// JSON of a refinement report (keys as in `gcmap register`'s report.json "refinement"); `options` gives the
/// bounds.
nlohmann::json refine_report_to_json(const RefineReport& r, const RefineOptions& options);
/// JSON of the label parts: {split: [{label, parts, similarity}], kept: [{label, side, parts, similarity,
/// largest_similarity}]}.
nlohmann::json label_parts_to_json(const std::vector<LabelPartSplit>& split,
                                   const std::vector<LabelPartChoice>& kept);
/// JSON of a label match: matched count, renamed pairs with their rule, names left on either side, ambiguous
/// names.
nlohmann::json label_match_to_json(const LabelMatch& m);

}  // namespace gcmap
