// Feature graphs on disk surfaces: straight segments of the disk map lifted back and inserted as vertex
// chains.
#include "gcmap/morph/surface_graph.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "cut_segments.hpp"
#include "disk_embedding.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/graph/split_chords.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/morph/three_connected.hpp"

namespace gcmap::morph {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<
    K, CGAL::Triangulation_data_structure_2<Vb, CGAL::Constrained_triangulation_face_base_2<K>>,
    CGAL::Exact_predicates_tag>;

using detail::disk_embedding;
using detail::draw_in_common_domain;
using detail::Embedding;
using detail::orient;
using detail::place_boundary_nodes;
using detail::Segment;

// Proper crossing of segments pq and rs (interiors meet), or one passing through an end of the other.
bool segments_meet(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r,
                   const Eigen::Vector2d& s) {
  const double scale = std::max({(q - p).norm(), (s - r).norm(), 1e-300});
  const double eps = 1e-12 * scale * scale;
  const double o1 = orient(p, q, r), o2 = orient(p, q, s), o3 = orient(r, s, p), o4 = orient(r, s, q);
  if (((o1 > eps && o2 < -eps) || (o1 < -eps && o2 > eps)) &&
      ((o3 > eps && o4 < -eps) || (o3 < -eps && o4 > eps)))
    return true;
  const auto on = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& x,
                      double o) {
    if (std::abs(o) > eps) return false;
    const double t = (x - a).dot(b - a) / (b - a).squaredNorm();
    return t > 1e-9 && t < 1 - 1e-9;
  };
  return on(p, q, r, o1) || on(p, q, s, o2) || on(r, s, p, o3) || on(r, s, q, o4);
}

// Pairs (i < j) of the straight edges (node ids; `pos` gives a node's position) for which `meet(i, j)` holds,
// with only the pairs whose boxes share a cell of a uniform grid tested (about √edges cells a side):
// near-linear for the short edges of a landmark graph instead of all pairs.
template <typename Pos, typename Meet>
std::vector<std::pair<int, int>> meeting_pairs(const std::vector<std::array<int, 2>>& edges, const Pos& pos,
                                               const Meet& meet) {
  std::vector<std::pair<int, int>> out;
  const int m = static_cast<int>(edges.size());
  if (m < 2) return out;
  Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  std::vector<Eigen::Vector4d> box(m);
  for (int i = 0; i < m; ++i) {
    const Eigen::Vector2d p = pos(edges[i][0]), q = pos(edges[i][1]);
    box[i] << p.cwiseMin(q), p.cwiseMax(q);
    lo = lo.cwiseMin(p.cwiseMin(q)), hi = hi.cwiseMax(p.cwiseMax(q));
  }
  const int g = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(m))), 1, 1024);
  const Eigen::Vector2d size = (hi - lo).cwiseMax(1e-300);
  const auto cell = [&](double x, double l, double s) {
    return std::clamp(static_cast<int>((x - l) / s * g), 0, g - 1);
  };
  std::vector<std::vector<int>> cells(static_cast<size_t>(g) * g);
  for (int i = 0; i < m; ++i)
    for (int y = cell(box[i][1], lo.y(), size.y()); y <= cell(box[i][3], lo.y(), size.y()); ++y)
      for (int x = cell(box[i][0], lo.x(), size.x()); x <= cell(box[i][2], lo.x(), size.x()); ++x)
        cells[static_cast<size_t>(y) * g + x].push_back(i);
  std::set<std::pair<int, int>> tested;
  for (const auto& c : cells)
    for (size_t a = 0; a < c.size(); ++a)
      for (size_t b = a + 1; b < c.size(); ++b) {
        const int i = std::min(c[a], c[b]), j = std::max(c[a], c[b]);
        if (box[i][0] > box[j][2] || box[j][0] > box[i][2] || box[i][1] > box[j][3] || box[j][1] > box[i][3])
          continue;
        if (!tested.insert({i, j}).second) continue;
        if (meet(i, j)) out.push_back({i, j});
      }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

