#include "gcmap/eval/curvature.hpp"

#include <cmath>

namespace gcmap {

Eigen::VectorXd gaussian_curvature(const Mesh& mesh, const Topology& t) {
  const int nv = mesh.num_vertices();
  Eigen::VectorXd angle = Eigen::VectorXd::Zero(nv), area = Eigen::VectorXd::Zero(nv);
  const Eigen::VectorXd fa = face_areas(mesh);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      angle[mesh.F(f, k)] += corner_angle(mesh, f, k);
      area[mesh.F(f, k)] += fa[f] / 3.0;
    }
  Eigen::VectorXd g = Eigen::VectorXd::Zero(nv);
  for (int v = 0; v < nv; ++v)
    if (!t.is_boundary_vertex(v) && area[v] > 0) g[v] = (2 * M_PI - angle[v]) / area[v];
  return g;
}

double curvature_accuracy(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double s = 0;
  int n = 0;
  for (int v = 0; v < a.size(); ++v)
    if (a[v] != 0 && b[v] != 0) s += (a[v] - b[v]) * (a[v] - b[v]), ++n;
  return n ? s / n : 0.0;
}

}  // namespace gcmap
