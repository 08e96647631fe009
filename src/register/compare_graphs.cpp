#include "gcmap/register/compare_graphs.hpp"

#include <algorithm>
#include <map>
#include <numeric>
#include <set>

#include "gcmap/errors.hpp"

namespace gcmap {
namespace {

std::string label_name(const LabelTable& t, int l) {
  return l == kOutsideRegion ? std::string("<outside>") : t.name_of(l);
}

std::vector<std::string> node_key(const AtlasGraph& g, const LabelTable& t, int n) {
  std::vector<std::string> k;
  for (int l : g.nodes[n].key) k.push_back(label_name(t, l));
  std::sort(k.begin(), k.end());
  return k;
}

std::vector<std::vector<int>> node_neighbours(const AtlasGraph& g) {
  std::vector<std::vector<int>> nb(g.nodes.size());
  for (const auto& e : g.edges)
    if (e.from >= 0 && e.to >= 0 && e.from != e.to) nb[e.from].push_back(e.to), nb[e.to].push_back(e.from);
  return nb;
}

std::pair<std::string, std::string> edge_labels(const AtlasGraph& g, const LabelTable& t, int e) {
  std::string a = label_name(t, g.edges[e].left), b = label_name(t, g.edges[e].right);
  if (b < a) std::swap(a, b);
  return {a, b};
}

}  // namespace

int GraphComparison::matched_nodes() const {
  return static_cast<int>(
      std::count_if(node_match_a.begin(), node_match_a.end(), [](int x) { return x >= 0; }));
}
int GraphComparison::matched_edges() const {
  return static_cast<int>(
      std::count_if(edge_match_a.begin(), edge_match_a.end(), [](int x) { return x >= 0; }));
}
bool GraphComparison::consistent() const {
  return only_a.empty() && only_b.empty() && matched_nodes() == static_cast<int>(node_match_a.size()) &&
         matched_nodes() == static_cast<int>(node_match_b.size()) &&
         matched_edges() == static_cast<int>(edge_match_a.size()) &&
         matched_edges() == static_cast<int>(edge_match_b.size());
}

GraphComparison compare_graphs(const AtlasGraph& a, const LabelTable& ta, const AtlasGraph& b,
                               const LabelTable& tb) {
  GraphComparison c;
  std::set<std::string> na, nb;
  for (const auto& r : a.regions) na.insert(ta.name_of(r.label));
  for (const auto& r : b.regions) nb.insert(tb.name_of(r.label));
  std::set_intersection(na.begin(), na.end(), nb.begin(), nb.end(), std::back_inserter(c.shared_labels));
  std::set_difference(na.begin(), na.end(), nb.begin(), nb.end(), std::back_inserter(c.only_a));
  std::set_difference(nb.begin(), nb.end(), na.begin(), na.end(), std::back_inserter(c.only_b));
  if (c.shared_labels.empty())
    throw InvalidInputError("the two label tables share no region name (first has " +
                            (na.empty() ? "none" : *na.begin()) + ", ...; second has " +
                            (nb.empty() ? "none" : *nb.begin()) + ", ...)");
  c.node_match_a.assign(a.nodes.size(), -1);
  c.node_match_b.assign(b.nodes.size(), -1);
  // Nodes by key; unique keys first, then ties by the number of already-matched neighbours, repeated until
  // stable.
  std::map<std::vector<std::string>, std::vector<int>> ka, kb;
  for (int n = 0; n < static_cast<int>(a.nodes.size()); ++n) ka[node_key(a, ta, n)].push_back(n);
  for (int n = 0; n < static_cast<int>(b.nodes.size()); ++n) kb[node_key(b, tb, n)].push_back(n);
  for (const auto& [k, v] : ka)
    if (v.size() > 1 || (kb.count(k) && kb[k].size() > 1)) ++c.ambiguous_node_keys;
  const auto nba = node_neighbours(a), nbb = node_neighbours(b);
  for (int round = 0; round < 8; ++round) {
    bool changed = false;
    for (const auto& [k, va] : ka) {
      auto it = kb.find(k);
      if (it == kb.end()) continue;
      const auto& vb = it->second;
      // Score every free pair by shared matched neighbours; take the best pairs greedily.
      std::vector<std::tuple<int, int, int>> pairs;  // (-score, node a, node b)
      for (int x : va) {
        if (c.node_match_a[x] >= 0) continue;
        for (int y : vb) {
          if (c.node_match_b[y] >= 0) continue;
          int score = 0;
          for (int p : nba[x])
            if (c.node_match_a[p] >= 0 && std::count(nbb[y].begin(), nbb[y].end(), c.node_match_a[p]))
              ++score;
          pairs.emplace_back(-score, x, y);
        }
      }
      std::sort(pairs.begin(), pairs.end());
      const bool unique = va.size() == 1 && vb.size() == 1;
      for (auto [ns, x, y] : pairs) {
        if (c.node_match_a[x] >= 0 || c.node_match_b[y] >= 0) continue;
        if (!unique && ns == 0 && round < 7) continue;  // wait for context before guessing a tie
        c.node_match_a[x] = y;
        c.node_match_b[y] = x;
        changed = true;
      }
    }
    if (!changed && round > 0) break;
  }
  // Edges: same label pair between matched end nodes (node-less loops: same label pair).
  c.edge_match_a.assign(a.edges.size(), -1);
  c.edge_match_b.assign(b.edges.size(), -1);
  std::map<std::tuple<int, int, std::string, std::string>, std::vector<int>> eb;
  for (int e = 0; e < static_cast<int>(b.edges.size()); ++e) {
    const auto [l1, l2] = edge_labels(b, tb, e);
    int u = b.edges[e].from, v = b.edges[e].to;
    if (u > v) std::swap(u, v);
    eb[{u, v, l1, l2}].push_back(e);
  }
  for (int e = 0; e < static_cast<int>(a.edges.size()); ++e) {
    const auto [l1, l2] = edge_labels(a, ta, e);
    int u = a.edges[e].from < 0 ? -1 : c.node_match_a[a.edges[e].from];
    int v = a.edges[e].to < 0 ? -1 : c.node_match_a[a.edges[e].to];
    if ((a.edges[e].from >= 0 && u < 0) || (a.edges[e].to >= 0 && v < 0)) continue;
    if (u > v) std::swap(u, v);
    auto it = eb.find({u, v, l1, l2});
    if (it == eb.end()) continue;
    for (int f : it->second)
      if (c.edge_match_b[f] < 0) {
        c.edge_match_a[e] = f;
        c.edge_match_b[f] = e;
        break;
      }
  }
  for (const auto& r : a.regions) c.two_edged_a += r.kind == RegionKind::TwoNodes;
  for (const auto& r : b.regions) c.two_edged_b += r.kind == RegionKind::TwoNodes;
  auto total = [](const AtlasGraph& g) {
    double s = 0;
    for (const auto& e : g.edges) s += e.length;
    return s > 0 ? s : 1.0;
  };
  const double la = total(a), lb = total(b);
  for (size_t e = 0; e < a.edges.size(); ++e)
    if (c.edge_match_a[e] < 0) c.unmatched_edge_length_a.push_back(a.edges[e].length / la);
  for (size_t e = 0; e < b.edges.size(); ++e)
    if (c.edge_match_b[e] < 0) c.unmatched_edge_length_b.push_back(b.edges[e].length / lb);
  return c;
}

nlohmann::json comparison_to_json(const GraphComparison& c, const AtlasGraph& a, const AtlasGraph& b,
                                  const LabelTable& ta, const LabelTable& tb) {
  using nlohmann::json;
  auto unmatched_edges = [](const AtlasGraph& g, const LabelTable& t, const std::vector<int>& m) {
    json arr = json::array();
    for (size_t e = 0; e < g.edges.size(); ++e)
      if (m[e] < 0)
        arr.push_back({{"edge", e},
                       {"regions", {label_name(t, g.edges[e].left), label_name(t, g.edges[e].right)}},
                       {"length", g.edges[e].length}});
    return arr;
  };
  auto unmatched_nodes = [](const AtlasGraph& g, const LabelTable& t, const std::vector<int>& m) {
    json arr = json::array();
    for (size_t n = 0; n < g.nodes.size(); ++n)
      if (m[n] < 0) {
        json key = json::array();
        for (int l : g.nodes[n].key) key.push_back(label_name(t, l));
        arr.push_back({{"node", n}, {"vertex", g.nodes[n].vertex}, {"key", key}});
      }
    return arr;
  };
  return {
      {"consistent", c.consistent()},
      {"labels", {{"shared", c.shared_labels.size()}, {"only_source", c.only_a}, {"only_target", c.only_b}}},
      {"nodes",
       {{"a", a.nodes.size()},
        {"b", b.nodes.size()},
        {"matched", c.matched_nodes()},
        {"ambiguous_keys", c.ambiguous_node_keys},
        {"unmatched_a", unmatched_nodes(a, ta, c.node_match_a)},
        {"unmatched_b", unmatched_nodes(b, tb, c.node_match_b)}}},
      {"edges",
       {{"a", a.edges.size()},
        {"b", b.edges.size()},
        {"matched", c.matched_edges()},
        {"unmatched_a", unmatched_edges(a, ta, c.edge_match_a)},
        {"unmatched_b", unmatched_edges(b, tb, c.edge_match_b)},
        {"unmatched_relative_length_a", c.unmatched_edge_length_a},
        {"unmatched_relative_length_b", c.unmatched_edge_length_b}}},
      {"two_edged_regions", {{"a", c.two_edged_a}, {"b", c.two_edged_b}}}};
}

GraphComparison compare_surfaces(const LabeledSurface& a, const LabeledSurface& b) {
  const Topology ta(a.mesh), tb(b.mesh);
  return compare_graphs(extract_atlas_graph(a.mesh, ta, a.face_labels), a.table,
                        extract_atlas_graph(b.mesh, tb, b.face_labels), b.table);
}

}  // namespace gcmap
