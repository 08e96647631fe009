#include "refine_merge.hpp"

#include <algorithm>
#include <cstdint>
#include <functional>

#include "gcmap/prepare/clean_regions.hpp"

namespace gcmap::refine_detail {
namespace {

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

// Widens `group` until it is one connected piece on both surfaces: first by regions touching two of its
// pieces, else by the neighbour of the smallest piece with the longest shared boundary. False if that does
// not converge.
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
        const auto smallest = std::min_element(
            comps.begin(), comps.end(), [](const auto& x, const auto& y) { return x.size() < y.size(); });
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

}  // namespace

size_t Merger::fewest_originals(const std::vector<std::set<std::string>>& groups) const {
  size_t best = 0, best_n = SIZE_MAX;
  for (size_t i = 0; i < groups.size(); ++i) {
    size_t n = 0;
    for (const std::string& x : groups[i]) n += originals(x).size();
    if (n < best_n) best = i, best_n = n;
  }
  return best;
}

void Merger::apply(const std::vector<std::set<std::string>>& groups,
                   const std::vector<std::vector<std::string>>& reasons,
                   std::vector<LabeledSurface*> surfaces, std::vector<std::optional<Topology>*> topologies,
                   std::vector<AtlasGraph*> graphs, std::vector<std::vector<char>*> virtual_faces) {
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    std::vector<std::string> orig, reason;
    for (const std::string& n : groups[gi]) {
      for (const std::string& o : originals(n)) orig.push_back(o);
      if (auto it = why.find(n); it != why.end())
        reason.insert(reason.end(), it->second.begin(), it->second.end());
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
        if (const LabelEntry* first = s.table.find(*ids.begin()))
          entry.r = first->r, entry.g = first->g, entry.b = first->b;
      s.table.entries.push_back(entry);
      for (int f = 0; f < s.face_labels.size(); ++f)
        if (ids.count(s.face_labels[f])) s.face_labels[f] = next;
    }
  }
  for (size_t i = 0; i < surfaces.size(); ++i) {
    LabeledSurface& s = *surfaces[i];
    // A union of regions can touch itself at a vertex: clean it like preparation does (such faces count as
    // virtual).
    const Eigen::VectorXi before = s.face_labels;
    clean_regions(s, **topologies[i], {});
    for (int f = 0; f < s.face_labels.size(); ++f)
      if (s.face_labels[f] != before[f]) (*virtual_faces[i])[f] = 1;
    *graphs[i] = extract_atlas_graph(s.mesh, **topologies[i], s.face_labels);
  }
}

// The regions of each remaining conflict of `cmp`, each widened to one connected piece on both surfaces, and
// the conflicts that gave them. Regions present on one surface only go with their longest-boundary neighbour.
void conflict_groups(const GraphComparison& cmp, const AtlasGraph& ga, const LabelTable& ta,
                     const AtlasGraph& gb, const LabelTable& tb, std::vector<std::set<std::string>>& groups,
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
        if ((shared && !best_shared) || (shared == best_shared && len > best_len))
          best = y, best_len = len, best_shared = shared;
      }
    if (!best.empty()) items.push_back({{n, best}, "region only in " + std::string(side) + ": " + n});
  };
  for (const std::string& n : cmp.only_a) missing(n, adj_a, "A");
  for (const std::string& n : cmp.only_b) missing(n, adj_b, "B");
  if (only_missing)
    items.erase(std::remove_if(items.begin(), items.end(), [](const auto& x) { return x.first.size() < 2; }),
                items.end());
  auto edges = [&](const AtlasGraph& g, const LabelTable& t, const std::vector<int>& match,
                   const NamedAdjacency& other, const char* side) {
    for (int e = 0; e < static_cast<int>(g.edges.size()); ++e) {
      if (match[e] >= 0) continue;
      const GraphEdge& ed = g.edges[e];
      std::set<std::string> group;
      for (int l : {ed.left, ed.right})
        if (is_region(l)) group.insert(t.name_of(l));
      const Pair p = pair_of(g, t, e);
      const bool both =
          group.size() == 2 && other.next.count(p.first) && other.next.at(p.first).count(p.second);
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

}  // namespace gcmap::refine_detail
