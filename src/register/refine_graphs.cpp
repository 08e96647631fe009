#include "gcmap/register/refine_graphs.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <map>
#include <optional>
#include <set>

#include "gcmap/errors.hpp"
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

// How one edge is contracted (dissertation §4.4.1, Case 1): the strip of faces along its chain `v` on each side
// goes, before the middle vertex, to the region beyond that side at the first node and, after it, to the region
// beyond it at the last node; the sides keep the middle vertex's central faces, so all regions meet there in one
// node. An edge with one end on the disk boundary is contracted onto that end (the boundary node stays); a region's
// stretch of boundary is contracted to the middle of that stretch.
struct Contraction {
  int edge = -1;
  std::vector<int> v;   // chain, first node to last (the boundary node last when onto_end)
  int side[2] = {0, 0};  // labels either side (the second kOutsideRegion for a stretch of boundary)
  int before[2] = {0, 0}, after[2] = {0, 0};  // new label of each side's strip before / after the middle vertex
  bool onto_end = false;
  bool one_sided = false;  // only side[0]'s strip changes (a two-edged region's split)
  int middle_edge = -1;    // chain edge whose midpoint is the middle vertex (-1: as the case decides)
  std::vector<std::pair<Pair, int>> delta;  // expected change of the region-pair counts
  bool check_pairs = true;  // false: the caller checks the result (a split may also join Z and O)
  std::string what;
};

bool plan_contraction(const LabeledSurface& s, const Topology& t, const AtlasGraph& g, int e, Contraction& c) {
  const GraphEdge& ed = g.edges[e];
  if (ed.from < 0 || ed.from == ed.to || ed.vertices.size() < 2) return false;
  c.edge = e;
  c.delta = {{pair_of(g, s.table, e), -1}};
  c.v = ed.vertices;
  const int n = static_cast<int>(c.v.size()) - 1;
  const bool b0 = g.nodes[ed.from].boundary, b1 = g.nodes[ed.to].boundary;
  c.side[0] = ed.left, c.side[1] = ed.right;
  auto valid = [](std::pair<int, int> p) { return is_region(p.first) && is_region(p.second); };
  if (ed.on_boundary()) {
    const int x = is_region(ed.left) ? ed.left : ed.right;
    c.side[0] = x, c.side[1] = kOutsideRegion;
    // Where both ends are three-region nodes, the stretch shrinks to its middle. Where one end has more regions, the
    // region beyond that end's neighbour of x does not touch the boundary: the stretch goes, whole, to the region
    // at the other end, and x keeps only the busy end vertex.
    const std::vector<int> s0 = sectors(t, s.face_labels, c.v[0]), sn = sectors(t, s.face_labels, c.v[n]);
    if (s0.size() > 3 && sn.size() > 3) return false;
    if (s0.size() > 3) std::reverse(c.v.begin(), c.v.end());
    const int y = beyond(s0.size() > 3 ? sn : s0, x, kOutsideRegion).first;
    if (s0.size() > 3 || sn.size() > 3) {
      if (!is_region(y)) return false;
      c.before[0] = y;
      c.onto_end = true;
      c.what = "boundary of " + nm(s.table, x) + " given to " + nm(s.table, y) + " up to its node with more regions";
      return true;
    }
    const int z = beyond(sn, x, kOutsideRegion).first;
    if (!is_region(y) || !is_region(z) || y == z) return false;
    c.before[0] = y, c.after[0] = z;
    c.what = "boundary of " + nm(s.table, x) + " contracted to a node with " + nm(s.table, y) + " and " + nm(s.table, z);
  } else if (b0 && b1) {
    return false;  // an interior edge from boundary to boundary would need the boundary path itself moved
  } else if (b0 || b1) {
    if (b0) std::reverse(c.v.begin(), c.v.end());
    const auto xs = beyond(sectors(t, s.face_labels, c.v[0]), c.side[0], c.side[1]);
    if (!valid(xs)) return false;
    c.before[0] = xs.first, c.before[1] = xs.second;
    c.onto_end = true;
    c.what = nm(s.table, c.side[0]) + "|" + nm(s.table, c.side[1]) + " contracted onto the boundary (" +
             nm(s.table, xs.first) + (xs.first == xs.second ? "" : ", " + nm(s.table, xs.second)) + " reach it)";
  } else {
    const std::vector<int> s0 = sectors(t, s.face_labels, c.v[0]), sn = sectors(t, s.face_labels, c.v[n]);
    if (s0.size() > 3 || sn.size() > 3) {
      // An end where more regions meet: contract onto it, so they all stay together (merging the two nodes). The
      // strip goes to the regions beyond the sides at the other end, which must have at most four.
      if (std::min(s0.size(), sn.size()) > 4) return false;
      if (s0.size() > sn.size()) std::reverse(c.v.begin(), c.v.end());
      const auto xs = beyond(s0.size() > sn.size() ? sn : s0, c.side[0], c.side[1]);
      if (!valid(xs)) return false;
      c.before[0] = xs.first, c.before[1] = xs.second;
      c.onto_end = true;
      c.what = nm(s.table, c.side[0]) + "|" + nm(s.table, c.side[1]) + " contracted onto its node with more regions (" +
               nm(s.table, xs.first) + (xs.first == xs.second ? "" : ", " + nm(s.table, xs.second)) + " reach it)";
      return true;
    }
    const auto x0 = beyond(s0, c.side[0], c.side[1]);
    const auto xn = beyond(sn, c.side[0], c.side[1]);
    if (!valid(x0) || !valid(xn)) return false;
    c.before[0] = x0.first, c.before[1] = x0.second, c.after[0] = xn.first, c.after[1] = xn.second;
    c.what = nm(s.table, c.side[0]) + "|" + nm(s.table, c.side[1]) + " contracted to a node with " +
             nm(s.table, x0.first) + " and " + nm(s.table, xn.first);
  }
  return true;
}

