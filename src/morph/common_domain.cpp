// One drawing domain for two surfaces' landmark graphs (see common_domain.hpp).
#include "common_domain.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "gcmap/errors.hpp"
#include "gcmap/map/injective_spread.hpp"
#include "gcmap/mesh/mesh.hpp"
#include "gcmap/mesh/planar_geometry.hpp"
#include "gcmap/morph/morph_surfaces.hpp"

namespace gcmap::morph::detail {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<
    K, CGAL::Triangulation_data_structure_2<Vb, CGAL::Constrained_triangulation_face_base_2<K>>,
    CGAL::Exact_predicates_tag>;

bool inside_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    if ((poly[i].y() > p.y()) != (poly[j].y() > p.y()) &&
        p.x() <
            (poly[j].x() - poly[i].x()) * (p.y() - poly[i].y()) / (poly[j].y() - poly[i].y()) + poly[i].x())
      in = !in;
  return in;
}

}  // namespace

std::vector<Eigen::Vector2d> common_layout(const Eigen::MatrixX3d& pa, const Eigen::MatrixX3d& pb,
                                           const Eigen::Vector3d& normal,
                                           const std::vector<Eigen::Vector2d>& ua,
                                           const std::vector<Eigen::Vector2d>& ub, double max_radius) {
  const int L = static_cast<int>(pa.rows());
  const Eigen::MatrixX3d m = 0.5 * (pa + fit_similarity(pb, pa).apply(pb));
  const Eigen::RowVector3d centre = m.colwise().mean();
  const Eigen::MatrixX3d c = m.rowwise() - centre;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(c.transpose() * c);
  Eigen::Vector3d n = eig.eigenvectors().col(0);  // smallest spread: the plane's normal
  if (n.dot(normal) < 0) n = -n;
  Eigen::Vector3d e1 = eig.eigenvectors().col(2);
  const Eigen::Vector3d e2 = n.cross(e1);
  std::vector<Eigen::Vector2d> q(L), goal(L);
  Eigen::Vector2d qc = Eigen::Vector2d::Zero(), gc = Eigen::Vector2d::Zero();
  for (int i = 0; i < L; ++i) {
    q[i] = Eigen::Vector2d(c.row(i).dot(e1), c.row(i).dot(e2));
    goal[i] = 0.5 * (ua[i] + ub[i]);
    qc += q[i], gc += goal[i];
  }
  qc /= L, gc /= L;
  // 2D similarity (rotation, no reflection) of q onto the mean drawing, least squares.
  double sxx = 0, sxy = 0, qq = 0;
  for (int i = 0; i < L; ++i) {
    const Eigen::Vector2d a = q[i] - qc, b = goal[i] - gc;
    sxx += a.dot(b), sxy += a.x() * b.y() - a.y() * b.x(), qq += a.squaredNorm();
  }
  const double th = std::atan2(sxy, sxx), s = qq > 0 ? std::hypot(sxx, sxy) / qq : 1.0;
  const Eigen::Matrix2d R =
      (Eigen::Matrix2d() << std::cos(th), -std::sin(th), std::sin(th), std::cos(th)).finished();
  std::vector<Eigen::Vector2d> out(L);
  double far = 0;
  for (int i = 0; i < L; ++i) out[i] = gc + s * R * (q[i] - qc), far = std::max(far, out[i].norm());
  if (far > max_radius)
    for (auto& p : out) p *= max_radius / far;
  return out;
}

std::vector<Eigen::Vector2d> mean_layout(const std::vector<Eigen::Vector2d>& ua,
                                         const std::vector<Eigen::Vector2d>& ub, double max_radius) {
  std::vector<Eigen::Vector2d> out(ua.size());
  double far = 0;
  for (size_t i = 0; i < ua.size(); ++i) out[i] = 0.5 * (ua[i] + ub[i]), far = std::max(far, out[i].norm());
  if (far > max_radius)
    for (auto& p : out) p *= max_radius / far;
  return out;
}

