#include "refine_contraction.hpp"

#include <algorithm>
#include <array>
#include <set>

#include "gcmap/mesh/split_edges.hpp"
#include "gcmap/prepare/clean_regions.hpp"

namespace gcmap::refine_detail {
namespace {

// A node's regions by name, sorted (comparable across surfaces).
std::vector<std::string> named_key(const std::vector<int>& key, const LabelTable& t) {
  std::vector<std::string> k;
  for (int l : key) k.push_back(nm(t, l));
  std::sort(k.begin(), k.end());
  k.erase(std::unique(k.begin(), k.end()), k.end());
  return k;
}

}  // namespace

bool plan_contraction(const LabeledSurface& s, const Topology& t, const AtlasGraph& g, int e,
                      Contraction& c) {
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
    // Where both ends are three-region nodes, the stretch shrinks to its middle. Where one end has more
    // regions, the region beyond that end's neighbour of x does not touch the boundary: the stretch goes,
    // whole, to the region at the other end, and x keeps only the busy end vertex.
    const std::vector<int> s0 = sectors(t, s.face_labels, c.v[0]), sn = sectors(t, s.face_labels, c.v[n]);
    if (s0.size() > 3 && sn.size() > 3) return false;
    if (s0.size() > 3) std::reverse(c.v.begin(), c.v.end());
    const int y = beyond(s0.size() > 3 ? sn : s0, x, kOutsideRegion).first;
    if (s0.size() > 3 || sn.size() > 3) {
      if (!is_region(y)) return false;
      c.before[0] = y;
      c.onto_end = true;
      c.what = "boundary of " + nm(s.table, x) + " given to " + nm(s.table, y) +
               " up to its node with more regions";
      return true;
    }
    const int z = beyond(sn, x, kOutsideRegion).first;
    if (!is_region(y) || !is_region(z) || y == z) return false;
    c.before[0] = y, c.after[0] = z;
    c.what = "boundary of " + nm(s.table, x) + " contracted to a node with " + nm(s.table, y) + " and " +
             nm(s.table, z);
  } else if (b0 && b1) {
    return false;  // an interior edge from boundary to boundary would need the boundary path itself moved
  } else if (b0 || b1) {
    if (b0) std::reverse(c.v.begin(), c.v.end());
    const auto xs = beyond(sectors(t, s.face_labels, c.v[0]), c.side[0], c.side[1]);
    if (!valid(xs)) return false;
    c.before[0] = xs.first, c.before[1] = xs.second;
    c.onto_end = true;
    c.what = nm(s.table, c.side[0]) + "|" + nm(s.table, c.side[1]) + " contracted onto the boundary (" +
             nm(s.table, xs.first) + (xs.first == xs.second ? "" : ", " + nm(s.table, xs.second)) +
             " reach it)";
  } else {
    const std::vector<int> s0 = sectors(t, s.face_labels, c.v[0]), sn = sectors(t, s.face_labels, c.v[n]);
    if (s0.size() > 3 || sn.size() > 3) {
      // An end where more regions meet: contract onto it, so they all stay together (merging the two nodes).
      // The strip goes to the regions beyond the sides at the other end, which must have at most four.
      if (std::min(s0.size(), sn.size()) > 4) return false;
      if (s0.size() > sn.size()) std::reverse(c.v.begin(), c.v.end());
      const auto xs = beyond(s0.size() > sn.size() ? sn : s0, c.side[0], c.side[1]);
      if (!valid(xs)) return false;
      c.before[0] = xs.first, c.before[1] = xs.second;
      c.onto_end = true;
      c.what = nm(s.table, c.side[0]) + "|" + nm(s.table, c.side[1]) +
               " contracted onto its node with more regions (" + nm(s.table, xs.first) +
               (xs.first == xs.second ? "" : ", " + nm(s.table, xs.second)) + " reach it)";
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

bool apply_contractions(LabeledSurface& s, std::vector<char>& virtual_faces, const Topology& t,
                        const PairCounts& counts, const std::vector<Contraction>& cs, int max_node_regions,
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
    for (size_t i = 0; i < sp.face_parent.size(); ++i)
      virtual_faces[nf_before + i] = virtual_faces[sp.face_parent[i]];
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
        if (s.face_labels[f] == cs[i].side[sd] &&
            (s.mesh.F(f, 0) == end || s.mesh.F(f, 1) == end || s.mesh.F(f, 2) == end))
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
    for (size_t j = 0; j < chains[i].size(); ++j)
      position[chains[i][j]] = static_cast<int>(j), owner[chains[i][j]] = static_cast<int>(i);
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

std::vector<int> merging_candidates(const AtlasGraph& g, const LabelTable& t,
                                    const std::vector<int>& edge_match, const AtlasGraph& other,
                                    const LabelTable& to, const std::vector<int>& other_node_match) {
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
  std::stable_sort(out.begin(), out.end(),
                   [&](int x, int y) { return g.edges[x].length < g.edges[y].length; });
  return out;
}

}  // namespace gcmap::refine_detail
