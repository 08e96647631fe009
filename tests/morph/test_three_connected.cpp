// 3-connectivity of feature graphs: the plane test (faces pairwise) and the general test (every node removed,
// cut vertices of the rest) against removing every pair of nodes, on random plane graphs; and a landmark
// graph of thousands of nodes built on two surfaces (issue 24 item 6: the all-pairs test took minutes there).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "gcmap/morph/morph_surfaces.hpp"
#include "gcmap/morph/surface_graph.hpp"
#include "gcmap/morph/three_connected.hpp"
#include "gcmap/prepare/prepare_scan.hpp"
#include "test_support.hpp"

using namespace gcmap;

namespace {

// Connected after removing nodes x and y (breadth first), for every pair: the definition, O(n²·m).
bool three_connected_by_pairs(int n, const std::vector<std::array<int, 2>>& edges) {
  if (n < 4) return false;
  std::vector<std::vector<int>> adj(n);
  for (auto [a, b] : edges) adj[a].push_back(b), adj[b].push_back(a);
  for (int x = -1; x < n; ++x)
    for (int y = x + 1; y < n; ++y) {
      std::vector<char> seen(n, 0);
      if (x >= 0) seen[x] = 1;
      seen[y] = 1;
      int start = 0;
      while (seen[start]) ++start;
      std::vector<int> q{start};
      seen[start] = 1;
      for (size_t i = 0; i < q.size(); ++i)
        for (int w : adj[q[i]])
          if (!seen[w]) seen[w] = 1, q.push_back(w);
      if (static_cast<int>(q.size()) != n - (x >= 0 ? 2 : 1)) return false;
    }
  return true;
}

// Faces of a straight-line plane drawing (node sets), traced through the rotation at each node.
std::vector<std::vector<int>> faces_of_drawing(const std::vector<Eigen::Vector2d>& p,
                                               const std::vector<std::array<int, 2>>& edges) {
  const int n = static_cast<int>(p.size());
  std::vector<std::vector<int>> around(n);
  for (auto [a, b] : edges) around[a].push_back(b), around[b].push_back(a);
  for (int v = 0; v < n; ++v)
    std::sort(around[v].begin(), around[v].end(), [&](int a, int b) {
      return std::atan2(p[a].y() - p[v].y(), p[a].x() - p[v].x()) <
             std::atan2(p[b].y() - p[v].y(), p[b].x() - p[v].x());
    });
  std::set<std::pair<int, int>> used;
  std::vector<std::vector<int>> faces;
  for (int u = 0; u < n; ++u)
    for (int v : around[u]) {
      if (used.count({u, v})) continue;
      std::vector<int> face;
      int a = u, b = v;
      while (used.insert({a, b}).second) {
        face.push_back(a);
        // Next: at b, the neighbour before a in counter-clockwise order.
        const auto& r = around[b];
        const int i = static_cast<int>(std::find(r.begin(), r.end(), a) - r.begin());
        const int c = r[(i + static_cast<int>(r.size()) - 1) % r.size()];
        a = b, b = c;
      }
      faces.push_back(face);
    }
  return faces;
}

}  // namespace

