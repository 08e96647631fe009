#pragma once
// The vertex-level skeleton of the atlas graph (METHOD §2): which mesh vertices lie on region boundaries,
// which of them are nodes, and the chains of boundary mesh edges between nodes.
#include <Eigen/Core>
#include <vector>

#include "gcmap/mesh/mesh.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap {

/// Region id used for the outside of a disk.
inline constexpr int kOutsideRegion = -2;

struct GraphChains {
  std::vector<char> on_graph;  ///< vertex touches two or more face labels, or the mesh boundary
  std::vector<char> is_node;   ///< interior: ≥3 labels; boundary: ≥2 labels
  /// Each chain: mesh vertices from node to node (first == last for a closed loop without nodes).
  std::vector<std::vector<int>> chains;
  /// Labels on the left and right of each chain (kOutsideRegion for the outside of the disk).
  std::vector<std::pair<int, int>> chain_regions;
  /// Chain of every on-graph vertex that is not a node, else -1.
  std::vector<int> chain_of;
  /// Chains incident to each node (CSR over vertices; empty for non-nodes).
  std::vector<int> node_chain_offset, node_chains;
};

/// Builds the chains. Precondition: `topo` is the topology of `mesh`; face_labels has #F entries and every
/// label forms one contiguous fan around each vertex (run `clean_regions` first), so non-node graph vertices
/// have exactly two incident boundary edges. Throws TopologyError otherwise, naming the vertex. `pinned` (#V,
/// optional): graph vertices that are nodes whatever their labels (the corners of a rectangle domain,
/// landmarks where only two regions meet); pinned vertices off the graph are ignored.
GraphChains extract_graph_chains(const Mesh& mesh, const Topology& topo, const Eigen::VectorXi& face_labels,
                                 const std::vector<char>* pinned = nullptr);

}  // namespace gcmap
