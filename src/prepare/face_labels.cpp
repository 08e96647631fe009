#include "gcmap/prepare/face_labels.hpp"

#include <vector>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/labels.hpp"

namespace gcmap {

Eigen::VectorXi face_labels_from_vertices(const Mesh& mesh, const Eigen::VectorXi& vl) {
  if (vl.size() != mesh.num_vertices())
    throw InvalidInputError("label count " + std::to_string(vl.size()) + " differs from vertex count " +
                            std::to_string(mesh.num_vertices()));
  Eigen::VectorXi fl(mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const int a = vl[mesh.F(f, 0)], b = vl[mesh.F(f, 1)], c = vl[mesh.F(f, 2)];
    if (a == b || a == c)
      fl[f] = a;
    else if (b == c)
      fl[f] = b;
    else {
      int best = 0;
      double best_angle = -1;
      for (int k = 0; k < 3; ++k) {
        const double ang = corner_angle(mesh, f, k);
        if (ang > best_angle) best_angle = ang, best = k;
      }
      fl[f] = vl[mesh.F(f, best)];
    }
  }
  return fl;
}

Eigen::VectorXi vertex_labels_from_faces(const Mesh& mesh, const Eigen::VectorXi& fl) {
  // Few labels meet at a vertex: a small per-vertex list beats a map.
  std::vector<std::vector<std::pair<int, double>>> acc(mesh.num_vertices());
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      auto& list = acc[mesh.F(f, k)];
      const double ang = corner_angle(mesh, f, k);
      bool found = false;
      for (auto& [l, w] : list)
        if (l == fl[f]) w += ang, found = true;
      if (!found) list.push_back({fl[f], ang});
    }
  Eigen::VectorXi vl = Eigen::VectorXi::Constant(mesh.num_vertices(), kUnlabeled);
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    double best = -1;
    for (auto [l, w] : acc[v])
      if (w > best || (w == best && l < vl[v])) best = w, vl[v] = l;
  }
  return vl;
}

}  // namespace gcmap
