#include "gcmap/cohort/stats/smooth_fwhm.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "gcmap/errors.hpp"

namespace gcmap::stats {

namespace {

struct Weighted {
  std::vector<int> start, nbr;
  std::vector<double> w;
  Eigen::VectorXd mass;
};

// Clamped cotangent weights (½(cot α + cot β) per edge, negative halves set to 0) and barycentric masses.
Weighted cotangent_graph(const Mesh& m) {
  const int V = m.num_vertices();
  std::map<std::pair<int, int>, double> edge;
  Weighted g;
  g.mass = Eigen::VectorXd::Zero(V);
  for (int f = 0; f < m.num_faces(); ++f) {
    const int i[3] = {m.F(f, 0), m.F(f, 1), m.F(f, 2)};
    for (int k = 0; k < 3; ++k)
      if (i[k] < 0 || i[k] >= V)
        throw InvalidInputError("smoothing: face " + std::to_string(f) + " names a vertex outside 0.." +
                                std::to_string(V - 1));
    const Eigen::Vector3d p[3] = {m.V.row(i[0]), m.V.row(i[1]), m.V.row(i[2])};
    const double area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
    for (int k = 0; k < 3; ++k) g.mass(i[k]) += area / 3;
    for (int k = 0; k < 3; ++k) {
      // The angle at corner k faces the edge (k+1, k+2).
      const Eigen::Vector3d a = p[(k + 1) % 3] - p[k], b = p[(k + 2) % 3] - p[k];
      const double s = a.cross(b).norm();
      const double cot = s > 0 ? a.dot(b) / s : 0.0;
      int u = i[(k + 1) % 3], v = i[(k + 2) % 3];
      if (u > v) std::swap(u, v);
      edge[{u, v}] += 0.5 * std::max(0.0, cot);
    }
  }
  g.start.assign(static_cast<size_t>(V) + 1, 0);
  for (const auto& [e, w] : edge)
    ++g.start[static_cast<size_t>(e.first) + 1], ++g.start[static_cast<size_t>(e.second) + 1];
  for (size_t k = 1; k < g.start.size(); ++k) g.start[k] += g.start[k - 1];
  g.nbr.resize(static_cast<size_t>(g.start.back()));
  g.w.resize(g.nbr.size());
  std::vector<int> fill(g.start.begin(), g.start.end() - 1);
  for (const auto& [e, w] : edge) {
    const auto a = static_cast<size_t>(fill[static_cast<size_t>(e.first)]++),
               b = static_cast<size_t>(fill[static_cast<size_t>(e.second)]++);
    g.nbr[a] = e.second, g.w[a] = w;
    g.nbr[b] = e.first, g.w[b] = w;
  }
  return g;
}

}  // namespace

SmoothResult smooth_fwhm(const Mesh& mesh, const Eigen::MatrixXd& values, const SmoothOptions& o) {
  const int V = mesh.num_vertices();
  if (values.rows() != V)
    throw InvalidInputError("smoothing: " + std::to_string(values.rows()) + " values per map for " +
                            std::to_string(V) + " vertices");
  if (!std::isfinite(o.fwhm) || o.fwhm < 0)
    throw InvalidInputError("smoothing: the FWHM must be a finite width >= 0 mm, not " +
                            std::to_string(o.fwhm));
  SmoothResult r;
  r.values = values;
  if (o.fwhm == 0 || V == 0) return r;
  const double diag = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm();
  if (!(o.fwhm <= diag))
    throw InvalidInputError("smoothing: a FWHM of " + std::to_string(o.fwhm) +
                            " mm is wider than the template (bounding-box diagonal " + std::to_string(diag) +
                            " mm)");
  const Weighted g = cotangent_graph(mesh);
  double rate = 0;  // the largest Σ_j w_ij / m_i: explicit steps are stable (and averaging) for dt ≤ 1 / rate
  for (int v = 0; v < V; ++v) {
    double s = 0;
    for (int e = g.start[static_cast<size_t>(v)]; e < g.start[static_cast<size_t>(v) + 1]; ++e)
      s += g.w[static_cast<size_t>(e)];
    if (g.mass(v) > 0) rate = std::max(rate, s / g.mass(v));
  }
  r.time = o.fwhm * o.fwhm / (16 * std::log(2.0));
  if (rate <= 0) return r;
  const double steps = std::ceil(r.time * rate / 0.5);
  if (steps > o.max_steps)
    throw InvalidInputError("smoothing: a FWHM of " + std::to_string(o.fwhm) + " mm needs " +
                            std::to_string(static_cast<long long>(steps)) +
                            " diffusion steps on this template (at most " + std::to_string(o.max_steps) +
                            ")");
  r.steps = static_cast<int>(steps);
  const double dt = r.time / r.steps;
  Eigen::MatrixXd next(values.rows(), values.cols());
  for (int it = 0; it < r.steps; ++it) {
    for (Eigen::Index c = 0; c < values.cols(); ++c)
      for (int v = 0; v < V; ++v) {
        const double x = r.values(v, c);
        if (!std::isfinite(x) || !(g.mass(v) > 0)) {
          next(v, c) = x;
          continue;
        }
        double flow = 0;
        for (int e = g.start[static_cast<size_t>(v)]; e < g.start[static_cast<size_t>(v) + 1]; ++e) {
          const double y = r.values(g.nbr[static_cast<size_t>(e)], c);
          if (std::isfinite(y)) flow += g.w[static_cast<size_t>(e)] * (y - x);
        }
        next(v, c) = x + dt * flow / g.mass(v);
      }
    r.values.swap(next);
  }
  return r;
}

}  // namespace gcmap::stats
