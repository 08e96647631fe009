#include "gcmap/map/weights.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace gcmap {

bool mean_value_weights(const Mesh& mesh, int v0, const int* nbrs, int k, bool cyclic, double* w) {
  constexpr int kMax = 64;
  double len[kMax], half_tan[kMax];
  Eigen::Vector3d dir[kMax];
  if (k > kMax || k < 2) return false;
  const Eigen::Vector3d p = mesh.V.row(v0);
  for (int i = 0; i < k; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(mesh.V.row(nbrs[i])) - p;
    len[i] = d.norm();
    if (!(len[i] > 0)) return false;
    dir[i] = d / len[i];
  }
  const int nang = cyclic ? k : k - 1;
  for (int i = 0; i < nang; ++i) {
    const Eigen::Vector3d& a = dir[i];
    const Eigen::Vector3d& b = dir[(i + 1) % k];
    const double ang = std::atan2(a.cross(b).norm(), a.dot(b));
    if (ang > M_PI - 1e-6) return false;
    half_tan[i] = std::tan(0.5 * ang);
  }
  double sum = 0;
  for (int i = 0; i < k; ++i) {
    double t = 0;
    if (cyclic || i > 0) t += half_tan[(i + nang - 1) % nang];
    if (cyclic || i < k - 1) t += half_tan[i];
    w[i] = t / len[i];
    sum += w[i];
  }
  if (!(sum > 0)) return false;
  for (int i = 0; i < k; ++i) w[i] /= sum;
  return true;
}

void inverse_distance_weights(const Mesh& mesh, int v0, const int* nbrs, int k, double* w) {
  double sum = 0;
  for (int i = 0; i < k; ++i) {
    const double d = (mesh.V.row(nbrs[i]) - mesh.V.row(v0)).norm();
    w[i] = 1.0 / std::max(d, 1e-300);
    sum += w[i];
  }
  for (int i = 0; i < k; ++i) w[i] /= sum;
}

}  // namespace gcmap
