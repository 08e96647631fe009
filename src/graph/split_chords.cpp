#include "gcmap/graph/split_chords.hpp"

#include <optional>

#include "gcmap/graph/graph_chains.hpp"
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
  int total = 0;
  std::optional<Topology> own;
  while (true) {
    if (topo && total == 0) {
      own.reset();
    } else {
      own.emplace(s.mesh);
    }
    const Topology& t = own ? *own : *topo;
    const GraphChains g = extract_graph_chains(s.mesh, t, gl);
    std::vector<char> busy(s.mesh.num_faces(), 0);
    std::vector<int> chosen;
    bool blocked = false;
    for (int e = 0; e < t.num_edges(); ++e) {
      const int h = t.edge_halfedge(e), tw = t.twin(h);
      if (tw < 0) continue;
      const int f1 = Topology::face_of(h), f2 = Topology::face_of(tw);
      if (gl[f1] != gl[f2]) continue;
      const int a = t.tail(h), b = t.head(h);
      if (!g.on_graph[a] || !g.on_graph[b] || !share_chain(g, a, b)) continue;
      if (busy[f1] || busy[f2]) {
        blocked = true;  // shares a face with a chosen chord: another round is needed
        continue;
      }
      busy[f1] = busy[f2] = 1;
      chosen.push_back(h);
    }
    if (chosen.empty()) break;
    const int nsplit = static_cast<int>(chosen.size());
    const int nv = s.mesh.num_vertices(), nf = s.mesh.num_faces();
    s.mesh.V.conservativeResize(nv + nsplit, 3);
    s.mesh.F.conservativeResize(nf + 2 * nsplit, 3);
    s.origin.conservativeResize(nv + nsplit, 2);
    s.origin_weight.conservativeResize(nv + nsplit);
    s.face_labels.conservativeResize(nf + 2 * nsplit);
    gl.conservativeResize(nf + 2 * nsplit);
    s.face_origin.resize(nf + 2 * nsplit);
    int m = nv, nf_next = nf;
    for (int h : chosen) {
      const int tw = t.twin(h);
      const int a = t.tail(h), b = t.head(h);
      s.mesh.V.row(m) = 0.5 * (s.mesh.V.row(a) + s.mesh.V.row(b));
      s.origin.row(m) << s.input_vertex(a), s.input_vertex(b);
      s.origin_weight[m] = 0.5;
      const int f1 = h / 3, k1 = h % 3, f2 = tw / 3, k2 = tw % 3;
      const int c = s.mesh.F(f1, (k1 + 2) % 3), d = s.mesh.F(f2, (k2 + 2) % 3);
      s.mesh.F(f1, (k1 + 1) % 3) = m;  // (a, m, c)
      s.mesh.F.row(nf_next) << m, b, c;
      s.face_labels[nf_next] = s.face_labels[f1];
      gl[nf_next] = gl[f1];
      s.face_origin[nf_next++] = s.face_origin[f1];
      s.mesh.F(f2, (k2 + 1) % 3) = m;  // (b, m, d)
      s.mesh.F.row(nf_next) << m, a, d;
      s.face_labels[nf_next] = s.face_labels[f2];
      gl[nf_next] = gl[f2];
      s.face_origin[nf_next++] = s.face_origin[f2];
      ++m;
    }
    total += nsplit;
    // Inserted vertices are off the graph, so splitting creates no new chords: done unless some were blocked.
    if (!blocked) break;
  }
  return total;
}

}  // namespace gcmap
