// The checks every planar map must pass (METHOD §3.4) and its distortion figures.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "gcmap/map/planar_map.hpp"
#include "gcmap/mesh/planar_geometry.hpp"

namespace gcmap {

namespace {
double signed_area(const Mesh& mesh, const Eigen::MatrixX2d& uv, int f) {
  return 0.5 * face_signed_area2(mesh.F, uv, f);
}
}  // namespace

void measure_distortion(const Mesh& mesh, const Eigen::MatrixX2d& uv, MapChecks& c) {
  const int nf = mesh.num_faces();
  double area2 = 0, area3 = 0;
  Eigen::VectorXd a2(nf), a3(nf);
  for (int f = 0; f < nf; ++f) {
    a2[f] = signed_area(mesh, uv, f);
    const Eigen::Vector3d q0 = mesh.V.row(mesh.F(f, 0)), q1 = mesh.V.row(mesh.F(f, 1)),
                          q2 = mesh.V.row(mesh.F(f, 2));
    a3[f] = 0.5 * (q1 - q0).cross(q2 - q0).norm();
    area2 += std::fabs(a2[f]);
    area3 += a3[f];
  }
  double angle_err = 0, log_area = 0, energy = 0;
  int log_count = 0;
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int i = mesh.F(f, k), j = mesh.F(f, (k + 1) % 3), l = mesh.F(f, (k + 2) % 3);
      const Eigen::Vector2d u1 = uv.row(j) - uv.row(i), u2 = uv.row(l) - uv.row(i);
      const Eigen::Vector3d w1 = mesh.V.row(j) - mesh.V.row(i), w2 = mesh.V.row(l) - mesh.V.row(i);
      const double ang2 = std::atan2(std::fabs(u1.x() * u2.y() - u1.y() * u2.x()), u1.dot(u2));
      const double ang3 = std::atan2(w1.cross(w2).norm(), w1.dot(w2));
      angle_err += std::fabs(ang2 - ang3);
      // Dirichlet energy: ¼ Σ cot θ_k |u_j − u_l|², θ measured in 3D.
      const double s = w1.cross(w2).norm();
      if (s > 0) energy += 0.25 * (w1.dot(w2) / s) * (uv.row(j) - uv.row(l)).squaredNorm();
    }
    if (a2[f] > 0 && a3[f] > 0) {
      log_area += std::fabs(std::log((a2[f] / area2) / (a3[f] / area3)));
      ++log_count;
    }
  }
  c.mean_angle_distortion = angle_err / (3.0 * nf);
  c.mean_log_area_distortion = log_count ? log_area / log_count : 0;
  c.dirichlet_energy = energy;
}

MapChecks check_map(const Mesh& mesh, const Eigen::MatrixX2d& uv, const ConstraintGraph* cg,
                    bool straight_boundary) {
  MapChecks c;
  const int nf = mesh.num_faces();
  // Area floors: relative to the median face and to the domain (the sum of the face areas).
  Eigen::VectorXd areas(nf);
  for (int f = 0; f < nf; ++f) areas[f] = signed_area(mesh, uv, f);
  double floor = 0;
  if (nf > 0) {
    std::vector<double> sorted(areas.data(), areas.data() + nf);
    std::nth_element(sorted.begin(), sorted.begin() + nf / 2, sorted.end());
    const double median = sorted[nf / 2];
    floor = std::max(kFaceAreaFloorOfMedian * median, kFaceAreaFloorOfDomain * areas.cwiseAbs().sum());
    c.min_face_area_ratio = median > 0 ? std::max(0.0, areas.minCoeff()) / median : 0.0;
  }
  for (int f = 0; f < nf; ++f) {
    // Degenerate relative to the triangle's own size (a strongly compressed region has tiny, valid
    // triangles), or below the area floors.
    const double a = areas[f];
    const Eigen::Vector2d p0 = uv.row(mesh.F(f, 0)), p1 = uv.row(mesh.F(f, 1)), p2 = uv.row(mesh.F(f, 2));
    const double l2 = std::max({(p1 - p0).squaredNorm(), (p2 - p1).squaredNorm(), (p0 - p2).squaredNorm()});
    const double tol = 1e-12 * l2;
    if (!(2 * a > tol)) {
      if (2 * a < -tol)
        ++c.flipped;
      else
        ++c.degenerate;
    } else if (a < floor) {
      ++c.degenerate;
      ++c.below_area_floor;
    }
  }
  if (!cg) return c;
  // Straight edges: distance of every chain vertex from the segment between the chain's nodes.
  const double diameter = 2.0 * uv.rowwise().norm().maxCoeff();
  for (const auto& e : cg->graph.edges) {
    if ((e.on_boundary() && !straight_boundary) || e.from < 0 || e.from == e.to) continue;
    const Eigen::Vector2d a = uv.row(e.vertices.front()), b = uv.row(e.vertices.back());
    const Eigen::Vector2d d = b - a;
    const double len = d.norm();
    double worst = 0;
    for (int v : e.vertices) {
      const Eigen::Vector2d p = uv.row(v);
      const double dist =
          len > 0 ? std::fabs(d.x() * (p - a).y() - d.y() * (p - a).x()) / len : (p - a).norm();
      worst = std::max(worst, dist);
    }
    worst /= diameter;
    c.max_edge_deviation = std::max(c.max_edge_deviation, worst);
    if (worst > 1e-9) ++c.crooked_edges;
  }
  // Convex regions: the outer boundary cycle (region on the left) never turns right.
  for (const auto& r : cg->graph.regions) {
    const auto& cyc = r.cycles[0];
    const int n = static_cast<int>(cyc.size());
    bool convex = true;
    for (int i = 0; i < n && convex; ++i) {
      const Eigen::Vector2d p0 = uv.row(cyc[(i + n - 1) % n]), p1 = uv.row(cyc[i]),
                            p2 = uv.row(cyc[(i + 1) % n]);
      const Eigen::Vector2d u = p1 - p0, w = p2 - p1;
      const double nu = u.norm(), nw = w.norm();
      if (nu == 0 || nw == 0) continue;
      const double sin_turn = (u.x() * w.y() - u.y() * w.x()) / (nu * nw);
      if (sin_turn < -1e-7) convex = false;
    }
    if (!convex) ++c.nonconvex_regions;
  }
  return c;
}

