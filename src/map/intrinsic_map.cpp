// The intrinsic graph-constrained map (METHOD §3.3, dissertation §4.4.2, Algorithm 2).
#include <Eigen/Sparse>
#include <chrono>
#include <map>
#include <tuple>

#include "gcmap/errors.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/map/region_solve.hpp"
#include "gcmap/map/weights.hpp"

namespace gcmap {

PlanarMap intrinsic_map(const Mesh& mesh, const Topology& t, const ConstraintGraph& cg,
                        const MapOptions& options) {
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();
  const int nv = mesh.num_vertices();
  const GraphChains& ch = cg.graph.chains;
  PlanarMap m;
  m.method = MapMethod::Intrinsic;
  m.uv = Eigen::MatrixX2d::Zero(nv, 2);
  m.corners = place_boundary(mesh, t, options, m.uv);
  // Unknowns of the graph subsystem: graph vertices off the boundary.
  std::vector<int> gidx(nv, -1);
  std::vector<int> gverts;
  for (int v = 0; v < nv; ++v)
    if (ch.on_graph[v] && !t.is_boundary_vertex(v)) {
      gidx[v] = static_cast<int>(gverts.size());
      gverts.push_back(v);
    }
  // Chain neighbours of every chain-interior vertex.
  std::vector<int> prev(nv, -1), next(nv, -1);
  for (const auto& c : ch.chains) {
    const bool loop = c.front() == c.back();
    const int n = static_cast<int>(c.size());
    for (int i = 1; i + 1 < n; ++i) prev[c[i]] = c[i - 1], next[c[i]] = c[i + 1];
    if (loop && !ch.is_node[c.front()]) prev[c.front()] = c[n - 2], next[c.front()] = c[1];
  }
  const int ng = static_cast<int>(gverts.size());
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(6 * ng);
  Eigen::MatrixX2d B = Eigen::MatrixX2d::Zero(ng, 2);
  std::vector<int> nbrs;
  std::vector<double> w(64);
  auto add = [&](int i, int u, double wt) {
    if (gidx[u] >= 0)
      trip.emplace_back(i, gidx[u], -wt);
    else
      B.row(i) += wt * m.uv.row(u);  // boundary vertex, already placed
  };
  for (int i = 0; i < ng; ++i) {
    const int v = gverts[i];
    trip.emplace_back(i, i, 1.0);
    if (!ch.is_node[v]) {
      const int a = prev[v], b = next[v];
      if (a < 0 || b < 0) throw TopologyError("graph vertex " + std::to_string(v) + " lies on no chain");
      const double da = (mesh.V.row(a) - mesh.V.row(v)).norm(), db = (mesh.V.row(b) - mesh.V.row(v)).norm();
      const double s = da + db;
      add(i, a, s > 0 ? db / s : 0.5);
      add(i, b, s > 0 ? da / s : 0.5);
      continue;
    }
    // Node: mean-value weights over its graph neighbours, in ring order.
    detail::graph_neighbours(t, cg.face_regions, v, nbrs);
    const int k = static_cast<int>(nbrs.size());
    if (k < 2)
      throw TopologyError("node at vertex " + std::to_string(v) + " has fewer than two graph neighbours");
    if (k > static_cast<int>(w.size())) w.resize(k);
    if (!mean_value_weights(mesh, v, nbrs.data(), k, true, w.data())) {
      inverse_distance_weights(mesh, v, nbrs.data(), k, w.data());
      ++m.node_fallbacks;
    }
    for (int j = 0; j < k; ++j) add(i, nbrs[j], w[j]);
  }
  Eigen::SparseMatrix<double> A(ng, ng);
  A.setFromTriplets(trip.begin(), trip.end());
  m.seconds_assembly = std::chrono::duration<double>(clock::now() - t0).count();
  t0 = clock::now();
  const Eigen::MatrixX2d X = detail::solve_sparse(A, B, "graph");
  for (int i = 0; i < ng; ++i) m.uv.row(gverts[i]) = X.row(i);
  m.graph_unknowns = ng;
  // Regions: independent Dirichlet problems.
  std::tie(m.regions_solved, m.interior_unknowns) =
      detail::solve_constraint_regions(mesh, t, cg, options.threads, m.uv);
  m.seconds_solve = std::chrono::duration<double>(clock::now() - t0).count();
  m.checks = check_map(mesh, m.uv, &cg, options.domain == MapDomain::Rectangle);
  return m;
}

}  // namespace gcmap
