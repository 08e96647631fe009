// The uniform convex map of Chapter 3 (Algorithm 1): Tutte embedding of the graph, then constrained harmonic
// map.
#include <Eigen/Sparse>
#include <chrono>
#include <cmath>
#include <tuple>

#include "gcmap/errors.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/map/region_solve.hpp"

namespace gcmap {

PlanarMap uniform_map(const Mesh& mesh, const Topology& t, const ConstraintGraph& cg,
                      const MapOptions& options) {
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();
  if (!t.is_disk()) throw TopologyError("the uniform map needs a disk (run 'gcmap prepare' first)");
  if (options.domain != MapDomain::Circle)
    throw InvalidInputError("the uniform map is defined on the circle domain only");
  const int nv = mesh.num_vertices();
  const AtlasGraph& g = cg.graph;
  PlanarMap m;
  m.method = MapMethod::Uniform;
  m.uv = Eigen::MatrixX2d::Zero(nv, 2);
  // Boundary "corners": the boundary nodes, plus virtual ones if fewer than 3.
  const auto& loop = t.boundary_loops()[0];
  const int nb = static_cast<int>(loop.size());
  std::vector<double> s(nb + 1, 0.0);
  for (int i = 0; i < nb; ++i)
    s[i + 1] = s[i] + (mesh.V.row(loop[(i + 1) % nb]) - mesh.V.row(loop[i])).norm();
  std::vector<int> corners;  // positions in the loop
  for (int i = 0; i < nb; ++i)
    if (g.node_of_vertex[loop[i]] >= 0) corners.push_back(i);
  auto nearest = [&](double target) {
    target = std::fmod(target + 2 * s[nb], s[nb]);
    int best = 0;
    for (int i = 1; i < nb; ++i)
      if (std::fabs(s[i] - target) < std::fabs(s[best] - target)) best = i;
    return best;
  };
  while (corners.size() < 3) {
    if (corners.empty()) corners.push_back(0);
    // Split the longest arc between consecutive corners at its middle.
    int best = 0;
    double longest = -1;
    for (size_t k = 0; k < corners.size(); ++k) {
      const double a = s[corners[k]], b = k + 1 < corners.size() ? s[corners[k + 1]] : s[corners[0]] + s[nb];
      if (b - a > longest) longest = b - a, best = static_cast<int>(k);
    }
    const int mid = nearest(s[corners[best]] + 0.5 * longest);
    corners.insert(corners.begin() + best + 1, mid);
    ++m.virtual_boundary_nodes;
    std::sort(corners.begin(), corners.end());
  }
  const int nc = static_cast<int>(corners.size());
  for (int k = 0; k < nc; ++k) {
    const double a = 2 * M_PI * k / nc;
    m.uv.row(loop[corners[k]]) << std::cos(a), std::sin(a);
  }
  // Boundary vertices on the straight segments between corners, by arc length.
  for (int k = 0; k < nc; ++k) {
    const int a = corners[k], b = corners[(k + 1) % nc];
    const double sa = s[a], sb = b > a ? s[b] : s[b] + s[nb];
    for (int i = a + 1; i != (b > a ? b : b + nb); ++i) {
      const int ii = i % nb;
      const double si = i < nb ? s[i] : s[ii] + s[nb];
      const double f = (si - sa) / (sb - sa);
      m.uv.row(loop[ii]) = (1 - f) * m.uv.row(loop[a]) + f * m.uv.row(loop[b]);
    }
  }
  // Tutte embedding of interior nodes: each at the average of its graph-adjacent nodes.
  std::vector<int> nidx(g.nodes.size(), -1);
  int ni = 0;
  for (size_t n = 0; n < g.nodes.size(); ++n)
    if (!g.nodes[n].boundary) nidx[n] = ni++;
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::MatrixX2d B = Eigen::MatrixX2d::Zero(ni, 2);
  std::vector<int> degree(g.nodes.size(), 0);
  for (const auto& e : g.edges)
    if (e.from >= 0 && e.from != e.to) ++degree[e.from], ++degree[e.to];
  for (const auto& e : g.edges) {
    if (e.from < 0 || e.from == e.to) continue;
    for (auto [a, b] : {std::pair{e.from, e.to}, std::pair{e.to, e.from}}) {
      if (nidx[a] < 0) continue;
      const double wgt = 1.0 / degree[a];
      if (nidx[b] >= 0)
        trip.emplace_back(nidx[a], nidx[b], -wgt);
      else
        B.row(nidx[a]) += wgt * m.uv.row(g.nodes[b].vertex);
    }
  }
  for (int i = 0; i < ni; ++i) trip.emplace_back(i, i, 1.0);
  Eigen::SparseMatrix<double> A(ni, ni);
  A.setFromTriplets(trip.begin(), trip.end());
  const Eigen::MatrixX2d X = detail::solve_sparse(A, B, "Tutte embedding");
  for (size_t n = 0; n < g.nodes.size(); ++n)
    if (nidx[n] >= 0) m.uv.row(g.nodes[n].vertex) = X.row(nidx[n]);
  m.graph_unknowns = ni;
  // Vertices inside interior edges on the straight segment between its nodes, by arc length.
  for (const auto& e : g.edges) {
    if (e.on_boundary() || e.from < 0) continue;
    const double len = e.length;
    double acc = 0;
    const Eigen::RowVector2d pa = m.uv.row(e.vertices.front()), pb = m.uv.row(e.vertices.back());
    for (size_t k = 1; k + 1 < e.vertices.size(); ++k) {
      acc += (mesh.V.row(e.vertices[k]) - mesh.V.row(e.vertices[k - 1])).norm();
      const double f = len > 0 ? acc / len : double(k) / (e.vertices.size() - 1);
      m.uv.row(e.vertices[k]) = (1 - f) * pa + f * pb;
    }
  }
  m.seconds_assembly = std::chrono::duration<double>(clock::now() - t0).count();
  t0 = clock::now();
  std::tie(m.regions_solved, m.interior_unknowns) =
      detail::solve_constraint_regions(mesh, t, cg, options.threads, m.uv);
  m.seconds_solve = std::chrono::duration<double>(clock::now() - t0).count();
  m.checks = check_map(mesh, m.uv, &cg);
  return m;
}

}  // namespace gcmap
