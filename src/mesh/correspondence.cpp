#include "gcmap/mesh/correspondence.hpp"

#include <cmath>
#include <limits>

#include "gcmap/errors.hpp"

namespace gcmap {

Correspondence Correspondence::unmapped(long long source_vertices, long long target_vertices,
                                        long long target_faces, IndexSpace space) {
  if (source_vertices < 0 || target_vertices < 0 || source_vertices > std::numeric_limits<int>::max() ||
      target_vertices > std::numeric_limits<int>::max())
    throw InvalidInputError(
        "correspondence: vertex counts must lie in [0, 2^31): " + std::to_string(source_vertices) +
        " source, " + std::to_string(target_vertices) + " target");
  Correspondence c;
  c.space = space;
  c.source_vertices = source_vertices;
  c.target_vertices = target_vertices;
  c.target_faces = target_faces;
  const int n = static_cast<int>(source_vertices);
  c.target_face = Eigen::VectorXi::Constant(n, -1);
  c.corners = Eigen::MatrixX3i::Constant(n, 3, -1);
  c.weights = Eigen::MatrixX3d::Zero(n, 3);
  return c;
}

int Correspondence::dominant_corner(int v) const {
  if (!is_mapped(v)) return -1;
  int k = 0;
  for (int j = 1; j < 3; ++j)
    if (weights(v, j) > weights(v, k)) k = j;
  return corners(v, k);
}

void Correspondence::set(int v, int f, const Eigen::MatrixX3i& F, const Eigen::Vector3d& w) {
  target_face[v] = f;
  corners.row(v) = F.row(f);
  weights.row(v) = w.transpose();
}

int Correspondence::mapped_count() const {
  int k = 0;
  for (int v = 0; v < corners.rows(); ++v) k += is_mapped(v);
  return k;
}

void Correspondence::validate(const std::string& what) const {
  if (source_vertices < 0 || target_vertices < 0)
    throw InvalidInputError(what + ": negative vertex count in the correspondence");
  if (corners.rows() != source_vertices || weights.rows() != source_vertices ||
      target_face.size() != source_vertices)
    throw InvalidInputError(what + ": correspondence has " + std::to_string(corners.rows()) + " rows for " +
                            std::to_string(source_vertices) + " source vertices");
  auto bad = [&](int v, const std::string& why) {
    throw InvalidInputError(what + ": row " + std::to_string(v) + " (source vertex " + std::to_string(v) +
                            ") " + why);
  };
  constexpr double kTol = 1e-6;
  for (int v = 0; v < corners.rows(); ++v) {
    const int f = target_face[v];
    if (corners(v, 0) < 0) {
      if (corners(v, 1) != -1 || corners(v, 2) != -1 || corners(v, 0) != -1 || f != -1)
        bad(v, "is partly unmapped (every corner and the face must be -1)");
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const long long t = corners(v, k);
      if (t < 0 || t >= target_vertices)
        bad(v, "names target vertex " + std::to_string(t) + ", but the target has " +
                   std::to_string(target_vertices));
      const double w = weights(v, k);
      if (!std::isfinite(w)) bad(v, "has a non-finite weight");
      if (w < -kTol || w > 1 + kTol) bad(v, "has weight " + std::to_string(w) + " outside [0, 1]");
    }
    if (corners(v, 0) == corners(v, 1) || corners(v, 1) == corners(v, 2) || corners(v, 0) == corners(v, 2))
      bad(v, "repeats a target vertex in its face");
    if (f < -1 || (target_faces >= 0 && f >= target_faces))
      bad(v,
          "names target face " + std::to_string(f) + ", but the target has " + std::to_string(target_faces));
    const double s = weights.row(v).sum();
    if (std::abs(s - 1) > kTol) bad(v, "has weights summing to " + std::to_string(s) + ", not 1");
  }
}

Eigen::MatrixXd Correspondence::transfer_values(const Eigen::MatrixXd& x) const {
  const Correspondence& c = *this;
  if (x.rows() != c.target_vertices)
    throw InvalidInputError("transfer: the data has " + std::to_string(x.rows()) +
                            " rows, the correspondence's target " + std::to_string(c.target_vertices) +
                            " vertices");
  const int n = static_cast<int>(c.corners.rows());
  Eigen::MatrixXd out = Eigen::MatrixXd::Constant(n, x.cols(), std::numeric_limits<double>::quiet_NaN());
  for (int v = 0; v < n; ++v) {
    if (!c.is_mapped(v)) continue;
    out.row(v) = c.weights(v, 0) * x.row(c.corners(v, 0)) + c.weights(v, 1) * x.row(c.corners(v, 1)) +
                 c.weights(v, 2) * x.row(c.corners(v, 2));
  }
  return out;
}

Eigen::VectorXi Correspondence::transfer_labels(const Eigen::VectorXi& labels, int unmapped_label) const {
  const Correspondence& c = *this;
  if (labels.size() != c.target_vertices)
    throw InvalidInputError("transfer: the labels have " + std::to_string(labels.size()) +
                            " entries, the correspondence's target " + std::to_string(c.target_vertices) +
                            " vertices");
  const int n = static_cast<int>(c.corners.rows());
  Eigen::VectorXi out = Eigen::VectorXi::Constant(n, unmapped_label);
  for (int v = 0; v < n; ++v) {
    if (c.is_mapped(v)) out[v] = labels[c.dominant_corner(v)];
  }
  return out;
}

}  // namespace gcmap
