#include "gcmap/register/refine_graphs.hpp"

#include <algorithm>
#include <map>
#include <set>

#include "gcmap/graph/atlas_graph.hpp"
#include "gcmap/graph/split_chords.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/prepare/clean_regions.hpp"

namespace gcmap {
namespace {

using Pair = std::pair<std::string, std::string>;

std::string nm(const LabelTable& t, int l) { return l == kOutsideRegion ? std::string("<outside>") : t.name_of(l); }

Pair pair_of(const AtlasGraph& g, const LabelTable& t, int e) {
  std::string a = nm(t, g.edges[e].left), b = nm(t, g.edges[e].right);
  if (b < a) std::swap(a, b);
  return {a, b};
}

std::set<Pair> adjacency(const AtlasGraph& g, const LabelTable& t) {
  std::set<Pair> s;
  for (int e = 0; e < static_cast<int>(g.edges.size()); ++e) s.insert(pair_of(g, t, e));
  return s;
}

// The label at node n other than the edge's two sides (and other than the outside), or kUnlabeled if not unique.
int third_label(const AtlasGraph& g, int n, int l, int r) {
  int found = kUnlabeled, count = 0;
  for (int x : g.nodes[n].key)
    if (x != l && x != r && x != kOutsideRegion) found = x, ++count;
  return count == 1 ? found : kUnlabeled;
}

// Splits the interior edge of half-edge h at its midpoint (both faces split in two, labels kept).
void split_edge(LabeledSurface& s, const Topology& t, int h) {
  const int tw = t.twin(h);
  const int a = t.tail(h), b = t.head(h);
  const int nv = s.mesh.num_vertices(), nf = s.mesh.num_faces();
  const int extra = tw >= 0 ? 2 : 1;
  s.mesh.V.conservativeResize(nv + 1, 3);
  s.mesh.F.conservativeResize(nf + extra, 3);
  s.origin.conservativeResize(nv + 1, 2);
  s.origin_weight.conservativeResize(nv + 1);
  s.face_labels.conservativeResize(nf + extra);
  s.face_origin.resize(nf + extra);
  s.mesh.V.row(nv) = 0.5 * (s.mesh.V.row(a) + s.mesh.V.row(b));
  s.origin.row(nv) << s.input_vertex(a), s.input_vertex(b);
  s.origin_weight[nv] = 0.5;
  int next = nf;
  for (int he : {h, tw}) {
    if (he < 0) continue;
    const int f = he / 3, k = he % 3;
    const int w = s.mesh.F(f, (k + 1) % 3), c = s.mesh.F(f, (k + 2) % 3);
    s.mesh.F(f, (k + 1) % 3) = nv;  // (u, m, c)
    s.mesh.F.row(next) << nv, w, c;
    s.face_labels[next] = s.face_labels[f];
    s.face_origin[next] = s.face_origin[f];
    ++next;
  }
}

struct Relabel {
  std::vector<std::pair<int, int>> faces;  // (face, new label)
};

// Faces of label l or r incident to vertex v get `to`.
void take_fan(const Topology& t, const Eigen::VectorXi& fl, int v, int l, int r, int to, Relabel& out) {
  auto [hb, he] = t.ring_halfedges(v);
  for (const int* h = hb; h != he; ++h)
    if (*h >= 0) {
      const int f = Topology::face_of(*h);
      if (fl[f] == l || fl[f] == r) out.faces.push_back({f, to});
    }
}

// Plans the contraction of edge e of surface s; returns false when no rule applies.
bool plan_contraction(const LabeledSurface& s, const Topology& t, const AtlasGraph& g, int e, Relabel& plan,
                      std::string& what, std::vector<int>& splits) {
  const GraphEdge& ed = g.edges[e];
  const auto& v = ed.vertices;
  const int n = static_cast<int>(v.size()) - 1;
  if (ed.from < 0 || n < 1) return false;
  const bool b0 = g.nodes[ed.from].boundary, b1 = g.nodes[ed.to].boundary;
  const int L = ed.left, R = ed.right;
  auto fan_size = [&](int vert, int label) {
    int c = 0;
    auto [hb, he] = t.ring_halfedges(vert);
    for (const int* h = hb; h != he; ++h) c += *h >= 0 && s.face_labels[Topology::face_of(*h)] == label;
    return c;
  };
  // Contract to a middle vertex m: C takes the strip from the first node to m, D the rest. m must keep a face of
  // each side that touches neither chain neighbour, or C and D would meet along an edge instead of at m.
  auto contract_middle = [&](int l, int r, int c, int d) {
    int k = -1;
    for (int dd = 0; dd <= n && k < 0; ++dd)
      for (int cand : {n / 2 - dd, n / 2 + dd})
        if (k < 0 && cand >= 1 && cand <= n - 1 && fan_size(v[cand], l) >= 3 && (r == kOutsideRegion || fan_size(v[cand], r) >= 3))
          k = cand;
    if (k < 0) {
      if (n < 2) return false;
      // Widen the fans at the middle vertex: split, on each side with only two faces there, the edge opposite the
      // middle vertex in the face before it; the caller applies the splits and plans again.
      const int m = v[n / 2];
      auto [hb, he] = t.ring_halfedges(m);
      for (const int* hp = hb; hp != he; ++hp) {
        if (*hp < 0) continue;
        const int f = Topology::face_of(*hp);
        const int lab = s.face_labels[f];
        if ((lab == l || lab == r) && fan_size(m, lab) < 3 && t.head(*hp) == v[n / 2 - 1]) {
          const int opposite = Topology::next(*hp);  // v[k-1] -> third vertex: not incident to m
          if (t.twin(opposite) >= 0) splits.push_back(opposite);
        }
        // the face on the other side of the chain: its half-edge out of m ends at v[k-1] on that side too
        if ((lab == l || lab == r) && fan_size(m, lab) < 3 && t.tail(Topology::prev(*hp)) == v[n / 2 - 1]) {
          const int opposite = Topology::next(*hp);
          if (t.twin(opposite) >= 0) splits.push_back(opposite);
        }
      }
      return false;
    }
    for (int i = 0; i < k; ++i) take_fan(t, s.face_labels, v[i], l, r, c, plan);
    for (int i = k + 1; i <= n; ++i) take_fan(t, s.face_labels, v[i], l, r, d, plan);
    return true;
  };
  if (ed.on_boundary()) {
    // A stretch of disk boundary owned by region X: contracted to one boundary vertex shared with the regions at
    // its two ends.
    const int X = L == kOutsideRegion ? R : L;
    const int Y = third_label(g, ed.from, X, kOutsideRegion), Z = third_label(g, ed.to, X, kOutsideRegion);
    if (Y == kUnlabeled || Z == kUnlabeled || !contract_middle(X, kOutsideRegion, Y, Z)) return false;
    what = "boundary of " + s.table.name_of(X) + " contracted to a node with " + s.table.name_of(Y) + " and " + s.table.name_of(Z);
    return true;
  }
  if (b0 && b1) return false;  // an interior edge from boundary to boundary: not handled
  if (b0 || b1) {
    // Contract onto the boundary node: the region at the interior end reaches the boundary.
    const int ni = b0 ? ed.to : ed.from;
    const int C = third_label(g, ni, L, R);
    const int nb_vertex = b0 ? v[0] : v[n];
    if (C == kUnlabeled || fan_size(nb_vertex, L) < 2 || fan_size(nb_vertex, R) < 2) return false;
    for (int i = 0; i < n; ++i) take_fan(t, s.face_labels, b0 ? v[n - i] : v[i], L, R, C, plan);
    what = s.table.name_of(L) + "|" + s.table.name_of(R) + " contracted onto the boundary (" + s.table.name_of(C) + " reaches it)";
    return true;
  }
  const int C = third_label(g, ed.from, L, R), D = third_label(g, ed.to, L, R);
  if (C == kUnlabeled || D == kUnlabeled || C == D) return false;
  if (!contract_middle(L, R, C, D)) return false;
  what = s.table.name_of(L) + "|" + s.table.name_of(R) + " contracted to a node with " + s.table.name_of(C) + " and " +
         s.table.name_of(D);
  return true;
}

// Applies the contractions of every edge of `g` whose region pair the other graph lacks. Returns how many applied.
int contract_unmatched(LabeledSurface& s, const Topology& t, const AtlasGraph& g, const std::set<Pair>& other,
                       std::vector<char>& virtual_faces, std::vector<std::string>& actions, const char* side) {
  std::map<int, long> count;
  for (int f = 0; f < s.face_labels.size(); ++f) ++count[s.face_labels[f]];
  std::set<int> busy;  // labels touched this round
  int done = 0;
  for (int e = 0; e < static_cast<int>(g.edges.size()); ++e) {
    if (other.count(pair_of(g, s.table, e))) continue;
    Relabel plan;
    std::string what;
    std::vector<int> splits;
    const bool planned = plan_contraction(s, t, g, e, plan, what, splits);
    if (!planned && !splits.empty()) {
      // Refine the mesh first; the next round plans this contraction again.
      std::sort(splits.begin(), splits.end());
      splits.erase(std::unique(splits.begin(), splits.end()), splits.end());
      split_edge(s, t, splits[0]);
      virtual_faces.resize(s.mesh.num_faces(), 0);
      actions.push_back(std::string(side) + ": split an edge beside " + pair_of(g, s.table, e).first + "|" +
                        pair_of(g, s.table, e).second + " to make room for its contraction");
      return done + 1;  // the topology changed: stop this round
    }
    if (!planned || plan.faces.empty()) {
      actions.push_back(std::string(side) + ": cannot refine edge " + pair_of(g, s.table, e).first + "|" +
                        pair_of(g, s.table, e).second);
      continue;
    }
    std::set<int> touched;
    std::map<int, long> loss;
    for (auto [f, to] : plan.faces) {
      touched.insert(s.face_labels[f]);
      touched.insert(to);
      if (s.face_labels[f] != to) ++loss[s.face_labels[f]];
    }
    bool ok = true;
    for (int l : touched) ok &= !busy.count(l);
    for (auto [l, lost] : loss) ok &= count[l] - lost > 0;  // regions never disappear
    if (!ok) continue;
    for (auto [f, to] : plan.faces) {
      if (s.face_labels[f] == to) continue;
      --count[s.face_labels[f]];
      ++count[to];
      s.face_labels[f] = to;
      virtual_faces[f] = 1;
    }
    busy.insert(touched.begin(), touched.end());
    actions.push_back(std::string(side) + ": " + what);
    ++done;
  }
  return done;
}

}  // namespace

RefineReport refine_pair(LabeledSurface& a, LabeledSurface& b, const RefineOptions& options) {
  RefineReport rep;
  rep.virtual_faces_a.assign(a.mesh.num_faces(), 0);
  rep.virtual_faces_b.assign(b.mesh.num_faces(), 0);
  const Eigen::VectorXd area_a = face_areas(a.mesh), area_b = face_areas(b.mesh);
  for (rep.rounds = 0; rep.rounds < options.max_rounds; ++rep.rounds) {
    const Topology ta(a.mesh), tb(b.mesh);
    const AtlasGraph ga = extract_atlas_graph(a.mesh, ta, a.face_labels), gb = extract_atlas_graph(b.mesh, tb, b.face_labels);
    if (compare_graphs(ga, a.table, gb, b.table).consistent()) {
      rep.consistent = true;
      break;
    }
    const std::set<Pair> pa = adjacency(ga, a.table), pb = adjacency(gb, b.table);
    const int da = contract_unmatched(a, ta, ga, pb, rep.virtual_faces_a, rep.actions, "A");
    const int db = contract_unmatched(b, tb, gb, pa, rep.virtual_faces_b, rep.actions, "B");
    rep.contracted_a += da;
    rep.contracted_b += db;
    if (da + db == 0) break;  // nothing more this procedure can do
    // Contractions may have split edges: clean up on the current connectivity.
    clean_regions(a, Topology(a.mesh), {});
    clean_regions(b, Topology(b.mesh), {});
  }
  // Contractions change chains: keep the no-chord guarantee.
  split_graph_chords(a);
  split_graph_chords(b);
  rep.virtual_faces_a.resize(a.mesh.num_faces(), 0);
  rep.virtual_faces_b.resize(b.mesh.num_faces(), 0);
  double sa = 0, sb = 0;
  for (int f = 0; f < area_a.size(); ++f) sa += rep.virtual_faces_a[f] ? area_a[f] : 0;
  for (int f = 0; f < area_b.size(); ++f) sb += rep.virtual_faces_b[f] ? area_b[f] : 0;
  rep.relabeled_area_a = sa / area_a.sum();
  rep.relabeled_area_b = sb / area_b.sum();
  if (!rep.consistent) {
    const Topology ta(a.mesh), tb(b.mesh);
    rep.consistent = compare_graphs(extract_atlas_graph(a.mesh, ta, a.face_labels), a.table,
                                    extract_atlas_graph(b.mesh, tb, b.face_labels), b.table)
                         .consistent();
  }
  return rep;
}

}  // namespace gcmap
