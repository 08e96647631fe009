// As-rigid-as-possible interpolation: per-face deformation gradients, polar decomposition, rotations
// unwrapped consistently over the face adjacency (relative to the global best-fit rotation), one Poisson
// solve per t.
#include "gcmap/morph/arap_interpolation.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <numeric>
#include <string>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/validate.hpp"

namespace gcmap::morph {
namespace {

// The rotation nearest to M (M = U Σ Vᵀ → U Vᵀ, the sign of the last column fixed for det = +1).
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M, Eigen::Matrix3d* stretch = nullptr) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  Eigen::Vector3d s = svd.singularValues();
  const Eigen::Matrix3d V = svd.matrixV();
  if ((U * V.transpose()).determinant() < 0) U.col(2) *= -1, s(2) *= -1;
  if (stretch) *stretch = V * s.asDiagonal() * V.transpose();
  return U * V.transpose();
}

int find(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

ArapInterpolator::ArapInterpolator(const Eigen::MatrixX3d& V0, const Eigen::MatrixX3d& V1,
                                   const Eigen::MatrixX3i& F, const ArapOptions& options)
    : V0_(V0), V1_(V1), F_(F) {
  const int nv = static_cast<int>(V0.rows()), nf = static_cast<int>(F.rows());
  if (V1.rows() != nv)
    throw InvalidInputError("the two poses have " + std::to_string(nv) + " and " + std::to_string(V1.rows()) +
                            " vertices");
  check_mesh_values(V0, F);
  check_mesh_values(V1, F);
  stats_.faces = nf;
  grad_.assign(nf, Eigen::Matrix3d::Zero());
  area_.assign(nf, 0.0);
  degenerate_.assign(nf, 0);
  stretch_.assign(nf, Eigen::Matrix3d::Identity());
  axis_.assign(nf, Eigen::Vector3d::UnitZ());
  angle_.assign(nf, 0.0);
  std::vector<Eigen::Matrix3d> rot(nf, Eigen::Matrix3d::Identity());
  std::vector<char> source_ok(nf, 0);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d x0 = V0.row(F(f, 0)), x1 = V0.row(F(f, 1)), x2 = V0.row(F(f, 2));
    const Eigen::Vector3d y0 = V1.row(F(f, 0)), y1 = V1.row(F(f, 1)), y2 = V1.row(F(f, 2));
    const Eigen::Vector3d e1 = x1 - x0, e2 = x2 - x0, d1 = y1 - y0, d2 = y2 - y0;
    const Eigen::Vector3d n = e1.cross(e2), m = d1.cross(d2);
    const double scale = e1.squaredNorm() + e2.squaredNorm(), scale_d = d1.squaredNorm() + d2.squaredNorm();
    if (!(n.norm() > 1e-10 * scale)) {  // no gradient on this face: it takes no part
      degenerate_[f] = 1;
      continue;
    }
    source_ok[f] = 1;
    area_[f] = 0.5 * n.norm();
    const Eigen::Vector3d nh = n.normalized();
    grad_[f].row(0) = nh.cross(x2 - x1).transpose() / n.norm();
    grad_[f].row(1) = nh.cross(x0 - x2).transpose() / n.norm();
    grad_[f].row(2) = nh.cross(x1 - x0).transpose() / n.norm();
    if (!(m.norm() > 1e-10 * scale_d)) {  // deformed triangle degenerate: follows the linear blend
      degenerate_[f] = 1;
      continue;
    }
    Eigen::Matrix3d P, Q;
    P << e1, e2, nh;
    Q << d1, d2, m.normalized();
    const Eigen::Matrix3d A = Q * P.inverse();
    rot[f] = nearest_rotation(A, &stretch_[f]);
  }
  for (int f = 0; f < nf; ++f) stats_.degenerate_faces += degenerate_[f];
  // Global best-fit rotation (Kabsch on the centred vertices).
  const Eigen::RowVector3d c0 = V0.colwise().mean(), c1 = V1.colwise().mean();
  const Eigen::Matrix3d H = (V0.rowwise() - c0).transpose() * (V1.rowwise() - c1);
  global_R_ = nv >= 3 ? nearest_rotation(H.transpose()) : Eigen::Matrix3d::Identity();
  const Eigen::AngleAxisd ga(global_R_);
  global_angle_ = ga.angle(), global_axis_ = ga.axis();
  stats_.global_angle = global_angle_;
  // Relative rotations as quaternions, signs chosen by agreement with a neighbour (breadth first from the
  // face that turns least), then angle and axis of each, unwrapped: an angle over π is the long way round.
  std::vector<Eigen::Quaterniond> q(nf);
  for (int f = 0; f < nf; ++f) {
    q[f] = Eigen::Quaterniond(global_R_.transpose() * rot[f]).normalized();
    if (q[f].w() < 0) q[f].coeffs() *= -1;
    if (!degenerate_[f] && 2 * std::acos(std::min(1.0, q[f].w())) > options.max_rotation) {
      degenerate_[f] = 1;  // folded rather than turned: follows the linear blend
      ++stats_.linear_faces;
    }
  }
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  std::vector<std::vector<int>> adj(nf);
  for (const auto& [e, fs] : edge_faces)
    for (size_t i = 0; i < fs.size(); ++i)
      for (size_t j = i + 1; j < fs.size(); ++j) adj[fs[i]].push_back(fs[j]), adj[fs[j]].push_back(fs[i]);
  std::vector<int> order(nf);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return q[a].w() > q[b].w(); });
  std::vector<char> seen(nf, 0);
  for (int seed : order) {
    if (seen[seed] || degenerate_[seed]) continue;
    std::deque<int> queue{seed};
    seen[seed] = 1;
    while (!queue.empty()) {
      const int f = queue.front();
      queue.pop_front();
      for (int g : adj[f]) {
        if (seen[g] || degenerate_[g]) continue;
        if (q[g].coeffs().dot(q[f].coeffs()) < 0) q[g].coeffs() *= -1;
        seen[g] = 1;
        queue.push_back(g);
      }
    }
  }
  for (int f = 0; f < nf; ++f) {
    if (degenerate_[f]) continue;
    const Eigen::Vector3d vec = q[f].vec();
    angle_[f] = 2 * std::atan2(vec.norm(), q[f].w());  // in [0, 2π]
    axis_[f] = vec.norm() > 0 ? Eigen::Vector3d(vec.normalized()) : Eigen::Vector3d::UnitZ();
    stats_.unwrapped_faces += angle_[f] > M_PI;
    stats_.max_relative_angle =
        std::max(stats_.max_relative_angle, std::min(angle_[f], 2 * M_PI - angle_[f]));
  }
  // Components over the faces with a gradient; one vertex pinned in each, vertices on none pinned alone.
  std::vector<int> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> used(nv, 0);
  for (int f = 0; f < nf; ++f) {
    if (!source_ok[f]) continue;
    for (int k = 0; k < 3; ++k) used[F(f, k)] = 1;
    parent[find(parent, F(f, 0))] = find(parent, F(f, 1));
    parent[find(parent, F(f, 1))] = find(parent, F(f, 2));
  }
  component_.assign(nv, -1);
  unknown_.assign(nv, -1);
  std::map<int, int> comp_of_root;
  for (int v = 0; v < nv; ++v) {
    const int r = find(parent, v);
    auto it = comp_of_root.find(r);
    if (it == comp_of_root.end()) {
      it = comp_of_root.emplace(r, static_cast<int>(pinned_.size())).first;
      pinned_.push_back(v);  // the first vertex of each component (or an unused vertex alone) is held
    }
    component_[v] = it->second;
  }
  stats_.components = 0;
  int free = 0;
  std::vector<char> is_pinned(nv, 0);
  for (int p : pinned_) is_pinned[p] = 1;
  for (int v = 0; v < nv; ++v) {
    if (!is_pinned[v])
      unknown_[v] = free++;
    else if (used[v])
      ++stats_.components;
  }
  // L = Gᵀ W G: the cotangent Laplacian of the source.
  std::vector<Eigen::Triplet<double>> full, reduced;
  for (int f = 0; f < nf; ++f) {
    if (!source_ok[f]) continue;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const double w = area_[f] * grad_[f].row(a).dot(grad_[f].row(b));
        full.emplace_back(F(f, a), F(f, b), w);
        const int ua = unknown_[F(f, a)], ub = unknown_[F(f, b)];
        if (ua >= 0 && ub >= 0) reduced.emplace_back(ua, ub, w);
      }
  }
  L_.resize(nv, nv);
  L_.setFromTriplets(full.begin(), full.end());
  Eigen::SparseMatrix<double> Lr(free, free);
  Lr.setFromTriplets(reduced.begin(), reduced.end());
  if (free > 0) {
    solver_.compute(Lr);
    if (solver_.info() != Eigen::Success)
      throw SolverError("the as-rigid-as-possible Laplacian cannot be factorised");
  }
}

