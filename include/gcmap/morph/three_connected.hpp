#pragma once
// Whether a feature graph is 3-connected (METHOD §2, §3.6.1): no node, and no pair of nodes, whose removal
// disconnects it. Two tests: one for any graph (every node removed in turn, the rest tested for cut vertices,
// O(n·m)) and one for a plane graph given its faces (cut vertices once, then the faces pairwise: O(m + Σ
// deg²)).
#include <array>
#include <vector>

namespace gcmap::morph {

/// Whether a graph (nodes 0..n−1, edges) with an extra node n joined to the `outer` nodes is 3-connected: it
/// has at least 4 nodes and no separating pair. Any graph; O(n·(n + m)): every node removed once and the rest
/// checked for a cut vertex (Hopcroft–Tarjan).
bool is_three_connected(int n, const std::vector<std::array<int, 2>>& edges, const std::vector<int>& outer);

/// The same for a simple plane graph (nodes 0..n−1, no loops or repeated edges) given the node sets of its
/// faces (every face of the embedding once, the outer one included): 3-connected iff it has at least 4 nodes,
/// is connected, has no cut vertex, satisfies Euler's formula with these faces (n − m + f = 2), and every two
/// faces meet in nothing, one node, or one edge (the two faces of that edge) — the faces of a 3-connected
/// plane graph are its induced non-separating cycles. O(n + m + Σ_v deg(v)²).
bool is_three_connected_plane(int n, const std::vector<std::array<int, 2>>& edges,
                              const std::vector<std::vector<int>>& faces);

/// Whether a graph (nodes 0..n−1) is connected and has no cut vertex; `removed` ≥ 0 is left out first.
bool is_biconnected(int n, const std::vector<std::vector<int>>& adjacency, int removed = -1);

}  // namespace gcmap::morph
