#pragma once
// Scores of a correspondence between a prepared source and a target (METHOD §7): Dice on the original
// constraint labels, held-out Dice on a parcellation that was not a constraint, and the distance to a known
// truth. Every method (ours, its baselines, a sphere.reg) is scored by the same function, on the same source
// faces.
#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gcmap/eval/dice.hpp"
#include "gcmap/mesh/correspondence.hpp"
#include "gcmap/mesh/labeled_surface.hpp"
#include "gcmap/mesh/labels.hpp"
#include "gcmap/prepare/prepare.hpp"

namespace gcmap {

/// Distance between where the source vertices land and their true images (mm when the surfaces are in mm).
struct TruthError {
  double mean = 0, max = 0;
  int vertices = 0;  ///< vertices scored
};

struct CorrespondenceScore {
  DiceResult dice;                     ///< original constraint labels, ids of the source table
  std::optional<DiceResult> held_out;  ///< held-out parcellation, ids of the held-out source table
  std::optional<TruthError> truth;     ///< every original source vertex
  std::optional<TruthError>
      truth_virtual;                 ///< only those on the virtual curves (where refinement relabelled)
  std::optional<int> flipped_faces;  ///< folds of the map behind the correspondence (none for a sphere.reg)
};

/// What a correspondence is scored against. Labels are per input vertex of their surface; label tables are
/// matched by name (target names not in the source table count as unlabelled). Pointers may be null where
/// noted.
struct ScoreReference {
  const LabeledSurface* source =
      nullptr;  ///< the prepared (and refined) source the correspondence starts from
  const Labels* source_labels = nullptr;    ///< original constraint labels of the source (input indexing)
  const Labels* target_labels = nullptr;    ///< ... and of the target, names matched to the source's
  const Labels* held_source = nullptr;      ///< optional held-out parcellation of the source ...
  const Labels* held_target = nullptr;      ///< ... and of the target (both or neither)
  const Eigen::MatrixX3d* truth = nullptr;  ///< optional: per source *input* vertex, its true image
  const std::vector<char>* virtual_vertices = nullptr;  ///< optional: source vertices on virtual curves
  /// Labels that are not regions (the medial wall), by name in either table, and unlabelled vertices: a
  /// source face with one of them is not scored, and a face carried onto one counts as a miss. A
  /// parcellation's medial wall differs from the constraint atlas's (the cut), so scoring it would count
  /// atlas differences, not the map.
  std::vector<std::string> ignore_names = PrepareOptions::default_cut_names();
};

/// Scores a correspondence given per prepared source vertex as the target input vertex it lands nearest to
/// (`target_vertex`, for Dice) and the 3D point it lands on (`position`, #V × 3, for the truth). Split
/// vertices are scored by Dice (they carry their input vertex's label) but not by the truth (it exists for
/// input vertices only). Throws InvalidInputError when sizes disagree.
CorrespondenceScore score_correspondence(const ScoreReference& ref, const std::vector<int>& target_vertex,
                                         const Eigen::MatrixX3d& position);

/// Per source vertex of a registration's correspondence `c` (onto prepared `target`): the target input vertex
/// at the corner with the largest barycentric weight.
std::vector<int> nearest_target_input_vertices(const LabeledSurface& target, const Correspondence& c);

/// Per prepared source vertex: the nearest target input vertex and the point of an input-indexing
/// correspondence (e.g. a sphere.reg's), read at each vertex's input vertex. `target_input` is the target
/// mesh `c` points into.
void sample_input_correspondence(const LabeledSurface& source, const Correspondence& c,
                                 const Mesh& target_input, std::vector<int>& target_vertex,
                                 Eigen::MatrixX3d& position);

/// JSON writers, one per result type. Dice: {"overall", "mean", "per_region": {name: value}} (names from
/// `table`).
nlohmann::json dice_to_json(const DiceResult& d, const LabelTable& table);
/// {"mean", "max", "vertices"}.
nlohmann::json truth_error_to_json(const TruthError& e);
/// {"dice", "held_out_dice", "truth_error", "truth_error_virtual", "flipped_faces"} (absent parts left out).
nlohmann::json score_to_json(const CorrespondenceScore& s, const LabelTable& source_table,
                             const LabelTable* held_source_table = nullptr);

}  // namespace gcmap
