// 3-connectivity of feature graphs: cut vertices by one depth-first search (Hopcroft–Tarjan low points),
// separating pairs by removing each node (any graph) or by the faces of a plane embedding.
#include "gcmap/morph/three_connected.hpp"

#include <algorithm>
#include <cstdint>
#include <unordered_map>

namespace gcmap::morph {

bool is_biconnected(int n, const std::vector<std::vector<int>>& adj, int removed) {
  const int alive = n - (removed >= 0 && removed < n ? 1 : 0);
  if (alive <= 1) return alive == 1;
  int root = 0;
  while (root == removed) ++root;
  // Iterative DFS with discovery times and low points.
  std::vector<int> disc(n, -1), low(n, 0), parent(n, -1);
  std::vector<size_t> next(n, 0);
  std::vector<int> stack{root};
  disc[root] = low[root] = 0;
  int time = 1, seen = 1, root_children = 0;
  while (!stack.empty()) {
    const int v = stack.back();
    if (next[v] < adj[v].size()) {
      const int w = adj[v][next[v]++];
      if (w == removed || w == parent[v]) continue;
      if (disc[w] < 0) {
        disc[w] = low[w] = time++;
        parent[w] = v;
        ++seen;
        if (v == root) ++root_children;
        stack.push_back(w);
      } else {
        low[v] = std::min(low[v], disc[w]);
      }
    } else {
      stack.pop_back();
      const int p = parent[v];
      if (p >= 0) {
        low[p] = std::min(low[p], low[v]);
        if (p != root && low[v] >= disc[p]) return false;  // p separates v's subtree
      }
    }
  }
  return seen == alive && root_children <= 1;
}

namespace {

std::vector<std::vector<int>> adjacency(int n, const std::vector<std::array<int, 2>>& edges) {
  std::vector<std::vector<int>> adj(n);
  for (auto [a, b] : edges)
    if (a != b) adj[a].push_back(b), adj[b].push_back(a);
  for (auto& a : adj) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  return adj;
}

}  // namespace

bool is_three_connected(int n, const std::vector<std::array<int, 2>>& edges, const std::vector<int>& outer) {
  std::vector<std::array<int, 2>> all = edges;
  for (int v : outer) all.push_back({v, n});
  const int N = n + 1;
  if (N < 4) return false;
  const std::vector<std::vector<int>> adj = adjacency(N, all);
  if (!is_biconnected(N, adj)) return false;
  for (int x = 0; x < N; ++x)
    if (!is_biconnected(N, adj, x)) return false;
  return true;
}

bool is_three_connected_plane(int n, const std::vector<std::array<int, 2>>& edges,
                              const std::vector<std::vector<int>>& faces) {
  if (n < 4) return false;
  const std::vector<std::vector<int>> adj = adjacency(n, edges);
  size_t m = 0;
  for (const auto& a : adj) m += a.size();
  m /= 2;
  if (static_cast<long long>(n) - static_cast<long long>(m) + static_cast<long long>(faces.size()) != 2)
    return false;
  if (!is_biconnected(n, adj)) return false;
  // Per node its faces; per pair of faces the nodes they share (counted through the nodes).
  std::vector<std::vector<int>> faces_of(n);
  for (size_t f = 0; f < faces.size(); ++f) {
    std::vector<int> nodes = faces[f];
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    if (nodes.size() < 3) return false;
    for (int v : nodes) {
      if (v < 0 || v >= n) return false;
      faces_of[v].push_back(static_cast<int>(f));
    }
  }
  const auto key = [](int f, int g) {
    return (static_cast<std::uint64_t>(f) << 32) | static_cast<std::uint32_t>(g);
  };
  std::unordered_map<std::uint64_t, std::array<int, 3>> shared;  // face pair -> count, first two shared nodes
  for (int v = 0; v < n; ++v) {
    const auto& fs = faces_of[v];
    for (size_t i = 0; i < fs.size(); ++i)
      for (size_t j = i + 1; j < fs.size(); ++j) {
        auto& s = shared
                      .try_emplace(key(std::min(fs[i], fs[j]), std::max(fs[i], fs[j])),
                                   std::array<int, 3>{0, -1, -1})
                      .first->second;
        if (++s[0] > 2) return false;
        s[s[0]] = v;
      }
  }
  // Two faces sharing two nodes u, v: only the two sides of the edge uv (then exactly these two faces hold
  // both).
  std::unordered_map<std::uint64_t, int> faces_with_pair;
  for (const auto& [k, s] : shared)
    if (s[0] == 2) ++faces_with_pair[key(s[1], s[2])];
  for (const auto& [k, s] : shared) {
    if (s[0] != 2) continue;
    const int u = s[1], v = s[2];
    if (!std::binary_search(adj[u].begin(), adj[u].end(), v)) return false;
    // Every face holding u and v shares them with each other such face: 2 faces give 1 pair, 3 give 3 (with ≥
    // 3 faces two of them lie on the same side, which a 3-connected embedding does not have).
    if (faces_with_pair[key(u, v)] != 1) return false;
  }
  return true;
}

}  // namespace gcmap::morph