DiskWarp warp_disk_map(const Mesh& mesh, const std::vector<int>& loop, std::vector<Eigen::Vector2d>& uv,
                       const std::vector<int>& vertices, const std::vector<Eigen::Vector2d>& targets,
                       bool renew_rest, int grid) {
  const auto t0 = std::chrono::steady_clock::now();
  DiskWarp w;
  const int nv = static_cast<int>(uv.size()), L = static_cast<int>(vertices.size());
  std::vector<Eigen::Vector2d> poly;
  for (int v : loop) poly.push_back(uv[v]);
  double lo_x = INFINITY, hi_x = -INFINITY, lo_y = INFINITY, hi_y = -INFINITY;
  for (const auto& p : poly)
    lo_x = std::min(lo_x, p.x()), hi_x = std::max(hi_x, p.x()), lo_y = std::min(lo_y, p.y()),
    hi_y = std::max(hi_y, p.y());
  const double h = std::max(hi_x - lo_x, hi_y - lo_y) / grid;
  double edge = 0;  // boundary edges longer than h get no grid point beside them closer than half an edge
  for (size_t i = 0; i < poly.size(); ++i)
    edge = std::max(edge, (poly[(i + 1) % poly.size()] - poly[i]).norm());
  const double keep_off = 0.5 * std::max(h, edge);
  const auto to_boundary = [&](const Eigen::Vector2d& p) {
    double d = INFINITY;
    for (size_t i = 0; i < poly.size(); ++i) {
      const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
      const double s = std::clamp((p - a).dot(b - a) / std::max((b - a).squaredNorm(), 1e-300), 0.0, 1.0);
      d = std::min(d, (a + s * (b - a) - p).norm());
    }
    return d;
  };
  std::vector<Eigen::Vector2d> grid_points;
  for (double y = lo_y + h / 2; y < hi_y; y += h)
    for (double x = lo_x + h / 2; x < hi_x; x += h) {
      const Eigen::Vector2d p(x, y);
      if (inside_polygon(poly, p) && to_boundary(p) >= keep_off) grid_points.push_back(p);
    }
  std::vector<std::vector<int>> vertex_faces(nv);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) vertex_faces[mesh.F(f, k)].push_back(f);
  std::vector<char> on_boundary(nv, 0);
  for (int v : loop) on_boundary[v] = 1;
  // Faces of the surface taken into the triangulation as they are (their vertices as points, their edges as
  // constraints): a face straddling the triangulation's edges can turn over where the warp's gradient jumps
  // (around a pulled landmark); taken in, with its neighbours, it becomes a triangle of the one-to-one warp.
  std::vector<char> taken(mesh.num_faces(), 0);
  std::vector<Eigen::Vector2d> out;
  for (int round = 0; round < 6; ++round) {
    // Points: boundary (held), landmarks (pulled), vertices of taken faces, the grid away from all of them.
    std::vector<int> index(nv, -1);
    std::vector<Eigen::Vector2d> pts;
    std::vector<char> fixed;
    const auto add_vertex = [&](int v) {
      if (index[v] >= 0) return;
      index[v] = static_cast<int>(pts.size());
      pts.push_back(uv[v]), fixed.push_back(on_boundary[v]);
    };
    for (int v : loop) add_vertex(v);
    for (int v : vertices) add_vertex(v);
    std::vector<int> taken_faces;
    for (int f = 0; f < mesh.num_faces(); ++f)
      if (taken[f]) {
        taken_faces.push_back(f);
        for (int k = 0; k < 3; ++k) add_vertex(mesh.F(f, k));
      }
    const int fine_points = static_cast<int>(pts.size());
    for (const Eigen::Vector2d& p : grid_points) {
      bool near = false;
      for (int i = 0; i < L && !near; ++i) near = (uv[vertices[i]] - p).norm() < 0.5 * h;
      for (int f : taken_faces) {
        if (near) break;
        const Eigen::Vector2d a = uv[mesh.F(f, 0)], b = uv[mesh.F(f, 1)], c = uv[mesh.F(f, 2)];
        near = std::min({(a - p).norm(), (b - p).norm(), (c - p).norm()}) < 0.5 * h ||
               (signed_area2(a, b, p) >= 0 && signed_area2(b, c, p) >= 0 && signed_area2(c, a, p) >= 0);
      }
      if (!near) pts.push_back(p), fixed.push_back(0);
    }
    Cdt cdt;
    std::vector<Cdt::Vertex_handle> vh(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      vh[i] = cdt.insert(Cdt::Point(pts[i].x(), pts[i].y()));
      vh[i]->info() = static_cast<int>(i);
    }
    if (cdt.number_of_vertices() != pts.size()) throw InvalidInputError("warp_disk_map: two points coincide");
    for (size_t i = 0; i < poly.size(); ++i) cdt.insert_constraint(vh[i], vh[(i + 1) % poly.size()]);
    for (int f : taken_faces)
      for (int k = 0; k < 3; ++k)
        cdt.insert_constraint(vh[index[mesh.F(f, k)]], vh[index[mesh.F(f, (k + 1) % 3)]]);
    if (cdt.number_of_vertices() != pts.size())
      throw InvalidInputError("warp_disk_map: the disk map's edges cross (it is not one-to-one)");
    const int n = static_cast<int>(pts.size());
    std::vector<Eigen::Vector3i> faces;
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
      const int a = f->vertex(0)->info(), b = f->vertex(1)->info(), c = f->vertex(2)->info();
      if (inside_polygon(poly, (pts[a] + pts[b] + pts[c]) / 3)) faces.emplace_back(a, b, c);
    }
    Eigen::MatrixX3i F(faces.size(), 3);
    for (size_t i = 0; i < faces.size(); ++i) F.row(static_cast<int>(i)) = faces[i].transpose();
    F = canonical_face_order(F);  // the warp's solves sum in face order: CGAL's order would change the result
    Eigen::MatrixX2d U(n, 2);
    Eigen::MatrixX3d rest = Eigen::MatrixX3d::Zero(n, 3);
    for (int i = 0; i < n; ++i) U.row(i) = pts[i].transpose(), rest.block<1, 2>(i, 0) = U.row(i);
    std::vector<PointTarget> goal;
    for (int i = 0; i < L; ++i) goal.push_back({index[vertices[i]], targets[i]});
    InjectiveAttractOptions ao;
    ao.renew_rest = renew_rest;
    const InjectiveAttractResult r = injective_attract(rest, F, U, fixed, goal, ao);
    w.coarse_vertices = n;
    w.iterations += r.iterations;
    w.max_distance = r.max_distance_after;
    // Every vertex of the surface through the warp: its own point, or its triangle's barycentric coordinates.
    out.assign(nv, Eigen::Vector2d::Zero());
    Cdt::Face_handle hint;
    for (int v = 0; v < nv; ++v) {
      if (index[v] >= 0 && index[v] < fine_points) {
        out[v] = r.uv.row(index[v]).transpose();
        continue;
      }
      const Cdt::Point p(uv[v].x(), uv[v].y());
      Cdt::Locate_type lt;
      int li;
      hint = cdt.locate(p, lt, li, hint);
      if (lt == Cdt::OUTSIDE_CONVEX_HULL || lt == Cdt::OUTSIDE_AFFINE_HULL || cdt.is_infinite(hint)) {
        out[v] = uv[v];
        continue;
      }
      const int a = hint->vertex(0)->info(), b = hint->vertex(1)->info(), c = hint->vertex(2)->info();
      const double area = signed_area2(pts[a], pts[b], pts[c]);
      const double la = signed_area2(uv[v], pts[b], pts[c]) / area,
                   lb = signed_area2(pts[a], uv[v], pts[c]) / area;
      out[v] = la * r.uv.row(a).transpose() + lb * r.uv.row(b).transpose() +
               (1 - la - lb) * r.uv.row(c).transpose();
    }
    std::vector<int> bad;
    for (int f = 0; f < mesh.num_faces(); ++f)
      if (!(signed_area2(out[mesh.F(f, 0)], out[mesh.F(f, 1)], out[mesh.F(f, 2)]) > 0)) bad.push_back(f);
    if (round == 0) w.flipped_faces = static_cast<int>(bad.size());
    if (bad.empty()) {
      uv = std::move(out);
      w.applied = true;
      break;
    }
    for (int f : bad)  // the face and the faces around its vertices
      for (int k = 0; k < 3; ++k)
        for (int g : vertex_faces[mesh.F(f, k)]) taken[g] = 1;
  }
  w.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return w;
}

