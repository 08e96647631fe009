#include "gcmap/graph/atlas_graph.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <string>

#include "gcmap/errors.hpp"

namespace gcmap {

const char* region_kind_name(RegionKind k) {
  switch (k) {
    case RegionKind::Good:
      return "good";
    case RegionKind::TwoNodes:
      return "two-edged (2 nodes)";
    case RegionKind::OneNode:
      return "one node";
    case RegionKind::NoNodes:
      return "no nodes (enclosed)";
    case RegionKind::WithHoles:
      return "encloses other regions";
  }
  return "?";
}

int AtlasGraph::region_index(int label) const {
  for (int i = 0; i < static_cast<int>(regions.size()); ++i)
    if (regions[i].label == label) return i;
  return -1;
}

std::string AtlasGraph::node_key(int n) const {
  std::string s;
  for (int l : nodes[n].key)
    s += (s.empty() ? "" : ",") + (l == kOutsideRegion ? std::string("outside") : std::to_string(l));
  return "{" + s + "}";
}

std::string AtlasGraph::edge_key(int e) const {
  const GraphEdge& ed = edges[e];
  auto lab = [](int l) { return l == kOutsideRegion ? std::string("outside") : std::to_string(l); };
  const int a = std::min(ed.left, ed.right), b = std::max(ed.left, ed.right);
  std::string k0 = ed.from >= 0 ? node_key(ed.from) : "{}", k1 = ed.to >= 0 ? node_key(ed.to) : "{}";
  if (k1 < k0) std::swap(k0, k1);
  return lab(a) + "|" + lab(b) + ":" + k0 + "-" + k1;
}

AtlasGraph extract_atlas_graph(const Mesh& mesh, const Topology& t, const Eigen::VectorXi& fl,
                               const std::vector<char>* pinned) {
  AtlasGraph g;
  g.chains = extract_graph_chains(mesh, t, fl, pinned);
  const GraphChains& c = g.chains;
  const int nv = mesh.num_vertices();
  g.node_of_vertex.assign(nv, -1);
  for (int v = 0; v < nv; ++v)
    if (c.is_node[v]) {
      g.node_of_vertex[v] = static_cast<int>(g.nodes.size());
      GraphNode n;
      n.vertex = v;
      n.boundary = t.is_boundary_vertex(v);
      auto [hb, he] = t.ring_halfedges(v);
      std::set<int> labels;
      for (const int* h = hb; h != he; ++h)
        if (*h >= 0) labels.insert(fl[Topology::face_of(*h)]);
      if (n.boundary) labels.insert(kOutsideRegion);
      n.key.assign(labels.begin(), labels.end());
      g.nodes.push_back(std::move(n));
    }
  // Edges from chains.
  for (size_t i = 0; i < c.chains.size(); ++i) {
    GraphEdge e;
    e.vertices = c.chains[i];
    e.left = c.chain_regions[i].first;
    e.right = c.chain_regions[i].second;
    e.from = g.node_of_vertex[e.vertices.front()];
    e.to = g.node_of_vertex[e.vertices.back()];
    for (size_t k = 1; k < e.vertices.size(); ++k)
      e.length += (mesh.V.row(e.vertices[k]) - mesh.V.row(e.vertices[k - 1])).norm();
    g.edges.push_back(std::move(e));
  }
  // Incident edges of each node in counter-clockwise order: order by the ring position of the first step.
  {
    std::vector<std::vector<std::pair<int, int>>> inc(g.nodes.size());  // (ring position, edge)
    auto ring_pos = [&](int v, int w) {
      auto [b, e] = t.ring(v);
      for (const int* p = b; p != e; ++p)
        if (*p == w) return static_cast<int>(p - b);
      return -1;
    };
    for (int i = 0; i < static_cast<int>(g.edges.size()); ++i) {
      const auto& ev = g.edges[i].vertices;
      if (g.edges[i].from >= 0) inc[g.edges[i].from].push_back({ring_pos(ev[0], ev[1]), i});
      if (g.edges[i].to >= 0) inc[g.edges[i].to].push_back({ring_pos(ev.back(), ev[ev.size() - 2]), i});
    }
    for (size_t n = 0; n < g.nodes.size(); ++n) {
      std::sort(inc[n].begin(), inc[n].end());
      for (auto [p, e] : inc[n]) g.nodes[n].edges.push_back(e);
    }
  }
  // Regions: boundary cycles of each label, followed with the region on the left.
  std::map<int, int> region_of;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    auto [it, fresh] = region_of.emplace(fl[f], static_cast<int>(g.regions.size()));
    if (fresh) {
      GraphRegion r;
      r.label = fl[f];
      g.regions.push_back(r);
    }
    ++g.regions[it->second].faces;
  }
  const Eigen::VectorXd area = face_areas(mesh);
  for (int f = 0; f < mesh.num_faces(); ++f) g.regions[region_of[fl[f]]].area += area[f];
  auto is_region_boundary = [&](int h) {
    const int tw = t.twin(h);
    return tw < 0 || fl[Topology::face_of(tw)] != fl[Topology::face_of(h)];
  };
  // Next boundary half-edge of the same label, rotating around the head inside the label's fan.
  auto next_boundary = [&](int h) {
    int g2 = Topology::next(h);
    for (int guard = 0; guard < 10000; ++guard) {
      if (is_region_boundary(g2)) return g2;
      g2 = Topology::next(t.twin(g2));
    }
    throw TopologyError("region boundary walk did not close at vertex " + std::to_string(t.head(h)));
  };
  std::vector<char> seen(3 * mesh.num_faces(), 0);
  std::vector<std::vector<std::vector<int>>> cycles(g.regions.size());
  std::vector<std::vector<char>> cycle_on_mesh_boundary(g.regions.size());
  std::vector<std::vector<int>> cycle_twin_face(g.regions.size());
  for (int h0 = 0; h0 < 3 * mesh.num_faces(); ++h0) {
    if (seen[h0] || !is_region_boundary(h0)) continue;
    const int r = region_of[fl[Topology::face_of(h0)]];
    std::vector<int> cyc;
    bool touches_outside = false;
    int twin_face = -1;
    for (int h = h0; !seen[h]; h = next_boundary(h)) {
      seen[h] = 1;
      cyc.push_back(t.tail(h));
      if (t.twin(h) < 0)
        touches_outside = true;
      else if (twin_face < 0)
        twin_face = Topology::face_of(t.twin(h));
    }
    cycles[r].push_back(std::move(cyc));
    cycle_on_mesh_boundary[r].push_back(touches_outside);
    cycle_twin_face[r].push_back(twin_face);
  }
  // Which complement component of a region reaches the mesh boundary decides its outer cycle.
  for (size_t r = 0; r < g.regions.size(); ++r) {
    GraphRegion& reg = g.regions[r];
    int outer = -1;
    for (size_t k = 0; k < cycles[r].size(); ++k)
      if (cycle_on_mesh_boundary[r][k]) outer = static_cast<int>(k);
    if (outer < 0 && cycles[r].size() == 1) outer = 0;
    if (outer < 0) {
      // Flood the complement from each cycle's neighbour face; the one reaching a boundary edge is outside.
      for (size_t k = 0; k < cycles[r].size() && outer < 0; ++k) {
        std::vector<char> vis(mesh.num_faces(), 0);
        std::vector<int> q{cycle_twin_face[r][k]};
        vis[q[0]] = 1;
        bool reaches = false;
        for (size_t qi = 0; qi < q.size() && !reaches; ++qi)
          for (int j = 0; j < 3; ++j) {
            const int tw = t.twin(3 * q[qi] + j);
            if (tw < 0) {
              reaches = true;
              break;
            }
            const int f2 = Topology::face_of(tw);
            if (!vis[f2] && fl[f2] != reg.label) vis[f2] = 1, q.push_back(f2);
          }
        if (reaches) outer = static_cast<int>(k);
      }
      if (outer < 0) outer = 0;
    }
    std::swap(cycles[r][0], cycles[r][outer]);
    reg.cycles = std::move(cycles[r]);
    for (int v : reg.cycles[0])
      if (g.node_of_vertex[v] >= 0) reg.nodes.push_back(g.node_of_vertex[v]);
    const size_t n = reg.nodes.size();
    if (reg.cycles.size() > 1)
      reg.kind = RegionKind::WithHoles;
    else if (n == 0)
      reg.kind = RegionKind::NoNodes;
    else if (n == 1)
      reg.kind = RegionKind::OneNode;
    else if (n == 2)
      reg.kind = RegionKind::TwoNodes;
  }
  for (int e = 0; e < static_cast<int>(g.edges.size()); ++e)
    for (int l : {g.edges[e].left, g.edges[e].right})
      if (l != kOutsideRegion) g.regions[region_of[l]].edges.push_back(e);
  return g;
}

