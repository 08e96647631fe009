#pragma once
// Internal to the refinement: the merge fallback (issue 16). The regions of a conflict the local contractions
// leave are relabelled as one constraint region on every surface; the merged labels remember their original
// members.
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "gcmap/register/compare_graphs.hpp"
#include "refine_common.hpp"

namespace gcmap::refine_detail {

/// The fallback's state over the surfaces: the original members of every merged label.
class Merger {
 public:
  std::map<std::string, std::vector<std::string>> members;  ///< merged label name -> original names
  std::map<std::string, std::vector<std::string>> why;  ///< merged label name -> the conflicts that forced it

  /// The original region names a current label stands for (itself when it was never merged).
  std::vector<std::string> originals(const std::string& name) const {
    const auto it = members.find(name);
    return it == members.end() ? std::vector<std::string>{name} : it->second;
  }
  /// Index of the group giving up fewest original regions (the first of those). Precondition: groups not
  /// empty.
  size_t fewest_originals(const std::vector<std::set<std::string>>& groups) const;

  /// Relabels every group (current label names) as one new label on all surfaces, cleans the unions like
  /// preparation does and re-extracts each surface's graph.
  void apply(const std::vector<std::set<std::string>>& groups,
             const std::vector<std::vector<std::string>>& reasons, std::vector<LabeledSurface*> surfaces,
             std::vector<std::optional<Topology>*> topologies, std::vector<AtlasGraph*> graphs,
             std::vector<std::vector<char>*> virtual_faces);
};

/// The regions of each remaining conflict of `cmp`, each widened to one connected piece on both surfaces, and
/// the conflicts that gave them. Regions present on one surface only go with their longest-boundary
/// neighbour.
void conflict_groups(const GraphComparison& cmp, const AtlasGraph& ga, const LabelTable& ta,
                     const AtlasGraph& gb, const LabelTable& tb, std::vector<std::set<std::string>>& groups,
                     std::vector<std::vector<std::string>>& reasons, bool unite, bool only_missing);

}  // namespace gcmap::refine_detail
