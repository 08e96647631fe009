#pragma once
// Internal to the map stage: the solver of one group of the injective spread (injective_spread.cpp) — its
// faces and free vertices, Tutte start, rest frames with a progressive reference, SLIM proxy solves of the
// symmetric Dirichlet energy with a flip-free line search (the step bound of Smith & Schaefer 2015), the
// neighbourhood of crowded faces (auto) or the whole group, and the pull of injective_attract.
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "gcmap/errors.hpp"
#include "gcmap/map/injective_spread.hpp"
#include "gcmap/mesh/planar_geometry.hpp"
#include "median_face_area.hpp"

namespace gcmap::detail::spread {

using Mat2 = Eigen::Matrix2d;
using Vec2 = Eigen::Vector2d;
using detail::median_face_area;

// Smallest positive root of a t² + b t + c (c > 0: the face's doubled signed area now), or +∞.
inline double smallest_positive_root(double a, double b, double c) {
  const double inf = std::numeric_limits<double>::infinity();
  const double scale = std::max({std::fabs(a), std::fabs(b), std::fabs(c)});
  if (scale == 0) return inf;
  if (std::fabs(a) <= 1e-14 * scale) return b < 0 ? -c / b : inf;
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return inf;
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  double r1 = q / a, r2 = q != 0 ? c / q : inf;
  if (r1 > r2) std::swap(r1, r2);
  if (r1 > 0) return r1;
  if (r2 > 0) return r2;
  return inf;
}

// One group's problem: its faces, free vertices (local index), rest frames.
struct Group {
  std::vector<int> faces;
  std::vector<int> free;  // global vertex ids of the free vertices
};

class GroupSolver {
 public:
  GroupSolver(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const Group& g,
              const std::vector<int>& local, const InjectiveSpreadOptions& o, Eigen::MatrixX2d& uv)
      : V_(V), F_(F), g_(g), local_(local), o_(o), uv_(uv) {}

  // Doubled signed planar area of face f.
  double det2(int f) const {
    const Vec2 p0 = uv_.row(F_(f, 0)), p1 = uv_.row(F_(f, 1)), p2 = uv_.row(F_(f, 2));
    return cross2(p1 - p0, p2 - p0);
  }

  int count_nonpositive() const {
    int n = 0;
    for (int f : g_.faces) n += !(det2(f) > 0);
    return n;
  }

