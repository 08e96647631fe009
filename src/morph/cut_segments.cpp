// Cutting straight disk-map segments into a surface as vertex chains (see cut_segments.hpp).
#include "cut_segments.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <tuple>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap::morph::detail {
namespace {

// Triangulates a polygon (vertex cycle, counter-clockwise in uv with sign `sign`) that is convex up to
// collinear points, by clipping ears at strict corners. Appends triangles to `out`.
void triangulate_polygon(std::vector<int> poly, const std::vector<Eigen::Vector2d>& uv, double sign,
                         std::vector<std::array<int, 3>>& out) {
  while (poly.size() > 3) {
    const int n = static_cast<int>(poly.size());
    int best = -1;
    double best_score = -1;
    for (int i = 0; i < n; ++i) {
      const int a = poly[(i + n - 1) % n], b = poly[i], c = poly[(i + 1) % n];
      const double area = sign * orient(uv[a], uv[b], uv[c]);
      const double scale =
          (uv[a] - uv[b]).squaredNorm() + (uv[c] - uv[b]).squaredNorm() + (uv[a] - uv[c]).squaredNorm();
      if (area <= 1e-14 * scale) continue;
      bool empty = true;
      for (int j = 0; j < n && empty; ++j) {
        const int x = poly[j];
        if (x == a || x == b || x == c) continue;
        const double o1 = sign * orient(uv[a], uv[b], uv[x]), o2 = sign * orient(uv[b], uv[c], uv[x]),
                     o3 = sign * orient(uv[c], uv[a], uv[x]);
        if (o1 >= -1e-15 * scale && o2 >= -1e-15 * scale && o3 >= -1e-15 * scale) empty = false;
      }
      if (!empty) continue;
      const double score = area / scale;  // prefer fat ears
      if (score > best_score) best_score = score, best = i;
    }
    if (best < 0) {  // only collinear corners left (numerically): fan from the first vertex
      for (int i = 1; i + 1 < n; ++i) out.push_back({poly[0], poly[i], poly[i + 1]});
      return;
    }
    out.push_back({poly[(best + n - 1) % n], poly[best], poly[(best + 1) % n]});
    poly.erase(poly.begin() + best);
  }
  out.push_back({poly[0], poly[1], poly[2]});
}

}  // namespace