TEST(ThreeConnected, PlaneAndGeneralTestsAgreeWithRemovingEveryPair) {
  std::mt19937 rng(7);
  int yes = 0, no = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int k = 3 + trial % 4;  // k×k jittered grid, one diagonal per cell, some edges removed
    std::uniform_real_distribution<double> jitter(-0.2, 0.2);
    std::vector<Eigen::Vector2d> p;
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j) p.emplace_back(j + jitter(rng), i + jitter(rng));
    std::vector<std::array<int, 2>> e;
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j) {
        const int v = i * k + j;
        if (j + 1 < k) e.push_back({v, v + 1});
        if (i + 1 < k) e.push_back({v, v + k});
        if (i + 1 < k && j + 1 < k)
          e.push_back(rng() % 2 ? std::array<int, 2>{v, v + k + 1} : std::array<int, 2>{v + 1, v + k});
      }
    const int drop = static_cast<int>(rng() % 5);
    for (int r = 0; r < drop && !e.empty(); ++r) e.erase(e.begin() + rng() % e.size());
    // An outside node joined to every node of the outer face when that face is a simple cycle (as the feature
    // graphs are built: the outside node of the disk), its faces the triangles over the outer cycle's sides.
    std::vector<std::vector<int>> faces = faces_of_drawing(p, e);
    const auto signed_area = [&](const std::vector<int>& f) {
      double a = 0;
      for (size_t i = 0; i < f.size(); ++i) {
        const Eigen::Vector2d u = p[f[i]], w = p[f[(i + 1) % f.size()]];
        a += u.x() * w.y() - w.x() * u.y();
      }
      return a;
    };
    size_t outer_face = 0;
    for (size_t f = 1; f < faces.size(); ++f)
      if (signed_area(faces[f]) < signed_area(faces[outer_face])) outer_face = f;
    const std::vector<int> rim = faces[outer_face];
    int n = k * k;
    if (std::set<int>(rim.begin(), rim.end()).size() == rim.size() && trial % 3 != 0) {
      faces.erase(faces.begin() + static_cast<long>(outer_face));
      for (size_t i = 0; i < rim.size(); ++i) {
        e.push_back({rim[i], n});
        faces.push_back({n, rim[i], rim[(i + 1) % rim.size()]});
      }
      ++n;
    }
    const bool truth = three_connected_by_pairs(n, e);
    (truth ? yes : no)++;
    EXPECT_EQ(morph::is_three_connected_plane(n, e, faces), truth) << "trial " << trial;
    // The general test: the last node as the outside node joined to its neighbours.
    std::vector<std::array<int, 2>> inner;
    std::vector<int> outer;
    for (auto [a, b] : e) {
      if (a == n - 1)
        outer.push_back(b);
      else if (b == n - 1)
        outer.push_back(a);
      else
        inner.push_back({a, b});
    }
    EXPECT_EQ(morph::is_three_connected(n - 1, inner, outer), truth) << "trial " << trial;
  }
  EXPECT_GT(yes, 20);
  EXPECT_GT(no, 20);
}

TEST(ThreeConnected, ThousandsOfLandmarksBuildInOnePass) {
  // A 120×120 grid surface and a swirled copy with 3,000 landmarks at off-grid points: the automatic graph
  // (Delaunay completion, crossing edges dropped, chains inserted, 3-connectivity) on both.
  const auto surface = [](int n, double turn) {
    Mesh m = test::planar_grid(n);
    for (int v = 0; v < m.num_vertices(); ++v) {
      const Eigen::Vector2d d(m.V(v, 0) - 0.5, m.V(v, 1) - 0.5);
      const double a = turn * std::exp(-d.squaredNorm() / 0.08);
      m.V(v, 0) = 0.5 + std::cos(a) * d.x() - std::sin(a) * d.y();
      m.V(v, 1) = 0.5 + std::sin(a) * d.x() + std::cos(a) * d.y();
      m.V(v, 2) = 0.2 * std::exp(-d.squaredNorm() / 0.1);
    }
    return m;
  };
  const int side = 55, L = side * side - 25;  // 3,000 landmarks
  std::vector<Eigen::Vector2d> uv;
  for (int i = 0; i < side && static_cast<int>(uv.size()) < L; ++i)
    for (int j = 0; j < side && static_cast<int>(uv.size()) < L; ++j)
      uv.emplace_back(0.05 + 0.9 * (j + 0.31 + 0.1 * std::sin(3.0 * i)) / side,
                      0.05 + 0.9 * (i + 0.27 + 0.1 * std::cos(5.0 * j)) / side);
  const auto lift = [&](const Mesh& m, double turn) {
    Eigen::MatrixX3d l(L, 3);
    for (int i = 0; i < L; ++i) {
      const Eigen::Vector2d d = uv[i] - Eigen::Vector2d(0.5, 0.5);
      const double a = turn * std::exp(-d.squaredNorm() / 0.08);
      l.row(i) << 0.5 + std::cos(a) * d.x() - std::sin(a) * d.y(),
          0.5 + std::sin(a) * d.x() + std::cos(a) * d.y(), 0.2 * std::exp(-d.squaredNorm() / 0.1);
    }
    (void)m;
    return l;
  };
  const Mesh a = surface(120, 0.0), b = surface(130, 0.5);
  const morph::PreparedFace pa = morph::prepare_face(a, lift(a, 0.0), "a");
  const morph::PreparedFace pb = morph::prepare_face(b, lift(b, 0.5), "b");
  const morph::SurfaceGraphPair g =
      morph::build_surface_graphs(pa.scan.surface, pa.landmarks.vertex, pb.scan.surface, pb.landmarks.vertex,
                                  morph::automatic_design(L, 8));
  EXPECT_TRUE(g.three_connected);
  EXPECT_TRUE(g.comparison.consistent());
  EXPECT_EQ(g.a.stats.nodes, L + 8);
  EXPECT_GT(g.edges.size(), static_cast<size_t>(2 * L));
}
