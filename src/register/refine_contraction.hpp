#pragma once
// Internal to the refinement: Case 1 (dissertation §4.4.1), the contraction of one unmatched edge by
// relabelling a thin strip of faces along it, and the candidates for it.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "refine_common.hpp"

namespace gcmap::refine_detail {

/// How one edge is contracted (dissertation §4.4.1, Case 1): the strip of faces along its chain `v` on each
/// side
// goes, before the middle vertex, to the region beyond that side at the first node and, after it, to the
// region beyond it at the last node; the sides keep the middle vertex's central faces, so all regions meet
// there in one node. An edge with one end on the disk boundary is contracted onto that end (the boundary node
// stays); a region's stretch of boundary is contracted to the middle of that stretch.
struct Contraction {
  int edge = -1;
  std::vector<int> v;    // chain, first node to last (the boundary node last when onto_end)
  int side[2] = {0, 0};  // labels either side (the second kOutsideRegion for a stretch of boundary)
  int before[2] = {0, 0},
      after[2] = {0, 0};  // new label of each side's strip before / after the middle vertex
  bool onto_end = false;
  bool one_sided = false;  // only side[0]'s strip changes (a two-edged region's split)
  int middle_edge = -1;    // chain edge whose midpoint is the middle vertex (-1: as the case decides)
  std::vector<std::pair<Pair, int>> delta;  // expected change of the region-pair counts
  bool check_pairs = true;  // false: the caller checks the result (a split may also join Z and O)
  std::string what;
};

/// Plans the contraction of edge `e` of `g` (Case 1; see refine_pair for the cases). False when the edge
/// cannot be contracted this way.
bool plan_contraction(const LabeledSurface& s, const Topology& t, const AtlasGraph& g, int e, Contraction& c);

// Applies contractions whose chains have disjoint closed one-rings, all at once. First every mesh edge at a
// chain's vertices is halved, so each strip — the faces at the refined chain — is half a triangle wide and
// reaches no other region, and the middle vertex (a chain midpoint) has three faces a side. The result is
// verified (regions clean, no pinched vertex, the region adjacencies those of before minus the contracted
// edges, no node where more than max_node_regions regions meet) and undone if it fails. Returns whether it
// was applied; if so, the new topology and graph are moved into result_topology / result_graph.
bool apply_contractions(LabeledSurface& s, std::vector<char>& virtual_faces, const Topology& t,
                        const PairCounts& counts, const std::vector<Contraction>& cs, int max_node_regions,
                        std::optional<Topology>& result_topology, AtlasGraph& result_graph);

// Unmatched edges of one graph whose region pair it has more often than the other graph: pairs the other
// lacks entirely first, then shorter edges first.
std::vector<int> candidates(const AtlasGraph& g, const LabelTable& t, const std::vector<int>& edge_match,
                            const PairCounts& own, const PairCounts& other);

// When the region pairs agree but nodes still differ: unmatched edges whose two end nodes, merged, give a
// node the other graph has and this one lacks (contracting the edge creates exactly that node). Shorter edges
// first.
std::vector<int> merging_candidates(const AtlasGraph& g, const LabelTable& t,
                                    const std::vector<int>& edge_match, const AtlasGraph& other,
                                    const LabelTable& to, const std::vector<int>& other_node_match);

}  // namespace gcmap::refine_detail
