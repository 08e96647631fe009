#pragma once
// Regions that two surfaces both show in several large pieces (issue 16). A coarse mesh cuts a thin or curved
// region in two: Glasser's V2 lies as a dorsal and a ventral half on both fsaverage5 and fs_LR, parted by V1
// at the occipital pole. Preparation keeps one piece per label and gives the others to a neighbour, and
// nothing makes the two surfaces keep the same half. Matching the pieces first, and keeping each as its own
// constraint region, keeps both halves as constraints on both surfaces; where only one surface has pieces
// (fsaverage5's DVT), the piece like the other surface's region is the one kept.
#include <string>
#include <vector>

#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"

namespace gcmap {

struct LabelPartOptions {
  /// A piece counts as a part when it has at least this share of its label's vertices (on its surface).
  double min_share = 0.2;
  int min_vertices = 3;
  int max_parts = 4;
  /// The parts of a label are matched by the labels around them; below this cosine similarity of the two
  /// neighbourhoods (for any matched pair) the label is left alone.
  double min_similarity = 0.3;
  /// Labels never split (the medial wall), by exact name.
  std::vector<std::string> ignore;
};

struct LabelPartSplit {
  std::string name;       ///< the label as given
  int parts = 0;          ///< parts on each surface; parts 2.. are named "NAME (part k)"
  double similarity = 0;  ///< the smallest neighbourhood similarity of a matched pair
};

/// A label in parts on one surface only: the part most like the other surface's region is kept and the others
/// go to their main neighbour (preparation would keep the largest by area).
struct LabelPartChoice {
  std::string name;
  std::string side;  ///< "source" or "target": the surface with the parts
  int parts = 0;
  double similarity = 0;          ///< of the kept part to the other surface's region
  double largest_similarity = 0;  ///< of the largest part
};

struct LabelParts {
  Labels source, target;  ///< copies of the inputs with parts 2.. relabelled to new entries of the same name
  std::vector<LabelPartSplit> split;
  std::vector<LabelPartChoice> kept;
  /// Whether `source` / `target` differ from the labels given.
  bool source_changed() const { return !split.empty() || changed_side("source"); }
  bool target_changed() const { return !split.empty() || changed_side("target"); }

 private:
  bool changed_side(const char* side) const {
    for (const LabelPartChoice& c : kept)
      if (c.side == side) return true;
    return false;
  }
};

/// Finds labels (by name: the target table already renamed by apply_label_match) that lie in the same number
/// k >= 2 of parts on both surfaces (vertex-connected pieces of at least min_share of the label, at most
/// max_parts), matches the parts of the two surfaces by the labels around them (every assignment tried) and
/// gives parts 2..k new labels "NAME (part k)" on both. A label in parts on one surface and in one on the
/// other keeps, on the first, the part most like the other's region (LabelPartChoice). The original labels
/// are not changed; score against them. Preconditions: label ids have one entry per vertex; F indexes V.
LabelParts split_shared_label_parts(const Mesh& source, const Labels& source_labels, const Mesh& target,
                                    const Labels& target_labels, const LabelPartOptions& options = {});

}  // namespace gcmap