DiskWarp warp_whole_disk_map(const Mesh& mesh, const std::vector<int>& loop, std::vector<Eigen::Vector2d>& uv,
                             const std::vector<int>& vertices, const std::vector<Eigen::Vector2d>& targets,
                             bool renew_rest) {
  const auto t0 = std::chrono::steady_clock::now();
  DiskWarp w;
  const int nv = static_cast<int>(uv.size()), L = static_cast<int>(vertices.size());
  Eigen::MatrixX2d U(nv, 2);
  Eigen::MatrixX3d rest = Eigen::MatrixX3d::Zero(nv, 3);
  for (int v = 0; v < nv; ++v) U.row(v) = uv[v].transpose(), rest.block<1, 2>(v, 0) = U.row(v);
  std::vector<char> fixed(nv, 0);
  for (int v : loop) fixed[v] = 1;
  std::vector<PointTarget> goal;
  for (int i = 0; i < L; ++i) goal.push_back({vertices[i], targets[i]});
  InjectiveAttractOptions ao;
  ao.renew_rest = renew_rest;
  const InjectiveAttractResult r = injective_attract(rest, mesh.F, U, fixed, goal, ao);
  w.iterations = r.iterations;
  w.max_distance = r.max_distance_after;
  w.coarse_vertices = nv;
  w.whole_mesh = true;
  bool positive = true;
  for (int f = 0; f < mesh.num_faces() && positive; ++f)
    positive = signed_area2(r.uv.row(mesh.F(f, 0)).transpose(), r.uv.row(mesh.F(f, 1)).transpose(),
                            r.uv.row(mesh.F(f, 2)).transpose()) > 0;
  if (positive) {
    for (int v = 0; v < nv; ++v) uv[v] = r.uv.row(v).transpose();
    w.applied = true;
  }
  w.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return w;
}

}  // namespace gcmap::morph::detail