  // Tutte (uniform) weights over the group's edges, fixed vertices held.
  void tutte() {
    const int n = static_cast<int>(g_.free.size());
    std::vector<Eigen::Triplet<double>> trip;
    Eigen::MatrixX2d B = Eigen::MatrixX2d::Zero(n, 2);
    for (int f : g_.faces)
      for (int k = 0; k < 3; ++k) {
        // each interior edge is seen from both faces: weight ½ per face side
        const int a = F_(f, k), b = F_(f, (k + 1) % 3);
        for (auto [x, y] : {std::pair<int, int>{a, b}, std::pair<int, int>{b, a}}) {
          const int i = local_[x];
          if (i < 0) continue;
          trip.emplace_back(i, i, 0.5);
          if (local_[y] >= 0)
            trip.emplace_back(i, local_[y], -0.5);
          else
            B.row(i) += 0.5 * uv_.row(y);
        }
      }
    Eigen::SparseMatrix<double> A(n, n);
    A.setFromTriplets(trip.begin(), trip.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
    if (solver.info() != Eigen::Success) throw SolverError("injective spread: the Tutte system is singular");
    const Eigen::MatrixX2d X = solver.solve(B);
    for (int i = 0; i < n; ++i) uv_.row(g_.free[i]) = X.row(i);
  }

  void setup_rest() {
    const int m = static_cast<int>(g_.faces.size());
    rest_.resize(m);
    area_.resize(m);
    double a3 = 0, a2 = 0;
    for (int i = 0; i < m; ++i) {
      const int f = g_.faces[i];
      const Eigen::Vector3d q0 = V_.row(F_(f, 0)), q1 = V_.row(F_(f, 1)), q2 = V_.row(F_(f, 2));
      const Eigen::Vector3d e1 = q1 - q0, e2 = q2 - q0;
      const double l1 = e1.norm();
      const Eigen::Vector3d x = l1 > 0 ? Eigen::Vector3d(e1 / l1) : Eigen::Vector3d::UnitX();
      Mat2 X;
      X << l1, e2.dot(x), 0, e1.cross(e2).norm() / std::max(l1, 1e-300);
      rest_[i] = X;
      a3 += 0.5 * X.determinant();
      a2 += 0.5 * det2(f);
    }
    // A 3D face of zero area has no shape: give it an equilateral one of the mean size.
    const double mean3 = a3 / std::max(1, m);
    for (int i = 0; i < m; ++i)
      if (!(rest_[i].determinant() > 1e-12 * mean3)) {
        const double s = std::sqrt(4 * mean3 / std::sqrt(3.0));
        rest_[i] << s, 0.5 * s, 0, 0.5 * std::sqrt(3.0) * s;
        a3 += 0.5 * rest_[i].determinant();
      }
    const double scale = a3 > 0 && a2 > 0 ? std::sqrt(a2 / a3) : 1.0;
    for (int i = 0; i < m; ++i) {
      rest_[i] *= scale;
      area_[i] = 0.5 * rest_[i].determinant();
    }
    if (active_faces_.empty()) activate_all();
  }

  // References for the next stage: the rest triangle rescaled so that current / reference area ∈ [1/b, b].
  // Returns whether any face needed it.
  bool renew_references() {
    const int m = static_cast<int>(g_.faces.size());
    ref_inv_.resize(m);
    bool clamped = false;
    const double b = o_.reference_ratio_bound;
    for (int i = 0; i < m; ++i) {
      const double cur = 0.5 * det2(g_.faces[i]);
      const double ratio = cur / area_[i];
      double c = 1;
      if (ratio < 1 / b)
        c = std::sqrt(ratio * b), clamped = true;
      else if (ratio > b)
        c = std::sqrt(ratio / b), clamped = true;
      ref_inv_[i] = (rest_[i] * c).inverse();
    }
    return clamped;
  }

  // Every free vertex of the group is solved for.
  void activate_all() {
    const int n = static_cast<int>(g_.free.size()), m = static_cast<int>(g_.faces.size());
    unknown_.resize(n);
    for (int i = 0; i < n; ++i) unknown_[i] = i;
    active_ = g_.free;
    active_faces_.resize(m);
    for (int i = 0; i < m; ++i) active_faces_[i] = i;
    pattern_ready_ = false;
  }

  // Only the free vertices within o_.active_rings rings of a crowded face (area below o_.active_area_ratio
  // of its rest area) are solved for this stage, the rest held; the whole group when there is no crowded
  // face or the neighbourhood holds most of the group's free vertices.
  void activate_crowded() {
    const int n = static_cast<int>(g_.free.size()), m = static_cast<int>(g_.faces.size());
    if (vertex_faces_start_.empty()) {  // the group's free vertex → faces adjacency, built once
      vertex_faces_start_.assign(n + 1, 0);
      for (int f : g_.faces)
        for (int k = 0; k < 3; ++k)
          if (local_[F_(f, k)] >= 0) ++vertex_faces_start_[local_[F_(f, k)] + 1];
      for (int i = 0; i < n; ++i) vertex_faces_start_[i + 1] += vertex_faces_start_[i];
      vertex_faces_.resize(vertex_faces_start_[n]);
      std::vector<int> fill(vertex_faces_start_.begin(), vertex_faces_start_.end() - 1);
      for (int i = 0; i < m; ++i)
        for (int k = 0; k < 3; ++k)
          if (local_[F_(g_.faces[i], k)] >= 0) vertex_faces_[fill[local_[F_(g_.faces[i], k)]]++] = i;
    }
    std::vector<char> in(n, 0);
    std::vector<int> front;
    for (int i = 0; i < m; ++i)
      if (0.5 * det2(g_.faces[i]) < o_.active_area_ratio * area_[i])
        for (int k = 0; k < 3; ++k) {
          const int l = local_[F_(g_.faces[i], k)];
          if (l >= 0 && !in[l]) in[l] = 1, front.push_back(l);
        }
    for (int ring = 0; ring < o_.active_rings && !front.empty(); ++ring) {
      std::vector<int> next;
      for (int l : front)
        for (int j = vertex_faces_start_[l]; j < vertex_faces_start_[l + 1]; ++j)
          for (int k = 0; k < 3; ++k) {
            const int q = local_[F_(g_.faces[vertex_faces_[j]], k)];
            if (q >= 0 && !in[q]) in[q] = 1, next.push_back(q);
          }
      front.swap(next);
    }
    const int count = static_cast<int>(std::count(in.begin(), in.end(), 1));
    if (count == 0 || 2 * count > n) {
      if (static_cast<int>(active_.size()) != n) activate_all();
      return;
    }
    std::vector<int> active;
    for (int i = 0; i < n; ++i)
      if (in[i]) active.push_back(g_.free[i]);
    if (active == active_) return;  // as the last stage: its pattern and symbolic factorisation hold
    active_.swap(active);
    unknown_.assign(n, -1);
    for (int i = 0, u = 0; i < n; ++i)
      if (in[i]) unknown_[i] = u++;
    active_faces_.clear();
    for (int i = 0; i < m; ++i)
      for (int k = 0; k < 3; ++k) {
        const int l = local_[F_(g_.faces[i], k)];
        if (l >= 0 && in[l]) {
          active_faces_.push_back(i);
          break;
        }
      }
    pattern_ready_ = false;
  }

  Mat2 jacobian(int i, const Eigen::MatrixX2d& P) const {
    const int f = g_.faces[i];
    Mat2 E;
    E.col(0) = (P.row(F_(f, 1)) - P.row(F_(f, 0))).transpose();
    E.col(1) = (P.row(F_(f, 2)) - P.row(F_(f, 0))).transpose();
    return E * ref_inv_[i];
  }

  // Target positions for free vertices (local index), pulled with weight `w` (injective_attract).
  void set_pull(std::vector<std::pair<int, Vec2>> pull, double w) {
    pull_ = std::move(pull);
    pull_weight_ = w;
    pattern_ready_ = false;
  }
  double total_area() const {
    double a = 0;
    for (double x : area_) a += x;
    return a;
  }

  // Σ A_f (|J|² + |J⁻¹|²) + w Σ |x − p|² over the active faces (the others do not change); +∞ if a face is
  // not positive.
  double energy(const Eigen::MatrixX2d& P) const {
    double e = 0;
    for (const auto& [i, p] : pull_) e += pull_weight_ * (P.row(g_.free[i]).transpose() - p).squaredNorm();
    for (int i : active_faces_) {
      const Mat2 J = jacobian(i, P);
      const double d = J.determinant();
      if (!(d > 0)) return std::numeric_limits<double>::infinity();
      const double n2 = J.squaredNorm();
      e += area_[i] * (n2 + n2 / (d * d));
    }
    return e;
  }

  // One proxy solve + flip-free line search. Returns the relative energy decrease. A face crushed onto a line
  // (a vertex the region solve put on a straight chain: 1e-10 of its rest area, still fat in 3D) has a
  // singular value near 1e-9, so its SLIM weight (~s⁻³) is ~1e27 and the proxy system is too ill-conditioned
  // to give a descent direction: the line search then fails at every step and nothing moves (a handle-cut
  // scan's h, session 9). Then the step is retried once with the singular values floored at 1e-3 (weights ≤
  // ~1e9): still a descent direction for the true energy, which the line search checks. Where the first step
  // works nothing changes.
  double iterate(double& e_now) {
    const double rel = iterate_with_floor(e_now, 1e-150);
    return rel > 0 ? rel : iterate_with_floor(e_now, 1e-3);
  }

  // Calls fn(entry, row, col) for each proxy matrix entry on or below the diagonal that active face j adds
  // to: entry (k·3 + l)·4 + r·2 + c is row r, column c of the 2×2 block of its vertices k and l.
  template <class Fn>
  void face_entries(size_t j, Fn fn) const {
    const int f = g_.faces[active_faces_[j]];
    for (int k = 0; k < 3; ++k)
      for (int l = 0; l < 3; ++l) {
        const int a = unknown_of(F_(f, k)), b = unknown_of(F_(f, l));
        if (a < 0 || b < 0) continue;
        for (int q = 0; q < 4; ++q)
          if (2 * a + q / 2 >= 2 * b + q % 2) fn((k * 3 + l) * 4 + q, 2 * a + q / 2, 2 * b + q % 2);
      }
  }

  // The proxy matrix's lower triangle (its pattern fixed while the active set is) and, for every active
  // face, where each of its entries goes in it (−1: a held vertex or above the diagonal); the symbolic
  // factorisation is done once per pattern.
  void build_pattern() {
    const int n = static_cast<int>(active_.size());
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(active_faces_.size() * 24 + pull_.size() * 2);
    for (size_t j = 0; j < active_faces_.size(); ++j)
      face_entries(j, [&](int, int row, int col) { trip.emplace_back(row, col, 0.0); });
    for (const auto& [i, p] : pull_)
      for (int r = 0; r < 2; ++r) trip.emplace_back(2 * unknown_[i] + r, 2 * unknown_[i] + r, 0.0);
    H_.resize(2 * n, 2 * n);
    H_.setFromTriplets(trip.begin(), trip.end());
    H_.makeCompressed();
    const auto slot = [&](int row, int col) {
      const int* rows = H_.innerIndexPtr();
      const int* at =
          std::lower_bound(rows + H_.outerIndexPtr()[col], rows + H_.outerIndexPtr()[col + 1], row);
      return static_cast<int>(at - rows);
    };
    slots_.assign(active_faces_.size() * 36, -1);
    for (size_t j = 0; j < active_faces_.size(); ++j)
      face_entries(j, [&](int e, int row, int col) { slots_[j * 36 + e] = slot(row, col); });
    pull_slots_.clear();
    for (const auto& [i, p] : pull_)
      for (int r = 0; r < 2; ++r) pull_slots_.push_back(slot(2 * unknown_[i] + r, 2 * unknown_[i] + r));
    solver_.analyzePattern(H_);
    pattern_ready_ = true;
  }

  // The unknown of a vertex (global id), or −1 when it is held.
  int unknown_of(int v) const { return local_[v] < 0 ? -1 : unknown_[local_[v]]; }

  double iterate_with_floor(double& e_now, double singular_floor) {
    if (!pattern_ready_) build_pattern();
    const int n = static_cast<int>(active_.size());
    double* h = H_.valuePtr();
    std::fill(h, h + H_.nonZeros(), 0.0);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(2 * n);
    for (size_t j = 0; j < active_faces_.size(); ++j) {
      const int i = active_faces_[j], f = g_.faces[i];
      const Mat2 J = jacobian(i, uv_);
      Eigen::JacobiSVD<Mat2> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
      const Vec2 s = svd.singularValues();
      const Mat2 U = svd.matrixU(), R = U * svd.matrixV().transpose();
      Vec2 w2;
      for (int k = 0; k < 2; ++k) {
        const double sk = std::max(s[k], singular_floor);
        w2[k] = (sk + 1) * (sk * sk + 1) / (sk * sk * sk);  // w² of SLIM for the symmetric Dirichlet energy
      }
      const Mat2 M = U * w2.asDiagonal() * U.transpose();
      const Mat2& D = ref_inv_[i];
      Vec2 g[3];
      g[1] = D.row(0).transpose();
      g[2] = D.row(1).transpose();
      g[0] = -(g[1] + g[2]);
      const double A = area_[i];
      const int* sl = &slots_[j * 36];
      for (int k = 0; k < 3; ++k) {
        const int lk = unknown_of(F_(f, k));
        if (lk < 0) continue;
        rhs.segment<2>(2 * lk) += A * M * (R * g[k]);
        for (int l = 0; l < 3; ++l) {
          const int vl = F_(f, l);
          const Mat2 H = A * g[k].dot(g[l]) * M;
          if (unknown_of(vl) < 0) {
            rhs.segment<2>(2 * lk) -= H * uv_.row(vl).transpose();
          } else {
            const int* e = sl + (k * 3 + l) * 4;
            for (int q = 0; q < 4; ++q)
              if (e[q] >= 0) h[e[q]] += H(q / 2, q % 2);
          }
        }
      }
    }
    for (size_t j = 0; j < pull_.size(); ++j) {
      const auto& [i, p] = pull_[j];
      h[pull_slots_[2 * j]] += pull_weight_;
      h[pull_slots_[2 * j + 1]] += pull_weight_;
      rhs.segment<2>(2 * unknown_[i]) += pull_weight_ * p;
    }
    solver_.factorize(H_);
    if (solver_.info() != Eigen::Success) return 0;
    const Eigen::VectorXd x = solver_.solve(rhs);
    if (solver_.info() != Eigen::Success || !x.allFinite()) return 0;
    // Direction (per unknown) and maximal flip-free step.
    Eigen::MatrixX2d d(n, 2);
    double dmax = 0, pmax = 0;
    for (int i = 0; i < n; ++i) {
      d.row(i) = x.segment<2>(2 * i).transpose() - uv_.row(active_[i]);
      dmax = std::max(dmax, d.row(i).cwiseAbs().maxCoeff());
      pmax = std::max(pmax, uv_.row(active_[i]).cwiseAbs().maxCoeff());
    }
    if (!(dmax > 1e-15 * std::max(pmax, 1e-300))) return 0;  // at the proxy's fixed point
    const auto move = [&](int v) {
      const int u = unknown_of(v);
      return u < 0 ? Vec2(Vec2::Zero()) : Vec2(d.row(u).transpose());
    };
    double tmax = std::numeric_limits<double>::infinity();
    for (int i : active_faces_) {
      const int f = g_.faces[i];
      const Vec2 p0 = uv_.row(F_(f, 0)), p1 = uv_.row(F_(f, 1)), p2 = uv_.row(F_(f, 2));
      const Vec2 d0 = move(F_(f, 0)), d1 = move(F_(f, 1)), d2 = move(F_(f, 2));
      const Vec2 e1 = p1 - p0, e2 = p2 - p0, f1 = d1 - d0, f2 = d2 - d0;
      tmax = std::min(
          tmax, smallest_positive_root(cross2(f1, f2), cross2(e1, f2) + cross2(f1, e2), cross2(e1, e2)));
    }
    double t = std::min(1.0, 0.8 * tmax);
    Eigen::MatrixX2d start(n, 2);
    for (int i = 0; i < n; ++i) start.row(i) = uv_.row(active_[i]);
    for (int tries = 0; tries < 40; ++tries, t *= 0.5) {
      for (int i = 0; i < n; ++i) uv_.row(active_[i]) = start.row(i) + t * d.row(i);
      const double e = energy(uv_);
      if (e < e_now) {
        const double rel = (e_now - e) / e_now;
        e_now = e;
        return rel;
      }
    }
    for (int i = 0; i < n; ++i) uv_.row(active_[i]) = start.row(i);
    return 0;
  }

  // The whole spread; fills r.iterations and r.energy_after.
  void run(GroupSpread& r, double median) {
    setup_rest();
    int it = 0;
    double least_before = 0;
    while (it < o_.max_iterations) {
      const bool clamped = renew_references();
      if (o_.active_rings > 0) activate_crowded();
      double e = energy(uv_);
      if (!std::isfinite(e)) break;
      int stage = 0;
      double last = 1;
      while (stage < o_.stage_iterations && it < o_.max_iterations) {
        last = iterate(e);
        ++stage, ++it;
        if (last < o_.tolerance) break;
      }
      if (!clamped && last < o_.tolerance) break;
      if (o_.stop_area_ratio > 0 && median > 0) {
        // Far enough from crowding; or 10x clear of the floor and its smallest face no longer doubling a
        // stage (pinned by fixed vertices, or growing slowly: the remaining solves would buy little).
        double least = std::numeric_limits<double>::infinity();
        for (int f : g_.faces) least = std::min(least, 0.5 * det2(f));
        if (least >= o_.stop_area_ratio * median) break;
        if (least >= 10 * kFaceAreaFloorOfMedian * median && least < 2 * least_before) break;
        least_before = least;
      }
    }
    renew_references();
    r.iterations = it;
    // The energy w.r.t. the true rest shapes, per unit area.
    activate_all();
    const int m = static_cast<int>(g_.faces.size());
    for (int i = 0; i < m; ++i) ref_inv_[i] = rest_[i].inverse();
    double total = 0;
    for (double a : area_) total += a;
    r.energy_after = total > 0 ? energy(uv_) / total : 0;
  }

 private:
  const Eigen::MatrixX3d& V_;
  const Eigen::MatrixX3i& F_;
  const Group& g_;
  const std::vector<int>& local_;
  const InjectiveSpreadOptions& o_;
  Eigen::MatrixX2d& uv_;
  std::vector<Mat2> rest_, ref_inv_;
  std::vector<double> area_;
  std::vector<std::pair<int, Vec2>> pull_;
  double pull_weight_ = 0;
  // The active problem: group free index → unknown (−1: held this stage), the unknowns' vertex ids, the
  // faces (group face index) with an unknown; the free vertex → face adjacency (activate_crowded).
  std::vector<int> unknown_, active_, active_faces_;
  std::vector<int> vertex_faces_start_, vertex_faces_;
  Eigen::SparseMatrix<double> H_;
  std::vector<int> slots_, pull_slots_;
  bool pattern_ready_ = false;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver_;
};

}  // namespace gcmap::detail::spread
