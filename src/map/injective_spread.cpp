// Injective spreading of a planar map: SLIM proxy solves of the symmetric Dirichlet energy with a flip-free
// line search and a progressive reference (see the header); the group solver is spread_group_solver.hpp.
#include "gcmap/map/injective_spread.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/planar_geometry.hpp"
#include "median_face_area.hpp"
#include "spread_group_solver.hpp"

namespace gcmap {

namespace {

using namespace detail::spread;

}  // namespace

namespace detail {

double median_face_area(const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& uv) {
  const int nf = static_cast<int>(F.rows());
  if (nf == 0) return 0;
  std::vector<double> a(nf);
  for (int f = 0; f < nf; ++f) {
    const Vec2 p0 = uv.row(F(f, 0)), p1 = uv.row(F(f, 1)), p2 = uv.row(F(f, 2));
    a[f] = 0.5 * cross2(p1 - p0, p2 - p0);
  }
  std::nth_element(a.begin(), a.begin() + nf / 2, a.end());
  return a[nf / 2];
}

}  // namespace detail

namespace {

// Smallest face area over `median`, nonpositive faces, mean |log area ratio| of a group.
void group_figures(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& uv,
                   const std::vector<int>& faces, double median, double& min_ratio, int& nonpositive,
                   double& mean_log) {
  double a2sum = 0, a3sum = 0, amin = std::numeric_limits<double>::infinity();
  nonpositive = 0;
  std::vector<double> a2(faces.size()), a3(faces.size());
  for (size_t i = 0; i < faces.size(); ++i) {
    const int f = faces[i];
    const Vec2 p0 = uv.row(F(f, 0)), p1 = uv.row(F(f, 1)), p2 = uv.row(F(f, 2));
    a2[i] = 0.5 * cross2(p1 - p0, p2 - p0);
    const Eigen::Vector3d q0 = V.row(F(f, 0)), q1 = V.row(F(f, 1)), q2 = V.row(F(f, 2));
    a3[i] = 0.5 * (q1 - q0).cross(q2 - q0).norm();
    a2sum += a2[i], a3sum += a3[i];
    amin = std::min(amin, a2[i]);
    nonpositive += !(a2[i] > 0);
  }
  min_ratio = median > 0 ? std::max(0.0, amin) / median : 0.0;
  double s = 0;
  int c = 0;
  for (size_t i = 0; i < faces.size(); ++i)
    if (a2[i] > 0 && a3[i] > 0 && a2sum > 0 && a3sum > 0)
      s += std::fabs(std::log((a2[i] / a2sum) / (a3[i] / a3sum))), ++c;
  mean_log = c ? s / c : 0;
}

}  // namespace

InjectiveSpreadResult injective_spread(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                                       const Eigen::MatrixX2d& uv, const std::vector<char>& fixed,
                                       const Eigen::VectorXi& face_group, const InjectiveSpreadOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const int nv = static_cast<int>(V.rows()), nf = static_cast<int>(F.rows());
  if (uv.rows() != nv || static_cast<int>(fixed.size()) != nv ||
      (face_group.size() != 0 && face_group.size() != nf))
    throw InvalidInputError("injective_spread: " + std::to_string(nv) + " vertices but " +
                            std::to_string(uv.rows()) + " map rows, " + std::to_string(fixed.size()) +
                            " fixed flags and " + std::to_string(face_group.size()) + " face groups for " +
                            std::to_string(nf) + " faces");
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= nv))
    throw InvalidInputError("injective_spread: a face index is outside the " + std::to_string(nv) +
                            " vertices");
  InjectiveSpreadResult res;
  res.uv = uv;
  auto group_of = [&](int f) { return face_group.size() ? face_group[f] : 0; };
  int ngroups = 0;
  for (int f = 0; f < nf; ++f) ngroups = std::max(ngroups, group_of(f) + 1);
  // Vertex group: the common group of its faces, −2 when they differ, −1 when none.
  std::vector<int> vgroup(nv, -1);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      int& vg = vgroup[F(f, k)];
      const int g = group_of(f);
      if (vg == -1)
        vg = g;
      else if (vg != g)
        vg = -2;
    }
  std::vector<Group> groups(ngroups);
  std::vector<int> local(nv, -1);
  for (int f = 0; f < nf; ++f)
    if (group_of(f) >= 0) groups[group_of(f)].faces.push_back(f);
  for (int v = 0; v < nv; ++v)
    if (!fixed[v] && vgroup[v] >= 0) {
      local[v] = static_cast<int>(groups[vgroup[v]].free.size());
      groups[vgroup[v]].free.push_back(v);
    }
  const double median_before = median_face_area(F, uv);
  std::vector<int> order;
  for (int g = 0; g < ngroups; ++g)
    if (!groups[g].free.empty()) order.push_back(g);
  res.groups.resize(order.size());
  for (size_t i = 0; i < order.size(); ++i) {
    GroupSpread& r = res.groups[i];
    const Group& g = groups[order[i]];
    r.group = order[i];
    r.faces = static_cast<int>(g.faces.size());
    r.free_vertices = static_cast<int>(g.free.size());
    group_figures(V, F, uv, g.faces, median_before, r.min_area_over_median_before, r.flipped_before,
                  r.mean_log_area_before);
  }
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    for (size_t i = next++; i < order.size(); i = next++) {
      GroupSpread& r = res.groups[i];
      const Group& g = groups[order[i]];
      try {
        if (r.flipped_before == 0 && o.trigger_area_ratio > 0 &&
            r.min_area_over_median_before >= o.trigger_area_ratio)
          continue;
        GroupSolver s(V, F, g, local, o, res.uv);
        if (r.flipped_before > 0) {
          if (!o.untangle) {
            r.valid = false;
            continue;
          }
          s.tutte();
          r.untangled = true;
          if (s.count_nonpositive() > 0) {
            for (int v : g.free) res.uv.row(v) = uv.row(v);
            r.valid = false;
            continue;
          }
        }
        s.run(r, median_before);
        r.spread = true;
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  const int hw = o.threads > 0 ? o.threads : static_cast<int>(std::thread::hardware_concurrency());
  const int nthreads = std::max(1, std::min(hw, static_cast<int>(order.size())));
  std::vector<std::thread> pool;
  for (int i = 1; i < nthreads; ++i) pool.emplace_back(work);
  work();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
  const double median_after = median_face_area(F, res.uv);
  for (size_t i = 0; i < order.size(); ++i) {
    GroupSpread& r = res.groups[i];
    group_figures(V, F, res.uv, groups[order[i]].faces, median_after, r.min_area_over_median_after,
                  r.flipped_after, r.mean_log_area_after);
    res.groups_spread += r.spread;
    res.groups_untangled += r.untangled;
    res.groups_failed += !r.valid;
    res.flipped_before += r.flipped_before;
    res.flipped_after += r.flipped_after;
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

InjectiveAttractResult injective_attract(const Eigen::MatrixX3d& R, const Eigen::MatrixX3i& F,
                                         const Eigen::MatrixX2d& uv, const std::vector<char>& fixed,
                                         const std::vector<PointTarget>& targets,
                                         const InjectiveAttractOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const int nv = static_cast<int>(R.rows()), nf = static_cast<int>(F.rows());
  if (uv.rows() != nv || static_cast<int>(fixed.size()) != nv)
    throw InvalidInputError("injective_attract: " + std::to_string(nv) + " vertices but " +
                            std::to_string(uv.rows()) + " map rows and " + std::to_string(fixed.size()) +
                            " fixed flags");
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= nv))
    throw InvalidInputError("injective_attract: a face index is outside the " + std::to_string(nv) +
                            " vertices");
  InjectiveAttractResult res;
  res.uv = uv;
  Group g;
  std::vector<int> local(nv, -1);
  for (int f = 0; f < nf; ++f) g.faces.push_back(f);
  for (int v = 0; v < nv; ++v)
    if (!fixed[v]) local[v] = static_cast<int>(g.free.size()), g.free.push_back(v);
  std::vector<std::pair<int, Vec2>> pull;
  for (const PointTarget& t : targets) {
    if (t.vertex < 0 || t.vertex >= nv)
      throw InvalidInputError("injective_attract: target vertex " + std::to_string(t.vertex) +
                              " is outside the " + std::to_string(nv) + " vertices");
    if (fixed[t.vertex])
      throw InvalidInputError("injective_attract: target vertex " + std::to_string(t.vertex) +
                              " is held fixed");
    pull.push_back({local[t.vertex], t.position});
  }
  const auto farthest = [&](const Eigen::MatrixX2d& P) {
    double d = 0;
    for (const PointTarget& t : targets) d = std::max(d, (P.row(t.vertex).transpose() - t.position).norm());
    return d;
  };
  res.max_distance_before = res.max_distance_after = farthest(uv);
  InjectiveSpreadOptions so;
  so.reference_ratio_bound = o.reference_ratio_bound;
  Eigen::MatrixX3d rest = R;  // renewed from the map between stages when o.renew_rest
  GroupSolver s(rest, F, g, local, so, res.uv);
  if (s.count_nonpositive() > 0)
    throw InvalidInputError("injective_attract: the start map has " + std::to_string(s.count_nonpositive()) +
                            " faces of non-positive area (it must be one-to-one)");
  if (targets.empty() || g.free.empty()) return res;
  s.setup_rest();
  const double area = s.total_area(), reach = o.tolerance * std::sqrt(std::max(area, 1e-300));
  double w = o.first_weight * area;
  for (int stage = 0; stage < o.max_stages && res.max_distance_after > reach; ++stage, w *= o.weight_growth) {
    if (o.renew_rest && stage > 0) {
      rest.leftCols<2>() = res.uv;
      rest.col(2).setZero();
      s.setup_rest();
    }
    s.renew_references();
    s.set_pull(pull, w);
    double e = s.energy(res.uv);
    if (!std::isfinite(e)) break;
    for (int it = 0; it < o.stage_iterations; ++it) {
      ++res.iterations;
      if (s.iterate(e) < 1e-6) break;
    }
    res.max_distance_after = farthest(res.uv);
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace gcmap