SurfaceGraphPair build_surface_graphs(LabeledSurface sa, const std::vector<int>& vertex_a, LabeledSurface sb,
                                      const std::vector<int>& vertex_b, const SurfaceGraphDesign& d,
                                      const std::string& name_a, const std::string& name_b) {
  const int L = d.landmarks, B = d.boundary_nodes;
  if (static_cast<int>(vertex_a.size()) != L || static_cast<int>(vertex_b.size()) != L)
    throw InvalidInputError("the two surfaces have " + std::to_string(vertex_a.size()) + " and " +
                            std::to_string(vertex_b.size()) + " landmarks; the graph needs " +
                            std::to_string(L) + " on each");
  if (d.nodes.size() < 3)
    throw InvalidInputError("too few landmarks for a feature graph: " + std::to_string(d.nodes.size()) +
                            " (at least 3)");
  if (B < 3) throw InvalidInputError("a feature graph needs at least 3 boundary nodes");
  SurfaceGraphPair out;
  Embedding ea = disk_embedding(sa, vertex_a, d, name_a), eb = disk_embedding(sb, vertex_b, d, name_b);
  if (d.common_domain != CommonDomain::Off) draw_in_common_domain(sa, ea, sb, eb, d, name_a, name_b);
  place_boundary_nodes(sa, ea, d, name_a);
  place_boundary_nodes(sb, eb, d, name_b);
  std::vector<int> ids(d.nodes);
  for (int k = 0; k < B; ++k) ids.push_back(L + k);
  const auto pos = [&](const Embedding& e, int id) { return e.uv[e.node_vertex[id]]; };
  const auto ename = [&](const std::array<int, 2>& e) {
    return node_name(d, e[0]) + " – " + node_name(d, e[1]);
  };
  const auto share = [](const std::array<int, 2>& p, const std::array<int, 2>& q) {
    return p[0] == q[0] || p[0] == q[1] || p[1] == q[0] || p[1] == q[1];
  };
  const auto meets = [&](const std::array<int, 2>& p, const std::array<int, 2>& q, const Embedding& e) {
    if (share(p, q)) {
      // Edges from one node: overlapping when collinear and pointing the same way.
      const int c = (p[0] == q[0] || p[0] == q[1]) ? p[0] : p[1];
      const int x = p[0] == c ? p[1] : p[0], y = q[0] == c ? q[1] : q[0];
      if (x == y) return true;
      const Eigen::Vector2d u = pos(e, x) - pos(e, c), w = pos(e, y) - pos(e, c);
      return std::abs(orient(Eigen::Vector2d::Zero(), u, w)) <= 1e-12 * u.norm() * w.norm() && u.dot(w) > 0;
    }
    return segments_meet(pos(e, p[0]), pos(e, p[1]), pos(e, q[0]), pos(e, q[1]));
  };
  // Required edges must be plane in both surfaces; nodes not on them.
  std::vector<std::array<int, 2>> req;
  for (auto e : d.edges) {
    if (e[0] > e[1]) std::swap(e[0], e[1]);
    if (std::find(req.begin(), req.end(), e) == req.end()) req.push_back(e);
  }
  for (size_t i = 0; i < req.size(); ++i) {
    for (const Embedding* e : {&ea, &eb}) {
      for (size_t j = i + 1; j < req.size(); ++j)
        if (meets(req[i], req[j], *e))
          throw InvalidInputError("graph edges " + ename(req[i]) + " and " + ename(req[j]) +
                                  " cross in the disk map of " + (e == &ea ? name_a : name_b));
      for (int id : ids)
        if (id != req[i][0] && id != req[i][1]) {
          const Eigen::Vector2d p = pos(*e, req[i][0]), q = pos(*e, req[i][1]), x = pos(*e, id);
          const double t = (x - p).dot(q - p) / (q - p).squaredNorm();
          if (std::abs(orient(p, q, x)) <= 1e-12 * (q - p).squaredNorm() && t > 0 && t < 1)
            throw InvalidInputError("graph edge " + ename(req[i]) + " passes through " + node_name(d, id) +
                                    " in the disk map of " + (e == &ea ? name_a : name_b));
        }
    }
  }
  // The completion, and the landmarks it cannot give 3 edges: with d.unpin_short_landmarks they leave the
  // graph one at a time (fewest edges first) and the completion is redone without them.
  std::vector<std::array<int, 2>> edges;
  while (true) {
    edges = req;
    std::vector<char> required(edges.size(), 1);
    out.dropped_edges = 0;
    if (d.complete) {
      Cdt cdt;
      std::map<int, Cdt::Vertex_handle> vh;
      for (int id : ids) {
        const Eigen::Vector2d m = 0.5 * (pos(ea, id) + pos(eb, id));
        vh[id] = cdt.insert(Cdt::Point(m.x(), m.y()));
        vh[id]->info() = id;
      }
      if (cdt.number_of_vertices() != ids.size())
        throw InvalidInputError("two graph nodes coincide in the mean disk map");
      for (int k = 0; k < B; ++k) cdt.insert_constraint(vh[L + k], vh[L + (k + 1) % B]);
      for (auto e : req) {
        bool ok = true;  // a required edge crossing a boundary chord in the mean drawing is left out of the
                         // constraints
        for (int k = 0; k < B; ++k) {
          const std::array<int, 2> c{L + k, L + (k + 1) % B};
          if (!share(e, c) &&
              segments_meet(0.5 * (pos(ea, e[0]) + pos(eb, e[0])), 0.5 * (pos(ea, e[1]) + pos(eb, e[1])),
                            0.5 * (pos(ea, c[0]) + pos(eb, c[0])), 0.5 * (pos(ea, c[1]) + pos(eb, c[1]))))
            ok = false;
        }
        if (ok) cdt.insert_constraint(vh[e[0]], vh[e[1]]);
      }
      for (auto it = cdt.finite_edges_begin(); it != cdt.finite_edges_end(); ++it) {
        int i = it->first->vertex(Cdt::cw(it->second))->info(),
            j = it->first->vertex(Cdt::ccw(it->second))->info();
        if (i < 0 || j < 0) throw InvalidInputError("required graph edges cross in the mean disk map");
        if (i >= L && j >= L)
          continue;  // boundary arcs are added below; chords between boundary nodes are not edges
        if (i > j) std::swap(i, j);
        const std::array<int, 2> e{i, j};
        if (std::find(edges.begin(), edges.end(), e) != edges.end()) continue;
        edges.push_back(e);
        required.push_back(0);
      }
      // In node order, not CGAL's: its face order follows the addresses of its blocks, so the same input gave
      // a different edge order (and so a different cut and map) from run to run.
      std::sort(edges.begin() + static_cast<std::ptrdiff_t>(req.size()), edges.end());
      // Drop completion edges that meet another edge in either surface, most meetings first (the meeting
      // pairs found once through a grid, the counts kept up to date as edges go).
      std::vector<char> alive(edges.size(), 1);
      std::vector<std::vector<int>> partners(edges.size());
      std::vector<int> count(edges.size(), 0);
      for (const Embedding* e : {&ea, &eb})
        for (auto [i, j] : meeting_pairs(
                 edges, [&](int id) { return pos(*e, id); },
                 [&](int i, int j) { return meets(edges[i], edges[j], *e); })) {
          if (required[i] && required[j]) continue;
          if (std::find(partners[i].begin(), partners[i].end(), j) != partners[i].end()) continue;
          partners[i].push_back(j), partners[j].push_back(i), ++count[i], ++count[j];
        }
      while (true) {
        int worst = -1;
        for (size_t e = 0; e < edges.size(); ++e) {
          if (!alive[e] || required[e] || count[e] == 0) continue;
          if (worst < 0 || count[e] > count[worst]) worst = static_cast<int>(e);
        }
        if (worst < 0) break;
        alive[worst] = 0;
        for (int f : partners[worst])
          if (alive[f]) --count[f];
        count[worst] = 0;
        ++out.dropped_edges;
      }
      std::vector<std::array<int, 2>> kept;
      for (size_t e = 0; e < edges.size(); ++e)
        if (alive[e]) kept.push_back(edges[e]);
      edges = kept;
    }
    // Every landmark node needs 3 edges, every boundary node one besides its two arcs.
    std::map<int, int> degree;
    for (auto [a, b] : edges) ++degree[a], ++degree[b];
    int short_node = -1, unpin = -1;
    const auto in_required = [&](int id) {
      return std::any_of(req.begin(), req.end(), [&](const auto& e) { return e[0] == id || e[1] == id; });
    };
    for (int id : ids) {
      if (degree[id] >= (id < L ? 3 : 1)) continue;
      if (short_node < 0) short_node = id;
      if (id < L && !in_required(id) && (unpin < 0 || degree[id] < degree[unpin])) unpin = id;
    }
    if (short_node < 0) break;
    const int pinned = static_cast<int>(ids.size()) - B;
    if (!d.unpin_short_landmarks || unpin < 0 || pinned <= 3) {
      const int id = short_node, need = id < L ? 3 : 1;
      throw InvalidInputError(
          "the feature graph leaves " + node_name(d, id) + " with " + std::to_string(degree[id]) +
          " edge(s) (at least " + std::to_string(need) + (id < L ? "" : " besides the boundary") + " needed" +
          (out.unpinned_landmarks.empty() ? std::string()
                                          : " after " + std::to_string(out.unpinned_landmarks.size()) +
                                                " landmark(s) were left unpinned") +
          "): add edges at it, or let the graph be completed");
    }
    out.unpinned_landmarks.push_back(unpin);
    ids.erase(std::find(ids.begin(), ids.end(), unpin));
    ea.node_vertex[unpin] = eb.node_vertex[unpin] = -1;
  }
  // Planarity of the final graph in both surfaces (for a given graph without completion this is the check).
  for (const Embedding* e : {&ea, &eb}) {
    const auto pairs = meeting_pairs(
        edges, [&](int id) { return pos(*e, id); },
        [&](int i, int j) { return meets(edges[i], edges[j], *e); });
    if (!pairs.empty())
      throw InvalidInputError("graph edges " + ename(edges[pairs[0].first]) + " and " +
                              ename(edges[pairs[0].second]) + " cross in the disk map of " +
                              (e == &ea ? name_a : name_b) + " (" + std::to_string(pairs.size()) +
                              " crossing pairs in all)");
  }
  const size_t inner_edges = edges.size();
  for (int k = 0; k < B; ++k) edges.push_back({L + k, L + (k + 1) % B});
  out.edges = edges;
  // Insert the chains and label the regions on each surface.
  std::vector<std::string> seg_names;
  for (size_t i = 0; i < inner_edges; ++i) seg_names.push_back(ename(edges[i]));
  std::vector<std::vector<int>> keys_a, keys_b;
  for (int side = 0; side < 2; ++side) {
    LabeledSurface& s = side == 0 ? sa : sb;
    Embedding& e = side == 0 ? ea : eb;
    EmbeddedGraph& g = side == 0 ? out.a : out.b;
    std::vector<Segment> segs;
    for (size_t i = 0; i < inner_edges; ++i)
      segs.push_back({e.node_vertex[edges[i][0]], e.node_vertex[edges[i][1]], static_cast<int>(i)});
    g.chains = cut_segments(s, e.uv, segs, seg_names, g.crossing_vertices);
    // Boundary arcs: along the loop from b_k to b_{k+1}.
    const Topology t(s.mesh);
    if (!t.is_disk()) throw TopologyError("inserting the graph edges broke the disk (a bug)");
    const std::vector<int>& loop = t.boundary_loops()[0];
    std::map<int, int> at;
    for (size_t i = 0; i < loop.size(); ++i) at[loop[i]] = static_cast<int>(i);
    for (int k = 0; k < B; ++k) {
      const int from = e.node_vertex[L + k], to = e.node_vertex[L + (k + 1) % B];
      std::vector<int> best;
      for (int dir : {1, -1}) {
        std::vector<int> c{from};
        int i = at.at(from);
        bool ok = true;
        while (true) {
          i = (i + dir + static_cast<int>(loop.size())) % static_cast<int>(loop.size());
          c.push_back(loop[i]);
          if (loop[i] == to) break;
          for (int kk = 0; kk < B; ++kk)
            if (loop[i] == e.node_vertex[L + kk]) ok = false;
          if (!ok) break;
        }
        if (ok && (best.empty() || c.size() < best.size())) best = c;
      }
      if (best.empty()) throw TopologyError("boundary arc " + std::to_string(k) + " not found (a bug)");
      g.chains.push_back(best);
    }
    // Check the chains: consecutive vertices are mesh edges; interiors disjoint and free of nodes.
    std::set<std::pair<int, int>> mesh_edges;
    for (int f = 0; f < s.mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int u = s.mesh.F(f, k), w = s.mesh.F(f, (k + 1) % 3);
        mesh_edges.insert({std::min(u, w), std::max(u, w)});
      }
    std::set<int> node_vertices(e.node_vertex.begin(), e.node_vertex.end());
    std::map<int, int> owner;
    std::set<std::pair<int, int>> graph_edges;
    for (size_t c = 0; c < g.chains.size(); ++c) {
      const auto& ch = g.chains[c];
      const std::string nm = ename(edges[c]);
      for (size_t i = 0; i + 1 < ch.size(); ++i) {
        const std::pair<int, int> me{std::min(ch[i], ch[i + 1]), std::max(ch[i], ch[i + 1])};
        if (!mesh_edges.count(me))
          throw TopologyError("graph edge " + nm + " is not a chain of mesh edges (a bug)");
        graph_edges.insert(me);
      }
      for (size_t i = 1; i + 1 < ch.size(); ++i) {
        if (node_vertices.count(ch[i]))
          throw InvalidInputError("graph edge " + nm + " touches another node on " +
                                  (side ? name_b : name_a));
        if (auto it = owner.find(ch[i]); it != owner.end())
          throw InvalidInputError("graph edges " + ename(edges[it->second]) + " and " + nm + " touch on " +
                                  (side ? name_b : name_a));
        owner[ch[i]] = static_cast<int>(c);
      }
    }
    // Regions: faces connected across non-graph edges; key: the nodes on the region.
    std::map<int, std::vector<int>> node_of_vertex;
    for (size_t n = 0; n < e.node_vertex.size(); ++n)
      if (e.node_vertex[n] >= 0) node_of_vertex[e.node_vertex[n]].push_back(static_cast<int>(n));
    std::vector<int> region(s.mesh.num_faces(), -1);
    std::vector<std::vector<int>> keys;
    for (int f0 = 0; f0 < s.mesh.num_faces(); ++f0) {
      if (region[f0] >= 0) continue;
      const int id = static_cast<int>(keys.size());
      std::set<int> key;
      std::vector<int> q{f0};
      region[f0] = id;
      for (size_t qi = 0; qi < q.size(); ++qi) {
        const int f = q[qi];
        for (int k = 0; k < 3; ++k) {
          const int v = s.mesh.F(f, k);
          if (auto it = node_of_vertex.find(v); it != node_of_vertex.end())
            key.insert(it->second.begin(), it->second.end());
          const int h = t.twin(3 * f + k);
          if (h < 0) continue;
          const int u = s.mesh.F(f, k), w = s.mesh.F(f, (k + 1) % 3);
          if (graph_edges.count({std::min(u, w), std::max(u, w)})) continue;
          const int g2 = Topology::face_of(h);
          if (region[g2] < 0) region[g2] = id, q.push_back(g2);
        }
      }
      keys.emplace_back(key.begin(), key.end());
    }
    for (int f = 0; f < s.mesh.num_faces(); ++f) s.face_labels[f] = region[f];
    (side == 0 ? keys_a : keys_b) = keys;
    g.disk_uv.resize(static_cast<int>(e.uv.size()), 2);
    for (size_t v = 0; v < e.uv.size(); ++v) g.disk_uv.row(static_cast<int>(v)) = e.uv[v].transpose();
    g.node_vertex = e.node_vertex;
    g.disk_map_spread_vertices = e.spread_vertices;
    g.common_domain_distance = e.common_domain_distance;
    g.common_domain_warp = e.common_domain_warp;
  }
  // Three-connectivity of the graph with an outside node joined to the boundary nodes (node ids compacted),
  // from its faces on the source: the regions and the triangles outside node – b_k – b_k+1.
  {
    std::map<int, int> compact;
    for (int id : ids) compact[id] = static_cast<int>(compact.size());
    const int o = static_cast<int>(ids.size());
    std::vector<std::array<int, 2>> ce;
    for (auto [a, b] : edges) ce.push_back({compact[a], compact[b]});
    std::vector<std::vector<int>> faces;
    for (const auto& k : keys_a) {
      std::vector<int> f;
      for (int id : k) f.push_back(compact[id]);
      faces.push_back(std::move(f));
    }
    for (int k = 0; k < B; ++k) {
      ce.push_back({compact[L + k], o});
      faces.push_back({o, compact[L + k], compact[L + (k + 1) % B]});
    }
    out.three_connected = is_three_connected_plane(o + 1, ce, faces);
  }
  // Same regions on both surfaces, numbered in key order and named.
  std::vector<std::vector<int>> sorted_a = keys_a, sorted_b = keys_b;
  std::sort(sorted_a.begin(), sorted_a.end());
  std::sort(sorted_b.begin(), sorted_b.end());
  if (sorted_a != sorted_b)
    throw InvalidInputError("the feature graph has " + std::to_string(keys_a.size()) +
                            " regions on the source and " + std::to_string(keys_b.size()) +
                            " on the target, or regions with different nodes");
  for (size_t i = 0; i + 1 < sorted_a.size(); ++i)
    if (sorted_a[i] == sorted_a[i + 1])
      throw InvalidInputError(
          "two regions of the feature graph have the same nodes; add edges to tell them apart");
  LabelTable table;
  for (size_t r = 0; r < sorted_a.size(); ++r) {
    std::map<std::string, int> votes;
    bool outer = false;
    for (int n : sorted_a[r]) {
      if (n >= L)
        outer = true;
      else if (!d.groups.empty() && !d.groups[n].empty())
        ++votes[d.groups[n]];
    }
    std::string g = "region";
    int best = 0;
    for (auto& [k, c] : votes)
      if (c > best) best = c, g = k;
    if (outer) g = "outer";
    const std::string nm = g + "_" + std::to_string(r);
    out.region_names.push_back(nm);
    table.entries.push_back(make_label_entry(static_cast<int>(r), nm));
  }
  for (int side = 0; side < 2; ++side) {
    LabeledSurface& s = side == 0 ? sa : sb;
    const auto& keys = side == 0 ? keys_a : keys_b;
    std::vector<int> relabel(keys.size());
    for (size_t k = 0; k < keys.size(); ++k)
      relabel[k] =
          static_cast<int>(std::lower_bound(sorted_a.begin(), sorted_a.end(), keys[k]) - sorted_a.begin());
    for (int f = 0; f < s.mesh.num_faces(); ++f) s.face_labels[f] = relabel[s.face_labels[f]];
    s.table = table;
    split_graph_chords(s);
    EmbeddedGraph& g = side == 0 ? out.a : out.b;
    g.surface = std::move(s);
  }
  for (EmbeddedGraph* g : {&out.a, &out.b}) {
    const Topology t(g->surface.mesh);
    g->stats = connectivity_stats(extract_atlas_graph(g->surface.mesh, t, g->surface.face_labels));
  }
  out.comparison = compare_surfaces(out.a.surface, out.b.surface);
  if (!out.comparison.consistent())
    throw InvalidInputError("the feature graphs of the two surfaces are not isomorphic (" +
                            std::to_string(out.comparison.matched_edges()) + " edges matched)");
  return out;
}

}  // namespace gcmap::morph
