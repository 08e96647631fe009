#include "gcmap/graph/split_chords.hpp"

#include <optional>

#include "gcmap/graph/graph_chains.hpp"
#include "gcmap/mesh/split_edges.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap {
namespace {

bool share_chain(const GraphChains& g, int a, int b) {
  auto chains_of = [&](int v, int* buf) -> std::pair<const int*, const int*> {
    if (g.chain_of[v] >= 0) {
      buf[0] = g.chain_of[v];
      return {buf, buf + 1};
    }
    return {g.node_chains.data() + g.node_chain_offset[v], g.node_chains.data() + g.node_chain_offset[v + 1]};
  };
  int ba[1], bb[1];
  auto [a0, a1] = chains_of(a, ba);
  auto [b0, b1] = chains_of(b, bb);
  for (const int* p = a0; p != a1; ++p)
    for (const int* q = b0; q != b1; ++q)
      if (*p == *q) return true;
  return false;
}

}  // namespace

int split_graph_chords(LabeledSurface& s) {
  Eigen::VectorXi labels = s.face_labels;
  return split_graph_chords(s, labels);
}

int split_graph_chords(LabeledSurface& s, Eigen::VectorXi& gl, const Topology* topo) {
  std::optional<Topology> own;
  if (!topo) own.emplace(s.mesh);
  const Topology& t = own ? *own : *topo;
  const GraphChains g = extract_graph_chains(s.mesh, t, gl);
  std::vector<std::array<int, 2>> chords;
  for (int e = 0; e < t.num_edges(); ++e) {
    const int h = t.edge_halfedge(e), tw = t.twin(h);
    if (tw < 0 || gl[Topology::face_of(h)] != gl[Topology::face_of(tw)]) continue;
    const int a = t.tail(h), b = t.head(h);
    if (g.on_graph[a] && g.on_graph[b] && share_chain(g, a, b)) chords.push_back({a, b});
  }
  if (chords.empty()) return 0;
  // Inserted vertices are off the graph and every new edge touches one, so one pass removes every chord.
  const int nf = s.mesh.num_faces();
  const EdgeSplit split = split_edges(s, chords);
  gl.conservativeResize(s.mesh.num_faces());
  for (size_t i = 0; i < split.face_parent.size(); ++i)
    gl[nf + static_cast<int>(i)] = gl[split.face_parent[i]];
  return static_cast<int>(chords.size());
}

}  // namespace gcmap
