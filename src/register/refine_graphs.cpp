#include "gcmap/register/refine_graphs.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <unordered_map>

#include "gcmap/graph/atlas_graph.hpp"
#include "gcmap/graph/split_chords.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/prepare/clean_regions.hpp"
#include "gcmap/prepare/split_edges.hpp"

namespace gcmap {
namespace {

using Pair = std::pair<std::string, std::string>;
using PairCounts = std::map<Pair, int>;

std::string nm(const LabelTable& t, int l) { return l == kOutsideRegion ? std::string("<outside>") : t.name_of(l); }

Pair pair_of(const AtlasGraph& g, const LabelTable& t, int e) {
  std::string a = nm(t, g.edges[e].left), b = nm(t, g.edges[e].right);
  if (b < a) std::swap(a, b);
  return {a, b};
}

PairCounts pair_counts(const AtlasGraph& g, const LabelTable& t) {
  PairCounts c;
  for (int e = 0; e < static_cast<int>(g.edges.size()); ++e) ++c[pair_of(g, t, e)];
  return c;
}

int count_of(const PairCounts& c, const Pair& p) {
  auto it = c.find(p);
  return it == c.end() ? 0 : it->second;
}

// Labels of the face sectors around v in counter-clockwise order; the boundary gap counts as kOutsideRegion.
std::vector<int> sectors(const Topology& t, const Eigen::VectorXi& fl, int v) {
  std::vector<int> s;
  auto [hb, he] = t.ring_halfedges(v);
  for (const int* h = hb; h != he; ++h) {
    const int l = *h < 0 ? kOutsideRegion : fl[Topology::face_of(*h)];
    if (s.empty() || s.back() != l) s.push_back(l);
  }
  while (s.size() > 1 && s.front() == s.back()) s.pop_back();
  return s;
}

// At a node where the sectors of l and r are neighbours: the sector beyond l and the one beyond r (away from each
// other). {kUnlabeled, kUnlabeled} when the node has fewer than three sectors or l or r occurs twice.
std::pair<int, int> beyond(const std::vector<int>& s, int l, int r) {
  const int n = static_cast<int>(s.size());
  if (n < 3 || std::count(s.begin(), s.end(), l) != 1 || std::count(s.begin(), s.end(), r) != 1)
    return {kUnlabeled, kUnlabeled};
  for (int i = 0; i < n; ++i) {
    if (s[i] == l && s[(i + 1) % n] == r) return {s[(i + n - 1) % n], s[(i + 2) % n]};
    if (s[i] == r && s[(i + 1) % n] == l) return {s[(i + 2) % n], s[(i + n - 1) % n]};
  }
  return {kUnlabeled, kUnlabeled};
}

bool is_region(int l) { return l != kUnlabeled && l != kOutsideRegion; }

// Faces incident to vertex v (one scan of F).
std::vector<int> faces_at(const Mesh& m, int v) {
  std::vector<int> out;
  for (int f = 0; f < m.num_faces(); ++f)
    if (m.F(f, 0) == v || m.F(f, 1) == v || m.F(f, 2) == v) out.push_back(f);
  return out;
}

// Contracts edge e of s (graph g on topology t; its pair counts `counts`) by relabelling a strip of faces along it
// (dissertation §4.4.1, Case 1). First every mesh edge at the chain's vertices is halved, so the strip — the faces
// at the refined chain — is half a triangle wide and reaches no other region. Then the strip before the chosen
// middle vertex goes to the regions beyond the edge's sides at its first node, and the strip after it to those at
// its last node; the sides keep the middle vertex's central faces, so all regions meet there in one node. An edge
// with one end on the disk boundary is contracted onto that end (the boundary node stays). A region's stretch of
// boundary is contracted to the middle of that stretch. The result is verified (regions clean, the region
// adjacencies those of before minus this edge) and undone if it fails. Returns whether it was applied.
bool contract_edge(LabeledSurface& s, std::vector<char>& virtual_faces, const Topology& t, const AtlasGraph& g,
                   const PairCounts& counts, int e, std::string& what) {
  const GraphEdge& ed = g.edges[e];
  if (ed.from < 0 || ed.from == ed.to) return false;
  std::vector<int> v = ed.vertices;
  const int n = static_cast<int>(v.size()) - 1;
  if (n < 1) return false;
  const bool b0 = g.nodes[ed.from].boundary, b1 = g.nodes[ed.to].boundary;
  int side[2] = {ed.left, ed.right};
  int before[2], after[2];  // new label of each side's strip before / after the middle vertex
  bool onto_end = false;
  auto valid = [](std::pair<int, int> p) { return is_region(p.first) && is_region(p.second); };
  if (ed.on_boundary()) {
    const int x = is_region(ed.left) ? ed.left : ed.right;
    side[0] = x, side[1] = kOutsideRegion;
    const int y = beyond(sectors(t, s.face_labels, v[0]), x, kOutsideRegion).first;
    const int z = beyond(sectors(t, s.face_labels, v[n]), x, kOutsideRegion).first;
    if (!is_region(y) || !is_region(z) || y == z) return false;
    before[0] = y, after[0] = z;
    what = "boundary of " + nm(s.table, x) + " contracted to a node with " + nm(s.table, y) + " and " + nm(s.table, z);
  } else if (b0 && b1) {
    return false;  // an interior edge from boundary to boundary would need the boundary path itself moved
  } else if (b0 || b1) {
    if (b0) std::reverse(v.begin(), v.end());  // the boundary node last
    const auto xs = beyond(sectors(t, s.face_labels, v[0]), side[0], side[1]);
    if (!valid(xs)) return false;
    before[0] = xs.first, before[1] = xs.second;
    onto_end = true;
    what = nm(s.table, side[0]) + "|" + nm(s.table, side[1]) + " contracted onto the boundary (" +
           nm(s.table, xs.first) + (xs.first == xs.second ? "" : ", " + nm(s.table, xs.second)) + " reach it)";
  } else {
    const auto x0 = beyond(sectors(t, s.face_labels, v[0]), side[0], side[1]);
    const auto xn = beyond(sectors(t, s.face_labels, v[n]), side[0], side[1]);
    if (!valid(x0) || !valid(xn)) return false;
    before[0] = x0.first, before[1] = x0.second, after[0] = xn.first, after[1] = xn.second;
    what = nm(s.table, side[0]) + "|" + nm(s.table, side[1]) + " contracted to a node with " + nm(s.table, x0.first) +
           " and " + nm(s.table, xn.first);
  }

  LabeledSurface saved = s;
  std::vector<char> saved_virtual = virtual_faces;
  auto undo = [&] {
    s = std::move(saved);
    virtual_faces = std::move(saved_virtual);
    return false;
  };
  auto extend_virtual = [&](int nf_before, const EdgeSplit& sp) {
    virtual_faces.resize(s.mesh.num_faces(), 0);
    for (size_t i = 0; i < sp.face_parent.size(); ++i) virtual_faces[nf_before + i] = virtual_faces[sp.face_parent[i]];
  };
  // 1. Halve every edge at the chain (chain edges first: their midpoints interleave the refined chain).
  std::vector<std::array<int, 2>> cut;
  for (int i = 0; i < n; ++i) cut.push_back({v[i], v[i + 1]});
  for (int x : v) {
    auto [rb, re] = t.ring(x);
    for (const int* w = rb; w != re; ++w) cut.push_back({x, *w});
  }
  int nf = s.mesh.num_faces();
  const EdgeSplit sp = split_edges(s, cut);
  extend_virtual(nf, sp);
  std::vector<int> chain;
  for (int i = 0; i <= n; ++i) {
    chain.push_back(v[i]);
    if (i < n) chain.push_back(sp.midpoint[i]);
  }
  const int last = 2 * n;
  const int k = onto_end ? last : 2 * ((n - 1) / 2) + 1;  // the middle vertex: a chain midpoint (three faces a side)
  if (onto_end) {
    // Each side must keep a face at the boundary node: split the far edge of a side's only face there.
    for (int sd = 0; sd < 2; ++sd) {
      std::vector<int> fan;
      for (int f : faces_at(s.mesh, chain[last]))
        if (s.face_labels[f] == side[sd]) fan.push_back(f);
      if (fan.size() != 1) continue;
      int c = 0;
      while (s.mesh.F(fan[0], c) != chain[last]) ++c;
      nf = s.mesh.num_faces();
      extend_virtual(nf, split_edges(s, {{s.mesh.F(fan[0], (c + 1) % 3), s.mesh.F(fan[0], (c + 2) % 3)}}));
    }
  }
  // 2. Relabel the strip.
  std::unordered_map<int, int> position;
  for (int j = 0; j <= last; ++j) position[chain[j]] = j;
  std::vector<int> changed;
  for (int f = 0; f < s.mesh.num_faces(); ++f) {
    const int l = s.face_labels[f];
    const int sd = l == side[0] ? 0 : l == side[1] ? 1 : -1;
    if (sd < 0) continue;
    int lo = last + 1, hi = -1;
    for (int c = 0; c < 3; ++c) {
      auto it = position.find(s.mesh.F(f, c));
      if (it != position.end()) lo = std::min(lo, it->second), hi = std::max(hi, it->second);
    }
    if (hi < 0) continue;
    if (lo < k && hi > k) return undo();  // a face spanning the middle vertex: both strips would meet in it
    const int to = lo < k ? before[sd] : hi > k ? after[sd] : l;
    if (to == l) continue;
    s.face_labels[f] = to;
    virtual_faces[f] = 1;
    changed.push_back(f);
  }
  // 3. Verify: clean regions, no pinched vertex, and the adjacencies of before minus this edge.
  if (!fragmented_labels(s.mesh, s.face_labels).empty()) return undo();
  const Topology t2(s.mesh);
  for (int f : changed)
    for (int c = 0; c < 3; ++c) {
      const std::vector<int> sec = sectors(t2, s.face_labels, s.mesh.F(f, c));
      std::set<int> distinct(sec.begin(), sec.end());
      if (distinct.size() != sec.size()) return undo();
    }
  PairCounts expected = counts;
  if (--expected[pair_of(g, s.table, e)] == 0) expected.erase(pair_of(g, s.table, e));
  if (pair_counts(extract_atlas_graph(s.mesh, t2, s.face_labels), s.table) != expected) return undo();
  return true;
}

// Unmatched edges of one graph whose region pair it has more often than the other graph: pairs the other lacks
// entirely first, then shorter edges first.
std::vector<int> candidates(const AtlasGraph& g, const LabelTable& t, const std::vector<int>& edge_match,
                            const PairCounts& own, const PairCounts& other) {
  std::vector<int> out;
  for (int e = 0; e < static_cast<int>(g.edges.size()); ++e) {
    const Pair p = pair_of(g, t, e);
    if (edge_match[e] < 0 && count_of(own, p) > count_of(other, p)) out.push_back(e);
  }
  std::stable_sort(out.begin(), out.end(), [&](int x, int y) {
    const bool ax = count_of(other, pair_of(g, t, x)) == 0, ay = count_of(other, pair_of(g, t, y)) == 0;
    if (ax != ay) return ax;
    return g.edges[x].length < g.edges[y].length;
  });
  return out;
}

}  // namespace

RefineReport refine_pair(LabeledSurface& a, LabeledSurface& b, const RefineOptions& options) {
  RefineReport rep;
  rep.virtual_faces_a.assign(a.mesh.num_faces(), 0);
  rep.virtual_faces_b.assign(b.mesh.num_faces(), 0);
  std::set<std::string> failed;  // edges (by side and key) that could not be contracted
  for (rep.rounds = 0; rep.rounds < options.max_rounds; ++rep.rounds) {
    const Topology ta(a.mesh), tb(b.mesh);
    const AtlasGraph ga = extract_atlas_graph(a.mesh, ta, a.face_labels), gb = extract_atlas_graph(b.mesh, tb, b.face_labels);
    const GraphComparison cmp = compare_graphs(ga, a.table, gb, b.table);
    if (cmp.consistent()) {
      rep.consistent = true;
      break;
    }
    const PairCounts ca = pair_counts(ga, a.table), cb = pair_counts(gb, b.table);
    int done = 0;
    // One contraction in each surface per round: a contraction only removes adjacencies, so the other surface's
    // candidates stay valid.
    auto one = [&](LabeledSurface& s, std::vector<char>& vf, const Topology& t, const AtlasGraph& g,
                   const std::vector<int>& match, const PairCounts& own, const PairCounts& other, const char* name,
                   int& counter) {
      for (int e : candidates(g, s.table, match, own, other)) {
        const std::string key = std::string(name) + g.edge_key(e);
        if (failed.count(key)) continue;
        std::string what;
        if (contract_edge(s, vf, t, g, own, e, what)) {
          rep.actions.push_back(std::string(name) + ": " + what);
          ++counter, ++done;
          return;
        }
        failed.insert(key);
        const Pair p = pair_of(g, s.table, e);
        rep.actions.push_back(std::string(name) + ": cannot contract " + p.first + "|" + p.second);
      }
    };
    one(a, rep.virtual_faces_a, ta, ga, cmp.edge_match_a, ca, cb, "A", rep.contracted_a);
    one(b, rep.virtual_faces_b, tb, gb, cmp.edge_match_b, cb, ca, "B", rep.contracted_b);
    if (done == 0) break;  // nothing more this procedure can do
  }
  // Contractions change chains: keep the no-chord guarantee.
  const int nfa = a.mesh.num_faces(), nfb = b.mesh.num_faces();
  split_graph_chords(a);
  split_graph_chords(b);
  rep.virtual_faces_a.resize(a.mesh.num_faces(), 0);
  rep.virtual_faces_b.resize(b.mesh.num_faces(), 0);
  (void)nfa, (void)nfb;
  const Eigen::VectorXd area_a = face_areas(a.mesh), area_b = face_areas(b.mesh);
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
