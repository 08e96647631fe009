// The part of a target surface a source patch maps onto: landmark cells by geodesic (edge-path) distance, the
// source's reach per cell carried to the target.
#include "gcmap/morph/target_region.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <utility>

#include "gcmap/errors.hpp"

namespace gcmap::morph {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Edges {
  std::vector<std::vector<std::pair<int, double>>> adj;  // per vertex: (neighbour, length)
  std::vector<char> boundary;                            // per vertex: on an edge with one face
};

Edges edges_of(const Mesh& m) {
  std::vector<std::pair<int, int>> e;
  e.reserve(3 * static_cast<size_t>(m.num_faces()));
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      e.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(e.begin(), e.end());
  Edges out;
  out.adj.resize(m.num_vertices());
  out.boundary.assign(m.num_vertices(), 0);
  for (size_t i = 0; i < e.size();) {
    size_t j = i;
    while (j < e.size() && e[j] == e[i]) ++j;
    const auto [a, b] = e[i];
    const double len = (m.V.row(a) - m.V.row(b)).norm();
    out.adj[a].emplace_back(b, len), out.adj[b].emplace_back(a, len);
    if (j - i == 1) out.boundary[a] = out.boundary[b] = 1;
    i = j;
  }
  return out;
}

// Per landmark the nearest vertex of the mesh (Euclidean).
std::vector<int> nearest_vertices(const Mesh& m, const Eigen::MatrixX3d& l) {
  std::vector<int> out(l.rows());
  for (Eigen::Index i = 0; i < l.rows(); ++i) {
    Eigen::Index best = 0;
    (m.V.rowwise() - l.row(i)).rowwise().squaredNorm().minCoeff(&best);
    out[i] = static_cast<int>(best);
  }
  return out;
}

// Multi-source Dijkstra: per vertex the distance to its nearest seed and that seed's index.
void cells(const Edges& g, const std::vector<int>& seeds, std::vector<double>& dist,
           std::vector<int>& owner) {
  const size_t n = g.adj.size();
  dist.assign(n, kInf);
  owner.assign(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  for (size_t i = 0; i < seeds.size(); ++i)
    if (dist[seeds[i]] > 0)
      dist[seeds[i]] = 0, owner[seeds[i]] = static_cast<int>(i), q.emplace(0.0, seeds[i]);
  while (!q.empty()) {
    const auto [d, v] = q.top();
    q.pop();
    if (d > dist[v]) continue;
    for (const auto& [w, len] : g.adj[v])
      if (d + len < dist[w]) dist[w] = d + len, owner[w] = owner[v], q.emplace(d + len, w);
  }
}

// The vertices inside the landmarks' convex hull on the surface: those whose projection onto the landmarks'
// best plane lies inside the hull of the projected landmarks, reached from the landmarks' nearest vertices
// through such vertices only (so that the back of a head, which projects inside too, is not), and the
// landmarks' nearest vertices themselves.
std::vector<int> hull_inside(const Mesh& m, const Edges& g, const Eigen::MatrixX3d& l,
                             const std::vector<int>& seeds) {
  const Eigen::RowVector3d mean = l.colwise().mean();
  const Eigen::MatrixX3d c = l.rowwise() - mean;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(c.transpose() * c);
  const Eigen::Vector3d e0 = pca.eigenvectors().col(2), e1 = pca.eigenvectors().col(1);
  const auto project = [&](const Eigen::RowVector3d& x) {
    const Eigen::Vector3d d = (x - mean).transpose();
    return Eigen::Vector2d(d.dot(e0), d.dot(e1));
  };
  std::vector<Eigen::Vector2d> p;
  for (Eigen::Index i = 0; i < l.rows(); ++i) p.push_back(project(l.row(i)));
  std::sort(p.begin(), p.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * p.size());  // Andrew's monotone chain, counter-clockwise
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k > 1 ? k - 1 : k);
  const auto inside = [&](const Eigen::Vector2d& x) {
    if (hull.size() < 3) return false;
    for (size_t i = 0; i < hull.size(); ++i)
      if (cross(hull[i], hull[(i + 1) % hull.size()], x) < 0) return false;
    return true;
  };
  std::vector<char> in(m.num_vertices()), seen(m.num_vertices(), 0);
  for (int v = 0; v < m.num_vertices(); ++v) in[v] = inside(project(m.V.row(v)));
  std::vector<int> out, stack;
  for (int s : seeds)
    if (!seen[s]) seen[s] = 1, stack.push_back(s);
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    out.push_back(v);
    for (const auto& nb : g.adj[v])
      if (!seen[nb.first] && in[nb.first]) seen[nb.first] = 1, stack.push_back(nb.first);
  }
  return out;
}

