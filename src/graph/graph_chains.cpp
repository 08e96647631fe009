#include "gcmap/graph/graph_chains.hpp"

#include <algorithm>
#include <string>

#include "gcmap/errors.hpp"

namespace gcmap {
namespace {

// Labels on the two sides of the edge of half-edge h: (left = face of h, right = face of twin or outside).
std::pair<int, int> sides(const Topology& t, const Eigen::VectorXi& fl, int h) {
  const int tw = t.twin(h);
  return {fl[Topology::face_of(h)], tw < 0 ? kOutsideRegion : fl[Topology::face_of(tw)]};
}

}  // namespace

GraphChains extract_graph_chains(const Mesh& mesh, const Topology& t, const Eigen::VectorXi& fl,
                                 const std::vector<char>* pinned) {
  const int nv = mesh.num_vertices();
  GraphChains g;
  g.on_graph.assign(nv, 0);
  g.is_node.assign(nv, 0);
  g.chain_of.assign(nv, -1);
  // Graph edges: boundary edges and edges between different labels.
  auto is_graph_he = [&](int h) {
    const auto [l, r] = sides(t, fl, h);
    return l != r;
  };
  std::vector<int> labels;
  for (int v = 0; v < nv; ++v) {
    auto [hb, he] = t.ring_halfedges(v);
    labels.clear();
    for (const int* p = hb; p != he; ++p)
      if (*p >= 0) labels.push_back(fl[Topology::face_of(*p)]);
    std::sort(labels.begin(), labels.end());
    const int distinct = static_cast<int>(std::unique(labels.begin(), labels.end()) - labels.begin());
    const bool boundary = t.is_boundary_vertex(v);
    g.on_graph[v] = boundary || distinct >= 2;
    g.is_node[v] = boundary ? distinct >= 2 : distinct >= 3;
    if (pinned && v < static_cast<int>(pinned->size()) && (*pinned)[v] && g.on_graph[v]) g.is_node[v] = 1;
  }
  // Graph half-edges out of each vertex (one per undirected graph edge and direction).
  auto graph_out = [&](int v, std::vector<int>& out) {
    out.clear();
    auto [hb, he] = t.ring_halfedges(v);
    for (const int* p = hb; p != he; ++p) {
      int h = *p;
      if (h < 0) {
        // Last boundary neighbour: the edge to it belongs to the previous face; use that face's incoming
        // half-edge.
        const int hin = Topology::prev(*(p - 1));  // runs from the last neighbour to v
        out.push_back(-1 - hin);                   // encoded: reversed
        continue;
      }
      if (is_graph_he(h)) out.push_back(h);
    }
  };
  // Walk helpers over encoded directed edges: e >= 0 is half-edge h (v = tail), e < 0 is reversed half-edge.
  auto tip = [&](int e) { return e >= 0 ? t.head(e) : t.tail(-1 - e); };
  auto edge_id = [&](int e) { return t.edge_of(e >= 0 ? e : -1 - e); };
  auto left_right = [&](int e) {
    if (e >= 0) return sides(t, fl, e);
    const auto [l, r] = sides(t, fl, -1 - e);
    return std::make_pair(r, l);
  };
  std::vector<char> edge_used(t.num_edges(), 0);
  std::vector<int> out, out2;
  auto walk = [&](int start_v, int e0) {
    std::vector<int> chain{start_v};
    const auto regions = left_right(e0);
    int e = e0;
    while (true) {
      edge_used[edge_id(e)] = 1;
      const int w = tip(e);
      chain.push_back(w);
      if (g.is_node[w] || w == start_v) break;
      graph_out(w, out2);
      int nxt = 0, count = 0;
      for (int c : out2)
        if (edge_id(c) != edge_id(e)) nxt = c, ++count;
      if (count != 1)
        throw TopologyError(
            "graph vertex " + std::to_string(w) + " has " + std::to_string(count + 1) +
            " region-boundary edges but fewer than 3 labels (a label touches it in several fans)");
      e = nxt;
    }
    g.chains.push_back(std::move(chain));
    g.chain_regions.push_back(regions);
  };
  for (int v = 0; v < nv; ++v) {
    if (!g.is_node[v]) continue;
    graph_out(v, out);
    for (int e : out)
      if (!edge_used[edge_id(e)]) walk(v, e);
  }
  // Remaining graph edges are closed loops around node-less regions.
  for (int v = 0; v < nv; ++v) {
    if (!g.on_graph[v] || g.is_node[v]) continue;
    graph_out(v, out);
    for (int e : out)
      if (!edge_used[edge_id(e)]) {
        walk(v, e);
        break;
      }
  }
  g.node_chain_offset.assign(nv + 1, 0);
  for (size_t c = 0; c < g.chains.size(); ++c) {
    const auto& ch = g.chains[c];
    for (size_t i = 1; i + 1 < ch.size(); ++i) g.chain_of[ch[i]] = static_cast<int>(c);
    if (ch.front() != ch.back() || g.is_node[ch.front()]) {
      ++g.node_chain_offset[ch.front() + 1];
      ++g.node_chain_offset[ch.back() + 1];
    } else {
      g.chain_of[ch.front()] = static_cast<int>(c);
    }
  }
  for (int v = 0; v < nv; ++v) g.node_chain_offset[v + 1] += g.node_chain_offset[v];
  g.node_chains.assign(g.node_chain_offset[nv], -1);
  std::vector<int> fill(g.node_chain_offset.begin(), g.node_chain_offset.end() - 1);
  for (size_t c = 0; c < g.chains.size(); ++c) {
    const auto& ch = g.chains[c];
    if (ch.front() == ch.back() && !g.is_node[ch.front()]) continue;
    g.node_chains[fill[ch.front()]++] = static_cast<int>(c);
    g.node_chains[fill[ch.back()]++] = static_cast<int>(c);
  }
  return g;
}

}  // namespace gcmap