// Applies contractions whose chains have disjoint closed one-rings, all at once. First every mesh edge at a chain's
// vertices is halved, so each strip — the faces at the refined chain — is half a triangle wide and reaches no other
// region, and the middle vertex (a chain midpoint) has three faces a side. The result is verified (regions clean, no
// pinched vertex, the region adjacencies those of before minus the contracted edges, no node where more than
// max_node_regions regions meet) and undone if it fails.
// Returns whether it was applied; if so, the new topology and graph are moved into result_topology / result_graph.
bool apply_contractions(LabeledSurface& s, std::vector<char>& virtual_faces, const Topology& t, const PairCounts& counts,
                        const std::vector<Contraction>& cs, int max_node_regions,
                        std::optional<Topology>& result_topology, AtlasGraph& result_graph) {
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
  // 1. Halve every edge at the chains (chain edges first: their midpoints interleave the refined chains).
  std::vector<std::array<int, 2>> cut;
  for (const Contraction& c : cs)
    for (size_t i = 0; i + 1 < c.v.size(); ++i) cut.push_back({c.v[i], c.v[i + 1]});
  for (const Contraction& c : cs)
    for (int x : c.v) {
      auto [rb, re] = t.ring(x);
      for (const int* w = rb; w != re; ++w) cut.push_back({x, *w});
    }
  int nf = s.mesh.num_faces();
  const EdgeSplit sp = split_edges(s, cut);
  extend_virtual(nf, sp);
  std::vector<std::vector<int>> chains;
  std::vector<int> middle;
  size_t next_mid = 0;
  for (const Contraction& c : cs) {
    const int n = static_cast<int>(c.v.size()) - 1;
    std::vector<int> chain;
    for (int i = 0; i <= n; ++i) {
      chain.push_back(c.v[i]);
      if (i < n) chain.push_back(sp.midpoint[next_mid++]);
    }
    chains.push_back(std::move(chain));
    // A chain midpoint: three faces a side.
    middle.push_back(c.middle_edge >= 0 ? 2 * c.middle_edge + 1 : c.onto_end ? 2 * n : 2 * ((n - 1) / 2) + 1);
  }
  for (size_t i = 0; i < cs.size(); ++i) {
    if (!cs[i].onto_end) continue;
    // Each side must keep a face at the boundary node: split the far edge of a side's only face there.
    const int end = chains[i].back();
    for (int sd = 0; sd < 2; ++sd) {
      std::vector<int> fan;
      for (int f = 0; f < s.mesh.num_faces(); ++f)
        if (s.face_labels[f] == cs[i].side[sd] && (s.mesh.F(f, 0) == end || s.mesh.F(f, 1) == end || s.mesh.F(f, 2) == end))
          fan.push_back(f);
      if (fan.size() != 1) continue;
      int k = 0;
      while (s.mesh.F(fan[0], k) != end) ++k;
      nf = s.mesh.num_faces();
      extend_virtual(nf, split_edges(s, {{s.mesh.F(fan[0], (k + 1) % 3), s.mesh.F(fan[0], (k + 2) % 3)}}));
    }
  }
  // 2. Relabel the strips.
  std::vector<int> position(s.mesh.num_vertices(), -1), owner(s.mesh.num_vertices(), -1);
  for (size_t i = 0; i < chains.size(); ++i)
    for (size_t j = 0; j < chains[i].size(); ++j) position[chains[i][j]] = static_cast<int>(j), owner[chains[i][j]] = static_cast<int>(i);
  std::vector<int> changed;
  for (int f = 0; f < s.mesh.num_faces(); ++f) {
    int who = -1, lo = 1 << 30, hi = -1;
    for (int k = 0; k < 3; ++k) {
      const int x = s.mesh.F(f, k);
      if (owner[x] < 0) continue;
      if (who >= 0 && owner[x] != who) return undo();  // two strips in one face
      who = owner[x];
      lo = std::min(lo, position[x]), hi = std::max(hi, position[x]);
    }
    if (who < 0) continue;
    const Contraction& c = cs[who];
    const int l = s.face_labels[f];
    const int sd = l == c.side[0] ? 0 : !c.one_sided && l == c.side[1] ? 1 : -1;
    if (sd < 0) continue;
    const int k = middle[who];
    if (lo < k && hi > k) return undo();  // a face spanning the middle vertex: both strips would meet in it
    const int to = lo < k ? c.before[sd] : hi > k ? c.after[sd] : l;
    if (to == l) continue;
    s.face_labels[f] = to;
    virtual_faces[f] = 1;
    changed.push_back(f);
  }
  // 3. Verify.
  Topology t2(s.mesh);
  if (!fragmented_labels(s.mesh, t2, s.face_labels).empty()) return undo();
  for (int f : changed)
    for (int k = 0; k < 3; ++k) {
      const std::vector<int> sec = sectors(t2, s.face_labels, s.mesh.F(f, k));
      std::set<int> distinct(sec.begin(), sec.end());
      if (distinct.size() != sec.size()) return undo();
    }
  PairCounts expected = counts;
  for (const Contraction& c : cs)
    for (const auto& [p, d] : c.delta)
      if ((expected[p] += d) == 0) expected.erase(p);
  AtlasGraph g2 = extract_atlas_graph(s.mesh, t2, s.face_labels);
  const bool check = std::all_of(cs.begin(), cs.end(), [](const Contraction& c) { return c.check_pairs; });
  if (check && pair_counts(g2, s.table) != expected) return undo();
  if (!check) {
    // No region may disappear.
    auto names = [](const PairCounts& c) {
      std::set<std::string> out;
      for (const auto& [p, n] : c) out.insert(p.first), out.insert(p.second);
      return out;
    };
    if (names(pair_counts(g2, s.table)) != names(counts)) return undo();
  }
  for (const GraphNode& node : g2.nodes)
    if (static_cast<int>(node.key.size()) > max_node_regions) return undo();  // a degenerate constraint
  result_topology = std::move(t2);
  result_graph = std::move(g2);
  return true;
}

// Splits of the two-edged region `f` (dissertation §4.4.1, Case 2), keyed so that both surfaces make the same one:
// at one of f's nodes, S is f's neighbour on one side and O the region beyond S (the outside when S meets the
// boundary there); the S|O edge e1 leads to a node where Z lies beyond S. Z takes S's strip along e1 and along the
// first half of the f|S edge, so f meets O (or what lies beyond), Z and S at three nodes. Shortest first.
struct Split {
  std::string key;  // node, S and Z by name: the same split in both surfaces
  Contraction c;
  double length = 0;
};

