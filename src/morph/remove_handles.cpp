#include "gcmap/morph/remove_handles.hpp"

#include <CGAL/Curves_on_surface_topology.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap::morph {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using Halfedge = SurfaceMesh::Halfedge_index;

// The surface with each boundary loop closed by a fan around a centre vertex (index ≥ mesh.num_vertices()),
// so that a non-contractible cycle is a handle's, never one around a hole.
struct Closed {
  Mesh mesh;
  int original_vertices = 0, original_faces = 0;
  int loops = 0;
};

Closed close_up(const Mesh& m, const Topology& t) {
  Closed c;
  c.original_vertices = m.num_vertices();
  c.original_faces = m.num_faces();
  std::vector<std::array<int, 3>> faces;
  std::vector<Eigen::RowVector3d> centres;
  for (const auto& loop : t.boundary_loops()) {
    const int n = static_cast<int>(loop.size());
    bool along = false;  // existing faces traverse loop[0] -> loop[1]: the cap goes the other way
    auto [hb, he] = t.ring_halfedges(loop[0]);
    for (auto h = hb; h != he; ++h)
      if (*h >= 0 && t.head(*h) == loop[1] && t.twin(*h) < 0) along = true;
    Eigen::RowVector3d centre = Eigen::RowVector3d::Zero();
    for (int v : loop) centre += m.V.row(v);
    const int ci = c.original_vertices + static_cast<int>(centres.size());
    centres.push_back(centre / n);
    for (int i = 0; i < n; ++i) {
      const int a = loop[i], b = loop[(i + 1) % n];
      if (along)
        faces.push_back({b, a, ci});
      else
        faces.push_back({a, b, ci});
    }
  }
  c.loops = static_cast<int>(centres.size());
  c.mesh.V.resize(c.original_vertices + c.loops, 3);
  c.mesh.V.topRows(c.original_vertices) = m.V;
  for (int i = 0; i < c.loops; ++i) c.mesh.V.row(c.original_vertices + i) = centres[i];
  c.mesh.F.resize(c.original_faces + static_cast<int>(faces.size()), 3);
  c.mesh.F.topRows(c.original_faces) = m.F;
  for (size_t i = 0; i < faces.size(); ++i)
    c.mesh.F.row(c.original_faces + static_cast<int>(i)) << faces[i][0], faces[i][1], faces[i][2];
  return c;
}

// Edge weights: 3D length; edges of a cap (to its centre) practically forbidden, hole rims discouraged (a cut
// along a rim would merge with the hole).
struct Weight {
  using Weight_t = double;
  const SurfaceMesh* sm;
  const Closed* c;
  const std::vector<char>* rim;
  double forbidden;
  double operator()(Halfedge h) const {
    const int a = static_cast<int>(sm->source(h)), b = static_cast<int>(sm->target(h));
    if (a >= c->original_vertices || b >= c->original_vertices) return forbidden;
    // Ties broken by the edge's vertex indices, never by memory: equal-length cycles (a regular tube, a
    // symmetric scan) would otherwise be chosen by CGAL's internal order of darts, which follows their
    // addresses, and the cut, and everything after it, would differ from run to run.
    const std::uint64_t lo = static_cast<std::uint64_t>(std::min(a, b)),
                        hi = static_cast<std::uint64_t>(std::max(a, b));
    const std::uint64_t key =
        (lo * 0x9E3779B97F4A7C15ull) ^ (hi + 0x632BE59BD9B4E019ull + (lo << 6) + (lo >> 2));
    const double tie = 1.0 + 1e-9 * static_cast<double>((key >> 11) % 1000003) / 1000003.0;
    const double len = (c->mesh.V.row(a) - c->mesh.V.row(b)).norm() * tie;
    return (*rim)[a] && (*rim)[b] ? 4 * len : len;
  }
};

// The simple cycles a closed edge path decomposes into at its repeated vertices (empty when the darts do not
// chain). The shortest non-contractible loop through a base point far from a handle is a lasso whose two legs
// need not be the same path (ties on regular meshes), so the loop itself is rarely simple; but a
// non-contractible loop is a product of its pieces, so one of the simple pieces is non-contractible too.
std::vector<std::vector<int>> simple_cycles(const std::vector<std::pair<int, int>>& edges) {
  if (edges.size() < 2) return {};
  // Orient: the first edge's head must be shared with the second edge.
  auto [a, b] = edges[0];
  if (b != edges[1].first && b != edges[1].second) std::swap(a, b);
  if (b != edges[1].first && b != edges[1].second) return {};
  std::vector<int> walk = {a, b};
  int cur = b;
  for (size_t i = 1; i < edges.size(); ++i) {
    const auto [u, v] = edges[i];
    if (u == cur)
      cur = v;
    else if (v == cur)
      cur = u;
    else
      return {};
    walk.push_back(cur);
  }
  if (walk.back() != walk.front()) return {};
  walk.pop_back();  // cyclic sequence w_0 .. w_{k-1}
  std::vector<std::vector<int>> out;
  std::vector<int> stack;
  std::map<int, size_t> at;  // vertex -> its position on the stack
  for (int v : walk) {
    if (const auto it = at.find(v); it != at.end()) {
      std::vector<int> piece(stack.begin() + static_cast<std::ptrdiff_t>(it->second), stack.end());
      for (size_t q = it->second + 1; q < stack.size(); ++q) at.erase(stack[q]);
      stack.resize(it->second + 1);
      if (piece.size() >= 3) out.push_back(std::move(piece));
    } else {
      at[v] = stack.size();
      stack.push_back(v);
    }
  }
  if (stack.size() >= 3) out.push_back(std::move(stack));  // closes through w_{k-1} -> w_0
  return out;
}

