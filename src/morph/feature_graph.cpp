// Feature graphs of image pairs: a common constrained Delaunay graph pruned to be plane in
// both images, the iBUG-68 curve design.
#include "gcmap/morph/feature_graph.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "gcmap/errors.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/mesh/mesh.hpp"
#include "gcmap/mesh/planar_geometry.hpp"

namespace gcmap::morph {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;

double signed_area2(const Eigen::MatrixX2d& p, const std::vector<int>& cycle) {
  double a = 0;
  for (size_t k = 0; k < cycle.size(); ++k) {
    const int i = cycle[k], j = cycle[(k + 1) % cycle.size()];
    a += p(i, 0) * p(j, 1) - p(j, 0) * p(i, 1);
  }
  return a;
}

FeatureGraph frame_points(const io::ImageLandmarks& l, int w, int h, int per_side, const std::string& which,
                          const std::string& landmark_file) {
  if (w < 2 || h < 2) throw InvalidInputError(which + ": the image is smaller than 2×2 pixels");
  const int n = static_cast<int>(l.points.rows());
  FeatureGraph g;
  g.width = w, g.height = h, g.landmarks = n;
  g.points.resize(n + 4 + 4 * per_side, 2);
  for (int i = 0; i < n; ++i) {
    const double x = l.points(i, 0), y = l.points(i, 1);
    if (!std::isfinite(x) || !std::isfinite(y) || x < 0.5 || y < 0.5 || x > w - 1.5 || y > h - 1.5)
      throw InvalidInputError(l.describe(i) + " of image " + which + " at (" + std::to_string(x) + ", " +
                              std::to_string(y) + ") is not inside the " + std::to_string(w) + "×" +
                              std::to_string(h) + " image (at least 0.5 px from its border)");
    g.points.row(i) << x, y;
  }
  const Eigen::RowVector2d c[4] = {{0, 0}, {w - 1.0, 0}, {w - 1.0, h - 1.0}, {0, h - 1.0}};
  for (int k = 0; k < 4; ++k) g.corners[k] = n + k, g.points.row(n + k) = c[k];
  // Border: corner k, its side's points, corner k+1: the border segments in order.
  int next = n + 4;
  for (int k = 0; k < 4; ++k) {
    int prev = n + k;
    for (int i = 1; i <= per_side; ++i) {
      const double f = double(i) / (per_side + 1);
      // Clamped: (1 − f)·c + f·c' can round past w − 1 (then "graph point ... lies outside the image").
      const Eigen::RowVector2d p = (1 - f) * c[k] + f * c[(k + 1) % 4];
      g.points.row(next) << std::clamp(p[0], 0.0, w - 1.0), std::clamp(p[1], 0.0, h - 1.0);
      g.edges.push_back({prev, next});
      prev = next++;
    }
    g.edges.push_back({prev, n + (k + 1) % 4});
  }
  return g;
}

}  // namespace

