// The disk embeddings of a surface graph: disk map and turn, common domain, boundary nodes (see
// disk_embedding.hpp).
#include "disk_embedding.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "common_domain.hpp"
#include "cut_segments.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/map/injective_spread.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap::morph::detail {

// Disk map and its rotation (see the header).
Embedding disk_embedding(LabeledSurface& s, const std::vector<int>& landmark_vertex,
                         const SurfaceGraphDesign& d, const std::string& what) {
  Embedding e;
  const Topology t0(s.mesh);
  e.boundary_loop = t0.boundary_loops()[0];
  PlanarMap pm = disk_map(s.mesh, t0);
  // A harmonic disk map crowds protrusions and thin pieces (the two stumps a cut handle leaves, a long strip
  // of scan) exponentially; with the circle held it is spread by the injective energy (as `gcmap map` does
  // per region), and refused only if that fails.
  if (!pm.checks.bijective()) {
    std::vector<char> fixed(s.mesh.num_vertices(), 0);
    for (int v = 0; v < s.mesh.num_vertices(); ++v) fixed[v] = t0.is_boundary_vertex(v);
    const InjectiveSpreadResult res = injective_spread(s.mesh.V, s.mesh.F, pm.uv, fixed);
    const MapChecks after = check_map(s.mesh, res.uv, nullptr);
    if (after.bijective()) {
      pm.uv = res.uv, pm.checks = after;
      for (const GroupSpread& g : res.groups) e.spread_vertices += g.free_vertices;
    }
  }
  if (!pm.checks.bijective())
    throw TopologyError(
        what + ": its unconstrained disk map is not one-to-one: " + std::to_string(pm.checks.flipped) +
        " flipped and " + std::to_string(pm.checks.degenerate) + " degenerate faces (" +
        std::to_string(pm.checks.below_area_floor) +
        " of positive area below the floor of 1e-8 of the median: crowded, not folded, e.g. a long "
        "thin piece of the scan or slivers around a landmark)");
  const int L = d.landmarks;
  e.node_vertex.assign(L + d.boundary_nodes, -1);
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int i : d.nodes) {
    const int v = landmark_vertex[i];
    if (t0.is_boundary_vertex(v))
      throw InvalidInputError(
          what + ": " + node_name(d, i) +
          " lies on the surface's boundary; graph nodes on the boundary are placed by the graph");
    e.node_vertex[i] = v;
    c += pm.uv.row(v).transpose();
  }
  c /= static_cast<double>(d.nodes.size());
  const Eigen::Vector2d dir = pm.uv.row(landmark_vertex[d.reference]).transpose() - c;
  if (dir.norm() < 1e-12)
    throw InvalidInputError(what + ": the reference landmark is at the centre of the landmarks");
  const double rot = M_PI / 2 - std::atan2(dir.y(), dir.x());
  const Eigen::Matrix2d R =
      (Eigen::Matrix2d() << std::cos(rot), -std::sin(rot), std::sin(rot), std::cos(rot)).finished();
  e.uv.resize(s.mesh.num_vertices());
  for (int v = 0; v < s.mesh.num_vertices(); ++v) e.uv[v] = R * pm.uv.row(v).transpose();
  return e;
}

