// Feature graphs of image pairs: landmarks read from files, a common constrained Delaunay graph pruned to be plane in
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
#include "gcmap/io/bytes.hpp"

namespace gcmap::morph {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;

Landmarks landmarks_from_json(const nlohmann::json& j, const std::string& path) {
  const nlohmann::json* pts = &j;
  if (j.is_object()) {
    if (j.contains("landmarks") && j["landmarks"].is_object() && j["landmarks"].contains("points"))
      pts = &j["landmarks"]["points"];
    else if (j.contains("points"))
      pts = &j["points"];
    else
      throw IoError(path + ": JSON landmarks need a \"points\" array");
  }
  if (!pts->is_array()) throw IoError(path + ": \"points\" is not an array");
  Landmarks l;
  l.points.resize(static_cast<Eigen::Index>(pts->size()), 2);
  for (size_t i = 0; i < pts->size(); ++i) {
    const auto& p = (*pts)[i];
    if (!p.is_array() || p.size() < 2 || !p[0].is_number() || !p[1].is_number())
      throw IoError(path + ": point " + std::to_string(i) + " is not [x, y]");
    l.points(static_cast<Eigen::Index>(i), 0) = p[0].get<double>();
    l.points(static_cast<Eigen::Index>(i), 1) = p[1].get<double>();
  }
  return l;
}

// Whether segments pq and rs cross (share no endpoint; touching or overlapping counts as crossing).
bool cross(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r, const Eigen::Vector2d& s) {
  auto orient = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    const double d = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    return d > 0 ? 1 : (d < 0 ? -1 : 0);
  };
  auto on = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {  // c on segment ab
    return std::min(a.x(), b.x()) <= c.x() && c.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= c.y() &&
           c.y() <= std::max(a.y(), b.y());
  };
  const int o1 = orient(p, q, r), o2 = orient(p, q, s), o3 = orient(r, s, p), o4 = orient(r, s, q);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && on(p, q, r)) || (o2 == 0 && on(p, q, s)) || (o3 == 0 && on(r, s, p)) || (o4 == 0 && on(r, s, q));
}

FeatureGraph frame_points(const Landmarks& l, int w, int h, int per_side, const std::string& which,
                          const std::string& landmark_file) {
  if (w < 2 || h < 2) throw InvalidInputError(which + ": the image is smaller than 2×2 pixels");
  const int n = static_cast<int>(l.points.rows());
  FeatureGraph g;
  g.width = w, g.height = h, g.landmarks = n;
  g.points.resize(n + 4 + 4 * per_side, 2);
  for (int i = 0; i < n; ++i) {
    const double x = l.points(i, 0), y = l.points(i, 1);
    if (!std::isfinite(x) || !std::isfinite(y) || x < 0.5 || y < 0.5 || x > w - 1.5 || y > h - 1.5)
      throw InvalidInputError((landmark_file.empty() ? which : landmark_file) + ": landmark " +
                              std::to_string(i + 1) + " at (" + std::to_string(x) + ", " + std::to_string(y) +
                              ") is not inside the " + std::to_string(w) + "×" + std::to_string(h) +
                              " image " + which + " (at least 0.5 px from its border)");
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

Landmarks read_landmarks(const std::string& path) {
  const std::string text = io::read_file_bytes(path);
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && (text[first] == '[' || text[first] == '{')) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const std::exception& e) {
      throw IoError(path + ": not valid JSON (" + e.what() + ")");
    }
    return landmarks_from_json(j, path);
  }
  std::vector<std::array<double, 2>> pts;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto s = line.find_first_not_of(" \t");
    if (s == std::string::npos || line[s] == '#') continue;
    std::replace(line.begin(), line.end(), ';', ',');
    std::replace(line.begin(), line.end(), '\t', ',');
    std::istringstream cols(line);
    std::string a, b;
    std::getline(cols, a, ',');
    std::getline(cols, b, ',');
    char* end_a = nullptr;
    char* end_b = nullptr;
    const double x = std::strtod(a.c_str(), &end_a), y = std::strtod(b.c_str(), &end_b);
    const bool ok = end_a != a.c_str() && end_b != b.c_str() && std::isfinite(x) && std::isfinite(y);
    if (!ok) {
      if (pts.empty() && !header_seen) {  // one header line before the data
        header_seen = true;
        continue;
      }
      throw IoError(path + ":" + std::to_string(lineno) + ": expected 'x,y', got '" + line + "'");
    }
    pts.push_back({x, y});
  }
  Landmarks l;
  l.points.resize(static_cast<Eigen::Index>(pts.size()), 2);
  for (size_t i = 0; i < pts.size(); ++i) l.points.row(static_cast<Eigen::Index>(i)) << pts[i][0], pts[i][1];
  if (pts.empty()) throw IoError(path + ": no landmarks");
  return l;
}