std::vector<Split> plan_splits(const LabeledSurface& s, const Topology& t, const AtlasGraph& g, int f) {
  std::vector<Split> out;
  auto joins = [](const GraphEdge& e, int a, int b) { return (e.left == a && e.right == b) || (e.left == b && e.right == a); };
  for (int n : g.regions[g.region_index(f)].nodes) {
    const GraphNode& node = g.nodes[n];
    const std::vector<int> sec = sectors(t, s.face_labels, node.vertex);
    const int k = static_cast<int>(sec.size());
    const int at = static_cast<int>(std::find(sec.begin(), sec.end(), f) - sec.begin());
    if (k < 3 || at == k) continue;
    for (int dir : {1, -1}) {
      // S: f's neighbour at this node on one side; O: the region beyond S (the outside if S meets the boundary).
      const int S = sec[(at + dir + k) % k], O = sec[(at + 2 * dir + 2 * k) % k];
      if (!is_region(S) || O == f) continue;
      int e1 = -1, ef = -1;
      for (int e : node.edges) {
        if (joins(g.edges[e], S, O)) e1 = e;
        if (joins(g.edges[e], S, f)) ef = e;
      }
      if (e1 < 0 || ef < 0) continue;
      const GraphEdge &E1 = g.edges[e1], &EF = g.edges[ef];
      if (E1.from < 0 || E1.from == E1.to || EF.from == EF.to) continue;
      const int far = E1.from == n ? E1.to : E1.from;
      const int Z = beyond(sectors(t, s.face_labels, g.nodes[far].vertex), S, O).first;
      if (!is_region(Z) || Z == f) continue;
      Split sp;
      Contraction& c = sp.c;
      c.v = E1.vertices;
      if (E1.from == n) std::reverse(c.v.begin(), c.v.end());  // far node -> n
      std::vector<int> b = EF.vertices;
      if (EF.to == n) std::reverse(b.begin(), b.end());  // n -> f's other node
      const int half = (static_cast<int>(b.size()) - 2) / 2;
      for (int i = 1; i <= half + 1; ++i) c.v.push_back(b[i]);
      c.edge = e1;
      c.side[0] = S, c.side[1] = kUnlabeled;
      c.one_sided = true;
      c.before[0] = Z, c.after[0] = S;
      c.middle_edge = static_cast<int>(c.v.size()) - 2;
      c.check_pairs = false;  // S|O loses an edge, f|Z gains one, Z|O may gain one: checked by comparing both
      c.what = "two-edged " + nm(s.table, f) + " split: " + nm(s.table, Z) + " reaches it along " + nm(s.table, S) + "|" +
               nm(s.table, O);
      std::vector<std::string> at_node;  // which node, by its regions' names (the same in both surfaces)
      for (int l : node.key) at_node.push_back(nm(s.table, l));
      std::sort(at_node.begin(), at_node.end());
      for (const std::string& x : at_node) sp.key += x + ",";
      sp.key += ":" + nm(s.table, S) + ">" + nm(s.table, Z);
      sp.length = E1.length + EF.length / 2;
      out.push_back(std::move(sp));
    }
  }
  std::sort(out.begin(), out.end(), [](const Split& x, const Split& y) { return x.length < y.length; });
  return out;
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

// A node's regions by name, sorted (comparable across surfaces).
std::vector<std::string> named_key(const std::vector<int>& key, const LabelTable& t) {
  std::vector<std::string> k;
  for (int l : key) k.push_back(nm(t, l));
  std::sort(k.begin(), k.end());
  k.erase(std::unique(k.begin(), k.end()), k.end());
  return k;
}

// When the region pairs agree but nodes still differ: unmatched edges whose two end nodes, merged, give a node the
// other graph has and this one lacks (contracting the edge creates exactly that node). Shorter edges first.
std::vector<int> merging_candidates(const AtlasGraph& g, const LabelTable& t, const std::vector<int>& edge_match,
                                    const AtlasGraph& other, const LabelTable& to, const std::vector<int>& other_node_match) {
  std::set<std::vector<std::string>> wanted;
  for (int n = 0; n < static_cast<int>(other.nodes.size()); ++n)
    if (other_node_match[n] < 0) wanted.insert(named_key(other.nodes[n].key, to));
  std::vector<int> out;
  for (int e = 0; e < static_cast<int>(g.edges.size()); ++e) {
    const GraphEdge& ed = g.edges[e];
    if (edge_match[e] >= 0 || ed.from < 0 || ed.from == ed.to) continue;
    std::vector<int> merged = g.nodes[ed.from].key;
    merged.insert(merged.end(), g.nodes[ed.to].key.begin(), g.nodes[ed.to].key.end());
    if (wanted.count(named_key(merged, t))) out.push_back(e);
  }
  std::stable_sort(out.begin(), out.end(), [&](int x, int y) { return g.edges[x].length < g.edges[y].length; });
  return out;
}

// One surface under refinement: its topology and graph kept current.
struct SurfaceState {
  LabeledSurface* s;
  std::vector<char>* virtual_faces;
  std::optional<Topology> t;
  AtlasGraph g;
};

// Case 2 over surfaces whose graphs are consistent: each two-edged region of the first is split the same way (same
// key) in all of them, or in none. Returns the number split; names left unsplit go to `left`.
int split_two_edged(std::vector<SurfaceState>& st, int max_node_regions, const std::string& who,
                    std::vector<std::string>& actions, std::vector<std::string>& left) {
  int split_count = 0;
  std::set<std::string> given_up;
  for (int guard = 0; guard < 256; ++guard) {
    const LabeledSurface& ref = *st[0].s;
    std::string name;
    for (const GraphRegion& r : st[0].g.regions)
      if (r.kind == RegionKind::TwoNodes && !given_up.count(ref.table.name_of(r.label))) {
        name = ref.table.name_of(r.label);
        break;
      }
    if (name.empty()) break;
    // The region's label and its splits in every surface (it is two-edged in all: the graphs are consistent).
    std::vector<int> label(st.size(), kUnlabeled);
    std::vector<std::vector<Split>> plans(st.size());
    bool everywhere = true;
    for (size_t i = 0; i < st.size() && everywhere; ++i) {
      const LabelEntry* e = st[i].s->table.find(name);
      const int ri = e ? st[i].g.region_index(e->id) : -1;
      everywhere = ri >= 0 && st[i].g.regions[ri].kind == RegionKind::TwoNodes;
      if (everywhere) label[i] = e->id, plans[i] = plan_splits(*st[i].s, *st[i].t, st[i].g, e->id);
    }
    bool split = false;
    for (size_t k = 0; everywhere && k < plans[0].size() && !split; ++k) {
      const std::string& key = plans[0][k].key;
      std::vector<const Contraction*> chosen;
      for (const auto& p : plans) {
        auto it = std::find_if(p.begin(), p.end(), [&](const Split& z) { return z.key == key; });
        if (it == p.end()) break;
        chosen.push_back(&it->c);
      }
      if (chosen.size() != st.size()) continue;
      std::vector<LabeledSurface> keep;
      std::vector<std::vector<char>> keep_virtual;
      std::vector<std::optional<Topology>> nt(st.size());
      std::vector<AtlasGraph> ng(st.size());
      bool ok = true;
      size_t done = 0;
      for (; done < st.size() && ok; ++done) {
        keep.push_back(*st[done].s);
        keep_virtual.push_back(*st[done].virtual_faces);
        ok = apply_contractions(*st[done].s, *st[done].virtual_faces, *st[done].t, pair_counts(st[done].g, st[done].s->table),
                                {*chosen[done]}, max_node_regions, nt[done], ng[done]);
        if (ok) ok = ng[done].regions[ng[done].region_index(label[done])].kind != RegionKind::TwoNodes;
        if (ok && done > 0) ok = compare_graphs(ng[0], st[0].s->table, ng[done], st[done].s->table).consistent();
      }
      if (!ok) {
        // Undo every surface already changed (a refused contraction undid itself; restoring it again is harmless).
        for (size_t i = 0; i < done; ++i) *st[i].s = std::move(keep[i]), *st[i].virtual_faces = std::move(keep_virtual[i]);
        continue;
      }
      for (size_t i = 0; i < st.size(); ++i) st[i].t = std::move(nt[i]), st[i].g = std::move(ng[i]);
      actions.push_back(who + chosen[0]->what);
      ++split_count;
      split = true;
    }
    if (!split) {
      given_up.insert(name);
      left.push_back(name);
    }
  }
  return split_count;
}


// ---- Merge fallback (issue 16) -------------------------------------------------------------------------------------

// Region adjacency of a graph by name (the outside left out), with the shared boundary length of each pair.
struct NamedAdjacency {
  std::map<std::string, std::map<std::string, double>> next;
  std::set<std::string> regions;
};

NamedAdjacency named_adjacency(const AtlasGraph& g, const LabelTable& t) {
  NamedAdjacency a;
  for (const GraphRegion& r : g.regions)
    if (is_region(r.label)) a.regions.insert(t.name_of(r.label));
  for (const GraphEdge& e : g.edges) {
    if (!is_region(e.left) || !is_region(e.right) || e.left == e.right) continue;
    const std::string l = t.name_of(e.left), r = t.name_of(e.right);
    a.next[l][r] += e.length;
    a.next[r][l] += e.length;
  }
  return a;
}

// Components of `group` (the members present in `adj`) under adjacency.
std::vector<std::set<std::string>> components(const std::set<std::string>& group, const NamedAdjacency& adj) {
  std::vector<std::set<std::string>> out;
  std::set<std::string> seen;
  for (const std::string& start : group) {
    if (!adj.regions.count(start) || seen.count(start)) continue;
    std::set<std::string> comp{start};
    std::vector<std::string> stack{start};
    seen.insert(start);
    while (!stack.empty()) {
      const std::string x = stack.back();
      stack.pop_back();
      const auto it = adj.next.find(x);
      if (it == adj.next.end()) continue;
      for (const auto& [y, len] : it->second)
        if (group.count(y) && !seen.count(y)) seen.insert(y), comp.insert(y), stack.push_back(y);
    }
    out.push_back(std::move(comp));
  }
  return out;
}

// Widens `group` until it is one connected piece on both surfaces: first by regions touching two of its pieces, else
// by the neighbour of the smallest piece with the longest shared boundary. False if that does not converge.
bool make_connected(std::set<std::string>& group, const NamedAdjacency& a, const NamedAdjacency& b) {
  for (int guard = 0; guard < 64; ++guard) {
    bool all = true;
    for (const NamedAdjacency* adj : {&a, &b}) {
      const std::vector<std::set<std::string>> comps = components(group, *adj);
      if (comps.size() <= 1) continue;
      all = false;
      std::map<std::string, int> touching;
      for (const auto& c : comps) {
        std::set<std::string> nb;
        for (const std::string& x : c)
          if (auto it = adj->next.find(x); it != adj->next.end())
            for (const auto& [y, len] : it->second)
              if (!group.count(y)) nb.insert(y);
        for (const std::string& y : nb) ++touching[y];
      }
      bool added = false;
      for (const auto& [y, n] : touching)
        if (n >= 2) group.insert(y), added = true;
      if (!added) {
        const auto smallest = std::min_element(comps.begin(), comps.end(), [](const auto& x, const auto& y) { return x.size() < y.size(); });
        std::string best;
        double best_len = -1;
        for (const std::string& x : *smallest)
          if (auto it = adj->next.find(x); it != adj->next.end())
            for (const auto& [y, len] : it->second)
              if (!group.count(y) && len > best_len) best = y, best_len = len;
        if (best.empty()) return false;
        group.insert(best);
      }
      break;
    }
    if (all) return true;
  }
  return false;
}

// The fallback's state over both surfaces: the original members of every merged label.
struct Merger {
  std::map<std::string, std::vector<std::string>> members;  // merged label name -> original names
  std::map<std::string, std::vector<std::string>> why;

  std::vector<std::string> originals(const std::string& name) const {
    const auto it = members.find(name);
    return it == members.end() ? std::vector<std::string>{name} : it->second;
  }

  // Relabels every group (current label names) as one new label on both surfaces.
  void apply(const std::vector<std::set<std::string>>& groups, const std::vector<std::vector<std::string>>& reasons,
             std::vector<LabeledSurface*> surfaces, std::vector<std::optional<Topology>*> topologies,
             std::vector<AtlasGraph*> graphs, std::vector<std::vector<char>*> virtual_faces) {
    for (size_t gi = 0; gi < groups.size(); ++gi) {
      std::vector<std::string> orig, reason;
      for (const std::string& n : groups[gi]) {
        for (const std::string& o : originals(n)) orig.push_back(o);
        if (auto it = why.find(n); it != why.end()) reason.insert(reason.end(), it->second.begin(), it->second.end());
        members.erase(n), why.erase(n);
      }
      std::sort(orig.begin(), orig.end());
      reason.insert(reason.end(), reasons[gi].begin(), reasons[gi].end());
      std::string name;
      for (const std::string& o : orig) name += (name.empty() ? "" : "+") + o;
      members[name] = orig;
      why[name] = reason;
      for (size_t i = 0; i < surfaces.size(); ++i) {
        LabeledSurface& s = *surfaces[i];
        std::set<int> ids;
        int next = 0;
        for (const LabelEntry& e : s.table.entries) {
          if (groups[gi].count(e.name)) ids.insert(e.id);
          next = std::max(next, e.id + 1);
        }
        LabelEntry entry = make_label_entry(next, name);
        if (!ids.empty())
          if (const LabelEntry* first = s.table.find(*ids.begin())) entry.r = first->r, entry.g = first->g, entry.b = first->b;
        s.table.entries.push_back(entry);
        for (int f = 0; f < s.face_labels.size(); ++f)
          if (ids.count(s.face_labels[f])) s.face_labels[f] = next;
      }
    }
    for (size_t i = 0; i < surfaces.size(); ++i) {
      LabeledSurface& s = *surfaces[i];
      // A union of regions can touch itself at a vertex: clean it like preparation does (such faces count as virtual).
      const Eigen::VectorXi before = s.face_labels;
      clean_regions(s, **topologies[i], {});
      for (int f = 0; f < s.face_labels.size(); ++f)
        if (s.face_labels[f] != before[f]) (*virtual_faces[i])[f] = 1;
      *graphs[i] = extract_atlas_graph(s.mesh, **topologies[i], s.face_labels);
    }
  }
};

// The regions of each remaining conflict of `cmp`, each widened to one connected piece on both surfaces, and the
// conflicts that gave them. Regions present on one surface only go with their longest-boundary neighbour.
void conflict_groups(const GraphComparison& cmp, const AtlasGraph& ga, const LabelTable& ta, const AtlasGraph& gb,
                     const LabelTable& tb, std::vector<std::set<std::string>>& groups,
                     std::vector<std::vector<std::string>>& reasons, bool unite, bool only_missing) {
  const NamedAdjacency adj_a = named_adjacency(ga, ta), adj_b = named_adjacency(gb, tb);
  std::vector<std::pair<std::set<std::string>, std::string>> items;
  auto missing = [&](const std::string& n, const NamedAdjacency& adj, const char* side) {
    // The neighbour of longest shared boundary, among those the other surface has too when there are any.
    const NamedAdjacency& other = &adj == &adj_a ? adj_b : adj_a;
    std::string best;
    double best_len = -1;
    bool best_shared = false;
    if (auto it = adj.next.find(n); it != adj.next.end())
      for (const auto& [y, len] : it->second) {
        const bool shared = other.regions.count(y) > 0;
        if ((shared && !best_shared) || (shared == best_shared && len > best_len)) best = y, best_len = len, best_shared = shared;
      }
    if (!best.empty()) items.push_back({{n, best}, "region only in " + std::string(side) + ": " + n});
  };
  for (const std::string& n : cmp.only_a) missing(n, adj_a, "A");
  for (const std::string& n : cmp.only_b) missing(n, adj_b, "B");
  if (only_missing) items.erase(std::remove_if(items.begin(), items.end(), [](const auto& x) { return x.first.size() < 2; }), items.end());
  auto edges = [&](const AtlasGraph& g, const LabelTable& t, const std::vector<int>& match, const NamedAdjacency& other,
                   const char* side) {
    for (int e = 0; e < static_cast<int>(g.edges.size()); ++e) {
      if (match[e] >= 0) continue;
      const GraphEdge& ed = g.edges[e];
      std::set<std::string> group;
      for (int l : {ed.left, ed.right})
        if (is_region(l)) group.insert(t.name_of(l));
      const Pair p = pair_of(g, t, e);
      const bool both = group.size() == 2 && other.next.count(p.first) && other.next.at(p.first).count(p.second);
      if (!both)  // the pair is not adjacent on the other surface: take in the regions at the edge's ends
        for (int n : {ed.from, ed.to})
          if (n >= 0)
            for (int l : g.nodes[n].key)
              if (is_region(l)) group.insert(t.name_of(l));
      if (group.size() < 2) continue;
      items.push_back({group, std::string(side) + ": " + p.first + "|" + p.second});
    }
  };
  if (!only_missing) {
    edges(ga, ta, cmp.edge_match_a, adj_b, "A");
    edges(gb, tb, cmp.edge_match_b, adj_a, "B");
  }
  if (items.empty() && !only_missing) {
    // Edges all matched but nodes not: the regions at the unmatched nodes.
    for (int n = 0; n < static_cast<int>(ga.nodes.size()); ++n)
      if (cmp.node_match_a[n] < 0) {
        std::set<std::string> group;
        for (int l : ga.nodes[n].key)
          if (is_region(l)) group.insert(ta.name_of(l));
        if (group.size() >= 2) items.push_back({group, "A: node " + ga.node_key(n)});
      }
  }
  for (auto& [g, why] : items) make_connected(g, adj_a, adj_b);
  if (!unite) {
    for (auto& [g, why] : items) groups.push_back(g), reasons.push_back({why});
    return;
  }
  // Overlapping groups become one.
  std::vector<int> parent(items.size());
  for (size_t i = 0; i < items.size(); ++i) parent[i] = static_cast<int>(i);
  std::function<int(int)> root = [&](int i) { return parent[i] == i ? i : parent[i] = root(parent[i]); };
  std::map<std::string, int> owner;
  for (size_t i = 0; i < items.size(); ++i)
    for (const std::string& n : items[i].first) {
      auto [it, fresh] = owner.emplace(n, static_cast<int>(i));
      if (!fresh) parent[root(static_cast<int>(i))] = root(it->second);
    }
  std::map<int, size_t> slot;
  for (size_t i = 0; i < items.size(); ++i) {
    const int r = root(static_cast<int>(i));
    if (!slot.count(r)) slot[r] = groups.size(), groups.emplace_back(), reasons.emplace_back();
    groups[slot[r]].insert(items[i].first.begin(), items[i].first.end());
    reasons[slot[r]].push_back(items[i].second);
  }
}
}  // namespace

