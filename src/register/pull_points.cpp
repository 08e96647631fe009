// One-to-one pulls of single vertices of a planar map inside a window around each pull.
#include "gcmap/register/pull_points.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "gcmap/errors.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/mesh/planar_geometry.hpp"

namespace gcmap {

PullPointsResult pull_points(const Eigen::MatrixX3i& F, Eigen::MatrixX2d& h, const std::vector<char>& fixed,
                             const std::vector<PointTarget>& pulls) {
  const auto t0 = std::chrono::steady_clock::now();
  PullPointsResult out;
  const int nv = static_cast<int>(h.rows());
  if (static_cast<int>(fixed.size()) != nv)
    throw InvalidInputError("pull_points: fixed has " + std::to_string(fixed.size()) + " entries for " +
                            std::to_string(nv) + " vertices");
  if (pulls.empty()) return out;
  // Local edge length around each pulled vertex: the window never shrinks below a few triangles.
  std::vector<double> edge(nv, 0.0);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      const double l = (h.row(a) - h.row(b)).norm();
      edge[a] = std::max(edge[a], l), edge[b] = std::max(edge[b], l);
    }
  std::vector<char> held(nv, 1);
  for (const PointTarget& p : pulls) {
    if (p.vertex < 0 || p.vertex >= nv)
      throw InvalidInputError("pull_points: vertex " + std::to_string(p.vertex) + " is out of range");
    if (fixed[p.vertex])
      throw InvalidInputError("pull_points: vertex " + std::to_string(p.vertex) + " is held");
    const Eigen::Vector2d a = h.row(p.vertex).transpose(), b = p.position;
    const double margin = std::max(0.5 * (b - a).norm(), 3 * edge[p.vertex]);
    out.max_distance_before = std::max(out.max_distance_before, (b - a).norm());
    // Distance of each vertex to the segment a–b.
    const Eigen::Vector2d d = b - a;
    const double dd = std::max(d.squaredNorm(), 1e-300);
    for (int v = 0; v < nv; ++v) {
      if (fixed[v]) continue;
      const Eigen::Vector2d x = h.row(v).transpose();
      const double t = std::clamp((x - a).dot(d) / dd, 0.0, 1.0);
      if ((x - (a + t * d)).norm() <= margin) held[v] = 0;
    }
  }
  for (int v = 0; v < nv; ++v) out.free_vertices += held[v] ? 0 : 1;
  // The faces with a free vertex and their vertices: the problem the pull solves (the rest stays as it is).
  std::vector<int> local(nv, -1), global;
  std::vector<Eigen::Vector3i> faces;
  for (int f = 0; f < F.rows(); ++f) {
    if (held[F(f, 0)] && held[F(f, 1)] && held[F(f, 2)]) continue;
    Eigen::Vector3i t;
    for (int k = 0; k < 3; ++k) {
      int& l = local[F(f, k)];
      if (l < 0) l = static_cast<int>(global.size()), global.push_back(F(f, k));
      t[k] = l;
    }
    faces.push_back(t);
  }
  const int n = static_cast<int>(global.size());
  Eigen::MatrixX3i Fl(static_cast<int>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) Fl.row(static_cast<int>(f)) = faces[f].transpose();
  Eigen::MatrixX2d U(n, 2);
  Eigen::MatrixX3d rest = Eigen::MatrixX3d::Zero(n, 3);
  std::vector<char> fl(n);
  for (int i = 0; i < n; ++i) {
    U.row(i) = h.row(global[i]);
    rest.row(i).head<2>() = h.row(global[i]);
    fl[i] = held[global[i]];
  }
  // Flip-free steps need a one-to-one start: where h already folds in the window (a registration the
  // caller will refuse), nothing is moved.
  for (int f = 0; f < Fl.rows(); ++f) {
    if (face_signed_area2(Fl, U, f) <= 0) {
      out.folded_start = true;
      out.max_distance_after = out.max_distance_before;
      return out;
    }
  }
  std::vector<PointTarget> goals;
  for (const PointTarget& p : pulls) goals.push_back({local[p.vertex], p.position});
  // The floor the registration's checks apply (planar_map.hpp), from the whole map's median face (areas
  // doubled on both sides of the comparison).
  std::vector<double> area(static_cast<size_t>(F.rows()));
  for (int f = 0; f < F.rows(); ++f) area[f] = face_signed_area2(F, h, f);
  std::nth_element(area.begin(), area.begin() + static_cast<std::ptrdiff_t>(area.size() / 2), area.end());
  const double floor = 10 * kFaceAreaFloorOfMedian * area[area.size() / 2];  // 10: clear of it
  // A pull strong enough to reach its goal can crush the faces ahead of it below that floor; then a weaker
  // one (fewer stages of the growing weight) stops short instead, and failing that nothing moves.
  for (int stages : {10, 6, 3}) {
    InjectiveAttractOptions ao;
    ao.renew_rest = true;  // far pulls: the deformation accumulates stage by stage
    ao.max_stages = stages;
    const InjectiveAttractResult r = injective_attract(rest, Fl, U, fl, goals, ao);
    out.iterations += r.iterations;
    bool crushed = false;
    for (int f = 0; f < Fl.rows() && !crushed; ++f) crushed = face_signed_area2(Fl, r.uv, f) <= floor;
    if (crushed) {
      out.weakened = true;
      continue;
    }
    for (int i = 0; i < n; ++i) h.row(global[i]) = r.uv.row(i);
    out.max_distance_after = r.max_distance_after;
    out.stages = stages;
    break;
  }
  if (out.stages == 0) out.max_distance_after = out.max_distance_before;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace gcmap