// Both disk maps onto one landmark layout (see the header).
void draw_in_common_domain(LabeledSurface& sa, Embedding& ea, LabeledSurface& sb, Embedding& eb,
                           const SurfaceGraphDesign& d, const std::string& name_a,
                           const std::string& name_b) {
  const int L = static_cast<int>(d.nodes.size());
  Eigen::MatrixX3d pa(L, 3), pb(L, 3);
  std::vector<Eigen::Vector2d> ua, ub;
  std::vector<int> va, vb;
  for (int k = 0; k < L; ++k) {
    const int i = d.nodes[k];
    va.push_back(ea.node_vertex[i]), vb.push_back(eb.node_vertex[i]);
    pa.row(k) = sa.mesh.V.row(va.back()), pb.row(k) = sb.mesh.V.row(vb.back());
    ua.push_back(ea.uv[va.back()]), ub.push_back(eb.uv[vb.back()]);
  }
  const Eigen::Vector3d normal = face_normals(sa.mesh).transpose() * face_areas(sa.mesh);
  const bool by_mean = d.common_domain == CommonDomain::PlasticMean;
  const std::vector<Eigen::Vector2d> layout =
      by_mean ? detail::mean_layout(ua, ub) : detail::common_layout(pa, pb, normal, ua, ub);
  // The carried warp on a 40 point grid. Short of the layout by more than a thousandth (a landmark that must
  // turn about another, which a coarse piecewise-linear map cannot follow), the straight-line graph drawn
  // there may cross in one map and leave landmarks without edges: the plastic drawing (the last try) is then
  // solved on an 80 point grid, then on the whole disk map. The elastic one is not (measured on james.obj /
  // template.ply with 12 and 17 landmarks: 30–40 s per surface on the whole disk map, and it stopped as
  // short); it gives way to the plastic one.
  constexpr double kCloseEnough = 1e-3;
  const bool plastic = d.common_domain == CommonDomain::Plastic || by_mean;
  for (auto [s, e, v, nm] : {std::tuple{&sa, &ea, &va, &name_a}, std::tuple{&sb, &eb, &vb, &name_b}}) {
    detail::DiskWarp w, best;
    std::vector<Eigen::Vector2d> best_uv;
    for (int grid : {40, 80}) {
      if (grid > 40 && !plastic) break;
      std::vector<Eigen::Vector2d> uv = e->uv;
      w = detail::warp_disk_map(s->mesh, e->boundary_loop, uv, *v, layout, plastic, grid);
      if (w.applied && (!best.applied || w.max_distance < best.max_distance)) {
        best = w, best_uv = std::move(uv);
        e->common_domain_warp = "grid " + std::to_string(grid);
      }
      if (best.applied && best.max_distance <= kCloseEnough) break;
    }
    if (plastic && (!best.applied || best.max_distance > kCloseEnough)) {
      std::vector<Eigen::Vector2d> uv = e->uv;
      const detail::DiskWarp whole =
          detail::warp_whole_disk_map(s->mesh, e->boundary_loop, uv, *v, layout, plastic);
      if (whole.applied && (!best.applied || whole.max_distance < best.max_distance)) {
        best = whole, best_uv = std::move(uv);
        e->common_domain_warp = "whole mesh";
      }
    }
    if (!best.applied)
      throw InvalidInputError(*nm + ": drawing the feature graph in a common domain would turn " +
                              std::to_string(w.flipped_faces) + " faces of its disk map over");
    e->uv = std::move(best_uv);
    e->common_domain_distance = best.max_distance;
  }
}

