#pragma once
// Internal to the refinement (refine_graphs.hpp): region pairs by name, the sectors around a vertex, and the
// state of one surface under refinement. Shared by the contraction, two-edged split and merge fallback files.
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gcmap/graph/atlas_graph.hpp"
#include "gcmap/mesh/labeled_surface.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap::refine_detail {

using Pair = std::pair<std::string, std::string>;
using PairCounts = std::map<Pair, int>;

/// A label's name; "<outside>" for kOutsideRegion.
std::string nm(const LabelTable& t, int l);
/// The region pair of edge `e` by name, sorted.
Pair pair_of(const AtlasGraph& g, const LabelTable& t, int e);
/// How often each region pair is an edge of `g`.
PairCounts pair_counts(const AtlasGraph& g, const LabelTable& t);
int count_of(const PairCounts& c, const Pair& p);

/// Labels of the face sectors around v in counter-clockwise order; the boundary gap counts as kOutsideRegion.
std::vector<int> sectors(const Topology& t, const Eigen::VectorXi& fl, int v);
/// At a node where the sectors of l and r are neighbours: the sector beyond l and the one beyond r (away from
/// each other). {kUnlabeled, kUnlabeled} when the node has fewer than three sectors or l or r occurs twice.
std::pair<int, int> beyond(const std::vector<int>& s, int l, int r);

inline bool is_region(int l) {
  return l != kUnlabeled && l != kOutsideRegion;
}

/// One surface under refinement: its topology and graph kept current.
struct SurfaceState {
  LabeledSurface* s;
  std::vector<char>* virtual_faces;
  std::optional<Topology> t;
  AtlasGraph g;
};

}  // namespace gcmap::refine_detail
