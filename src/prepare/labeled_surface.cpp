#include "gcmap/prepare/labeled_surface.hpp"

namespace gcmap {

void LabeledSurface::remap(const std::vector<int>& vertex_map, const std::vector<int>& face_map) {
  Eigen::MatrixX2i o(vertex_map.size(), 2);
  Eigen::VectorXd w(vertex_map.size());
  for (size_t i = 0; i < vertex_map.size(); ++i) {
    o.row(i) = origin.row(vertex_map[i]);
    w[i] = origin_weight[vertex_map[i]];
  }
  origin = std::move(o);
  origin_weight = std::move(w);
  Eigen::VectorXi fl(face_map.size());
  std::vector<int> fo(face_map.size());
  for (size_t i = 0; i < face_map.size(); ++i) {
    fl[i] = face_labels[face_map[i]];
    fo[i] = face_origin[face_map[i]];
  }
  face_labels = std::move(fl);
  face_origin = std::move(fo);
}

double area_fraction(const Mesh& mesh, const std::vector<int>& faces) {
  const Eigen::VectorXd a = face_areas(mesh);
  double s = 0;
  for (int f : faces) s += a[f];
  const double total = a.sum();
  return total > 0 ? s / total : 0.0;
}

}  // namespace gcmap
