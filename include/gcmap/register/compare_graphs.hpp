#pragma once
// Graph consistency of two labelled surfaces (METHOD §5, dissertation §4.4.1, Table 4.1): node and edge
// matching by keys in a label space shared by name, ties resolved by adjacency.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gcmap/graph/atlas_graph.hpp"
#include "gcmap/mesh/labeled_surface.hpp"
#include "gcmap/mesh/labels.hpp"

namespace gcmap {

struct GraphComparison {
  std::vector<std::string> shared_labels, only_a, only_b;  ///< label names
  std::vector<int> node_match_a;                           ///< node of A -> node of B, or -1
  std::vector<int> node_match_b;                           ///< node of B -> node of A, or -1
  std::vector<int> edge_match_a;                           ///< edge of A -> edge of B, or -1
  std::vector<int> edge_match_b;
  int ambiguous_node_keys = 0;  ///< keys carried by several nodes (resolved by adjacency)
  int two_edged_a = 0, two_edged_b = 0;
  /// 3D lengths of the unmatched edges, relative to the total edge length of their graph (Fig. 4.7).
  std::vector<double> unmatched_edge_length_a, unmatched_edge_length_b;

  int matched_nodes() const;
  int matched_edges() const;
  bool consistent() const;  ///< every node and edge of both graphs matched, same labels
};

/// Matches graph `a` (labels named by `ta`) against `b` (named by `tb`). Labels are identified by name, so
/// two parcellations that number the same regions differently compare correctly. Throws InvalidInputError
/// when the two label tables share no region name.
GraphComparison compare_graphs(const AtlasGraph& a, const LabelTable& ta, const AtlasGraph& b,
                               const LabelTable& tb);

/// The same for two prepared surfaces: builds both topologies and atlas graphs, then compares them.
GraphComparison compare_surfaces(const LabeledSurface& a, const LabeledSurface& b);

nlohmann::json comparison_to_json(const GraphComparison& c, const AtlasGraph& a, const AtlasGraph& b,
                                  const LabelTable& ta, const LabelTable& tb);

}  // namespace gcmap
