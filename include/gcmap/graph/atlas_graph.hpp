#pragma once
// The atlas graph of a labelled disk (METHOD §2, dissertation §3.3, §3.6.1): nodes, edges (vertex chains with
// their left and right regions), regions with their cyclic boundaries, node and edge keys, and the
// 3-connectivity test.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gcmap/graph/graph_chains.hpp"
#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap {

struct GraphNode {
  int vertex = -1;
  bool boundary = false;
  std::vector<int> edges;  ///< incident edges in counter-clockwise order around the vertex
  std::vector<int> key;    ///< sorted labels around the node (kOutsideRegion for the outside)
};

struct GraphEdge {
  std::vector<int>
      vertices;  ///< mesh vertices from node `from` to node `to` (first == last for a node-less loop)
  int from = -1, to = -1;   ///< node indices (-1 for a loop without nodes)
  int left = 0, right = 0;  ///< labels on either side (kOutsideRegion outside the disk)
  double length = 0;        ///< 3D length
  bool on_boundary() const { return left == kOutsideRegion || right == kOutsideRegion; }
};

enum class RegionKind { Good, TwoNodes, OneNode, NoNodes, WithHoles };
const char* region_kind_name(RegionKind k);

struct GraphRegion {
  int label = 0;
  /// Boundary cycles as vertex sequences with the region on the left; cycles[0] is the outer one.
  std::vector<std::vector<int>> cycles;
  std::vector<int> nodes;  ///< nodes along the outer cycle, in order
  std::vector<int> edges;  ///< edges bounding the region (any cycle)
  int faces = 0;
  double area = 0;
  RegionKind kind = RegionKind::Good;
};

struct AtlasGraph {
  GraphChains chains;  ///< vertex-level view (on-graph flags, chains = edges in the same order)
  std::vector<GraphNode> nodes;
  std::vector<GraphEdge> edges;
  std::vector<GraphRegion> regions;
  std::vector<int> node_of_vertex;  ///< node index per mesh vertex, -1 elsewhere

  int region_index(int label) const;
  /// Edge key: its two labels (sorted) and the keys of its two nodes (sorted), as text.
  std::string edge_key(int e) const;
  std::string node_key(int n) const;
};

/// Extracts the graph. Preconditions as for extract_graph_chains (a cleaned labelled disk).
/// `pinned`: vertices that are nodes whatever their labels (see extract_graph_chains).
AtlasGraph extract_atlas_graph(const Mesh& mesh, const Topology& topo, const Eigen::VectorXi& face_labels,
                               const std::vector<char>* pinned = nullptr);

/// Table 3.1 figures: 3-connected ("good") when every node has ≥ 3 neighbouring regions and every region has
/// ≥ 3 nodes on its boundary (and no holes).
struct ConnectivityStats {
  int regions = 0, nodes = 0, boundary_nodes = 0, edges = 0;
  int nodes_below_3_regions = 0;
  int two_node_regions = 0, one_node_regions = 0, no_node_regions = 0, regions_with_holes = 0;
  bool three_connected() const {
    return nodes_below_3_regions == 0 && two_node_regions == 0 && one_node_regions == 0 &&
           no_node_regions == 0 && regions_with_holes == 0;
  }
  int bad_regions() const {
    return two_node_regions + one_node_regions + no_node_regions + regions_with_holes;
  }
};
ConnectivityStats connectivity_stats(const AtlasGraph& g);

/// The statistics as JSON (the form used in every report).
nlohmann::json stats_to_json(const ConnectivityStats& s);

/// JSON description (nodes with positions and keys, edges, regions with names and kinds, statistics).
nlohmann::json graph_to_json(const AtlasGraph& g, const Mesh& mesh, const LabelTable& table);

}  // namespace gcmap
