// Internal to gcmap_morph: cutting straight disk-map segments into a surface as vertex chains (used by
// surface_graph.cpp; its VertexAppender also by disk_embedding.cpp).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <map>
#include <string>
#include <vector>

#include "gcmap/mesh/labeled_surface.hpp"
#include "gcmap/mesh/planar_geometry.hpp"

namespace gcmap::morph::detail {

// Twice the signed area of abc (the one planar-geometry header's; a value, since the cut measures distances).
inline double orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return signed_area2(a, b, c);
}

// Vertices appended as affine combinations of existing ones (3D position, uv and prolongation row alike).
struct VertexAppender {
  LabeledSurface& s;
  std::vector<Eigen::Vector2d>& uv;
  const int n0;
  std::vector<std::map<int, double>> rows;
  std::vector<Eigen::RowVector3d> pos;

  VertexAppender(LabeledSurface& surf, std::vector<Eigen::Vector2d>& u)
      : s(surf), uv(u), n0(surf.mesh.num_vertices()) {}
  std::map<int, double> row(int v) const {
    if (v >= n0) return rows[v - n0];
    std::map<int, double> r;
    for (Prolongation::InnerIterator it(s.prolongation, v); it; ++it)
      r[static_cast<int>(it.col())] = it.value();
    return r;
  }
  Eigen::RowVector3d position(int v) const {
    return v >= n0 ? pos[v - n0] : Eigen::RowVector3d(s.mesh.V.row(v));
  }
  int lerp(int u, int w, double t) {
    std::map<int, double> r;
    for (auto [c, x] : row(u)) r[c] += (1 - t) * x;
    for (auto [c, x] : row(w)) r[c] += t * x;
    const Eigen::RowVector3d p = (1 - t) * position(u) + t * position(w);
    const Eigen::Vector2d q = (1 - t) * uv[u] + t * uv[w];
    rows.push_back(std::move(r));
    pos.push_back(p);
    uv.push_back(q);
    return n0 + static_cast<int>(rows.size()) - 1;
  }
  void finish() {
    if (rows.empty()) return;
    const int nv = n0 + static_cast<int>(rows.size());
    s.mesh.V.conservativeResize(nv, 3);
    for (size_t i = 0; i < pos.size(); ++i) s.mesh.V.row(n0 + static_cast<int>(i)) = pos[i];
    std::vector<Eigen::Triplet<double>> t;
    for (int v = 0; v < n0; ++v)
      for (Prolongation::InnerIterator it(s.prolongation, v); it; ++it)
        t.emplace_back(v, it.col(), it.value());
    for (size_t i = 0; i < rows.size(); ++i)
      for (auto [c, w] : rows[i]) t.emplace_back(n0 + static_cast<int>(i), c, w);
    Prolongation p(nv, s.prolongation.cols());
    p.setFromTriplets(t.begin(), t.end());
    p.makeCompressed();
    s.prolongation = std::move(p);
  }
};

struct Segment {
  int a, b;  // vertices
  int edge;  // graph edge index
};

/// Inserts the straight uv segments (between existing vertices) into `s` as vertex chains: edges crossed are
/// split, faces re-triangulated; a segment passing very close to a vertex is bent through it where nothing
/// else is in the way. `uv` (one row per vertex of s) gains a row per inserted vertex; `names` name the
/// segments in messages; `inserted` receives the count of vertices added. Returns per segment its chain, ends
/// included.
std::vector<std::vector<int>> cut_segments(LabeledSurface& s, std::vector<Eigen::Vector2d>& uv,
                                           const std::vector<Segment>& segs,
                                           const std::vector<std::string>& names, int& inserted);

}  // namespace gcmap::morph::detail