// Boundary nodes on the rim (see the header).
void place_boundary_nodes(LabeledSurface& s, Embedding& e, const SurfaceGraphDesign& d,
                          const std::string& what) {
  const int L = d.landmarks;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int i : d.nodes) c += e.uv[e.node_vertex[i]];
  c /= static_cast<double>(d.nodes.size());
  // Boundary nodes: where each ray from c leaves the boundary polygon.
  const std::vector<int> loop = e.boundary_loop;
  VertexAppender app(s, e.uv);
  struct Hit {
    int k, i;
    double lambda;
  };
  std::vector<Hit> hits;
  const auto ray_hit = [&](int k, double th) {
    const Eigen::Vector2d r(std::cos(th), std::sin(th));
    double best = INFINITY;
    Hit h{k, -1, 0};
    for (size_t i = 0; i < loop.size(); ++i) {
      const Eigen::Vector2d p = e.uv[loop[i]], q = e.uv[loop[(i + 1) % loop.size()]];
      // c + s r = p + λ (q − p)
      Eigen::Matrix2d A;
      A.col(0) = r;
      A.col(1) = p - q;
      if (std::abs(A.determinant()) < 1e-300) continue;
      const Eigen::Vector2d x = A.inverse() * (p - c);
      if (x[0] > 0 && x[1] >= 0 && x[1] <= 1 && x[0] < best)
        best = x[0], h.i = static_cast<int>(i), h.lambda = x[1];
    }
    if (h.i < 0) throw TopologyError(what + ": boundary node " + std::to_string(k) + " found no boundary");
    return h;
  };
  if (d.boundary_placement == BoundaryPlacement::Rays) {
    for (int k = 0; k < d.boundary_nodes; ++k)
      hits.push_back(ray_hit(k, M_PI / 2 + 2 * M_PI * k / d.boundary_nodes));
  } else {
    // Node 0 where the reference ray leaves the disk, the others at equal fractions of the rim's 3D length
    // from it, counter-clockwise in the map.
    const Hit h0 = ray_hit(0, M_PI / 2);
    const int nl = static_cast<int>(loop.size());
    std::vector<double> cum(nl + 1, 0.0);
    double area = 0;
    for (int i = 0; i < nl; ++i) {
      cum[i + 1] = cum[i] + (s.mesh.V.row(loop[(i + 1) % nl]) - s.mesh.V.row(loop[i])).norm();
      const Eigen::Vector2d p = e.uv[loop[i]], q = e.uv[loop[(i + 1) % nl]];
      area += p.x() * q.y() - q.x() * p.y();
    }
    const double total = cum[nl], dir = area > 0 ? 1.0 : -1.0;
    const double s0 = cum[h0.i] + h0.lambda * (cum[h0.i + 1] - cum[h0.i]);
    hits.push_back(h0);
    for (int k = 1; k < d.boundary_nodes; ++k) {
      double sk = std::fmod(s0 + dir * total * k / d.boundary_nodes, total);
      if (sk < 0) sk += total;
      const int i = std::clamp(
          static_cast<int>(std::upper_bound(cum.begin(), cum.end(), sk) - cum.begin()) - 1, 0, nl - 1);
      const double len = cum[i + 1] - cum[i];
      hits.push_back({k, i, len > 0 ? std::clamp((sk - cum[i]) / len, 0.0, 1.0) : 0.0});
    }
  }
  // Insert on boundary edges (several nodes on one edge: in order along it).
  std::map<int, std::vector<std::pair<double, int>>> on_edge;
  for (const auto& h : hits) on_edge[h.i].push_back({h.lambda, h.k});
  const Mesh& m = s.mesh;
  std::vector<int> new_loop;
  std::vector<std::array<int, 4>> face_splits;  // face, corner index of the edge start, new vertex, (unused)
  std::vector<std::pair<int, std::vector<int>>> edge_new;  // loop index -> new vertices in order
  for (size_t i = 0; i < loop.size(); ++i) {
    new_loop.push_back(loop[i]);
    auto it = on_edge.find(static_cast<int>(i));
    if (it == on_edge.end()) continue;
    auto pts = it->second;
    std::sort(pts.begin(), pts.end());
    const int u = loop[i], w = loop[(i + 1) % loop.size()];
    std::vector<int> made;
    for (auto [l, k] : pts) {
      int v;
      const double len = (e.uv[w] - e.uv[u]).norm();
      if (l * len < 1e-9)
        v = u;
      else if ((1 - l) * len < 1e-9)
        v = w;
      else
        v = app.lerp(u, w, l), made.push_back(v), new_loop.push_back(v);
      for (int kk = 0; kk < d.boundary_nodes; ++kk)
        if (e.node_vertex[L + kk] == v)
          throw InvalidInputError(what + ": boundary nodes " + std::to_string(kk) + " and " +
                                  std::to_string(k) + " coincide");
      e.node_vertex[L + k] = v;
    }
    if (!made.empty()) edge_new.push_back({static_cast<int>(i), made});
  }
  app.finish();
  // Split the one face of each boundary edge into a fan over the new vertices.
  for (auto& [i, made] : edge_new) {
    const int u = loop[i], w = loop[(i + 1) % loop.size()];
    int face = -1, k0 = -1;
    for (int f = 0; f < m.num_faces() && face < 0; ++f)
      for (int k = 0; k < 3; ++k)
        if ((m.F(f, k) == u && m.F(f, (k + 1) % 3) == w) || (m.F(f, k) == w && m.F(f, (k + 1) % 3) == u))
          face = f, k0 = k;
    const int p = s.mesh.F(face, k0), q = s.mesh.F(face, (k0 + 1) % 3), o = s.mesh.F(face, (k0 + 2) % 3);
    std::vector<int> chain{p};
    if (p == u)
      chain.insert(chain.end(), made.begin(), made.end());
    else
      chain.insert(chain.end(), made.rbegin(), made.rend());
    chain.push_back(q);
    const int nf = s.mesh.num_faces(), extra = static_cast<int>(chain.size()) - 2;
    s.mesh.F.row(face) << chain[0], chain[1], o;
    s.mesh.F.conservativeResize(nf + extra, 3);
    s.face_labels.conservativeResize(nf + extra);
    for (int j = 0; j < extra; ++j) {
      s.mesh.F.row(nf + j) << chain[j + 1], chain[j + 2], o;
      s.face_labels[nf + j] = s.face_labels[face];
      s.face_origin.push_back(s.face_origin[face]);
    }
  }
  e.boundary_loop = new_loop;
  // Distinct node positions.
  std::vector<int> ids;
  for (int i : d.nodes) ids.push_back(i);
  for (int k = 0; k < d.boundary_nodes; ++k) ids.push_back(L + k);
  for (size_t i = 0; i < ids.size(); ++i)
    for (size_t j = i + 1; j < ids.size(); ++j)
      if ((e.uv[e.node_vertex[ids[i]]] - e.uv[e.node_vertex[ids[j]]]).norm() < 1e-9)
        throw InvalidInputError(what + ": " + node_name(d, ids[i]) + " and " + node_name(d, ids[j]) +
                                " coincide in the disk map");
}

}  // namespace gcmap::morph::detail