FeatureGraphPair pair_landmark_graph(const io::ImageLandmarks& la, int wa, int ha,
                                     const io::ImageLandmarks& lb, int wb, int hb,
                                     const PairGraphOptions& o) {
  if (la.points.rows() != lb.points.rows())
    throw InvalidInputError("the landmark sets differ in size: " + std::to_string(la.points.rows()) +
                            " in A, " + std::to_string(lb.points.rows()) + " in B");
  if (la.points.rows() < 1) throw InvalidInputError("no landmarks");
  const int per_side = std::max(0, o.border_points_per_side);
  FeatureGraphPair out;
  out.a = frame_points(la, wa, ha, per_side, o.name_a, o.landmarks_name_a);
  out.b = frame_points(lb, wb, hb, per_side, o.name_b, o.landmarks_name_b);
  const int np = static_cast<int>(out.a.points.rows()), n = out.a.landmarks;
  for (const FeatureGraph* g : {&out.a, &out.b})
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        if ((g->points.row(i) - g->points.row(j)).norm() < 0.5)
          throw InvalidInputError((g == &out.a ? la : lb).describe(i) + " and " + std::to_string(j) +
                                  " of image " + (g == &out.a ? o.name_a : o.name_b) +
                                  " are closer than 0.5 px");
  // Mean of the two drawings, B's scaled to A's size: where the common triangulation is made.
  Eigen::MatrixX2d mean(np, 2);
  for (int i = 0; i < np; ++i)
    mean.row(i) << 0.5 * (out.a.points(i, 0) + out.b.points(i, 0) * (wa - 1) / (wb - 1)),
        0.5 * (out.a.points(i, 1) + out.b.points(i, 1) * (ha - 1) / (hb - 1));
  using Cdt = CGAL::Constrained_Delaunay_triangulation_2<
      K, CGAL::Triangulation_data_structure_2<Vb, CGAL::Constrained_triangulation_face_base_2<K>>,
      CGAL::Exact_predicates_tag>;
  Cdt cdt;
  std::vector<Cdt::Vertex_handle> vh(np);
  for (int i = 0; i < np; ++i) {
    vh[i] = cdt.insert(Cdt::Point(mean(i, 0), mean(i, 1)));
    vh[i]->info() = i;
  }
  if (cdt.number_of_vertices() != static_cast<size_t>(np))
    throw InvalidInputError("two graph points coincide in the mean of the two landmark drawings");
  auto valid = [&](const std::array<int, 2>& e) {
    return e[0] >= 0 && e[1] >= 0 && e[0] < n && e[1] < n && e[0] != e[1];
  };
  // Required edges that cross nothing in either image (nor each other) are inserted as constraints.
  std::vector<std::array<int, 2>> kept_required;
  for (const auto& e : o.required_edges) {
    if (!valid(e)) continue;
    bool ok = true;
    for (const auto& f : kept_required) {
      if (e[0] == f[0] || e[0] == f[1] || e[1] == f[0] || e[1] == f[1]) continue;
      for (const FeatureGraph* g : {&out.a, &out.b})
        ok &= !segments_intersect(g->points.row(e[0]), g->points.row(e[1]), g->points.row(f[0]),
                                  g->points.row(f[1]));
    }
    if (ok) kept_required.push_back(e), cdt.insert_constraint(vh[e[0]], vh[e[1]]);
  }
  std::set<std::array<int, 2>> border, required;
  for (auto e : out.a.edges) border.insert({std::min(e[0], e[1]), std::max(e[0], e[1])});
  for (auto e : kept_required) required.insert({std::min(e[0], e[1]), std::max(e[0], e[1])});
  // Regions: the triangles (counter-clockwise in the mean), then merged where a region is not a simple
  // counter-clockwise polygon in both drawings.
  std::vector<std::vector<int>> regions;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    std::vector<int> c;
    for (int k = 0; k < 3; ++k) c.push_back(f->vertex(k)->info());
    if (std::any_of(c.begin(), c.end(), [](int i) { return i < 0; }))
      throw InvalidInputError("two graph points coincide in the mean drawing");
    regions.push_back(std::move(c));
  }
  // In point order, not CGAL's (which follows its blocks' addresses and changes from run to run).
  for (auto& c : regions) std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
  std::sort(regions.begin(), regions.end());
  auto good_in = [&](const std::vector<int>& c, const FeatureGraph& g) {
    const double scale = double(g.width) * g.height;
    if (signed_area2(g.points, c) <= 1e-9 * scale) return false;
    if (c.size() == 3) return true;
    const size_t m = c.size();
    for (size_t e = 0; e < m; ++e)
      for (size_t f = e + 2; f < m; ++f) {
        if (e == 0 && f == m - 1) continue;  // adjacent through the closing vertex
        if (segments_intersect(g.points.row(c[e]), g.points.row(c[(e + 1) % m]), g.points.row(c[f]),
                               g.points.row(c[(f + 1) % m])))
          return false;
      }
    return true;
  };
  auto good = [&](const std::vector<int>& c) { return good_in(c, out.a) && good_in(c, out.b); };
  for (const auto& c : regions) out.flipped_triangles += !good(c);
  // Merges region P with its neighbour across P's edge (u, v): P from v round to u, then Q from u round to v.
  auto merged = [](const std::vector<int>& p, size_t k, const std::vector<int>& q) {
    const int u = p[k];
    std::vector<int> c;
    for (size_t i = 0; i < p.size(); ++i) c.push_back(p[(k + 1 + i) % p.size()]);  // v … u
    const size_t qu = std::find(q.begin(), q.end(), u) - q.begin();
    for (size_t i = 1; i + 1 < q.size(); ++i) c.push_back(q[(qu + i) % q.size()]);  // after u, before v
    return c;
  };
  std::vector<char> alive(regions.size(), 1);
  while (true) {
    int bad = -1;
    for (size_t r = 0; r < regions.size() && bad < 0; ++r)
      if (alive[r] && !good(regions[r])) bad = static_cast<int>(r);
    if (bad < 0) break;
    const std::vector<int>& p = regions[bad];
    // Candidates: p's edges that are not on the border, with the region on their other side.
    struct Candidate {
      size_t k;
      int other;
      std::vector<int> cycle;
      bool good, required;
      double length;
    };
    std::vector<Candidate> cand;
    for (size_t k = 0; k < p.size(); ++k) {
      const int u = p[k], v = p[(k + 1) % p.size()];
      if (border.count({std::min(u, v), std::max(u, v)})) continue;
      int other = -1;
      for (size_t r = 0; r < regions.size() && other < 0; ++r) {
        if (!alive[r] || static_cast<int>(r) == bad) continue;
        const auto& q = regions[r];
        for (size_t i = 0; i < q.size(); ++i)
          if (q[i] == v && q[(i + 1) % q.size()] == u) other = static_cast<int>(r);
      }
      if (other < 0) continue;
      std::vector<int> c = merged(p, k, regions[other]);
      std::vector<int> sorted = c;
      std::sort(sorted.begin(), sorted.end());
      if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
        continue;  // would leave a slit or a hole
      const bool req = required.count({std::min(u, v), std::max(u, v)}) > 0;
      cand.push_back({k, other, std::move(c), false, req, (mean.row(u) - mean.row(v)).norm()});
      cand.back().good = good(cand.back().cycle);
    }
    if (cand.empty()) {
      // Name the landmarks of the region, and the image where it turns.
      std::string which = !good_in(p, out.a) ? "A" : "B";
      std::string names;
      int shown = 0;
      for (int i : p)
        if (i < n) names += (shown++ ? ", " : "") + la.describe(i);
      if (names.empty()) names = "only border points";
      throw InvalidInputError(
          "the landmarks " + names + " turn the other way round in image " + which +
          " than in the other image (their triangle is flipped) and no neighbouring region can take them in: "
          "check "
          "that both files list the same points in the same order; if they do, leave one of these landmarks "
          "out of "
          "both files (or move it so it lies on the same side of the others in both images)");
    }
    std::stable_sort(cand.begin(), cand.end(), [](const Candidate& x, const Candidate& y) {
      if (x.good != y.good) return x.good;
      if (x.required != y.required) return !x.required;
      return x.length > y.length;
    });
    Candidate& c = cand.front();
    regions[bad] = std::move(c.cycle);
    alive[c.other] = 0;
    ++out.dropped_edges;
  }
  std::set<std::array<int, 2>> edges;
  for (size_t r = 0; r < regions.size(); ++r) {
    if (!alive[r]) continue;
    const auto& c = regions[r];
    for (size_t k = 0; k < c.size(); ++k) {
      const std::array<int, 2> e{std::min(c[k], c[(k + 1) % c.size()]),
                                 std::max(c[k], c[(k + 1) % c.size()])};
      if (!border.count(e)) edges.insert(e);
    }
  }
  for (const auto& e : edges) out.a.edges.push_back(e), out.b.edges.push_back(e);
  return out;
}

