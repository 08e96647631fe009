#pragma once
// Matching the regions of two parcellations before registration (issue 16): an explicit map (source name ->
// target name), exact names, names normalised for the usual naming variants, or label keys (ids) for two
// files of one parcellation whose names differ by version. The match renames the target's table so that
// everything downstream, which identifies labels by name, sees one label space.
#include <string>
#include <vector>

#include "gcmap/mesh/labels.hpp"

namespace gcmap {

enum class LabelMatchMode { Name, Key };

struct LabelMatchOptions {
  /// Explicit pairs (source name, target name); they take precedence over every other rule.
  std::vector<std::pair<std::string, std::string>> map;
  /// Name: exact names, then normalised names (normalize_label_name). Key: equal label ids, names ignored.
  LabelMatchMode mode = LabelMatchMode::Name;
  bool normalize = true;
  /// Labels never matched nor reported (e.g. the medial wall), by exact or normalised name.
  std::vector<std::string> ignore;
};

/// One matched pair, with the rule that matched it ("map", "name", "normalised", "key").
struct LabelPair {
  int source_id = 0, target_id = 0;
  std::string source_name, target_name, how;
};

struct LabelMatch {
  std::vector<LabelPair> pairs;
  /// Used labels of either side that found no partner (names), and names that normalise alike within one
  /// table (so were matched by their exact name only).
  std::vector<std::string> only_source, only_target, ambiguous;
  int renamed() const;  ///< pairs whose target name differs from the source name
};

/// The name with case folded, hemisphere tokens (L, R, lh, rh, left, right, ctx) and an "ROI" token dropped,
/// and the separators . _ - and space unified: "L_V1_ROI", "lh.V1" and "v1" all give "v1".
std::string normalize_label_name(const std::string& name);

/// Matches the labels used by `source` (ids that occur) against those used by `target`. Each label is matched
/// at most once. Throws InvalidInputError when a map entry names a label absent from its table.
LabelMatch match_labels(const Labels& source, const Labels& target, const LabelMatchOptions& options = {});

/// Renames the target table after `m`: each matched target label takes its source name; an unmatched target
/// label whose name a source label also has (a different region then) gets " (target)" appended.
void apply_label_match(const LabelMatch& m, LabelTable& target);

/// Reads a label map: CSV or whitespace-separated text, two columns (source name, target name), an optional
/// header line "source,target", '#' comments. Throws IoError naming the file and line.
std::vector<std::pair<std::string, std::string>> read_label_map(const std::string& path);

/// The match as text: a table of the pairs found by a rule other than the exact name (renamed ones), then one
/// line per unmatched region ("only in source: NAME").
std::string label_match_table(const LabelMatch& m);

}  // namespace gcmap
