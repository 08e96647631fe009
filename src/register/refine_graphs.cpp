#include "gcmap/register/refine_graphs.hpp"

#include <algorithm>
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

// Faces incident to vertex v (one scan of F).
std::vector<int> faces_at(const Mesh& m, int v) {
  std::vector<int> out;
  for (int f = 0; f < m.num_faces(); ++f)
    if (m.F(f, 0) == v || m.F(f, 1) == v || m.F(f, 2) == v) out.push_back(f);
  return out;
}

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
  std::string what;
};

bool plan_contraction(const LabeledSurface& s, const Topology& t, const AtlasGraph& g, int e, Contraction& c) {
  const GraphEdge& ed = g.edges[e];
  if (ed.from < 0 || ed.from == ed.to || ed.vertices.size() < 2) return false;
  c.edge = e;
  c.v = ed.vertices;
  const int n = static_cast<int>(c.v.size()) - 1;
  const bool b0 = g.nodes[ed.from].boundary, b1 = g.nodes[ed.to].boundary;
  c.side[0] = ed.left, c.side[1] = ed.right;
  auto valid = [](std::pair<int, int> p) { return is_region(p.first) && is_region(p.second); };
  if (ed.on_boundary()) {
    const int x = is_region(ed.left) ? ed.left : ed.right;
    c.side[0] = x, c.side[1] = kOutsideRegion;
    const int y = beyond(sectors(t, s.face_labels, c.v[0]), x, kOutsideRegion).first;
    const int z = beyond(sectors(t, s.face_labels, c.v[n]), x, kOutsideRegion).first;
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
    const auto x0 = beyond(sectors(t, s.face_labels, c.v[0]), c.side[0], c.side[1]);
    const auto xn = beyond(sectors(t, s.face_labels, c.v[n]), c.side[0], c.side[1]);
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
// pinched vertex, the region adjacencies those of before minus the contracted edges) and undone if it fails.
// Returns whether it was applied; if so, the new topology and graph are moved into result_topology / result_graph.
bool apply_contractions(LabeledSurface& s, std::vector<char>& virtual_faces, const Topology& t, const AtlasGraph& g,
                        const PairCounts& counts, const std::vector<Contraction>& cs,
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
    middle.push_back(c.onto_end ? 2 * n : 2 * ((n - 1) / 2) + 1);  // a chain midpoint: three faces a side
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
    const int sd = l == c.side[0] ? 0 : l == c.side[1] ? 1 : -1;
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
  for (const Contraction& c : cs) {
    const Pair p = pair_of(g, s.table, c.edge);
    if (--expected[p] == 0) expected.erase(p);
  }
  AtlasGraph g2 = extract_atlas_graph(s.mesh, t2, s.face_labels);
  if (pair_counts(g2, s.table) != expected) return undo();
  result_topology = std::move(t2);
  result_graph = std::move(g2);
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
  std::optional<Topology> ta(std::in_place, a.mesh), tb(std::in_place, b.mesh);
  AtlasGraph ga = extract_atlas_graph(a.mesh, *ta, a.face_labels), gb = extract_atlas_graph(b.mesh, *tb, b.face_labels);
  for (rep.rounds = 0; rep.rounds < options.max_rounds; ++rep.rounds) {
    const GraphComparison cmp = compare_graphs(ga, a.table, gb, b.table);
    if (cmp.consistent()) {
      rep.consistent = true;
      break;
    }
    const PairCounts ca = pair_counts(ga, a.table), cb = pair_counts(gb, b.table);
    int done = 0;
    // Contractions in each surface per round: a contraction only removes adjacencies, so the other surface's
    // candidates stay valid. A successful contraction hands back the new topology and graph.
    auto one = [&](LabeledSurface& s, std::vector<char>& vf, std::optional<Topology>& t, AtlasGraph& g,
                   const std::vector<int>& match, const PairCounts& own, const PairCounts& other, const char* name,
                   int& counter) {
      // All plannable candidates whose neighbourhoods are disjoint, at once; if that fails, one at a time.
      std::vector<Contraction> batch, rest;
      std::vector<char> taken(s.mesh.num_vertices(), 0);
      for (int e : candidates(g, s.table, match, own, other)) {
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
        std::optional<Topology> nt;
        AtlasGraph ng;
        if (!apply_contractions(s, vf, *t, g, own, cs, nt, ng)) return false;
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
        failed.insert(std::string(name) + g.edge_key(c.edge));
        const Pair p = pair_of(g, s.table, c.edge);
        rep.actions.push_back(std::string(name) + ": cannot contract " + p.first + "|" + p.second);
      }
    };
    one(a, rep.virtual_faces_a, ta, ga, cmp.edge_match_a, ca, cb, "A", rep.contracted_a);
    one(b, rep.virtual_faces_b, tb, gb, cmp.edge_match_b, cb, ca, "B", rep.contracted_b);
    if (done == 0) break;  // nothing more this procedure can do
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
  for (rep.passes = 1; rep.passes <= max_passes; ++rep.passes) {
    bool changed = false, all = true;
    for (size_t i = 1; i < n; ++i) {
      const RefineReport rr = refine_pair(surfaces[0], surfaces[i], options);
      all &= rr.consistent;
      changed |= rr.contracted_a + rr.contracted_b > 0;
      rep.contracted[0] += rr.contracted_a;
      rep.contracted[i] += rr.contracted_b;
      merge(rep.virtual_faces[0], rr.virtual_faces_a);
      merge(rep.virtual_faces[i], rr.virtual_faces_b);
      for (const std::string& a : rr.actions)
        rep.actions.push_back("surface " + std::to_string(a[0] == 'A' ? 0 : i) + a.substr(1));
    }
    if (!changed) {
      rep.consistent = all;
      break;
    }
  }
  rep.passes = std::min(rep.passes, max_passes);
  for (size_t i = 0; i < n; ++i) {
    rep.virtual_faces[i].resize(surfaces[i].mesh.num_faces(), 0);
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
