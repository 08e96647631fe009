#include "gcmap/mesh/insert_points.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "gcmap/errors.hpp"

namespace gcmap {

Eigen::Vector3d closest_point_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Ericson, Real-Time Collision Detection §5.1.5 (Voronoi regions of the triangle).
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  if (!std::isfinite(v) || !std::isfinite(w)) return {1, 0, 0};  // degenerate triangle
  return {1 - v - w, v, w};
}

namespace {

using Row = std::map<int, double>;

struct Inserter {
  LabeledSurface& s;
  const int n0;
  std::vector<Row> new_rows;

  explicit Inserter(LabeledSurface& surf) : s(surf), n0(surf.mesh.num_vertices()) {}

  Row row(int v) const {
    if (v >= n0) return new_rows[v - n0];
    Row r;
    for (Prolongation::InnerIterator it(s.prolongation, v); it; ++it)
      r[static_cast<int>(it.col())] = it.value();
    return r;
  }
  int add_vertex(const std::vector<std::pair<int, double>>& combo) {
    Row r;
    Eigen::RowVector3d x = Eigen::RowVector3d::Zero();
    for (auto [v, w] : combo) {
      if (w == 0) continue;
      x += w * s.mesh.V.row(v);
      for (auto [c, wc] : row(v)) r[c] += w * wc;
    }
    const int id = s.mesh.num_vertices();
    s.mesh.V.conservativeResize(id + 1, 3);
    s.mesh.V.row(id) = x;
    new_rows.push_back(std::move(r));
    return id;
  }
  void set_face(int f, int a, int b, int c) { s.mesh.F.row(f) << a, b, c; }
  int append_face(int parent, int a, int b, int c) {
    const int f = s.mesh.num_faces();
    s.mesh.F.conservativeResize(f + 1, 3);
    s.mesh.F.row(f) << a, b, c;
    s.face_labels.conservativeResize(f + 1);
    s.face_labels[f] = s.face_labels[parent];
    s.face_origin.push_back(s.face_origin[parent]);
    return f;
  }
  // Splits edge (a, b) at (1 − t)·a + t·b in every face that has it.
  int split_edge(int a, int b, double t) {
    const int x = add_vertex({{a, 1 - t}, {b, t}});
    const int nf = s.mesh.num_faces();
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) {
        const int p = s.mesh.F(f, k), q = s.mesh.F(f, (k + 1) % 3), o = s.mesh.F(f, (k + 2) % 3);
        if ((p == a && q == b) || (p == b && q == a)) {
          set_face(f, p, x, o);
          append_face(f, x, q, o);
          break;
        }
      }
    return x;
  }
  int split_face(int f, const Eigen::Vector3d& bary) {
    const int a = s.mesh.F(f, 0), b = s.mesh.F(f, 1), c = s.mesh.F(f, 2);
    const int x = add_vertex({{a, bary[0]}, {b, bary[1]}, {c, bary[2]}});
    set_face(f, a, b, x);
    append_face(f, b, c, x);
    append_face(f, c, a, x);
    return x;
  }
  void finish() {
    if (new_rows.empty()) return;
    std::vector<Eigen::Triplet<double>> t;
    for (int v = 0; v < n0; ++v)
      for (Prolongation::InnerIterator it(s.prolongation, v); it; ++it)
        t.emplace_back(v, it.col(), it.value());
    for (size_t i = 0; i < new_rows.size(); ++i)
      for (auto [c, w] : new_rows[i]) t.emplace_back(n0 + static_cast<int>(i), c, w);
    Prolongation p(s.mesh.num_vertices(), s.prolongation.cols());
    p.setFromTriplets(t.begin(), t.end());
    p.makeCompressed();
    s.prolongation = std::move(p);
  }
};

}  // namespace