FeatureGraphPair pair_landmark_graph(const Landmarks& la, int wa, int ha, const Landmarks& lb, int wb, int hb,
                                     const PairGraphOptions& o) {
  if (la.points.rows() != lb.points.rows())
    throw InvalidInputError("the landmark sets differ in size: " + std::to_string(la.points.rows()) + " in A, " +
                            std::to_string(lb.points.rows()) + " in B");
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
          throw InvalidInputError((g == &out.a ? o.name_a : o.name_b) + ": landmarks " +
                                  std::to_string(i + 1) + " and " + std::to_string(j + 1) + " (rows of " +
                                  ((g == &out.a ? o.landmarks_name_a : o.landmarks_name_b).empty()
                                       ? std::string("the landmark list")
                                       : (g == &out.a ? o.landmarks_name_a : o.landmarks_name_b)) +
                                  ", from 1) are closer than 0.5 px");
  // Mean of the two normalised drawings: where the common triangulation is made.
  Eigen::MatrixX2d mean(np, 2);
  for (int i = 0; i < np; ++i)
    mean.row(i) << 0.5 * (out.a.points(i, 0) / (wa - 1) + out.b.points(i, 0) / (wb - 1)),
        0.5 * (out.a.points(i, 1) / (ha - 1) + out.b.points(i, 1) / (hb - 1));
  using Cdt = CGAL::Constrained_Delaunay_triangulation_2<
      K, CGAL::Triangulation_data_structure_2<Vb, CGAL::Constrained_triangulation_face_base_2<K>>, CGAL::Exact_predicates_tag>;
  Cdt cdt;
  std::vector<Cdt::Vertex_handle> vh(np);
  for (int i = 0; i < np; ++i) {
    vh[i] = cdt.insert(Cdt::Point(mean(i, 0), mean(i, 1)));
    vh[i]->info() = i;
  }
  if (cdt.number_of_vertices() != static_cast<size_t>(np))
    throw InvalidInputError("two graph points coincide in the mean of the two landmark drawings");
  auto valid = [&](const std::array<int, 2>& e) { return e[0] >= 0 && e[1] >= 0 && e[0] < n && e[1] < n && e[0] != e[1]; };
  // Required edges that cross nothing in either image (nor each other) are inserted as constraints.
  std::vector<std::array<int, 2>> kept_required;
  for (const auto& e : o.required_edges) {
    if (!valid(e)) continue;
    bool ok = true;
    for (const auto& f : kept_required) {
      if (e[0] == f[0] || e[0] == f[1] || e[1] == f[0] || e[1] == f[1]) continue;
      for (const FeatureGraph* g : {&out.a, &out.b})
        ok &= !cross(g->points.row(e[0]), g->points.row(e[1]), g->points.row(f[0]), g->points.row(f[1]));
    }
    if (ok) kept_required.push_back(e), cdt.insert_constraint(vh[e[0]], vh[e[1]]);
  }
  std::set<std::array<int, 2>> border(out.a.edges.begin(), out.a.edges.end());
  for (auto e : out.a.edges) border.insert({e[1], e[0]});
  std::vector<std::array<int, 2>> edges;
  for (auto it = cdt.finite_edges_begin(); it != cdt.finite_edges_end(); ++it) {
    const int i = it->first->vertex(Cdt::cw(it->second))->info(), j = it->first->vertex(Cdt::ccw(it->second))->info();
    if (i < 0 || j < 0) throw InvalidInputError("two graph points coincide in the mean drawing");
    if (border.count({i, j})) continue;
    edges.push_back({std::min(i, j), std::max(i, j)});
  }
  // Remove edges that cross in either drawing, the one with most crossings (then the longest) first.
  std::vector<char> alive(edges.size(), 1);
  while (true) {
    std::vector<int> count(edges.size(), 0);
    int total = 0;
    for (size_t e = 0; e < edges.size(); ++e) {
      if (!alive[e]) continue;
      for (size_t f = e + 1; f < edges.size(); ++f) {
        if (!alive[f]) continue;
        const auto &p = edges[e], &q = edges[f];
        if (p[0] == q[0] || p[0] == q[1] || p[1] == q[0] || p[1] == q[1]) continue;
        bool c = false;
        for (const FeatureGraph* g : {&out.a, &out.b})
          c |= cross(g->points.row(p[0]), g->points.row(p[1]), g->points.row(q[0]), g->points.row(q[1]));
        if (c) ++count[e], ++count[f], ++total;
      }
    }
    if (total == 0) break;
    size_t worst = 0;
    double worst_len = -1;
    for (size_t e = 0; e < edges.size(); ++e) {
      if (!alive[e] || count[e] == 0) continue;
      const double len = (mean.row(edges[e][0]) - mean.row(edges[e][1])).norm();
      if (count[e] > count[worst] || (count[e] == count[worst] && len > worst_len) || count[worst] == 0)
        worst = e, worst_len = len;
    }
    alive[worst] = 0;
    ++out.dropped_edges;
  }
  for (size_t e = 0; e < edges.size(); ++e)
    if (alive[e]) out.a.edges.push_back(edges[e]), out.b.edges.push_back(edges[e]);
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
  return F;
}

}  // namespace gcmap::morph
