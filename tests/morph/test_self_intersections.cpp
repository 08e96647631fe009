// Self-intersection counting: constructed meshes with known edge–triangle crossing counts, neighbours that
// touch only at shared vertices, and the AABB tree against a brute-force count over every (edge, triangle)
// pair.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/morph/self_intersections.hpp"
#include "test_support.hpp"

using namespace gcmap;
using morph::count_self_intersections;

namespace {

// Two triangles: a large one in z = 0 and a small vertical one whose two long edges pierce it.
void piercing_pair(Eigen::MatrixX3d& V, Eigen::MatrixX3i& F, double lift) {
  V.resize(6, 3);
  V << -1, -1, 0, 2, -1, 0, -1, 2, 0,  //
      0.2, 0.2, -1 + lift, 0.3, 0.2, 1 + lift, 0.2, 0.3, 1 + lift;
  F.resize(2, 3);
  F << 0, 1, 2, 3, 4, 5;
}

// Independent check: signed volumes in doubles (no ties in a randomly perturbed mesh).
double orient(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
              const Eigen::Vector3d& d) {
  return (b - a).cross(c - a).dot(d - a);
}

int brute_force(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  std::set<std::pair<int, int>> edges;
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  int n = 0;
  for (const auto& [a, b] : edges)
    for (int f = 0; f < F.rows(); ++f) {
      if ((F.row(f).array() == a).any() || (F.row(f).array() == b).any()) continue;
      const Eigen::Vector3d p = V.row(a), q = V.row(b), x = V.row(F(f, 0)), y = V.row(F(f, 1)),
                            z = V.row(F(f, 2));
      if (orient(x, y, z, p) * orient(x, y, z, q) > 0) continue;  // both ends on one side of the plane
      const double s1 = orient(p, q, x, y), s2 = orient(p, q, y, z), s3 = orient(p, q, z, x);
      n += (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0);
    }
  return n;
}

}  // namespace

TEST(SelfIntersections, PiercingTriangleCountsItsTwoEdges) {
  Eigen::MatrixX3d V;
  Eigen::MatrixX3i F;
  piercing_pair(V, F, 0);
  const auto r = count_self_intersections(V, F);
  EXPECT_EQ(r.crossings, 2);
  EXPECT_EQ(r.edges_crossing, 2);
  EXPECT_EQ(r.faces_crossed, 1);
  ASSERT_EQ(r.listed.size(), 2u);
  EXPECT_EQ(r.listed[0][2], 0);  // the big triangle is the one crossed
  // Lifted clear of the plane: nothing.
  piercing_pair(V, F, 1.5);
  EXPECT_EQ(count_self_intersections(V, F).crossings, 0);
}

TEST(SelfIntersections, NeighboursSharingAVertexDoNotCount) {
  // A flat grid, then the same grid folded sharply along a line (neighbours meet at shared edges only): both
  // 0.
  Mesh g = test::planar_grid(12);
  EXPECT_EQ(count_self_intersections(g.V, g.F).crossings, 0);
  Mesh folded = g;
  for (int v = 0; v < folded.V.rows(); ++v) {
    const double x = folded.V(v, 0);
    if (x > 0.5)
      folded.V.row(v) << 0.5 - 0.9 * (x - 0.5), folded.V(v, 1), 0.2 * (x - 0.5);  // folded back, 11°
  }
  EXPECT_EQ(count_self_intersections(folded.V, folded.F).crossings, 0);
  // Folded through the other half: the folded part passes through the flat one, many crossings.
  Mesh through = g;
  for (int v = 0; v < through.V.rows(); ++v) {
    const double x = through.V(v, 0), y = through.V(v, 1);
    if (x > 0.5) through.V.row(v) << 0.5 - (x - 0.5), y, 0.3 * std::sin(12 * (x - 0.5)) * (y - 0.5);
  }
  EXPECT_GT(count_self_intersections(through.V, through.F).crossings, 10);
}

TEST(SelfIntersections, TreeAgreesWithBruteForceOnACrumpledGrid) {
  Mesh g = test::planar_grid(14);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.06);
  for (int v = 0; v < g.V.rows(); ++v)
    g.V(v, 2) = noise(rng), g.V(v, 0) += noise(rng), g.V(v, 1) += noise(rng);
  const auto r = count_self_intersections(g.V, g.F);
  EXPECT_EQ(r.crossings, brute_force(g.V, g.F));
  EXPECT_GT(r.crossings, 0);  // the noise is large enough to fold the grid through itself
}

TEST(SelfIntersections, DegenerateFacesAreLeftOutAndBadIndicesThrow) {
  Eigen::MatrixX3d V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0;
  Eigen::MatrixX3i F(2, 3);
  F << 0, 1, 2, 0, 1, 3;
  EXPECT_EQ(count_self_intersections(V, F).degenerate_faces, 1);
  F(1, 2) = 9;
  EXPECT_THROW(count_self_intersections(V, F), InvalidInputError);
  F(1, 2) = 3;
  V(3, 0) = std::nan("");
  EXPECT_THROW(count_self_intersections(V, F), InvalidInputError);
}