PointInsertion insert_points(LabeledSurface& s, const Eigen::MatrixX3d& points, const InsertOptions& o) {
  PointInsertion out;
  if (s.mesh.num_faces() == 0) throw InvalidInputError("cannot insert points into a surface without faces");
  const double diag = (s.mesh.V.colwise().maxCoeff() - s.mesh.V.colwise().minCoeff()).norm();
  const double max_d = o.max_distance > 0 ? o.max_distance : 0.05 * diag;
  Inserter ins(s);
  const auto label = [&](int i) {
    return i < static_cast<int>(o.labels.size()) && !o.labels[i].empty() ? " (" + o.labels[i] + ")"
                                                                         : std::string();
  };
  const auto name = [&](int i) { return std::string(o.what) + " " + std::to_string(i) + label(i); };
  std::map<int, int> owner;  // vertex -> point
  for (int i = 0; i < points.rows(); ++i) {
    const Eigen::Vector3d p = points.row(i).transpose();
    if (!p.allFinite()) throw InvalidInputError(name(i) + " has a non-finite coordinate");
    int best = -1;
    double best_d2 = INFINITY;
    Eigen::Vector3d best_b(1, 0, 0);
    for (int f = 0; f < s.mesh.num_faces(); ++f) {
      const Eigen::Vector3d a = s.mesh.V.row(s.mesh.F(f, 0)), b = s.mesh.V.row(s.mesh.F(f, 1)),
                            c = s.mesh.V.row(s.mesh.F(f, 2));
      // Cheap reject by the bounding box.
      const Eigen::Vector3d lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
      const double dx = std::max({lo.x() - p.x(), 0.0, p.x() - hi.x()}),
                   dy = std::max({lo.y() - p.y(), 0.0, p.y() - hi.y()}),
                   dz = std::max({lo.z() - p.z(), 0.0, p.z() - hi.z()});
      if (dx * dx + dy * dy + dz * dz >= best_d2) continue;
      const Eigen::Vector3d bc = closest_point_barycentric(p, a, b, c);
      const double d2 = (bc[0] * a + bc[1] * b + bc[2] * c - p).squaredNorm();
      if (d2 < best_d2) best_d2 = d2, best = f, best_b = bc;
    }
    const double d = std::sqrt(best_d2);
    if (d > max_d)
      throw InvalidInputError(name(i) + " is " + std::to_string(d) +
                              " from the surface, farther than the tolerance " + std::to_string(max_d) +
                              " (is it on this surface, in the same units and frame?)");
    const int f = best;
    int corner[3] = {s.mesh.F(f, 0), s.mesh.F(f, 1), s.mesh.F(f, 2)};
    double longest = 0;
    for (int k = 0; k < 3; ++k)
      longest = std::max(longest, (s.mesh.V.row(corner[k]) - s.mesh.V.row(corner[(k + 1) % 3])).norm());
    const Eigen::Vector3d q = best_b[0] * s.mesh.V.row(corner[0]) + best_b[1] * s.mesh.V.row(corner[1]) +
                              best_b[2] * s.mesh.V.row(corner[2]);
    int vtx = -1;
    for (int k = 0; k < 3; ++k)
      if ((s.mesh.V.row(corner[k]).transpose() - q).norm() <= o.snap_fraction * longest) vtx = corner[k];
    if (vtx >= 0) {
      ++out.on_vertices;
    } else {
      int k_small = -1;
      for (int k = 0; k < 3; ++k) {
        // Distance of q from the edge opposite corner k, relative to the longest edge.
        const Eigen::Vector3d e0 = s.mesh.V.row(corner[(k + 1) % 3]), e1 = s.mesh.V.row(corner[(k + 2) % 3]);
        const double t = std::clamp((q - e0).dot(e1 - e0) / (e1 - e0).squaredNorm(), 0.0, 1.0);
        if ((e0 + t * (e1 - e0) - q).norm() <= o.snap_fraction * longest) k_small = k;
      }
      if (k_small >= 0) {
        const int a = corner[(k_small + 1) % 3], b = corner[(k_small + 2) % 3];
        const Eigen::Vector3d e0 = s.mesh.V.row(a), e1 = s.mesh.V.row(b);
        const double t = std::clamp((q - e0).dot(e1 - e0) / (e1 - e0).squaredNorm(), 0.0, 1.0);
        vtx = ins.split_edge(a, b, t);
        ++out.edges_split;
      } else {
        vtx = ins.split_face(f, best_b);
        ++out.faces_split;
      }
    }
    if (auto it = owner.find(vtx); it != owner.end())
      throw InvalidInputError(std::string(o.what) + "s " + std::to_string(it->second) + label(it->second) +
                              " and " + std::to_string(i) + label(i) + " coincide (both at surface vertex " +
                              std::to_string(vtx) + ")");
    owner[vtx] = i;
    out.vertex.push_back(vtx);
    out.distance.push_back((s.mesh.V.row(vtx) - p.transpose()).norm());
  }
  ins.finish();
  for (double d : out.distance) out.max_distance = std::max(out.max_distance, d), out.mean_distance += d;
  if (!out.distance.empty()) out.mean_distance /= static_cast<double>(out.distance.size());
  return out;
}

}  // namespace gcmap