double median_of(std::vector<double> d) {
  if (d.empty()) return -1;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

double median_boundary_distance(const Edges& g, const std::vector<double>& dist) {
  std::vector<double> d;
  for (size_t v = 0; v < dist.size(); ++v)
    if (g.boundary[v] && std::isfinite(dist[v])) d.push_back(dist[v]);
  return median_of(std::move(d));
}

int find(std::vector<int>& p, int x) {
  while (p[x] != x) x = p[x] = p[p[x]];
  return x;
}

}  // namespace
void TargetRegionOptions::validate() const {
  if (!(margin >= 0) || !std::isfinite(margin))
    throw InvalidInputError(
        "the target region margin must be a finite number ≥ 0 (a fraction of the landmark spread)");
  if (!(auto_ratio >= 1) || !std::isfinite(auto_ratio))
    throw InvalidInputError("the target region's automatic ratio must be a finite number ≥ 1");
}

TargetRegion restrict_target_region(const Mesh& source, const Eigen::MatrixX3d& source_landmarks,
                                    const Mesh& target, const Eigen::MatrixX3d& target_landmarks,
                                    const std::string& target_name, const TargetRegionOptions& o) {
  o.validate();
  using Mode = TargetRegionOptions::Mode;
  TargetRegion out;
  out.mode = o.mode == Mode::Automatic ? "automatic"
             : o.mode == Mode::Always  ? "always"
             : o.mode == Mode::Given   ? "given"
                                       : "none";
  const auto whole = [&] {
    out.mesh = target;
    out.vertex_of.resize(target.num_vertices());
    std::iota(out.vertex_of.begin(), out.vertex_of.end(), 0);
    out.face_of.resize(target.num_faces());
    std::iota(out.face_of.begin(), out.face_of.end(), 0);
    return out;
  };
  if (o.mode == Mode::None) {
    out.reason = "not asked for";
    return whole();
  }
  const int nt = target.num_vertices();
  const Edges gt = edges_of(target);
  const std::vector<int> seeds_t = nearest_vertices(target, target_landmarks);
  std::vector<char> keep(nt, 0);
  if (o.mode == Mode::Given) {
    if (static_cast<int>(o.mask.size()) != nt)
      throw InvalidInputError(o.mask_name + " has " + std::to_string(o.mask.size()) + " values, " +
                              target_name + " has " + std::to_string(nt) +
                              " vertices; give one value per vertex (non-zero: kept)");
    for (int v = 0; v < nt; ++v) keep[v] = o.mask[v] != 0;
    out.reason = "given by " + o.mask_name;
  } else {
    const Edges gs = edges_of(source);
    const std::vector<int> seeds_s = nearest_vertices(source, source_landmarks);
    std::vector<double> ds, dt, hs, ht;  // distances to the nearest landmark and to the hull's inside
    std::vector<int> os, ot, ignore;
    cells(gs, seeds_s, ds, os);
    cells(gt, seeds_t, dt, ot);
    cells(gs, hull_inside(source, gs, source_landmarks, seeds_s), hs, ignore);
    cells(gt, hull_inside(target, gt, target_landmarks, seeds_t), ht, ignore);
    const Eigen::MatrixX3d c = source_landmarks.rowwise() - source_landmarks.colwise().mean();
    out.spread = std::sqrt(c.squaredNorm() / std::max<Eigen::Index>(1, c.rows()));
    out.source_boundary_distance = median_boundary_distance(gs, hs);
    out.target_boundary_distance = median_boundary_distance(gt, ht);
    if (o.mode == Mode::Automatic) {
      if (out.target_boundary_distance < 0) {
        out.reason = target_name + " has no boundary (a closed surface)";
      } else if (out.target_boundary_distance > o.auto_ratio * std::max(out.source_boundary_distance, 0.0)) {
        out.reason =
            "the target's boundary lies " +
            std::to_string(out.target_boundary_distance / std::max(out.source_boundary_distance, 1e-300)) +
            " times as far from its landmarks' hull as the source's";
      } else {
        out.reason = "the two boundaries lie alike around their landmarks";
        return whole();
      }
    } else {
      out.reason = "asked for";
    }
    // Per landmark cell the source's reach beyond the hull: the median over its boundary vertices.
    const size_t L = static_cast<size_t>(source_landmarks.rows());
    std::vector<std::vector<double>> per(L);
    for (int v = 0; v < source.num_vertices(); ++v)
      if (gs.boundary[v] && os[v] >= 0 && std::isfinite(hs[v])) per[os[v]].push_back(hs[v]);
    const double all = out.source_boundary_distance < 0 ? kInf : out.source_boundary_distance;
    std::vector<double> reach(L);
    for (size_t i = 0; i < L; ++i) reach[i] = per[i].empty() ? all : median_of(per[i]);
    const double extra = o.margin * out.spread;
    for (int v = 0; v < nt; ++v) keep[v] = ot[v] >= 0 && ht[v] <= reach[ot[v]] + extra;
  }
  // Faces with three kept corners; the edge-connected piece holding the most landmarks.
  std::vector<int> faces;
  for (int f = 0; f < target.num_faces(); ++f)
    if (keep[target.F(f, 0)] && keep[target.F(f, 1)] && keep[target.F(f, 2)]) faces.push_back(f);
  std::vector<int> parent(faces.size());
  std::iota(parent.begin(), parent.end(), 0);
  {
    std::vector<std::pair<std::pair<int, int>, int>> e;
    for (size_t i = 0; i < faces.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const int a = target.F(faces[i], k), b = target.F(faces[i], (k + 1) % 3);
        e.push_back({{std::min(a, b), std::max(a, b)}, static_cast<int>(i)});
      }
    std::sort(e.begin(), e.end());
    for (size_t i = 1; i < e.size(); ++i)
      if (e[i].first == e[i - 1].first) parent[find(parent, e[i].second)] = find(parent, e[i - 1].second);
  }
  std::vector<int> vertex_piece(nt, -1);
  for (size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) vertex_piece[target.F(faces[i], k)] = find(parent, static_cast<int>(i));
  std::vector<int> count(faces.size(), 0);
  for (int s : seeds_t)
    if (vertex_piece[s] >= 0) ++count[vertex_piece[s]];
  const int best =
      faces.empty() ? -1 : static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
  if (best < 0 || count[best] < 3)
    throw InvalidInputError(
        target_name + ": the target region (" + out.reason + ") holds " +
        std::to_string(best < 0 ? 0 : count[best]) +
        " of the landmarks in one piece; a face graph needs at least 3" +
        (o.mode == Mode::Given ? "; check the mask" : "; try a larger margin or --target-region none"));
  std::vector<int> index(nt, -1);
  for (size_t i = 0; i < faces.size(); ++i) {
    if (find(parent, static_cast<int>(i)) != best) continue;
    for (int k = 0; k < 3; ++k) {
      int& x = index[target.F(faces[i], k)];
      if (x < 0) x = static_cast<int>(out.vertex_of.size()), out.vertex_of.push_back(target.F(faces[i], k));
    }
    out.face_of.push_back(faces[i]);
  }
  out.mesh.V.resize(static_cast<Eigen::Index>(out.vertex_of.size()), 3);
  for (size_t v = 0; v < out.vertex_of.size(); ++v) out.mesh.V.row(v) = target.V.row(out.vertex_of[v]);
  out.mesh.F.resize(static_cast<Eigen::Index>(out.face_of.size()), 3);
  for (size_t f = 0; f < out.face_of.size(); ++f)
    for (int k = 0; k < 3; ++k) out.mesh.F(f, k) = index[target.F(out.face_of[f], k)];
  out.restricted = out.face_of.size() < static_cast<size_t>(target.num_faces());
  return out;
}

}  // namespace gcmap::morph