RefineReport refine_pair(LabeledSurface& a, LabeledSurface& b, const RefineOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  RefineReport rep;
  rep.virtual_faces_a.assign(a.mesh.num_faces(), 0);
  rep.virtual_faces_b.assign(b.mesh.num_faces(), 0);
  std::set<std::string> failed;  // edges (by side and key) that could not be contracted
  std::optional<Topology> ta(std::in_place, a.mesh), tb(std::in_place, b.mesh);
  AtlasGraph ga = extract_atlas_graph(a.mesh, *ta, a.face_labels), gb = extract_atlas_graph(b.mesh, *tb, b.face_labels);
  const int faces_a0 = a.mesh.num_faces(), faces_b0 = b.mesh.num_faces();
  Merger merger;
  auto report = [&](const char* phase, int round, const GraphComparison& cmp) {
    if (!options.progress) return;
    RefineProgress p;
    p.phase = phase, p.round = round, p.attempts = rep.attempts, p.max_attempts = options.max_attempts;
    p.unmatched_edges = static_cast<int>(cmp.edge_match_a.size() + cmp.edge_match_b.size()) - 2 * cmp.matched_edges();
    p.merged_groups = static_cast<int>(merger.members.size());
    p.seconds = elapsed();
    options.progress(p);
  };
  auto merge_round = [&](const GraphComparison& cmp, bool smallest_only, bool only_missing = false) {
    std::vector<std::set<std::string>> groups;
    std::vector<std::vector<std::string>> reasons;
    conflict_groups(cmp, ga, a.table, gb, b.table, groups, reasons, !smallest_only, only_missing);
    if (groups.empty()) return false;
    if (smallest_only) {
      // The group giving up fewest original regions.
      size_t best = 0, best_n = SIZE_MAX;
      for (size_t i = 0; i < groups.size(); ++i) {
        size_t n = 0;
        for (const std::string& x : groups[i]) n += merger.originals(x).size();
        if (n < best_n) best = i, best_n = n;
      }
      groups = {groups[best]};
      reasons = {reasons[best]};
    }
    merger.apply(groups, reasons, {&a, &b}, {&ta, &tb}, {&ga, &gb}, {&rep.virtual_faces_a, &rep.virtual_faces_b});
    for (size_t i = 0; i < groups.size(); ++i) {
      std::string names;
      for (const std::string& n : groups[i]) names += (names.empty() ? "" : ", ") + n;
      rep.actions.push_back("A, B: merged into one constraint region: " + names);
    }
    ++rep.merge_rounds;
    return true;
  };
  {
    // Local refinement never creates or removes a region: regions on one surface only need the fallback.
    GraphComparison now = compare_graphs(ga, a.table, gb, b.table);
    // (A region whose partner is also on one side only needs a second round.)
    for (int k = 0; k < 8 && options.merge_fallback && (!now.only_a.empty() || !now.only_b.empty()); ++k) {
      if (!merge_round(now, false, true)) break;
      now = compare_graphs(ga, a.table, gb, b.table);
    }
    {
      if (!now.only_a.empty() || !now.only_b.empty()) {
        for (const std::string& n : now.only_a) rep.unmatched.push_back("region only in A: " + n);
        for (const std::string& n : now.only_b) rep.unmatched.push_back("region only in B: " + n);
        rep.seconds = elapsed();
        return rep;
      }
    }
  }
  bool stop = false;  // a bound was reached
  // Local contractions (Case 1) until consistent, out of candidates, or a bound.
  auto contract = [&] {
  for (int round = 0; round < options.max_rounds && !stop; ++round, ++rep.rounds) {
    const GraphComparison cmp = compare_graphs(ga, a.table, gb, b.table);
    report("contract", rep.rounds, cmp);
    if (cmp.consistent()) {
      rep.consistent = true;
      break;
    }
    if (elapsed() > options.time_limit) {
      rep.limit = "time";
      stop = true;
      break;
    }
    if (a.mesh.num_faces() > options.max_mesh_growth * faces_a0 || b.mesh.num_faces() > options.max_mesh_growth * faces_b0) {
      rep.limit = "growth";
      stop = true;
      break;
    }
    const PairCounts ca = pair_counts(ga, a.table), cb = pair_counts(gb, b.table);
    int done = 0;
    // Contractions in each surface per round: a contraction only removes adjacencies, so the other surface's
    // candidates stay valid. A successful contraction hands back the new topology and graph.
    auto one = [&](LabeledSurface& s, std::vector<char>& vf, std::optional<Topology>& t, AtlasGraph& g,
                   const std::vector<int>& cands, const PairCounts& own, const char* name, int& counter) {
      // All plannable candidates whose neighbourhoods are disjoint, at once; if that fails, one at a time.
      std::vector<Contraction> batch, rest;
      std::vector<char> taken(s.mesh.num_vertices(), 0);
      for (int e : cands) {
        const std::string key = std::string(name) + g.edge_key(e);
        Contraction c;
        if (failed.count(key)) continue;
        if (!plan_contraction(s, *t, g, e, c)) {
          failed.insert(key);
          const Pair p = pair_of(g, s.table, e);
          rep.actions.push_back(std::string(name) + ": cannot contract " + p.first + "|" + p.second);
          continue;
        }
        std::vector<int> near;
        for (int x : c.v) {
          near.push_back(x);
          auto [rb, re] = t->ring(x);
          near.insert(near.end(), rb, re);
        }
        bool free = true;
        for (int x : near) free &= !taken[x];
        if (!free) {
          rest.push_back(std::move(c));
          continue;
        }
        for (int x : near) taken[x] = 1;
        batch.push_back(std::move(c));
      }
      auto apply = [&](const std::vector<Contraction>& cs) {
        if (rep.attempts >= options.max_attempts) {
          rep.limit = "attempts";
          stop = true;
          return false;
        }
        ++rep.attempts;
        std::optional<Topology> nt;
        AtlasGraph ng;
        if (!apply_contractions(s, vf, *t, own, cs, options.max_node_regions, nt, ng)) return false;
        for (const Contraction& c : cs) rep.actions.push_back(std::string(name) + ": " + c.what);
        counter += static_cast<int>(cs.size());
        done += static_cast<int>(cs.size());
        t = std::move(nt);
        g = std::move(ng);
        return true;
      };
      if (batch.size() > 1 && apply(batch)) return;
      batch.insert(batch.end(), std::make_move_iterator(rest.begin()), std::make_move_iterator(rest.end()));
      for (const Contraction& c : batch) {
        if (apply({c})) return;
        if (stop) return;
        failed.insert(std::string(name) + g.edge_key(c.edge));
        const Pair p = pair_of(g, s.table, c.edge);
        rep.actions.push_back(std::string(name) + ": cannot contract " + p.first + "|" + p.second);
      }
    };
    one(a, rep.virtual_faces_a, ta, ga, candidates(ga, a.table, cmp.edge_match_a, ca, cb), ca, "A", rep.contracted_a);
    one(b, rep.virtual_faces_b, tb, gb, candidates(gb, b.table, cmp.edge_match_b, cb, ca), cb, "B", rep.contracted_b);
    if (done == 0) {
      // The pairs agree: merge nodes towards the ones only the other graph has (graphs unchanged since cmp).
      one(a, rep.virtual_faces_a, ta, ga, merging_candidates(ga, a.table, cmp.edge_match_a, gb, b.table, cmp.node_match_b),
          ca, "A", rep.contracted_a);
      if (done == 0)
        one(b, rep.virtual_faces_b, tb, gb, merging_candidates(gb, b.table, cmp.edge_match_b, ga, a.table, cmp.node_match_a),
            cb, "B", rep.contracted_b);
    }
    if (done == 0) break;  // nothing more this procedure can do
  }
  };
  contract();
  if (!rep.consistent && options.merge_fallback && rep.limit != "time") {
    // Fallback: merge the regions of the smallest remaining conflict on both surfaces, then let the local
    // contractions (while their bounds allow) resolve what the merge made local; repeat.
    for (int round = 0; round < options.max_merge_rounds; ++round) {
      const GraphComparison cmp = compare_graphs(ga, a.table, gb, b.table);
      report("merge", round, cmp);
      if (cmp.consistent()) {
        rep.consistent = true;
        break;
      }
      if (elapsed() > options.time_limit) {
        rep.limit = "time";
        break;
      }
      if (!merge_round(cmp, options.merge_one_at_a_time)) break;
      if (!stop) contract();
      if (rep.consistent) break;
    }
    if (!rep.consistent && compare_graphs(ga, a.table, gb, b.table).consistent()) rep.consistent = true;
  }
  for (const auto& [name, members] : merger.members) rep.merged.push_back({name, members, merger.why[name]});
  if (!rep.consistent) {
    const GraphComparison cmp = compare_graphs(ga, a.table, gb, b.table);
    for (int e = 0; e < static_cast<int>(ga.edges.size()); ++e)
      if (cmp.edge_match_a[e] < 0) rep.unmatched.push_back("A: " + pair_of(ga, a.table, e).first + "|" + pair_of(ga, a.table, e).second);
    for (int e = 0; e < static_cast<int>(gb.edges.size()); ++e)
      if (cmp.edge_match_b[e] < 0) rep.unmatched.push_back("B: " + pair_of(gb, b.table, e).first + "|" + pair_of(gb, b.table, e).second);
  }
  if (rep.consistent && options.split_two_edged) {
    std::vector<SurfaceState> st{{&a, &rep.virtual_faces_a, std::move(ta), std::move(ga)},
                                 {&b, &rep.virtual_faces_b, std::move(tb), std::move(gb)}};
    rep.split_regions = split_two_edged(st, options.max_node_regions, "A, B: ", rep.actions, rep.two_edged_left);
    ta = std::move(st[0].t), tb = std::move(st[1].t);
  }
  // Contractions change chains: keep the no-chord guarantee.
  for (auto [s, t] : {std::pair{&a, &ta}, std::pair{&b, &tb}}) {
    Eigen::VectorXi labels = s->face_labels;
    split_graph_chords(*s, labels, &**t);
  }
  rep.virtual_faces_a.resize(a.mesh.num_faces(), 0);
  rep.virtual_faces_b.resize(b.mesh.num_faces(), 0);
  const Eigen::VectorXd area_a = face_areas(a.mesh), area_b = face_areas(b.mesh);
  double sa = 0, sb = 0;
  for (int f = 0; f < area_a.size(); ++f) sa += rep.virtual_faces_a[f] ? area_a[f] : 0;
  for (int f = 0; f < area_b.size(); ++f) sb += rep.virtual_faces_b[f] ? area_b[f] : 0;
  rep.relabeled_area_a = sa / area_a.sum();
  rep.relabeled_area_b = sb / area_b.sum();
  rep.seconds = elapsed();
  return rep;
}

