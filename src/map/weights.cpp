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
    // tan(θ/2) = sin θ / (1 + cos θ) for unit vectors: no trigonometric calls in the hot loop.
    const double c = a.dot(b);
    if (1.0 + c < 5e-13) return false;  // θ within about 1e-6 of π
    half_tan[i] = a.cross(b).norm() / (1.0 + c);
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