ConnectivityStats connectivity_stats(const AtlasGraph& g) {
  ConnectivityStats s;
  s.regions = static_cast<int>(g.regions.size());
  s.nodes = static_cast<int>(g.nodes.size());
  s.edges = static_cast<int>(g.edges.size());
  for (const auto& n : g.nodes) {
    s.boundary_nodes += n.boundary;
    if (n.key.size() < 3) ++s.nodes_below_3_regions;
  }
  for (const auto& r : g.regions) switch (r.kind) {
      case RegionKind::TwoNodes:
        ++s.two_node_regions;
        break;
      case RegionKind::OneNode:
        ++s.one_node_regions;
        break;
      case RegionKind::NoNodes:
        ++s.no_node_regions;
        break;
      case RegionKind::WithHoles:
        ++s.regions_with_holes;
        break;
      default:
        break;
    }
  return s;
}

nlohmann::json graph_to_json(const AtlasGraph& g, const Mesh& mesh, const LabelTable& table) {
  using nlohmann::json;
  auto name = [&](int l) { return l == kOutsideRegion ? std::string("outside") : table.name_of(l); };
  json nodes = json::array(), edges = json::array(), regions = json::array();
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    const auto& n = g.nodes[i];
    json key = json::array();
    for (int l : n.key) key.push_back(name(l));
    nodes.push_back({{"id", i},
                     {"vertex", n.vertex},
                     {"boundary", n.boundary},
                     {"edges", n.edges},
                     {"key", key},
                     {"position", {mesh.V(n.vertex, 0), mesh.V(n.vertex, 1), mesh.V(n.vertex, 2)}}});
  }
  for (size_t i = 0; i < g.edges.size(); ++i) {
    const auto& e = g.edges[i];
    edges.push_back({{"id", i},
                     {"from", e.from},
                     {"to", e.to},
                     {"left", name(e.left)},
                     {"right", name(e.right)},
                     {"boundary", e.on_boundary()},
                     {"length", e.length},
                     {"vertices", e.vertices},
                     {"key", g.edge_key(static_cast<int>(i))}});
  }
  for (const auto& r : g.regions)
    regions.push_back({{"label", r.label},
                       {"name", name(r.label)},
                       {"nodes", r.nodes},
                       {"edges", r.edges},
                       {"faces", r.faces},
                       {"area", r.area},
                       {"kind", region_kind_name(r.kind)},
                       {"boundary_cycles", r.cycles.size()}});
  return {{"statistics", stats_to_json(connectivity_stats(g))},
          {"nodes", nodes},
          {"edges", edges},
          {"regions", regions}};
}

nlohmann::json stats_to_json(const ConnectivityStats& s) {
  return {{"regions", s.regions},
          {"nodes", s.nodes},
          {"boundary_nodes", s.boundary_nodes},
          {"edges", s.edges},
          {"three_connected", s.three_connected()},
          {"nodes_below_3_regions", s.nodes_below_3_regions},
          {"bad_regions", s.bad_regions()},
          {"two_node_regions", s.two_node_regions},
          {"one_node_regions", s.one_node_regions},
          {"no_node_regions", s.no_node_regions},
          {"regions_with_holes", s.regions_with_holes}};
}

}  // namespace gcmap
