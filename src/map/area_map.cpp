// The area-preserving graph-constrained map (docs/area.md): the intrinsic map's convex-combination systems
// with their positive weights reweighted until regions (graph layout) and faces (inside each region) get
// planar areas close to their share of the surface area.
#include <Eigen/Geometry>
#include <Eigen/Sparse>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <tuple>
#include <unordered_map>

#include "area_reweighting.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/map/weights.hpp"

namespace gcmap {

namespace {

double triangle_area_3d(const Mesh& m, int f) {
  const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
  return 0.5 * (b - a).cross(c - a).norm();
}

double triangle_area_2d(const Mesh& m, const Eigen::MatrixX2d& uv, int f) {
  const Eigen::Vector2d a = uv.row(m.F(f, 0)), b = uv.row(m.F(f, 1)), c = uv.row(m.F(f, 2));
  const Eigen::Vector2d u = b - a, w = c - a;
  return 0.5 * (u.x() * w.y() - u.y() * w.x());
}

// Shoelace area of a vertex cycle (positive when counter-clockwise).
double cycle_area(const std::vector<int>& cyc, const Eigen::MatrixX2d& uv) {
  double a = 0;
  const int n = static_cast<int>(cyc.size());
  for (int i = 0; i < n; ++i) {
    const int p = cyc[i], q = cyc[(i + 1) % n];
    a += uv(p, 0) * uv(q, 1) - uv(q, 0) * uv(p, 1);
  }
  return 0.5 * a;
}

// The boundary loop placed on the domain with every boundary edge's 3D length multiplied by `seg_scale`
// (parallel to the loop: edge loop[i] → loop[i+1]). Circle: angles by the scaled arc length from loop[0].
// Rectangle: the corners stay where place_boundary put them and each side is re-spaced by the scaled arc
// length.
void place_boundary_scaled(const Mesh& mesh, const std::vector<int>& loop, const std::array<int, 4>& corners,
                           const std::vector<double>& seg_scale, MapDomain domain, Eigen::MatrixX2d& uv) {
  const int n = static_cast<int>(loop.size());
  std::vector<double> len(n);
  for (int i = 0; i < n; ++i)
    len[i] = (mesh.V.row(loop[(i + 1) % n]) - mesh.V.row(loop[i])).norm() * seg_scale[i];
  if (domain == MapDomain::Circle) {
    double total = 0;
    for (double l : len) total += l;
    double s = 0;
    for (int i = 0; i < n; ++i) {
      const double a = total > 0 ? 2 * M_PI * s / total : 2 * M_PI * i / n;
      uv.row(loop[i]) << std::cos(a), std::sin(a);
      s += len[i];
    }
    return;
  }
  std::vector<int> at(4);
  for (int k = 0; k < 4; ++k)
    at[k] = static_cast<int>(std::find(loop.begin(), loop.end(), corners[k]) - loop.begin());
  for (int k = 0; k < 4; ++k) {
    const int a = at[k], steps = (at[(k + 1) % 4] - a + n) % n;
    const Eigen::RowVector2d pa = uv.row(loop[a]), pb = uv.row(loop[at[(k + 1) % 4]]);
    double total = 0;
    for (int i = 0; i < steps; ++i) total += len[(a + i) % n];
    double s = 0;
    for (int i = 1; i < steps; ++i) {
      s += len[(a + i - 1) % n];
      const double f = total > 0 ? s / total : double(i) / steps;
      uv.row(loop[(a + i) % n]) = (1 - f) * pa + f * pb;
    }
  }
}

// The intrinsic map's graph subsystem reduced to the nodes. A vertex inside a graph edge is the arc-length
// average of its two chain neighbours, so every edge's vertices lie on the segment between its nodes, spaced
// by arc length; a node's mean-value weight on its neighbour along edge e (at arc fraction f of e) therefore
// acts as weight (1 − f) on the node itself and f on the node at e's other end. Solving for the nodes alone
// gives the same positions as the whole graph system, in a system the size of the node count.
struct NodeArm {
  int edge = -1, far = -1;  // graph edge, node at its other end
  double w = 0, f = 1;      // mean-value weight of the neighbour along the edge, its arc fraction
};

struct NodeSystem {
  std::vector<int> unknown;                // per graph node: its unknown, or -1 (boundary)
  std::vector<int> nodes;                  // per unknown: graph node
  std::vector<std::vector<NodeArm>> arms;  // per unknown
  int fallbacks = 0;
};

NodeSystem node_system(const Mesh& mesh, const Topology& t, const ConstraintGraph& cg) {
  const AtlasGraph& g = cg.graph;
  const int nv = mesh.num_vertices();
  NodeSystem ns;
  ns.unknown.assign(g.nodes.size(), -1);
  for (int n = 0; n < static_cast<int>(g.nodes.size()); ++n)
    if (!g.nodes[n].boundary && !t.is_boundary_vertex(g.nodes[n].vertex)) {
      ns.unknown[n] = static_cast<int>(ns.nodes.size());
      ns.nodes.push_back(n);
    }
  std::unordered_map<long long, int> edge_at;  // (node vertex, next vertex along the edge) -> edge
  for (int e = 0; e < static_cast<int>(g.edges.size()); ++e) {
    const auto& vs = g.edges[e].vertices;
    if (g.edges[e].from < 0 || vs.size() < 2) continue;
    edge_at[static_cast<long long>(vs.front()) * nv + vs[1]] = e;
    edge_at[static_cast<long long>(vs.back()) * nv + vs[vs.size() - 2]] = e;
  }
  ns.arms.resize(ns.nodes.size());
  std::vector<int> nbrs;
  std::vector<double> w;
  for (size_t i = 0; i < ns.nodes.size(); ++i) {
    const int v = g.nodes[ns.nodes[i]].vertex;
    detail::graph_neighbours(t, cg.face_regions, v, nbrs);
    const int k = static_cast<int>(nbrs.size());
    if (k < 2)
      throw TopologyError("node at vertex " + std::to_string(v) + " has fewer than two graph neighbours");
    w.resize(k);
    if (!mean_value_weights(mesh, v, nbrs.data(), k, true, w.data())) {
      inverse_distance_weights(mesh, v, nbrs.data(), k, w.data());
      ++ns.fallbacks;
    }
    for (int j = 0; j < k; ++j) {
      const auto it = edge_at.find(static_cast<long long>(v) * nv + nbrs[j]);
      if (it == edge_at.end())
        throw TopologyError("node at vertex " + std::to_string(v) + ": no graph edge towards vertex " +
                            std::to_string(nbrs[j]));
      const GraphEdge& e = g.edges[it->second];
      NodeArm a;
      a.edge = it->second;
      const bool forward = e.vertices.front() == v && e.vertices[1] == nbrs[j];
      a.far = forward ? e.to : e.from;
      a.w = w[j];
      const double step = (mesh.V.row(v) - mesh.V.row(nbrs[j])).norm();
      a.f = e.length > 0 ? std::min(1.0, step / e.length) : 1.0;
      ns.arms[i].push_back(a);
    }
  }
  return ns;
}

// Node positions for edge scales `scale` (positive, per graph edge), the boundary nodes already in uv; then
// every interior edge's vertices on its segment by arc length.
void solve_node_layout(const Mesh& mesh, const ConstraintGraph& cg, const NodeSystem& ns,
                       const std::vector<double>& scale, Eigen::MatrixX2d& uv) {
  const AtlasGraph& g = cg.graph;
  const int n = static_cast<int>(ns.nodes.size());
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::MatrixX2d B = Eigen::MatrixX2d::Zero(n, 2);
  for (int i = 0; i < n; ++i) {
    double sum = 0;
    for (const NodeArm& a : ns.arms[i]) sum += a.w * scale[a.edge];
    double diag = 0;
    for (const NodeArm& a : ns.arms[i]) {
      const double wf = a.w * scale[a.edge] / sum * a.f;
      diag += wf;
      const int u = ns.unknown[a.far];
      if (a.far == ns.nodes[i])
        diag -= wf;
      else if (u >= 0)
        trip.emplace_back(i, u, -wf);
      else
        B.row(i) += wf * uv.row(g.nodes[a.far].vertex);
    }
    trip.emplace_back(i, i, diag);
  }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(trip.begin(), trip.end());
  const Eigen::MatrixX2d X = detail::solve_sparse(A, B, "node layout");
  for (int i = 0; i < n; ++i) uv.row(g.nodes[ns.nodes[i]].vertex) = X.row(i);
  for (const GraphEdge& e : g.edges) {
    if (e.on_boundary() || e.from < 0) continue;
    const Eigen::RowVector2d pa = uv.row(e.vertices.front()), pb = uv.row(e.vertices.back());
    double acc = 0;
    for (size_t k = 1; k + 1 < e.vertices.size(); ++k) {
      acc += (mesh.V.row(e.vertices[k]) - mesh.V.row(e.vertices[k - 1])).norm();
      const double f = e.length > 0 ? acc / e.length : double(k) / (e.vertices.size() - 1);
      uv.row(e.vertices[k]) = (1 - f) * pa + f * pb;
    }
  }
}

}  // namespace

namespace detail {

void reweight_region_areas(const Mesh& mesh, const Topology& t, const ConstraintGraph& cg, int rounds,
                           int threads, Eigen::MatrixX2d& uv) {
  const int nf = mesh.num_faces();
  std::unordered_map<int, int> index;
  for (const auto& r : cg.graph.regions) index.emplace(r.label, static_cast<int>(index.size()));
  std::vector<int> region(nf, -1);
  Eigen::VectorXd a3(nf);
  std::vector<double> r3(index.size(), 0.0);
  for (int f = 0; f < nf; ++f) {
    const auto it = index.find(cg.face_regions[f]);
    region[f] = it == index.end() ? -1 : it->second;
    a3[f] = triangle_area_3d(mesh, f);
    if (region[f] >= 0) r3[region[f]] += a3[f];
  }
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(nf);
  for (int round = 0; round < rounds; ++round) {
    std::vector<double> r2(index.size(), 0.0);
    Eigen::VectorXd a2(nf);
    for (int f = 0; f < nf; ++f) {
      a2[f] = triangle_area_2d(mesh, uv, f);
      if (region[f] >= 0) r2[region[f]] += a2[f];
    }
    for (int f = 0; f < nf; ++f) {
      const int r = region[f];
      if (r < 0 || !(a2[f] > 0) || !(a3[f] > 0) || !(r2[r] > 0) || !(r3[r] > 0)) continue;
      // ρ per round (a chain of springs in equilibrium has lengths ∝ 1 / stiffness: one round would even out
      // a 1D chain exactly), bounded to 1e±3 per round. Measured on fsaverage5 and fs_LR (docs/area.md): √ρ,
      // or a bound of 10, left faces below the area floor after one round.
      const double rho = (a2[f] / r2[r]) / (a3[f] / r3[r]);
      scale[f] *= std::clamp(rho, 1e-3, 1e3);
    }
    solve_constraint_regions(mesh, t, cg, threads, uv, &scale);
  }
}

}  // namespace detail

PlanarMap area_map(const Mesh& mesh, const Topology& t, const ConstraintGraph& cg,
                   const MapOptions& options) {
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();
  const AtlasGraph& g = cg.graph;
  PlanarMap m;
  m.method = MapMethod::Area;
  m.uv = Eigen::MatrixX2d::Zero(mesh.num_vertices(), 2);
  m.corners = place_boundary(mesh, t, options, m.uv);
  // Regions, their share of the surface area, and the region of every boundary edge.
  const int nr = static_cast<int>(g.regions.size());
  std::unordered_map<int, int> index;
  for (int r = 0; r < nr; ++r) index.emplace(g.regions[r].label, r);
  std::vector<double> share(nr, 0.0);
  double total3 = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const auto it = index.find(cg.face_regions[f]);
    const double a = triangle_area_3d(mesh, f);
    if (it != index.end()) share[it->second] += a;
    total3 += a;
  }
  for (double& s : share) s = total3 > 0 ? s / total3 : 0.0;
  const std::vector<int>& loop = t.boundary_loops()[0];
  const int nb = static_cast<int>(loop.size());
  std::vector<int> seg_region(nb, -1);
  for (int i = 0; i < nb; ++i) {
    const int v = loop[i], w = loop[(i + 1) % nb];
    auto [rb, re] = t.ring(v);
    auto [hb, he] = t.ring_halfedges(v);
    for (int j = 0; j < re - rb; ++j)
      if (rb[j] == w && hb[j] >= 0) {
        const auto it = index.find(cg.face_regions[Topology::face_of(hb[j])]);
        if (it != index.end()) seg_region[i] = it->second;
      }
  }
  // Rounds: graph edges between regions get the scale exp((k_left + k_right) / 2), boundary edges of a region
  // the length factor exp(b_r); a region with planar share / surface share ρ updates k_r += ½ log ρ (a
  // compressed region's edges soften, so its nodes move apart) and b_r −= ¼ log ρ (its stretch of the
  // boundary lengthens).
  std::vector<double> k(nr, 0.0), b(nr, 0.0), edge_scale(g.edges.size(), 1.0), seg_scale(nb, 1.0);
  auto region_of_label = [&](int label) {
    const auto it = index.find(label);
    return it == index.end() ? -1 : it->second;
  };
  double best = std::numeric_limits<double>::infinity();
  Eigen::MatrixX2d best_uv = m.uv;
  int since_best = 0;
  const NodeSystem ns = node_system(mesh, t, cg);
  m.node_fallbacks = ns.fallbacks;
  const int rounds = std::max(1, options.area_layout_iterations);
  std::vector<double> planar(nr);
  int round = 0;
  for (; round < rounds; ++round) {
    if (round > 0) {
      for (int i = 0; i < nb; ++i) seg_scale[i] = seg_region[i] >= 0 ? std::exp(b[seg_region[i]]) : 1.0;
      place_boundary_scaled(mesh, loop, m.corners, seg_scale, options.domain, m.uv);
      for (size_t e = 0; e < g.edges.size(); ++e) {
        const int l = region_of_label(g.edges[e].left), r = region_of_label(g.edges[e].right);
        edge_scale[e] = std::exp(0.5 * ((l >= 0 ? k[l] : 0.0) + (r >= 0 ? k[r] : 0.0)));
      }
    }
    solve_node_layout(mesh, cg, ns, edge_scale, m.uv);
    double total2 = 0;
    for (int r = 0; r < nr; ++r) total2 += planar[r] = cycle_area(g.regions[r].cycles[0], m.uv);
    double err = 0;
    bool valid = total2 > 0;
    for (int r = 0; r < nr && valid; ++r) {
      if (!(planar[r] > 0) || !(share[r] > 0)) {
        valid = false;
        break;
      }
      err += share[r] * std::fabs(std::log(planar[r] / total2 / share[r]));
    }
    if (!valid) break;  // cannot happen with positive weights; stop at the best layout so far
    if (err < best - 1e-4) {
      best = err, best_uv = m.uv, since_best = 0;
    } else if (++since_best >= 5) {
      break;
    }
    if (err < 1e-3) break;
    for (int r = 0; r < nr; ++r) {
      const double lr = std::log(planar[r] / total2 / share[r]);
      k[r] = std::clamp(k[r] + 0.5 * lr, -20.0, 20.0);
      b[r] = std::clamp(b[r] - 0.25 * lr, -5.0, 5.0);
    }
  }
  m.uv = best_uv;
  m.graph_unknowns = static_cast<int>(ns.nodes.size());
  m.area_layout_rounds = std::min(round + 1, rounds);
  m.area_layout_error = best;
  m.seconds_assembly = std::chrono::duration<double>(clock::now() - t0).count();
  t0 = clock::now();
  std::tie(m.regions_solved, m.interior_unknowns) =
      detail::solve_constraint_regions(mesh, t, cg, options.threads, m.uv);
  const int inner =
      options.region_area_iterations < 0 ? kAreaRegionIterations : options.region_area_iterations;
  if (inner > 0) detail::reweight_region_areas(mesh, t, cg, inner, options.threads, m.uv);
  m.seconds_solve = std::chrono::duration<double>(clock::now() - t0).count();
  m.checks = check_map(mesh, m.uv, &cg, options.domain == MapDomain::Rectangle);
  return m;
}

}  // namespace gcmap
