#include "gcmap/mesh/sphere_correspondence.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>

#include "gcmap/errors.hpp"

namespace gcmap {

Correspondence sphere_correspondence(const Mesh& src, const Mesh& tgt) {
  const int nf = tgt.num_faces();
  if (nf == 0) throw InvalidInputError("the target sphere has no faces");
  // Unit directions of the target vertices; a uniform grid over [-1, 1]^3 holds the faces by their bounding
  // boxes.
  Eigen::MatrixX3d U(tgt.num_vertices(), 3);
  for (int v = 0; v < tgt.num_vertices(); ++v) {
    const double r = tgt.V.row(v).norm();
    if (!(r > 0))
      throw InvalidInputError("target sphere vertex " + std::to_string(v) + " lies at the centre");
    U.row(v) = tgt.V.row(v) / r;
  }
  const int n = std::clamp(static_cast<int>(std::cbrt(nf / 2.0)), 4, 128);
  auto cell = [&](double x) { return std::clamp(static_cast<int>((x + 1.0) * 0.5 * n), 0, n - 1); };
  std::vector<int> offset(n * n * n + 1, 0), items;
  std::vector<std::array<int, 6>> box(nf);
  for (int f = 0; f < nf; ++f) {
    Eigen::Vector3d lo = U.row(tgt.F(f, 0)), hi = lo;
    for (int k = 1; k < 3; ++k)
      lo = lo.cwiseMin(U.row(tgt.F(f, k)).transpose()), hi = hi.cwiseMax(U.row(tgt.F(f, k)).transpose());
    box[f] = {cell(lo.x()), cell(hi.x()), cell(lo.y()), cell(hi.y()), cell(lo.z()), cell(hi.z())};
    for (int x = box[f][0]; x <= box[f][1]; ++x)
      for (int y = box[f][2]; y <= box[f][3]; ++y)
        for (int z = box[f][4]; z <= box[f][5]; ++z) ++offset[(x * n + y) * n + z + 1];
  }
  for (size_t i = 1; i < offset.size(); ++i) offset[i] += offset[i - 1];
  items.resize(offset.back());
  {
    std::vector<int> fill(offset.begin(), offset.end() - 1);
    for (int f = 0; f < nf; ++f)
      for (int x = box[f][0]; x <= box[f][1]; ++x)
        for (int y = box[f][2]; y <= box[f][3]; ++y)
          for (int z = box[f][4]; z <= box[f][5]; ++z) items[fill[(x * n + y) * n + z]++] = f;
  }
  // Per face, the cross products of its corner directions: the candidate test is then three dot products
  // (Cramer's rule, w_i ∝ q·(u_j × u_k)); the chosen face's coordinates are solved as before (LU), so the
  // result does not depend on the shortcut except for ties on an edge, where either face is right.
  std::vector<std::array<Eigen::Vector3d, 3>> cross(nf);
  std::vector<double> det(nf);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d u0 = U.row(tgt.F(f, 0)), u1 = U.row(tgt.F(f, 1)), u2 = U.row(tgt.F(f, 2));
    cross[f] = {u1.cross(u2), u2.cross(u0), u0.cross(u1)};
    det[f] = u0.dot(cross[f][0]);
  }
  auto solve = [&](int f, const Eigen::Vector3d& q) {
    Eigen::Matrix3d M;
    M << U.row(tgt.F(f, 0)).transpose(), U.row(tgt.F(f, 1)).transpose(), U.row(tgt.F(f, 2)).transpose();
    return Eigen::Vector3d(M.partialPivLu().solve(q));
  };
  Correspondence c = Correspondence::unmapped(src.num_vertices(), tgt.num_vertices(), tgt.num_faces());
  for (int v = 0; v < src.num_vertices(); ++v) {
    const double r = src.V.row(v).norm();
    if (!(r > 0))
      throw InvalidInputError("source sphere vertex " + std::to_string(v) + " lies at the centre");
    const Eigen::Vector3d q = src.V.row(v).transpose() / r;
    const int cx = cell(q.x()), cy = cell(q.y()), cz = cell(q.z());
    int best = -1;
    double best_min = -1e300;
    for (int i = offset[(cx * n + cy) * n + cz]; i < offset[(cx * n + cy) * n + cz + 1]; ++i) {
      const int f = items[i];
      // q = M·w with w ≥ 0 means the ray through q crosses the face; w/Σw are barycentric coordinates.
      if (!(det[f] != 0)) continue;
      Eigen::Vector3d w(q.dot(cross[f][0]) / det[f], q.dot(cross[f][1]) / det[f],
                        q.dot(cross[f][2]) / det[f]);
      if (!(w.sum() > 0)) continue;
      w /= w.sum();
      if (w.minCoeff() > best_min) best_min = w.minCoeff(), best = f;
      if (best_min >= 0) break;
    }
    if (best < 0) {  // degenerate corner directions only: the plain solve over the cell's faces
      for (int i = offset[(cx * n + cy) * n + cz]; i < offset[(cx * n + cy) * n + cz + 1]; ++i) {
        Eigen::Vector3d w = solve(items[i], q);
        if (!(w.sum() > 0)) continue;
        w /= w.sum();
        if (w.minCoeff() > best_min) best_min = w.minCoeff(), best = items[i];
      }
    }
    if (best < 0)
      throw InvalidInputError("source sphere vertex " + std::to_string(v) + " meets no target face");
    Eigen::Vector3d best_b = solve(best, q);
    best_b /= best_b.sum();
    best_b = best_b.cwiseMax(0.0);
    c.set(v, best, tgt.F, best_b / best_b.sum());
  }
  return c;
}

}  // namespace gcmap