std::vector<std::array<int, 2>> ibug68_curves() {
  std::vector<std::array<int, 2>> e;
  auto chain = [&](int from, int to, bool closed) {
    for (int i = from; i < to; ++i) e.push_back({i, i + 1});
    if (closed) e.push_back({to, from});
  };
  chain(0, 16, false);   // jaw line
  chain(17, 21, false);  // right brow
  chain(22, 26, false);  // left brow
  chain(27, 30, false);  // nose bridge
  chain(31, 35, false);  // nose base
  chain(36, 41, true);   // right eye
  chain(42, 47, true);   // left eye
  chain(48, 59, true);   // outer lip
  chain(60, 67, true);   // inner lip
  return e;
}

Eigen::MatrixX3i delaunay_triangles(const Eigen::MatrixX2d& points) {
  using Dt = CGAL::Delaunay_triangulation_2<K, CGAL::Triangulation_data_structure_2<Vb>>;
  Dt dt;
  for (int i = 0; i < points.rows(); ++i) {
    auto v = dt.insert(Dt::Point(points(i, 0), points(i, 1)));
    v->info() = i;
  }
  Eigen::MatrixX3i F(static_cast<Eigen::Index>(dt.number_of_faces()), 3);
  int k = 0;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f, ++k)
    F.row(k) << f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info();
  return canonical_face_order(F);
}

}  // namespace gcmap::morph
