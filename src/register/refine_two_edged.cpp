#include "refine_two_edged.hpp"

#include <algorithm>
#include <set>

#include "gcmap/register/compare_graphs.hpp"
#include "refine_contraction.hpp"

namespace gcmap::refine_detail {
namespace {

// Splits of the two-edged region `f` (dissertation §4.4.1, Case 2), keyed so that both surfaces make the same
// one: at one of f's nodes, S is f's neighbour on one side and O the region beyond S (the outside when S
// meets the boundary there); the S|O edge e1 leads to a node where Z lies beyond S. Z takes S's strip along
// e1 and along the first half of the f|S edge, so f meets O (or what lies beyond), Z and S at three nodes.
// Shortest first.
struct Split {
  std::string key;  // node, S and Z by name: the same split in both surfaces
  Contraction c;
  double length = 0;
};

std::vector<Split> plan_splits(const LabeledSurface& s, const Topology& t, const AtlasGraph& g, int f) {
  std::vector<Split> out;
  auto joins = [](const GraphEdge& e, int a, int b) {
    return (e.left == a && e.right == b) || (e.left == b && e.right == a);
  };
  for (int n : g.regions[g.region_index(f)].nodes) {
    const GraphNode& node = g.nodes[n];
    const std::vector<int> sec = sectors(t, s.face_labels, node.vertex);
    const int k = static_cast<int>(sec.size());
    const int at = static_cast<int>(std::find(sec.begin(), sec.end(), f) - sec.begin());
    if (k < 3 || at == k) continue;
    for (int dir : {1, -1}) {
      // S: f's neighbour at this node on one side; O: the region beyond S (the outside if S meets the
      // boundary).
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
      c.what = "two-edged " + nm(s.table, f) + " split: " + nm(s.table, Z) + " reaches it along " +
               nm(s.table, S) + "|" + nm(s.table, O);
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

}  // namespace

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
        ok = apply_contractions(*st[done].s, *st[done].virtual_faces, *st[done].t,
                                pair_counts(st[done].g, st[done].s->table), {*chosen[done]}, max_node_regions,
                                nt[done], ng[done]);
        if (ok) ok = ng[done].regions[ng[done].region_index(label[done])].kind != RegionKind::TwoNodes;
        if (ok && done > 0)
          ok = compare_graphs(ng[0], st[0].s->table, ng[done], st[done].s->table).consistent();
      }
      if (!ok) {
        // Undo every surface already changed (a refused contraction undid itself; restoring it again is
        // harmless).
        for (size_t i = 0; i < done; ++i)
          *st[i].s = std::move(keep[i]), *st[i].virtual_faces = std::move(keep_virtual[i]);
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

}  // namespace gcmap::refine_detail