SetRefineReport refine_set(std::vector<LabeledSurface>& surfaces, const RefineOptions& options, int max_passes) {
  if (surfaces.empty()) throw InvalidInputError("refine_set: no surfaces");
  const size_t n = surfaces.size();
  SetRefineReport rep;
  rep.contracted.assign(n, 0);
  rep.relabeled_area.assign(n, 0.0);
  rep.virtual_faces.resize(n);
  for (size_t i = 0; i < n; ++i) rep.virtual_faces[i].assign(surfaces[i].mesh.num_faces(), 0);
  auto merge = [](std::vector<char>& into, const std::vector<char>& add) {
    into.resize(std::max(into.size(), add.size()), 0);
    for (size_t f = 0; f < add.size(); ++f) into[f] |= add[f];
  };
  // Case 1 pair by pair against the reference; Case 2 once, over the whole set, so every surface splits alike.
  RefineOptions pairwise = options;
  pairwise.split_two_edged = false;
  pairwise.merge_fallback = false;  // merged labels of one pair would be regions unknown to the other surfaces
  // Local passes until one changes nothing (at most max_passes); true when every surface matches the reference.
  auto local_passes = [&] {
    bool all = false;
    for (int pass = 1; pass <= max_passes; ++pass) {
      ++rep.passes;
      bool changed = false;
      all = true;
      for (size_t i = 1; i < n; ++i) {
        const RefineReport rr = refine_pair(surfaces[0], surfaces[i], pairwise);
        all &= rr.consistent;
        changed |= rr.contracted_a + rr.contracted_b > 0;
        rep.contracted[0] += rr.contracted_a;
        rep.contracted[i] += rr.contracted_b;
        merge(rep.virtual_faces[0], rr.virtual_faces_a);
        merge(rep.virtual_faces[i], rr.virtual_faces_b);
        for (const std::string& a : rr.actions)
          rep.actions.push_back("surface " + std::to_string(a[0] == 'A' ? 0 : i) + a.substr(1));
      }
      if (!changed) return all;
    }
    return false;
  };
  rep.consistent = local_passes();
  // The merge fallback over the whole set (issue 16): a conflict between the reference and the first surface that
  // still differs is merged into one constraint region on every surface, so the set keeps one label set; then the
  // local passes again. Merged regions keep their original labels for scoring (SetRefineReport::merged).
  Merger merger;
  for (int round = 0; !rep.consistent && options.merge_fallback && round < options.max_merge_rounds; ++round) {
    std::vector<std::optional<Topology>> tops(n);
    std::vector<AtlasGraph> graphs(n);
    for (size_t i = 0; i < n; ++i) {
      tops[i].emplace(surfaces[i].mesh);
      graphs[i] = extract_atlas_graph(surfaces[i].mesh, *tops[i], surfaces[i].face_labels);
      rep.virtual_faces[i].resize(surfaces[i].mesh.num_faces(), 0);
    }
    size_t k = 0;
    GraphComparison cmp;
    for (size_t i = 1; i < n && k == 0; ++i) {
      cmp = compare_graphs(graphs[0], surfaces[0].table, graphs[i], surfaces[i].table);
      if (!cmp.consistent()) k = i;
    }
    if (k == 0) {
      rep.consistent = true;
      break;
    }
    std::vector<std::set<std::string>> groups;
    std::vector<std::vector<std::string>> reasons;
    conflict_groups(cmp, graphs[0], surfaces[0].table, graphs[k], surfaces[k].table, groups, reasons, false, false);
    if (groups.empty()) break;
    size_t best = 0, best_n = SIZE_MAX;  // the conflict giving up fewest original regions
    for (size_t g = 0; g < groups.size(); ++g) {
      size_t m = 0;
      for (const std::string& x : groups[g]) m += merger.originals(x).size();
      if (m < best_n) best = g, best_n = m;
    }
    for (std::string& r : reasons[best]) r = "surfaces 0/" + std::to_string(k) + " " + r;
    std::vector<LabeledSurface*> ps;
    std::vector<std::optional<Topology>*> pt;
    std::vector<AtlasGraph*> pg;
    std::vector<std::vector<char>*> pv;
    for (size_t i = 0; i < n; ++i) ps.push_back(&surfaces[i]), pt.push_back(&tops[i]), pg.push_back(&graphs[i]), pv.push_back(&rep.virtual_faces[i]);
    merger.apply({groups[best]}, {reasons[best]}, ps, pt, pg, pv);
    std::string names;
    for (const std::string& x : groups[best]) names += (names.empty() ? "" : ", ") + x;
    rep.actions.push_back("all surfaces: merged into one constraint region: " + names);
    ++rep.merge_rounds;
    rep.consistent = local_passes();
  }
  for (const auto& [name, members] : merger.members) rep.merged.push_back({name, members, merger.why[name]});
  for (size_t i = 0; i < n; ++i) rep.virtual_faces[i].resize(surfaces[i].mesh.num_faces(), 0);
  if (rep.consistent && options.split_two_edged) {
    std::vector<SurfaceState> st;
    for (size_t i = 0; i < n; ++i) {
      SurfaceState x{&surfaces[i], &rep.virtual_faces[i], std::nullopt, {}};
      x.t.emplace(surfaces[i].mesh);
      x.g = extract_atlas_graph(surfaces[i].mesh, *x.t, surfaces[i].face_labels);
      st.push_back(std::move(x));
    }
    rep.split_regions = split_two_edged(st, options.max_node_regions, "all surfaces: ", rep.actions, rep.two_edged_left);
    for (size_t i = 0; i < n; ++i) {
      Eigen::VectorXi labels = surfaces[i].face_labels;
      split_graph_chords(surfaces[i], labels, &*st[i].t);
      rep.virtual_faces[i].resize(surfaces[i].mesh.num_faces(), 0);
    }
  }
  for (size_t i = 0; i < n; ++i) {
    const Eigen::VectorXd area = face_areas(surfaces[i].mesh);
    double sum = 0;
    for (int f = 0; f < area.size(); ++f) sum += rep.virtual_faces[i][f] ? area[f] : 0;
    rep.relabeled_area[i] = sum / area.sum();
  }
  return rep;
}

std::vector<char> virtual_vertices(const Mesh& mesh, const std::vector<char>& virtual_faces) {
  std::vector<char> out(mesh.num_vertices(), 0);
  for (int f = 0; f < mesh.num_faces() && f < static_cast<int>(virtual_faces.size()); ++f)
    if (virtual_faces[f])
      for (int k = 0; k < 3; ++k) out[mesh.F(f, k)] = 1;
  return out;
}

}  // namespace gcmap
