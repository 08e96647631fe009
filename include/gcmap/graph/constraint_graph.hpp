#pragma once
// The graph used as mapping constraint (METHOD §2, dissertation §3.6.1): the atlas graph with its bad regions
// resolved by releasing edges, i.e. by merging a bad region with a neighbour for the purpose of mapping.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "gcmap/graph/atlas_graph.hpp"

namespace gcmap {

/// One release: `label` is mapped as part of region `into`; `why` says which rule applied.
struct RegionMerge {
  int label = 0, into = 0;
  std::string why;
};

/// The regions a constraint graph released, as every report gives them ("released"): a list of {region,
/// mapped_inside, why}.
nlohmann::json released_to_json(const std::vector<RegionMerge>& merges, const LabelTable& table);

struct ConstraintGraph {
  Eigen::VectorXi face_regions;  ///< per face: the label of the constraint region it belongs to
  AtlasGraph graph;              ///< graph of face_regions: every region has ≥ 3 nodes and no holes
  ConnectivityStats original;    ///< statistics of the atlas graph before any release (Table 3.1)
  std::vector<RegionMerge> merges;
};

/// Resolves bad regions until the graph is 3-connected: a two-edged region keeps one edge (the one on the
/// disk boundary if any, else the longer) and releases the other; a region with one or no node on its
/// boundary, and every region enclosed by another, is mapped as part of the region around it. Throws
/// TopologyError naming the regions when fewer than two regions remain (a surface with one region, or labels
/// that cannot give a graph).
ConstraintGraph build_constraint_graph(const Mesh& mesh, const Topology& topo,
                                       const Eigen::VectorXi& face_labels, const LabelTable& table);

/// The same, but first applying `merges` given by label name (region, into) — how a second surface is made to
/// release exactly what the first one released. Names missing from `table` are skipped.
ConstraintGraph build_constraint_graph(const Mesh& mesh, const Topology& topo,
                                       const Eigen::VectorXi& face_labels, const LabelTable& table,
                                       const std::vector<std::pair<std::string, std::string>>& merges);

}  // namespace gcmap
