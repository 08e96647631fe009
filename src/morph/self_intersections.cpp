// Edge–triangle crossings of a mesh through CGAL's AABB tree of its triangles: every unique edge is a segment
// query, the primitives it meets are kept unless they share a vertex with it.
#include "gcmap/morph/self_intersections.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/validate.hpp"

namespace gcmap::morph {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

}  // namespace

SelfIntersections count_self_intersections(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                                           const SelfIntersectionOptions& o) {
  const int nv = static_cast<int>(V.rows()), nf = static_cast<int>(F.rows());
  check_mesh_values(V, F);
  SelfIntersections out;
  auto point = [&](int v) { return K::Point_3(V(v, 0), V(v, 1), V(v, 2)); };
  Triangles tris;
  std::vector<int> face_of;  // triangle index → face
  tris.reserve(nf);
  for (int f = 0; f < nf; ++f) {
    K::Triangle_3 t(point(F(f, 0)), point(F(f, 1)), point(F(f, 2)));
    if (t.is_degenerate()) {
      ++out.degenerate_faces;
      continue;
    }
    tris.push_back(t);
    face_of.push_back(f);
  }
  // Unique edges.
  std::vector<std::array<int, 2>> edges;
  edges.reserve(3 * static_cast<size_t>(nf));
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      if (a != b) edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  if (tris.empty()) return out;
  Tree tree(tris.begin(), tris.end());
  std::vector<char> face_hit(nf, 0);
  std::vector<Tree::Primitive_id> hits;
  for (const auto& e : edges) {
    const K::Segment_3 s(point(e[0]), point(e[1]));
    if (s.is_degenerate()) continue;
    hits.clear();
    tree.all_intersected_primitives(s, std::back_inserter(hits));
    bool crossed = false;
    for (const auto& id : hits) {
      const int f = face_of[static_cast<size_t>(id - tris.cbegin())];
      bool shares = false;
      for (int k = 0; k < 3; ++k) shares |= F(f, k) == e[0] || F(f, k) == e[1];
      if (shares) continue;
      ++out.crossings;
      crossed = true;
      face_hit[f] = 1;
      if (static_cast<int>(out.listed.size()) < o.max_listed) out.listed.push_back({e[0], e[1], f});
    }
    out.edges_crossing += crossed;
  }
  out.faces_crossed = static_cast<int>(std::count(face_hit.begin(), face_hit.end(), 1));
  return out;
}

}  // namespace gcmap::morph
