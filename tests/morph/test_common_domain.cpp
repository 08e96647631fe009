// The common-domain warps of a disk map (src/morph/common_domain.hpp, internal to gcmap_morph): the
// whole-mesh warp that the plastic drawing falls back to reaches pulls a coarse grid cannot follow,
// one-to-one and with the rim held.
#include <gtest/gtest.h>

#include <cmath>

#include "gcmap/mesh/topology.hpp"
#include "morph/common_domain.hpp"
#include "test_support.hpp"

using namespace gcmap;

namespace {

int nonpositive_faces(const Mesh& m, const std::vector<Eigen::Vector2d>& uv) {
  int n = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector2d a = uv[m.F(f, 0)], b = uv[m.F(f, 1)], c = uv[m.F(f, 2)];
    n += !((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x() > 0);
  }
  return n;
}

}  // namespace

TEST(CommonDomain, WholeMeshWarpTurnsTwoLandmarksAboutEachOther) {
  // Two landmarks 0.1 apart in the middle of a 60×60 grid swap places (a half turn about their midpoint), a
  // third stays: the turn a crowded face scan's disk map needs when its eye corners are ordered unlike the
  // other scan's.
  const int n = 60;
  const Mesh m = test::planar_grid(n);
  std::vector<Eigen::Vector2d> uv(m.num_vertices());
  for (int v = 0; v < m.num_vertices(); ++v) uv[v] = m.V.row(v).leftCols<2>().transpose();
  const std::vector<int> rim = Topology(m).boundary_loops()[0];
  const std::vector<int> landmarks{test::nearest_vertex(m, 0.45, 0.5), test::nearest_vertex(m, 0.55, 0.5),
                                   test::nearest_vertex(m, 0.5, 0.25)};
  const std::vector<Eigen::Vector2d> goal{uv[landmarks[1]], uv[landmarks[0]], uv[landmarks[2]]};
  // Moving the two landmarks straight to their goals folds their neighbourhoods: the pull is not trivial.
  std::vector<Eigen::Vector2d> straight = uv;
  straight[landmarks[0]] = goal[0], straight[landmarks[1]] = goal[1];
  ASSERT_GT(nonpositive_faces(m, straight), 0);
  for (bool plastic : {false, true}) {
    std::vector<Eigen::Vector2d> warped = uv;
    const morph::detail::DiskWarp w =
        morph::detail::warp_whole_disk_map(m, rim, warped, landmarks, goal, plastic);
    ASSERT_TRUE(w.applied) << plastic;
    EXPECT_TRUE(w.whole_mesh);
    EXPECT_EQ(nonpositive_faces(m, warped), 0) << plastic;
    RecordProperty(plastic ? "plastic_distance" : "elastic_distance", std::to_string(w.max_distance));
    if (plastic) {
      EXPECT_LT(w.max_distance, 1e-3);
      for (int i = 0; i < 3; ++i) EXPECT_LT((warped[landmarks[i]] - goal[i]).norm(), 1e-3) << i;
    }
    for (int v : rim) EXPECT_EQ(warped[v], uv[v]) << v;  // the rim is held exactly
  }
}