double cycle_length(const Mesh& m, const std::vector<int>& c) {
  double len = 0;
  for (size_t i = 0; i < c.size(); ++i) len += (m.V.row(c[(i + 1) % c.size()]) - m.V.row(c[i])).norm();
  return len;
}

// Outgoing halfedge a -> b in t, or -1.
int halfedge_from_to(const Topology& t, int a, int b) {
  auto [hb, he] = t.ring_halfedges(a);
  for (auto h = hb; h != he; ++h)
    if (*h >= 0 && t.tail(*h) == a && t.head(*h) == b) return *h;
  return -1;
}

// Whether cutting the closed surface along the simple cycle keeps it in one piece.
bool non_separating(const Topology& t, const std::vector<int>& c) {
  std::set<std::pair<int, int>> cut;
  for (size_t i = 0; i < c.size(); ++i) {
    const int a = c[i], b = c[(i + 1) % c.size()];
    cut.insert({std::min(a, b), std::max(a, b)});
  }
  std::vector<char> seen(t.num_faces(), 0);
  std::vector<int> stack = {0};
  seen[0] = 1;
  int reached = 1;
  while (!stack.empty()) {
    const int f = stack.back();
    stack.pop_back();
    for (int k = 0; k < 3; ++k) {
      const int h = 3 * f + k, o = t.twin(h);
      if (o < 0) continue;
      const int a = t.tail(h), b = t.head(h);
      if (cut.count({std::min(a, b), std::max(a, b)})) continue;
      const int g = Topology::face_of(o);
      if (!seen[g]) seen[g] = 1, ++reached, stack.push_back(g);
    }
  }
  return reached == t.num_faces();
}

// Farthest-point samples of the first n vertices of m (Euclidean), starting at vertex 0.
std::vector<int> farthest_points(const Eigen::MatrixX3d& V, int n, int k) {
  std::vector<int> out;
  if (n == 0) return out;
  Eigen::VectorXd d = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  int next = 0;
  for (int i = 0; i < std::min(k, n); ++i) {
    out.push_back(next);
    for (int v = 0; v < n; ++v) d[v] = std::min(d[v], (V.row(v) - V.row(next)).squaredNorm());
    d.maxCoeff(&next);
  }
  return out;
}

std::string plural(long n, const std::string& one) {
  return std::to_string(n) + " " + one + (n == 1 ? "" : "s");
}

}  // namespace

void HandleOptions::validate() const {
  if (max_handles < 0) throw InvalidInputError("--max-handles must be ≥ 0 (0: cut none)");
  if (!(max_cycle_fraction > 0) || !std::isfinite(max_cycle_fraction))
    throw InvalidInputError("--max-handle-cycle must be a finite fraction > 0 of the bounding-box diagonal");
  if (base_points < 1) throw InvalidInputError("base_points must be ≥ 1");
}