Eigen::MatrixX3d ArapInterpolator::positions(double t) const {
  const int nv = static_cast<int>(V0_.rows()), nf = static_cast<int>(F_.rows());
  const Eigen::MatrixX3d linear = (1 - t) * V0_ + t * V1_;
  const Eigen::Matrix3d Rg = Eigen::AngleAxisd(t * global_angle_, global_axis_).toRotationMatrix();
  Eigen::MatrixX3d rhs = Eigen::MatrixX3d::Zero(nv, 3);
  for (int f = 0; f < nf; ++f) {
    if (area_[f] <= 0) continue;
    Eigen::Matrix3d G;  // the target differential on the source face (acting on its tangent vectors)
    if (degenerate_[f]) {
      G.setZero();
      for (int k = 0; k < 3; ++k) G += linear.row(F_(f, k)).transpose() * grad_[f].row(k);
    } else {
      const Eigen::Matrix3d R = Rg * Eigen::AngleAxisd(t * angle_[f], axis_[f]).toRotationMatrix();
      G = R * ((1 - t) * Eigen::Matrix3d::Identity() + t * stretch_[f]);
    }
    for (int k = 0; k < 3; ++k) rhs.row(F_(f, k)) += area_[f] * (G * grad_[f].row(k).transpose()).transpose();
  }
  Eigen::MatrixX3d X = Eigen::MatrixX3d::Zero(nv, 3);
  for (int p : pinned_) X.row(p) = linear.row(p);
  const Eigen::MatrixX3d moved = L_ * X;  // the pinned vertices' part, brought to the right-hand side
  const int free = static_cast<int>(solver_.rows());
  if (free > 0) {
    Eigen::MatrixX3d b(free, 3);
    for (int v = 0; v < nv; ++v)
      if (unknown_[v] >= 0) b.row(unknown_[v]) = rhs.row(v) - moved.row(v);
    const Eigen::MatrixX3d x = solver_.solve(b);
    for (int v = 0; v < nv; ++v)
      if (unknown_[v] >= 0) X.row(v) = x.row(unknown_[v]);
  }
  // Each component's centroid from the linear blend.
  const int nc = static_cast<int>(pinned_.size());
  Eigen::MatrixX3d shift = Eigen::MatrixX3d::Zero(nc, 3);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(nc);
  for (int v = 0; v < nv; ++v)
    shift.row(component_[v]) += linear.row(v) - X.row(v), count(component_[v]) += 1;
  for (int v = 0; v < nv; ++v) X.row(v) += shift.row(component_[v]) / count(component_[v]);
  return X;
}

}  // namespace gcmap::morph
