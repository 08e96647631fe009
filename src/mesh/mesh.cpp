#include "gcmap/mesh/mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace gcmap {

Eigen::VectorXd face_areas(const Mesh& mesh) {
  Eigen::VectorXd a(mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0)), p1 = mesh.V.row(mesh.F(f, 1)),
                          p2 = mesh.V.row(mesh.F(f, 2));
    a[f] = 0.5 * (p1 - p0).cross(p2 - p0).norm();
  }
  return a;
}

Eigen::MatrixX3d face_normals(const Mesh& mesh) {
  Eigen::MatrixX3d n(mesh.num_faces(), 3);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0)), p1 = mesh.V.row(mesh.F(f, 1)),
                          p2 = mesh.V.row(mesh.F(f, 2));
    Eigen::Vector3d c = (p1 - p0).cross(p2 - p0);
    const double len = c.norm();
    n.row(f) = len > 0 ? Eigen::Vector3d(c / len) : Eigen::Vector3d::Zero();
  }
  return n;
}

Eigen::MatrixX3d vertex_normals(const Mesh& mesh) {
  Eigen::MatrixX3d n = Eigen::MatrixX3d::Zero(mesh.num_vertices(), 3);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d p0 = mesh.V.row(mesh.F(f, 0)), p1 = mesh.V.row(mesh.F(f, 1)),
                          p2 = mesh.V.row(mesh.F(f, 2));
    const Eigen::Vector3d c = (p1 - p0).cross(p2 - p0);  // length = 2·area: area weighting
    for (int k = 0; k < 3; ++k) n.row(mesh.F(f, k)) += c;
  }
  for (int v = 0; v < n.rows(); ++v) {
    const double len = n.row(v).norm();
    if (len > 0) n.row(v) /= len;
  }
  return n;
}

double corner_angle(const Mesh& mesh, int f, int k) {
  const Eigen::Vector3d p = mesh.V.row(mesh.F(f, k));
  const Eigen::Vector3d a = Eigen::Vector3d(mesh.V.row(mesh.F(f, (k + 1) % 3))) - p;
  const Eigen::Vector3d b = Eigen::Vector3d(mesh.V.row(mesh.F(f, (k + 2) % 3))) - p;
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

Eigen::Vector3d clamped_barycentric(const Mesh& mesh, int f, const Eigen::Vector3d& p) {
  const Eigen::Vector3d A = mesh.V.row(mesh.F(f, 0)), B = mesh.V.row(mesh.F(f, 1)),
                        C = mesh.V.row(mesh.F(f, 2));
  const Eigen::Vector3d e0 = B - A, e1 = C - A, d = p - A;
  const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1), det = d00 * d11 - d01 * d01;
  Eigen::Vector3d w(1, 0, 0);
  if (det > 0) {
    const double wb = (d11 * e0.dot(d) - d01 * e1.dot(d)) / det,
                 wc = (d00 * e1.dot(d) - d01 * e0.dot(d)) / det;
    w = Eigen::Vector3d(1 - wb - wc, wb, wc).cwiseMax(0.0);
    w /= w.sum();
  }
  return w;
}

Eigen::MatrixX3i canonical_face_order(const Eigen::MatrixX3i& F) {
  std::vector<std::array<int, 3>> faces(static_cast<size_t>(F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    int k = 0;
    for (int j = 1; j < 3; ++j)
      if (F(f, j) < F(f, k)) k = j;
    faces[static_cast<size_t>(f)] = {F(f, k), F(f, (k + 1) % 3), F(f, (k + 2) % 3)};
  }
  std::sort(faces.begin(), faces.end());
  Eigen::MatrixX3i out(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    out.row(f) << faces[static_cast<size_t>(f)][0], faces[static_cast<size_t>(f)][1],
        faces[static_cast<size_t>(f)][2];
  return out;
}

}  // namespace gcmap