std::vector<RegionFault> region_faults(const Mesh& ms, const Eigen::MatrixX2d& h,
                                       const ConstraintGraph& cgs) {
  const int nf = ms.num_faces();
  std::vector<double> a(nf);
  for (int f = 0; f < nf; ++f) a[f] = signed_area(ms, h, f);
  if (nf == 0) return {};
  // The same tests as check_map: sign relative to the face's size, then the area floors.
  std::vector<double> sorted = a;
  std::nth_element(sorted.begin(), sorted.begin() + nf / 2, sorted.end());
  double total = 0;
  for (double x : a) total += std::fabs(x);
  const double floor = std::max(kFaceAreaFloorOfMedian * sorted[nf / 2], kFaceAreaFloorOfDomain * total);
  std::map<int, RegionFault> by;
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector2d p0 = h.row(ms.F(f, 0)), p1 = h.row(ms.F(f, 1)), p2 = h.row(ms.F(f, 2));
    const double l2 = std::max({(p1 - p0).squaredNorm(), (p2 - p1).squaredNorm(), (p0 - p2).squaredNorm()});
    const double tol = 1e-12 * l2;
    const bool flipped = 2 * a[f] < -tol, degenerate = !flipped && (!(2 * a[f] > tol) || a[f] < floor);
    if (!flipped && !degenerate) continue;
    RegionFault& rf = by[cgs.face_regions[f]];
    rf.label = cgs.face_regions[f];
    rf.flipped += flipped, rf.degenerate += degenerate;
  }
  std::vector<RegionFault> out;
  for (const auto& [l, f] : by) out.push_back(f);
  std::sort(out.begin(), out.end(), [](const RegionFault& x, const RegionFault& y) {
    return x.flipped + x.degenerate > y.flipped + y.degenerate;
  });
  return out;
}

std::string describe_faults(const std::vector<RegionFault>& faults, const LabelTable& table, int max_named) {
  std::string s;
  int shown = 0;
  for (const RegionFault& f : faults) {
    if (shown == max_named) {
      s += "; and " + std::to_string(faults.size() - shown) + " more regions";
      break;
    }
    s += (s.empty() ? "" : "; ") + table.name_of(f.label) + ":";
    if (f.flipped) s += " " + std::to_string(f.flipped) + " flipped";
    if (f.degenerate)
      s += std::string(f.flipped ? "," : "") + " " + std::to_string(f.degenerate) + " degenerate";
    ++shown;
  }
  return s;
}

nlohmann::json map_checks_to_json(const MapChecks& c) {
  return {{"flipped_faces", c.flipped},
          {"degenerate_faces", c.degenerate},
          {"faces_below_area_floor", c.below_area_floor},
          {"min_face_area_over_median", c.min_face_area_ratio},
          {"max_edge_deviation", c.max_edge_deviation},
          {"crooked_edges", c.crooked_edges},
          {"nonconvex_regions", c.nonconvex_regions},
          {"mean_angle_distortion_rad", c.mean_angle_distortion},
          {"mean_log_area_distortion", c.mean_log_area_distortion},
          {"dirichlet_energy", c.dirichlet_energy}};
}

}  // namespace gcmap