HandleCut cut_handles(const Mesh& mesh, const HandleOptions& o) {
  o.validate();
  const auto t0 = std::chrono::steady_clock::now();
  HandleCut out;
  out.mesh = mesh;
  out.vertex_of.resize(mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v) out.vertex_of[v] = v;
  const double diag = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm();
  const double limit = o.max_cycle_fraction * diag;
  for (;;) {
    Mesh& m = out.mesh;
    const Topology t(m);
    if (t.num_components() != 1)
      throw TopologyError("cutting handles needs one connected surface, this one has " +
                          plural(t.num_components(), "component"));
    const int closed_chi = t.euler_characteristic() + static_cast<int>(t.boundary_loops().size());
    const int genus = (2 - closed_chi) / 2;
    if (genus <= 0) break;
    const int cut = static_cast<int>(out.cycle_lengths.size());
    if (cut >= o.max_handles)
      throw TopologyError("the scan has " + plural(cut + genus, "handle") + " (genus " +
                          std::to_string(genus) + " left after cutting " + std::to_string(cut) +
                          "), more than --max-handles " + std::to_string(o.max_handles) +
                          "; raise --max-handles to cut more");
    const Closed c = close_up(m, t);
    const Topology ct(c.mesh);
    std::vector<char> rim(c.mesh.num_vertices(), 0);
    for (const auto& loop : t.boundary_loops())
      for (int v : loop) rim[v] = 1;
    SurfaceMesh sm;
    for (int v = 0; v < c.mesh.num_vertices(); ++v)
      sm.add_vertex(Kernel::Point_3(c.mesh.V(v, 0), c.mesh.V(v, 1), c.mesh.V(v, 2)));
    for (int f = 0; f < c.mesh.num_faces(); ++f) {
      const auto fi =
          sm.add_face(SurfaceMesh::Vertex_index(c.mesh.F(f, 0)), SurfaceMesh::Vertex_index(c.mesh.F(f, 1)),
                      SurfaceMesh::Vertex_index(c.mesh.F(f, 2)));
      if (fi == SurfaceMesh::null_face())
        throw TopologyError("cutting handles: face " + std::to_string(f) +
                            " does not fit an oriented manifold surface");
    }
    const Weight w{&sm, &c, &rim, 1e6 * std::max(diag, 1.0)};
    const CGAL::Surface_mesh_topology::Curves_on_surface_topology<SurfaceMesh> cst(sm);
    std::vector<int> best;
    double best_len = std::numeric_limits<double>::infinity();
    for (int base : farthest_points(m.V, c.original_vertices, o.base_points)) {
      if (t.ring_size(base) == 0) continue;
      const Halfedge h0 = sm.halfedge(SurfaceMesh::Vertex_index(base));
      if (h0 == SurfaceMesh::null_halfedge()) continue;
      const auto path = cst.compute_shortest_non_contractible_cycle_with_base_point(h0, w);
      std::vector<std::pair<int, int>> edges;
      for (std::size_t i = 0; i < path.length(); ++i) {
        const Halfedge h = path[i];
        edges.emplace_back(static_cast<int>(sm.source(h)), static_cast<int>(sm.target(h)));
      }
      for (std::vector<int>& cyc : simple_cycles(edges)) {
        if (*std::max_element(cyc.begin(), cyc.end()) >= c.original_vertices) continue;  // through a cap
        const double len = cycle_length(c.mesh, cyc);
        if (len >= best_len) continue;
        if (!non_separating(ct, cyc)) continue;
        best = std::move(cyc), best_len = len;
      }
    }
    if (best.empty())
      throw TopologyError("the scan has " + plural(genus, "handle") + " left after cutting " +
                          std::to_string(cut) +
                          " and no simple non-separating cycle to cut it along was found from " +
                          plural(o.base_points, "base point"));
    if (best_len > limit)
      throw TopologyError("the scan has " + plural(cut + genus, "handle") +
                          "; the shortest cycle around the next one is " + std::to_string(best_len) +
                          " long, more than --max-handle-cycle " + std::to_string(o.max_cycle_fraction) +
                          " of the bounding-box diagonal (" + std::to_string(limit) +
                          "): no topological noise; raise --max-handle-cycle to cut it");
    // Cut: at each cycle vertex w_i, the faces of the fan from the edge to w_{i+1} round to the edge to
    // w_{i-1} (one side of the cycle) get a copy of w_i.
    const int k = static_cast<int>(best.size());
    std::vector<std::pair<int, int>> retarget;  // (face, corner) -> new vertex
    std::vector<int> copy_of(k);
    for (int i = 0; i < k; ++i) {
      const int v = best[i], nxt = best[(i + 1) % k], prv = best[(i + k - 1) % k];
      int h = halfedge_from_to(ct, v, nxt);
      if (h < 0)
        throw TopologyError("cutting handles: the cycle's edge " + std::to_string(v) + "-" +
                            std::to_string(nxt) + " is not an edge of the surface");
      const int nv = m.num_vertices() + i;
      copy_of[i] = nv;
      for (int guard = 0; guard <= ct.ring_size(v) + 1; ++guard) {
        const int f = Topology::face_of(h);
        if (f < c.original_faces) retarget.emplace_back(f, v);
        const int p = Topology::prev(h);
        if (ct.tail(p) == prv) break;
        h = ct.twin(p);
        if (h < 0)
          throw TopologyError("cutting handles: the closed surface has a boundary at vertex " +
                              std::to_string(v));
      }
    }
    const int nv0 = m.num_vertices();
    m.V.conservativeResize(nv0 + k, 3);
    std::vector<int> new_index(nv0, -1);
    for (int i = 0; i < k; ++i) {
      m.V.row(nv0 + i) = m.V.row(best[i]);
      new_index[best[i]] = nv0 + i;
      out.vertex_of.push_back(out.vertex_of[best[i]]);
    }
    for (const auto& [f, v] : retarget)
      for (int j = 0; j < 3; ++j)
        if (m.F(f, j) == v) m.F(f, j) = new_index[v];
    out.cycle_lengths.push_back(best_len);
    out.cycle_edges.push_back(k);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

ScanOptions scan_options_with_handle_repair(const HandleOptions& options, const ScanOptions& base) {
  options.validate();
  ScanOptions s = base;
  s.cut_handles = [options](const Mesh& m) { return cut_handles(m, options); };
  return s;
}

}  // namespace gcmap::morph
