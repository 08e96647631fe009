#pragma once
// Per-vertex labels with the label table FreeSurfer annotations and GIfTI label files carry.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace gcmap {

/// One entry of a label table: integer id, name and RGBA colour.
struct LabelEntry {
  int id = 0;
  std::string name;
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
};

/// The table of known labels. Ids need not be contiguous.
struct LabelTable {
  std::vector<LabelEntry> entries;

  /// Entry with this id, or nullptr.
  const LabelEntry* find(int id) const;
  /// Entry with this exact name, or nullptr.
  const LabelEntry* find(const std::string& name) const;
  /// Name of id, or "label_<id>" when the table has none (a shipped GIfTI file lists only one of its 76
  /// labels).
  std::string name_of(int id) const;
};

/// Id used for vertices that carry no label (FreeSurfer's -1).
inline constexpr int kUnlabeled = -1;

/// ids: one label id per vertex (kUnlabeled allowed); table: names and colours.
struct Labels {
  Eigen::VectorXi ids;
  LabelTable table;
};

/// Deterministic distinct colours for generated tables (golden-ratio hue steps).
LabelEntry make_label_entry(int id, std::string name);

/// Adds entries "label_<id>" (with generated colours) for ids used in `ids` but missing from the table.
void complete_label_table(Labels& labels);

}  // namespace gcmap
