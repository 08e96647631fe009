#include "gcmap/mesh/labeled_surface.hpp"

#include <cmath>

#include "gcmap/errors.hpp"

namespace gcmap {

const char* index_space_name(IndexSpace s) {
  return s == IndexSpace::Input ? "input" : "prepared";
}

void LabeledSurface::set_identity_origin() {
  const int n = mesh.num_vertices();
  prolongation.resize(n, n);
  prolongation.setIdentity();
  face_origin.resize(mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f) face_origin[f] = f;
}

void LabeledSurface::remap(const std::vector<int>& vertex_map, const std::vector<int>& face_map) {
  prolongation.makeCompressed();  // the row sizes below are read from the outer index
  Prolongation p(static_cast<Eigen::Index>(vertex_map.size()), prolongation.cols());
  Eigen::VectorXi per_row(p.rows());
  for (size_t i = 0; i < vertex_map.size(); ++i)
    per_row[i] = static_cast<int>(prolongation.outerIndexPtr()[vertex_map[i] + 1] -
                                  prolongation.outerIndexPtr()[vertex_map[i]]);
  p.reserve(per_row);
  for (size_t i = 0; i < vertex_map.size(); ++i)
    for (Prolongation::InnerIterator it(prolongation, vertex_map[i]); it; ++it)
      p.insert(i, it.col()) = it.value();
  p.makeCompressed();
  prolongation = std::move(p);
  Eigen::VectorXi fl(face_map.size());
  std::vector<int> fo(face_map.size());
  for (size_t i = 0; i < face_map.size(); ++i) {
    fl[i] = face_labels[face_map[i]];
    fo[i] = face_origin[face_map[i]];
  }
  face_labels = std::move(fl);
  face_origin = std::move(fo);
}

int LabeledSurface::input_vertex(int v) const {
  int best = -1;
  double w = -1;
  for (Prolongation::InnerIterator it(prolongation, v); it;
       ++it)  // columns ascending: ties keep the smallest
    if (it.value() > w) w = it.value(), best = static_cast<int>(it.col());
  return best;
}

int LabeledSurface::original_vertex(int v) const {
  Prolongation::InnerIterator it(prolongation, v);
  if (!it || it.value() != 1.0) return -1;
  const int i = static_cast<int>(it.col());
  return ++it ? -1 : i;
}

Eigen::MatrixXd LabeledSurface::prolong(const Eigen::MatrixXd& x) const {
  if (x.rows() != prolongation.cols())
    throw InvalidInputError("prolong: the data has " + std::to_string(x.rows()) +
                            " rows, the input surface " + std::to_string(prolongation.cols()) + " vertices");
  return prolongation * x;
}

Eigen::MatrixXd LabeledSurface::restrict_to_input(const Eigen::MatrixXd& x, double fill) const {
  if (x.rows() != mesh.num_vertices())
    throw InvalidInputError("restrict_to_input: the data has " + std::to_string(x.rows()) +
                            " rows, the prepared surface " + std::to_string(mesh.num_vertices()) +
                            " vertices");
  Eigen::MatrixXd out = Eigen::MatrixXd::Constant(prolongation.cols(), x.cols(), fill);
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (const int i = original_vertex(v); i >= 0) out.row(i) = x.row(v);
  return out;
}

VertexField LabeledSurface::to_space(const VertexField& f, IndexSpace space) const {
  const long long expect = f.space == IndexSpace::Input ? prolongation.cols() : mesh.num_vertices();
  if (f.values.rows() != expect)
    throw InvalidInputError(std::string("vertex data declared in the ") + index_space_name(f.space) +
                            " indexing has " + std::to_string(f.values.rows()) + " rows, not " +
                            std::to_string(expect));
  if (f.space == space) return f;
  return {space, space == IndexSpace::Prepared ? prolong(f.values) : restrict_to_input(f.values)};
}

Eigen::VectorXi LabeledSurface::prepared_labels(const Eigen::VectorXi& input_labels) const {
  if (input_labels.size() != prolongation.cols())
    throw InvalidInputError("prepared_labels: " + std::to_string(input_labels.size()) + " labels for " +
                            std::to_string(prolongation.cols()) + " input vertices");
  Eigen::VectorXi out(mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v) out[v] = input_labels[input_vertex(v)];
  return out;
}

double area_fraction(const Mesh& mesh, const std::vector<int>& faces) {
  const Eigen::VectorXd a = face_areas(mesh);
  double s = 0;
  for (int f : faces) s += a[f];
  const double total = a.sum();
  return total > 0 ? s / total : 0.0;
}

}  // namespace gcmap
