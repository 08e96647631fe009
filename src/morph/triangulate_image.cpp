// The image rectangle triangulated with the feature graph as constraints. CGAL's 2D constrained Delaunay
// mesher (Delaunay_mesher_2 with a size and angle criterion) keeps every constraint as a chain of mesh edges
// (it only splits them at inserted points) and bounds the smallest angle, which the mean-value maps and the
// bilinear warps both like.
#include "gcmap/morph/triangulate_image.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <unordered_map>

#include "gcmap/errors.hpp"

namespace gcmap::morph {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Delaunay_mesh_vertex_base_2<K>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt =
    CGAL::Constrained_Delaunay_triangulation_2<K, Tds,
                                               CGAL::No_constraint_intersection_requiring_constructions_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<Cdt>;

}  // namespace

std::string describe_image_region(const ImageMesh& m, int region) {
  std::string s =
      "region " + std::to_string(region) + " of " + (m.name.empty() ? std::string("the image") : m.name);
  if (region < 0 || region >= static_cast<int>(m.region_keys.size())) return s;
  std::string marks;
  int border = 0;
  for (int p : m.region_keys[region]) {
    if (m.landmarks >= 0 && p >= m.landmarks) {
      ++border;
      continue;
    }
    marks += (marks.empty() ? "" : ", ") + std::to_string(m.landmarks >= 0 ? p + 1 : p);
  }
  if (m.landmarks < 0) return s + " (bounded by graph points " + marks + ")";
  if (marks.empty()) return s + " (at the image border, no landmark on its boundary)";
  s += " (bounded by landmarks " + marks + " (rows of the landmark file, from 1)";
  if (border) s += " and " + std::to_string(border) + " border point" + (border > 1 ? "s" : "");
  return s + ")";
}