// Inserts the straight uv segments into the mesh (see the header). Returns per segment its chain.
std::vector<std::vector<int>> cut_segments(LabeledSurface& s, std::vector<Eigen::Vector2d>& uv,
                                           const std::vector<Segment>& segs,
                                           const std::vector<std::string>& seg_names, int& inserted) {
  const int nv0 = s.mesh.num_vertices(), nf0 = s.mesh.num_faces();
  const Mesh& m = s.mesh;
  Eigen::MatrixX2d lo(nf0, 2), hi(nf0, 2);
  for (int f = 0; f < nf0; ++f) {
    lo.row(f) = uv[m.F(f, 0)].cwiseMin(uv[m.F(f, 1)]).cwiseMin(uv[m.F(f, 2)]).transpose();
    hi.row(f) = uv[m.F(f, 0)].cwiseMax(uv[m.F(f, 1)]).cwiseMax(uv[m.F(f, 2)]).transpose();
  }
  // Faces by a uniform grid over their uv boxes (about one face per cell), so that a segment looks at the
  // faces near it only; candidates in ascending order, as a scan over all faces would meet them.
  Eigen::Vector2d glo = lo.colwise().minCoeff().transpose(), ghi = hi.colwise().maxCoeff().transpose();
  const int gn = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(nf0))), 1, 2048);
  const Eigen::Vector2d gsize = (ghi - glo).cwiseMax(1e-300);
  const auto gcell = [&](double x, int axis) {
    return std::clamp(static_cast<int>((x - glo[axis]) / gsize[axis] * gn), 0, gn - 1);
  };
  std::vector<std::vector<int>> grid(static_cast<size_t>(gn) * gn);
  for (int f = 0; f < nf0; ++f)
    for (int y = gcell(lo(f, 1), 1); y <= gcell(hi(f, 1), 1); ++y)
      for (int x = gcell(lo(f, 0), 0); x <= gcell(hi(f, 0), 0); ++x)
        grid[static_cast<size_t>(y) * gn + x].push_back(f);
  // A segment passing closer to a vertex than a tenth of the vertex's smallest height in its triangles goes
  // through the vertex: crossing the edges beside it would cut slivers (a real case: 4e-9 of the median face
  // area, which the area floor then refuses). A tenth of the height moves no incident triangle past
  // degenerate, so the cut stays consistent; every other edge is then crossed at least a tenth of a height
  // away from its ends.
  std::vector<double> snap(nv0, INFINITY);
  for (int f = 0; f < nf0; ++f) {
    const double a2 = std::abs(orient(uv[m.F(f, 0)], uv[m.F(f, 1)], uv[m.F(f, 2)]));
    for (int k = 0; k < 3; ++k) {
      const double opposite = (uv[m.F(f, (k + 1) % 3)] - uv[m.F(f, (k + 2) % 3)]).norm();
      const int v = m.F(f, k);
      snap[v] = std::min(snap[v], opposite > 0 ? 0.1 * a2 / opposite : 0.0);
    }
  }
  std::vector<std::vector<int>> ring(nv0), faces_of(nv0);  // vertex neighbours and faces (original mesh)
  for (int f = 0; f < nf0; ++f)
    for (int k = 0; k < 3; ++k) {
      const int u = m.F(f, k), w = m.F(f, (k + 1) % 3);
      ring[u].push_back(w), ring[w].push_back(u);
      faces_of[u].push_back(f);
    }
  for (auto& r : ring) std::sort(r.begin(), r.end()), r.erase(std::unique(r.begin(), r.end()), r.end());
  // Boundary vertices are never snapped (the boundary arcs between boundary nodes are chains of their own),
  // nor nodes: a chain never passes one.
  const Topology topo(m);
  for (int v = 0; v < nv0; ++v)
    if (topo.is_boundary_vertex(v)) snap[v] = -1;
  for (const Segment& sg : segs) snap[sg.a] = snap[sg.b] = -1;
  VertexAppender app(s, uv);
  // Points of each segment: (t, vertex). Edge points per mesh edge: (λ from the smaller vertex, vertex).
  std::vector<std::vector<std::pair<double, int>>> seg_points(segs.size());
  std::map<std::pair<int, int>, std::vector<std::pair<double, int>>> edge_points;
  std::vector<int> vertex_on(nv0, -1);  // segment passing through an existing vertex
  struct Crossing {
    int u, w;
    double lambda;
  };
  // The triangle a bent segment sweeps at a snapped vertex: (a, apex, b) with a and b on the segment.
  struct Bend {
    Eigen::Vector2d a, apex, b;
    // Strict crossing of segments pq and rs (touching at an end does not count).
    static bool cross(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r,
                      const Eigen::Vector2d& s) {
      const double o1 = orient(p, q, r), o2 = orient(p, q, s), o3 = orient(r, s, p), o4 = orient(r, s, q);
      return ((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0));
    }
    bool inside(const Eigen::Vector2d& x) const {
      const double s0 = orient(a, apex, x), s1 = orient(apex, b, x), s2 = orient(b, a, x);
      return (s0 > 0 && s1 > 0 && s2 > 0) || (s0 < 0 && s1 < 0 && s2 < 0);
    }
    // Whether segment rs reaches into the triangle: crosses a bent side, or ends inside, or passes the apex.
    bool meets(const Eigen::Vector2d& r, const Eigen::Vector2d& s) const {
      if (cross(a, apex, r, s) || cross(apex, b, r, s) || inside(r) || inside(s)) return true;
      const double len = (s - r).norm(), t = len > 0 ? (apex - r).dot(s - r) / (len * len) : -1;
      return t > 0 && t < 1 && std::abs(orient(r, s, apex)) <= 1e-12 * len * len;
    }
    bool meets(const Bend& o) const {
      return meets(o.a, o.apex) || meets(o.apex, o.b) || o.meets(a, apex) || o.meets(apex, b);
    }
  };
  struct Plan {
    std::vector<std::pair<double, int>> on;  // (t, vertex) exactly on the segment or snapped to it
    std::vector<Crossing> cross;             // edges crossed
    std::vector<int> snapped;
    std::vector<int> conflicts;  // snapped vertices whose bend another segment reaches into
    std::vector<Bend> bends;
  };
  std::vector<Bend> bends;  // of the segments cut so far
  struct Geometry {
    Eigen::Vector2d pa, pb;
    double len2 = 0, len = 0, eps = 0;
    std::vector<int> near;  // candidate faces
  };
  std::vector<Geometry> geo(segs.size());
  for (size_t si = 0; si < segs.size(); ++si) {
    Geometry& g = geo[si];
    g.pa = uv[segs[si].a], g.pb = uv[segs[si].b];
    g.len2 = (g.pb - g.pa).squaredNorm(), g.len = std::sqrt(g.len2), g.eps = 1e-10 * g.len;
    const Eigen::Vector2d slo = g.pa.cwiseMin(g.pb), shi = g.pa.cwiseMax(g.pb);
    for (int y = gcell(slo.y(), 1); y <= gcell(shi.y(), 1); ++y)
      for (int x = gcell(slo.x(), 0); x <= gcell(shi.x(), 0); ++x) {
        const auto& c = grid[static_cast<size_t>(y) * gn + x];
        g.near.insert(g.near.end(), c.begin(), c.end());
      }
    std::sort(g.near.begin(), g.near.end());
    g.near.erase(std::unique(g.near.begin(), g.near.end()), g.near.end());
    g.near.erase(std::remove_if(g.near.begin(), g.near.end(),
                                [&](int f) {
                                  return lo(f, 0) > shi.x() || hi(f, 0) < slo.x() || lo(f, 1) > shi.y() ||
                                         hi(f, 1) < slo.y();
                                }),
                 g.near.end());
  }
  // The vertices each segment passes through exactly (a first, straight pass): never snapped to another one.
  // A vertex is snapped only where no other segment or bend reaches into its bend (Bend::meets).
  std::vector<int> exact_of(nv0, -1);
  const auto make_plan = [&](size_t si, bool allow_snap, const std::set<int>& forbidden, Plan& p) {
    const Geometry& g = geo[si];
    const int me = static_cast<int>(si);
    p = Plan{};
    // Whether the segment passes v (at signed distance d) so close that it crosses each of v's edges it
    // crosses within a tenth of the edge from v: the cut would leave v as the apex of slivers against the
    // chain.
    const auto hugs = [&](int v, double d) {
      bool any = false;
      for (int y : ring[v]) {
        const double dy = orient(g.pa, g.pb, uv[y]) / g.len;
        if (std::abs(dy) <= g.eps || (dy > 0) == (d > 0)) continue;
        const double o3 = orient(uv[v], uv[y], g.pa), o4 = orient(uv[v], uv[y], g.pb);
        if ((o3 > 0) == (o4 > 0)) continue;  // the line, not the segment, crosses it
        any = true;
        if (std::abs(d) / (std::abs(d) + std::abs(dy)) >= 0.1) return false;
      }
      return any;
    };
    const auto may_snap = [&](int v) {
      return snap[v] >= 0 && vertex_on[v] < 0 && (exact_of[v] < 0 || exact_of[v] == me) &&
             !forbidden.count(v);
    };
    std::set<std::pair<int, int>> seen;
    std::set<int> seen_v, here;
    for (int f : g.near) {
      for (int k = 0; k < 3; ++k) {
        const int v = m.F(f, k);
        if (v == segs[si].a || v == segs[si].b || seen_v.count(v)) continue;
        seen_v.insert(v);
        const double d = orient(g.pa, g.pb, uv[v]) / g.len;
        const double t = (uv[v] - g.pa).dot(g.pb - g.pa) / g.len2;
        if (!(t > 0 && t < 1)) continue;
        const bool exact = std::abs(d) <= g.eps;
        if (exact && ((vertex_on[v] >= 0 && vertex_on[v] != me) || (exact_of[v] >= 0 && exact_of[v] != me)))
          throw InvalidInputError("graph edges " + seg_names[vertex_on[v] >= 0 ? vertex_on[v] : exact_of[v]] +
                                  " and " + seg_names[si] + " pass through one surface vertex");
        if (exact || (allow_snap && may_snap(v) && (std::abs(d) <= snap[v] || hugs(v, d)))) {
          here.insert(v);
          p.on.push_back({t, v});
          if (!exact) p.snapped.push_back(v);
        }
      }
      for (int k = 0; k < 3; ++k) {
        int u = m.F(f, k), w = m.F(f, (k + 1) % 3);
        if (u > w) std::swap(u, w);
        if (!seen.insert({u, w}).second) continue;
        if (u == segs[si].a || u == segs[si].b || w == segs[si].a || w == segs[si].b) continue;
        const double ou = orient(g.pa, g.pb, uv[u]) / g.len, ow = orient(g.pa, g.pb, uv[w]) / g.len;
        // Through a vertex (exactly or snapped): recorded above.
        if (std::abs(ou) <= g.eps || std::abs(ow) <= g.eps || here.count(u) || here.count(w)) continue;
        if ((ou > 0) == (ow > 0)) continue;
        const double o3 = orient(uv[u], uv[w], g.pa), o4 = orient(uv[u], uv[w], g.pb);
        if ((o3 > 0) == (o4 > 0) || o3 == 0 || o4 == 0) continue;
        p.cross.push_back({u, w, ou / (ou - ow)});
      }
    }
    if (p.snapped.empty()) return true;
    // Safety nets for a snapped plan (else the straight one is used): consecutive points share a face (a
    // point's carrier: its vertex, or the edge it crosses), as the chain check after the cut requires; and no
    // vertex is enclosed by the chain (every neighbour on it or across it), which in the final map, where the
    // chain is straight, would have nowhere to go.
    std::vector<std::tuple<double, int, int>> pts;  // (t, vertex or -1, crossing index or -1)
    for (const auto& [t, v] : p.on) pts.emplace_back(t, v, -1);
    for (size_t c = 0; c < p.cross.size(); ++c) {
      const Eigen::Vector2d x =
          (1 - p.cross[c].lambda) * uv[p.cross[c].u] + p.cross[c].lambda * uv[p.cross[c].w];
      pts.emplace_back((x - g.pa).dot(g.pb - g.pa) / g.len2, -1, static_cast<int>(c));
    }
    std::sort(pts.begin(), pts.end());
    pts.insert(pts.begin(), {0.0, segs[si].a, -1});
    pts.emplace_back(1.0, segs[si].b, -1);
    // The bend at each snapped vertex v sweeps the triangle (previous point, v, next point) off the straight
    // segment; no other segment, and no other bend, may reach into it.
    const auto position = [&](const std::tuple<double, int, int>& q) -> Eigen::Vector2d {
      const int v = std::get<1>(q), c = std::get<2>(q);
      return v >= 0 ? uv[v]
                    : Eigen::Vector2d((1 - p.cross[c].lambda) * uv[p.cross[c].u] +
                                      p.cross[c].lambda * uv[p.cross[c].w]);
    };
    for (size_t i = 1; i + 1 < pts.size(); ++i) {
      const int v = std::get<1>(pts[i]);
      if (v < 0 || std::find(p.snapped.begin(), p.snapped.end(), v) == p.snapped.end()) continue;
      const Bend b{position(pts[i - 1]), uv[v], position(pts[i + 1])};
      bool clash = false;
      for (size_t sj = 0; sj < segs.size() && !clash; ++sj)
        clash = sj != si && b.meets(geo[sj].pa, geo[sj].pb);
      for (size_t k = 0; k < bends.size() && !clash; ++k) clash = b.meets(bends[k]);
      if (clash)
        p.conflicts.push_back(v);
      else
        p.bends.push_back(b);
    }
    if (!p.conflicts.empty()) return false;
    const auto carrier = [&](const std::tuple<double, int, int>& q) {
      const int v = std::get<1>(q), c = std::get<2>(q);
      return v >= 0 ? std::vector<int>{v} : std::vector<int>{p.cross[c].u, p.cross[c].w};
    };
    for (size_t i = 0; i + 1 < pts.size(); ++i) {
      std::vector<int> both = carrier(pts[i]);
      for (int v : carrier(pts[i + 1])) both.push_back(v);
      const auto in_face = [&](int f) {
        for (int v : both)
          if (m.F(f, 0) != v && m.F(f, 1) != v && m.F(f, 2) != v) return false;
        return true;
      };
      if (std::none_of(faces_of[both[0]].begin(), faces_of[both[0]].end(), in_face)) return false;
    }
    std::set<int> on_chain = here;
    on_chain.insert(segs[si].a), on_chain.insert(segs[si].b);
    std::set<std::pair<int, int>> crossed;
    for (const Crossing& c : p.cross) crossed.insert({c.u, c.w});
    for (const auto& [t, v] : p.on)
      for (int y : ring[v]) {
        if (on_chain.count(y)) continue;
        bool enclosed = true;
        for (int z : ring[y])
          if (!on_chain.count(z) && !crossed.count({std::min(y, z), std::max(y, z)})) enclosed = false;
        if (enclosed) return false;
      }
    return true;
  };
  const std::set<int> none;
  for (size_t si = 0; si < segs.size(); ++si) {
    Plan p;
    make_plan(si, false, none, p);
    for (const auto& [t, v] : p.on) exact_of[v] = static_cast<int>(si);
  }
  for (size_t si = 0; si < segs.size(); ++si) {
    // Snapped where no other segment or bend is in the way: vertices whose bends clash are left straight and
    // the plan made again (a few rounds, then none snapped).
    Plan p;
    std::set<int> forbidden;
    bool planned = false;
    for (int round = 0; round < 4 && !planned; ++round) {
      planned = make_plan(si, true, forbidden, p);
      if (p.conflicts.empty()) break;
      forbidden.insert(p.conflicts.begin(), p.conflicts.end());
    }
    if (!planned) make_plan(si, false, none, p);
    bends.insert(bends.end(), p.bends.begin(), p.bends.end());
    for (const auto& [t, v] : p.on) {
      vertex_on[v] = static_cast<int>(si);
      seg_points[si].push_back({t, v});
    }
    const Geometry& g = geo[si];
    for (const Crossing& c : p.cross) {
      const int x = app.lerp(c.u, c.w, c.lambda);
      seg_points[si].push_back({(uv[x] - g.pa).dot(g.pb - g.pa) / g.len2, x});
      edge_points[{c.u, c.w}].push_back({c.lambda, x});
    }
  }
  inserted = static_cast<int>(app.rows.size());
  std::vector<std::vector<int>> chains(segs.size());
  std::map<int, std::set<int>> segs_of_vertex;  // vertex -> segments it is a point of (ends included)
  for (size_t si = 0; si < segs.size(); ++si) {
    auto& p = seg_points[si];
    std::sort(p.begin(), p.end());
    chains[si].push_back(segs[si].a);
    for (auto [t, v] : p) chains[si].push_back(v);
    chains[si].push_back(segs[si].b);
    for (int v : chains[si]) segs_of_vertex[v].insert(static_cast<int>(si));
  }
  for (auto& [e, pts] : edge_points) std::sort(pts.begin(), pts.end());
  // Re-triangulate every face with points on its sides or chords through it.
  std::vector<std::array<int, 3>> new_faces;
  std::vector<int> new_parent;
  for (int f = 0; f < nf0; ++f) {
    std::vector<int> poly;
    bool touched = false;
    for (int k = 0; k < 3; ++k) {
      const int u = m.F(f, k), w = m.F(f, (k + 1) % 3);
      poly.push_back(u);
      auto it = edge_points.find({std::min(u, w), std::max(u, w)});
      if (it == edge_points.end()) continue;
      touched = true;
      if (u < w)
        for (auto [l, x] : it->second) poly.push_back(x);
      else
        for (auto r = it->second.rbegin(); r != it->second.rend(); ++r) poly.push_back(r->second);
    }
    // Chords: per segment, its points among the polygon's vertices.
    std::map<int, std::vector<int>> by_seg;
    for (int v : poly)
      if (auto it = segs_of_vertex.find(v); it != segs_of_vertex.end())
        for (int si : it->second) by_seg[si].push_back(v);
    std::vector<std::array<int, 2>> chords;
    const int n = static_cast<int>(poly.size());
    for (auto& [si, pts] : by_seg) {
      if (pts.size() < 2) continue;
      // Usually two points (in and out). More when the segment runs (numerically) along a side or through a
      // corner of the face and crosses it too: its consecutive points along the chain are joined, so the
      // chain stays a path of edges; the map's checks judge the pieces.
      const std::vector<int>& chain = chains[si];
      const auto at = [&](int v) { return std::find(chain.begin(), chain.end(), v) - chain.begin(); };
      std::sort(pts.begin(), pts.end(), [&](int x, int y) { return at(x) < at(y); });
      for (size_t k = 0; k + 1 < pts.size(); ++k) {
        const int i = static_cast<int>(std::find(poly.begin(), poly.end(), pts[k]) - poly.begin());
        const int j = static_cast<int>(std::find(poly.begin(), poly.end(), pts[k + 1]) - poly.begin());
        if ((i + 1) % n == j || (j + 1) % n == i) continue;  // along a side: already an edge
        chords.push_back({pts[k], pts[k + 1]});
      }
    }
    if (!touched && chords.empty()) continue;
    const double sign = orient(uv[m.F(f, 0)], uv[m.F(f, 1)], uv[m.F(f, 2)]) >= 0 ? 1.0 : -1.0;
    std::vector<std::vector<int>> polys{poly};
    for (auto [x, y] : chords) {
      for (size_t q = 0; q < polys.size(); ++q) {
        auto& P = polys[q];
        auto ix = std::find(P.begin(), P.end(), x), iy = std::find(P.begin(), P.end(), y);
        if (ix == P.end() || iy == P.end()) continue;
        int i = static_cast<int>(ix - P.begin()), j = static_cast<int>(iy - P.begin());
        if (i > j) std::swap(i, j);
        std::vector<int> A(P.begin() + i, P.begin() + j + 1), B(P.begin() + j, P.end());
        B.insert(B.end(), P.begin(), P.begin() + i + 1);
        polys[q] = std::move(A);
        polys.push_back(std::move(B));
        break;
      }
    }
    std::vector<std::array<int, 3>> tris;
    for (auto& P : polys) triangulate_polygon(P, uv, sign, tris);
    for (size_t i = 0; i < tris.size(); ++i) {
      new_faces.push_back(tris[i]);
      new_parent.push_back(i == 0 ? f : -1 - f);
    }
  }
  app.finish();
  // Apply: the first piece keeps the face index, the others are appended.
  std::vector<std::array<int, 3>> appended;
  std::vector<int> appended_parent;
  for (size_t i = 0; i < new_faces.size(); ++i) {
    if (new_parent[i] >= 0) {
      s.mesh.F.row(new_parent[i]) << new_faces[i][0], new_faces[i][1], new_faces[i][2];
    } else {
      appended.push_back(new_faces[i]);
      appended_parent.push_back(-1 - new_parent[i]);
    }
  }
  const int nf = nf0 + static_cast<int>(appended.size());
  s.mesh.F.conservativeResize(nf, 3);
  s.face_labels.conservativeResize(nf);
  s.face_origin.resize(nf);
  for (size_t i = 0; i < appended.size(); ++i) {
    const int f = nf0 + static_cast<int>(i);
    s.mesh.F.row(f) << appended[i][0], appended[i][1], appended[i][2];
    s.face_labels[f] = s.face_labels[appended_parent[i]];
    s.face_origin[f] = s.face_origin[appended_parent[i]];
  }
  return chains;
}

}  // namespace gcmap::morph::detail
