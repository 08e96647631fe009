#include "gcmap/graph/constraint_graph.hpp"

#include <algorithm>
#include <map>
#include <numeric>
#include <set>

#include "gcmap/errors.hpp"

namespace gcmap {

ConstraintGraph build_constraint_graph(const Mesh& mesh, const Topology& t,
                                       const Eigen::VectorXi& face_labels, const LabelTable& table) {
  return build_constraint_graph(mesh, t, face_labels, table, {});
}

ConstraintGraph build_constraint_graph(const Mesh& mesh, const Topology& t,
                                       const Eigen::VectorXi& face_labels, const LabelTable& table,
                                       const std::vector<std::pair<std::string, std::string>>& forced) {
  ConstraintGraph cg;
  cg.face_regions = face_labels;
  Eigen::VectorXi& fl = cg.face_regions;
  if (!forced.empty()) {
    cg.original = connectivity_stats(extract_atlas_graph(mesh, t, fl));
    for (const auto& [from, to] : forced) {
      const LabelEntry *a = table.find(from), *b = table.find(to);
      if (!a || !b) continue;
      for (int f = 0; f < fl.size(); ++f)
        if (fl[f] == a->id) fl[f] = b->id;
      cg.merges.push_back({a->id, b->id, "released as in the other surface"});
    }
  }
  {
    std::set<int> used(fl.data(), fl.data() + fl.size());
    if (used.size() < 2)
      throw TopologyError("the surface has a single region (" + table.name_of(*used.begin()) +
                          "): there is no graph to constrain a map");
  }
  for (int round = 0; round < 1000; ++round) {
    cg.graph = extract_atlas_graph(mesh, t, fl);
    const AtlasGraph& g = cg.graph;
    if (round == 0 && forced.empty()) cg.original = connectivity_stats(g);
    if (g.regions.size() < 2) break;
    // Decide this round's merges; a label takes part in at most one.
    std::map<int, int> into;
    std::set<int> busy;
    std::vector<int> order(g.regions.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return g.regions[a].area < g.regions[b].area; });
    auto other_side = [&](int e, int label) {
      return g.edges[e].left == label ? g.edges[e].right : g.edges[e].left;
    };
    for (int ri : order) {
      const GraphRegion& r = g.regions[ri];
      if (r.kind == RegionKind::Good || busy.count(r.label)) continue;
      std::vector<int> sources;  // labels to merge
      int target = kOutsideRegion;
      std::string why;
      if (r.kind == RegionKind::TwoNodes) {
        // Edges on the outer cycle: those between the two nodes.
        std::vector<int> outer;
        for (int e : r.edges)
          if (g.edges[e].from >= 0 &&
              std::find(r.nodes.begin(), r.nodes.end(), g.edges[e].from) != r.nodes.end() &&
              std::find(r.nodes.begin(), r.nodes.end(), g.edges[e].to) != r.nodes.end())
            outer.push_back(e);
        int release = -1;
        for (int e : outer)
          if (!g.edges[e].on_boundary() && (release < 0 || g.edges[e].length < g.edges[release].length))
            release = e;
        if (release < 0) continue;
        sources = {r.label};
        target = other_side(release, r.label);
        why = "two-edged region: its edge with " + table.name_of(target) + " released";
      } else if (r.kind == RegionKind::OneNode || r.kind == RegionKind::NoNodes) {
        // Merge with the region across its longest interior edge.
        int best = -1;
        for (int e : r.edges)
          if (!g.edges[e].on_boundary() && (best < 0 || g.edges[e].length > g.edges[best].length)) best = e;
        if (best < 0) continue;
        sources = {r.label};
        target = other_side(best, r.label);
        why = std::string(r.kind == RegionKind::OneNode ? "one node" : "no nodes") +
              " on its boundary: mapped inside " + table.name_of(target);
      } else {  // WithHoles: everything enclosed joins the region
        target = r.label;
        std::set<int> enclosed;
        for (size_t k = 1; k < r.cycles.size(); ++k) {
          // Faces on the other side of the hole cycle, flooded within the complement of the region.
          const std::vector<int>& cyc = r.cycles[k];
          std::vector<char> vis(mesh.num_faces(), 0);
          std::vector<int> q;
          for (int v : cyc) {
            auto [hb, he] = t.ring_halfedges(v);
            for (const int* h = hb; h != he; ++h)
              if (*h >= 0 && fl[Topology::face_of(*h)] != r.label && !vis[Topology::face_of(*h)])
                vis[Topology::face_of(*h)] = 1, q.push_back(Topology::face_of(*h));
          }
          for (size_t qi = 0; qi < q.size(); ++qi)
            for (int j = 0; j < 3; ++j) {
              const int tw = t.twin(3 * q[qi] + j);
              if (tw < 0) continue;
              const int f2 = Topology::face_of(tw);
              if (!vis[f2] && fl[f2] != r.label) vis[f2] = 1, q.push_back(f2);
            }
          for (int f : q) enclosed.insert(fl[f]);
        }
        sources.assign(enclosed.begin(), enclosed.end());
        why = "enclosed by " + table.name_of(r.label) + ": mapped inside it";
      }
      if (target == kOutsideRegion || busy.count(target)) continue;
      bool clash = false;
      for (int s : sources) clash |= busy.count(s) > 0;
      if (clash) continue;
      busy.insert(target);
      for (int s : sources) {
        busy.insert(s);
        into[s] = target;
        cg.merges.push_back({s, target, why});
      }
    }
    if (into.empty()) break;
    for (int f = 0; f < fl.size(); ++f)
      if (auto it = into.find(fl[f]); it != into.end()) fl[f] = it->second;
  }
  std::string bad;
  for (const auto& r : cg.graph.regions)
    if (r.kind != RegionKind::Good)
      bad += (bad.empty() ? "" : ", ") + table.name_of(r.label) + " (" + region_kind_name(r.kind) + ")";
  if (cg.graph.regions.size() < 2 || cg.graph.nodes.empty())
    throw TopologyError(
        "the labels do not give a graph with nodes: " + std::to_string(cg.graph.regions.size()) +
        " region(s) and no node remain after resolving " + std::to_string(cg.merges.size()) + " bad regions" +
        (bad.empty() ? "" : "; " + bad));
  if (!bad.empty()) throw TopologyError("cannot resolve bad regions of the atlas graph: " + bad);
  return cg;
}

nlohmann::json released_to_json(const std::vector<RegionMerge>& merges, const LabelTable& table) {
  nlohmann::json out = nlohmann::json::array();
  for (const RegionMerge& m : merges)
    out.push_back(
        {{"region", table.name_of(m.label)}, {"mapped_inside", table.name_of(m.into)}, {"why", m.why}});
  return out;
}

}  // namespace gcmap