ImageMesh triangulate_image(const FeatureGraph& g, const ImageMeshOptions& o) {
  const int w = g.width, h = g.height;
  if (w < 2 || h < 2) throw InvalidInputError("an image mesh needs an image of at least 2×2 pixels");
  const int np = static_cast<int>(g.points.rows());
  for (int i = 0; i < np; ++i)
    if (!(g.points(i, 0) >= 0 && g.points(i, 0) <= w - 1 && g.points(i, 1) >= 0 && g.points(i, 1) <= h - 1))
      throw InvalidInputError(
          "graph point " + std::to_string(i) + " at (" + std::to_string(g.points(i, 0)) + ", " +
          std::to_string(g.points(i, 1)) + ") lies outside the " + std::to_string(w) + "×" +
          std::to_string(h) + " image" +
          (i < g.landmarks ? " (landmark " + std::to_string(i + 1) + " of the file)" : " (a border point)"));
  Cdt cdt;
  std::vector<Cdt::Vertex_handle> vh(np);
  for (int i = 0; i < np; ++i) vh[i] = cdt.insert(Cdt::Point(g.points(i, 0), g.points(i, 1)));
  if (cdt.number_of_vertices() != static_cast<size_t>(np))
    throw InvalidInputError("two graph points coincide");
  for (const auto& e : g.edges) {
    if (e[0] < 0 || e[1] < 0 || e[0] >= np || e[1] >= np || e[0] == e[1])
      throw InvalidInputError("graph edge (" + std::to_string(e[0]) + ", " + std::to_string(e[1]) +
                              ") is not valid");
    try {
      cdt.insert_constraint(vh[e[0]], vh[e[1]]);
    } catch (const Cdt::Intersection_of_constraints_exception&) {
      throw InvalidInputError("graph edge (" + std::to_string(e[0]) + ", " + std::to_string(e[1]) +
                              ") crosses another graph edge");
    }
  }
  for (int i = 0; i < g.landmarks && o.landmark_fan > 0; ++i) {
    double nearest = 1e300;
    for (int j = 0; j < np; ++j)
      if (j != i) nearest = std::min(nearest, (g.points.row(i) - g.points.row(j)).norm());
    const double r = 0.25 * nearest;
    for (int k = 0; k < o.landmark_fan; ++k) {
      const double a = 2 * M_PI * (k + 0.5) / o.landmark_fan;
      const double x = g.points(i, 0) + r * std::cos(a), y = g.points(i, 1) + r * std::sin(a);
      if (x > 0 && y > 0 && x < w - 1 && y < h - 1) cdt.insert(Cdt::Point(x, y));
    }
  }
  const double max_edge = o.max_edge > 0 ? o.max_edge : (w + h) / 80.0;
  try {
    CGAL::refine_Delaunay_mesh_2(cdt, Criteria(o.angle_bound, max_edge));
  } catch (const Cdt::Intersection_of_constraints_exception&) {
    throw InvalidInputError("graph edges cross (found while refining the mesh)");
  }
  ImageMesh m;
  m.width = w, m.height = h;
  std::unordered_map<Cdt::Vertex_handle, int> index;
  const int nv = static_cast<int>(cdt.number_of_vertices());
  m.mesh.V.resize(nv, 3);
  m.vertex_point.assign(nv, -1);
  m.pinned.assign(nv, 0);
  // Vertices by position and faces in index order, not in CGAL's order (which follows the addresses of its
  // memory blocks, so the same input gave differently numbered meshes from run to run).
  std::vector<Cdt::Vertex_handle> vertices;
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) vertices.push_back(v);
  std::sort(vertices.begin(), vertices.end(), [](Cdt::Vertex_handle a, Cdt::Vertex_handle b) {
    return std::make_pair(a->point().x(), a->point().y()) < std::make_pair(b->point().x(), b->point().y());
  });
  for (int k = 0; k < nv; ++k) {
    index[vertices[k]] = k;
    m.mesh.V.row(k) << vertices[k]->point().x(), vertices[k]->point().y(), 0.0;
  }
  m.point_vertex.resize(np);
  for (int i = 0; i < np; ++i) {
    m.point_vertex[i] = index.at(vh[i]);
    m.vertex_point[m.point_vertex[i]] = i;
    m.pinned[m.point_vertex[i]] = 1;
  }
  for (int c = 0; c < 4; ++c) m.corners[c] = m.point_vertex[g.corners[c]];
  // Faces, and regions as the connected sets of faces across unconstrained edges.
  std::unordered_map<Cdt::Face_handle, int> findex;
  std::vector<std::pair<std::array<int, 3>, Cdt::Face_handle>> ordered;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    std::array<int, 3> c{index.at(f->vertex(0)), index.at(f->vertex(1)), index.at(f->vertex(2))};
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    ordered.emplace_back(c, f);
  }
  std::sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Cdt::Face_handle> faces;
  const int nf = static_cast<int>(ordered.size());
  m.mesh.F.resize(nf, 3);
  for (int f = 0; f < nf; ++f) {
    findex[ordered[f].second] = f;
    faces.push_back(ordered[f].second);
    m.mesh.F.row(f) << ordered[f].first[0], ordered[f].first[1], ordered[f].first[2];
  }
  std::vector<int> comp(nf, -1);
  int ncomp = 0;
  for (int f0 = 0; f0 < nf; ++f0) {
    if (comp[f0] >= 0) continue;
    std::vector<int> stack{f0};
    comp[f0] = ncomp;
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (int j = 0; j < 3; ++j) {
        if (faces[f]->is_constrained(j)) continue;
        const auto nb = faces[f]->neighbor(j);
        if (cdt.is_infinite(nb)) continue;
        const int fn = findex.at(nb);
        if (comp[fn] < 0) comp[fn] = ncomp, stack.push_back(fn);
      }
    }
    ++ncomp;
  }
  // Region keys: the graph points on each region's boundary (constrained edges' ends and the image border).
  std::vector<std::set<int>> keys(ncomp);
  for (int f = 0; f < nf; ++f)
    for (int j = 0; j < 3; ++j) {
      const bool graph_edge = faces[f]->is_constrained(j) || cdt.is_infinite(faces[f]->neighbor(j));
      if (!graph_edge) continue;
      for (int s : {Cdt::cw(j), Cdt::ccw(j)}) {
        const int p = m.vertex_point[index.at(faces[f]->vertex(s))];
        if (p >= 0) keys[comp[f]].insert(p);
      }
    }
  std::vector<int> order(ncomp);
  for (int i = 0; i < ncomp; ++i) order[i] = i;
  std::vector<std::vector<int>> kv(ncomp);
  for (int i = 0; i < ncomp; ++i) kv[i].assign(keys[i].begin(), keys[i].end());
  std::sort(order.begin(), order.end(), [&](int a, int b) { return kv[a] < kv[b]; });
  std::vector<int> rank(ncomp);
  for (int i = 0; i < ncomp; ++i) rank[order[i]] = i;
  for (int i = 0; i + 1 < ncomp; ++i)
    if (kv[order[i]] == kv[order[i + 1]])
      throw InvalidInputError(
          "two graph regions are bounded by the same graph points (a graph edge with the same region on both "
          "sides)");
  m.regions = ncomp;
  m.region_keys.resize(ncomp);
  for (int i = 0; i < ncomp; ++i) m.region_keys[rank[i]] = kv[i];
  m.face_regions.resize(nf);
  for (int f = 0; f < nf; ++f) m.face_regions[f] = rank[comp[f]];
  return m;
}

}  // namespace gcmap::morph
