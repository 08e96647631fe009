// The injective spread (map/injective_spread.hpp): crowded maps are spread, valid maps stay valid, folded
// ones are untangled, fixed vertices and other groups never move; on generated brains with thin strips and
// protrusions the maps keep every face above the area floor.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "gcmap/map/injective_spread.hpp"
#include "gcmap/map/map_surface.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/synth/synth_cortex.hpp"
#include "test_support.hpp"

using namespace gcmap;

namespace {

// Signed areas computed here, not by the code under test.
struct AreaFigures {
  int nonpositive = 0;
  double min_over_median = 0;
};
AreaFigures area_figures(const Mesh& m, const Eigen::MatrixX2d& uv) {
  std::vector<double> a(m.num_faces());
  AreaFigures r;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector2d p0 = uv.row(m.F(f, 0)), p1 = uv.row(m.F(f, 1)), p2 = uv.row(m.F(f, 2));
    a[f] = 0.5 * ((p1 - p0).x() * (p2 - p0).y() - (p1 - p0).y() * (p2 - p0).x());
    r.nonpositive += !(a[f] > 0);
  }
  std::vector<double> s = a;
  std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
  r.min_over_median = std::max(0.0, *std::min_element(a.begin(), a.end())) / s[s.size() / 2];
  return r;
}

std::vector<char> boundary_of_grid(int n) {
  std::vector<char> fixed((n + 1) * (n + 1), 0);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) fixed[i * (n + 1) + j] = i == 0 || j == 0 || i == n || j == n;
  return fixed;
}

}  // namespace

TEST(InjectiveSpread, CrowdedGridIsSpread) {
  // Radial compression towards the centre, x -> c + (x - c)(2d)^9 with d the max-norm distance from c:
  // one-to-one, the boundary unchanged, but the faces near the centre are ~1e-18 of the median.
  const int n = 24;
  const Mesh m = test::planar_grid(n);
  Eigen::MatrixX2d uv(m.num_vertices(), 2);
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double x = m.V(v, 0) - 0.5, y = m.V(v, 1) - 0.5, d = std::max(std::fabs(x), std::fabs(y));
    const double g = d > 0 ? std::pow(2 * d, 9) : 0.0;
    uv.row(v) << 0.5 + x * g, 0.5 + y * g;
  }
  const AreaFigures before = area_figures(m, uv);
  ASSERT_EQ(before.nonpositive, 0);
  ASSERT_LT(before.min_over_median, 1e-12);  // the start is crowded far below the floor
  const InjectiveSpreadResult r = injective_spread(m.V, m.F, uv, boundary_of_grid(n));
  const AreaFigures after = area_figures(m, r.uv);
  EXPECT_EQ(after.nonpositive, 0);
  EXPECT_GT(after.min_over_median, 0.05);
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_TRUE(r.groups[0].spread);
  EXPECT_LT(r.groups[0].mean_log_area_after, 0.2 * r.groups[0].mean_log_area_before);
  EXPECT_NEAR(r.groups[0].min_area_over_median_after, after.min_over_median, 1e-12);
  // The boundary did not move.
  const std::vector<char> fixed = boundary_of_grid(n);
  for (int v = 0; v < m.num_vertices(); ++v)
    if (fixed[v]) EXPECT_EQ(r.uv.row(v), uv.row(v));
}

TEST(InjectiveSpread, AVertexCrushedOntoAFixedLineIsSpread) {
  // A free vertex the region solve put on a straight fixed chain (a handle-cut scan's h): its faces against
  // the chain are 1e-13 of the median, fat in 3D. The SLIM weights of those faces (~s⁻³, s ~ 1e-13) made the
  // proxy system useless and every line search failed: the map was returned unchanged and the registration
  // refused.
  const int n = 12;
  const Mesh m = test::planar_grid(n);
  Eigen::MatrixX2d uv = m.V.leftCols(2);
  const std::vector<char> fixed = boundary_of_grid(n);
  // Vertex (1, 4) of the grid (row 1, next to the fixed bottom row) moved down to 1e-13 above the bottom row.
  const int v = 1 * (n + 1) + 4;
  uv(v, 1) = 1e-13;
  const AreaFigures before = area_figures(m, uv);
  ASSERT_EQ(before.nonpositive, 0);
  ASSERT_LT(before.min_over_median, 1e-10);
  const InjectiveSpreadResult r = injective_spread(m.V, m.F, uv, fixed);
  const AreaFigures after = area_figures(m, r.uv);
  EXPECT_EQ(after.nonpositive, 0);
  EXPECT_GT(after.min_over_median, 0.1) << "min/median " << after.min_over_median;
  EXPECT_NEAR(r.uv(v, 1), m.V(v, 1), 0.05 / n);  // back near its place in the grid
}

TEST(InjectiveSpread, LocalCrowdingIsSpreadInItsNeighbourhood) {
  // A radial compression around (0.3, 0.3) within max-norm distance 0.15, x -> c + (x - c)(d / 0.15)^9: the
  // faces near c are ~1e-16 of the median, the rest of the grid is as it was. Spread as `--spread auto` does
  // (until 1e-4 of the median, only 2 rings around the faces below 0.1 of their rest area): no face flips,
  // the smallest is far above the floor, and the vertices far from the compression never move; spread over
  // the whole group they do.
  const int n = 40;
  const Mesh m = test::planar_grid(n);
  Eigen::MatrixX2d uv = m.V.leftCols(2);
  const auto distance = [&](int v) {
    return std::max(std::fabs(m.V(v, 0) - 0.3), std::fabs(m.V(v, 1) - 0.3));
  };
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double d = distance(v);
    if (d < 0.15)
      uv.row(v) = Eigen::RowVector2d(0.3, 0.3) +
                  (m.V.row(v).head<2>() - Eigen::RowVector2d(0.3, 0.3)) * std::pow(d / 0.15, 9);
  }
  const AreaFigures before = area_figures(m, uv);
  ASSERT_EQ(before.nonpositive, 0);
  ASSERT_LT(before.min_over_median, 1e-12);
  InjectiveSpreadOptions o;
  o.stop_area_ratio = 100 * kSpreadTriggerOfMedian;
  o.active_rings = 2;
  const InjectiveSpreadResult r = injective_spread(m.V, m.F, uv, boundary_of_grid(n), {}, o);
  const AreaFigures after = area_figures(m, r.uv);
  EXPECT_EQ(after.nonpositive, 0);
  EXPECT_GT(after.min_over_median, 10 * kFaceAreaFloorOfMedian);
  EXPECT_GT(after.min_over_median, 1e3 * before.min_over_median);
  int far = 0;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (distance(v) > 0.4) {
      EXPECT_EQ(r.uv.row(v), uv.row(v)) << "vertex " << v;
      ++far;
    }
  EXPECT_GT(far, 0);
  o.active_rings = 0;
  const InjectiveSpreadResult whole = injective_spread(m.V, m.F, uv, boundary_of_grid(n), {}, o);
  int moved = 0;
  for (int v = 0; v < m.num_vertices(); ++v) moved += distance(v) > 0.4 && whole.uv.row(v) != uv.row(v);
  EXPECT_GT(moved, 0);
  EXPECT_EQ(area_figures(m, whole.uv).nonpositive, 0);
}

TEST(InjectiveSpread, IsometricMapIsLeftAlone) {
  // The planar grid mapped onto itself is the energy's minimum: nothing moves.
  const int n = 10;
  const Mesh m = test::planar_grid(n);
  const Eigen::MatrixX2d uv = m.V.leftCols(2);
  const InjectiveSpreadResult r = injective_spread(m.V, m.F, uv, boundary_of_grid(n));
  EXPECT_LT((r.uv - uv).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(r.groups[0].energy_after, 4.0, 1e-9);
}

TEST(InjectiveSpread, FoldedStartIsUntangled) {
  const int n = 10;
  const Mesh m = test::planar_grid(n);
  Eigen::MatrixX2d uv = m.V.leftCols(2);
  uv.row(5 * (n + 1) + 5) << 0.9, 0.15;  // far out of its one-ring: several faces flip
  ASSERT_GT(area_figures(m, uv).nonpositive, 0);
  const InjectiveSpreadResult r = injective_spread(m.V, m.F, uv, boundary_of_grid(n));
  EXPECT_EQ(area_figures(m, r.uv).nonpositive, 0);
  EXPECT_TRUE(r.groups[0].untangled);
  EXPECT_GT(r.groups[0].flipped_before, 0);
  EXPECT_EQ(r.groups[0].flipped_after, 0);
  EXPECT_EQ(r.groups_failed, 0);
  // Without untangling the group is reported, not silently kept.
  InjectiveSpreadOptions o;
  o.untangle = false;
  const InjectiveSpreadResult k = injective_spread(m.V, m.F, uv, boundary_of_grid(n), {}, o);
  EXPECT_EQ(k.groups_failed, 1);
  EXPECT_EQ(k.uv, uv);
}

TEST(InjectiveSpread, OnlyTheGivenGroupMoves) {
  // Left half group 0 (crowded), right half untouched (−1); the middle column is shared, so it stays.
  const int n = 16;
  const Mesh m = test::planar_grid(n);
  Eigen::MatrixX2d uv(m.num_vertices(), 2);
  for (int v = 0; v < m.num_vertices(); ++v) uv.row(v) << std::pow(m.V(v, 0), 6), std::pow(m.V(v, 1), 6);
  Eigen::VectorXi group(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    const double cx = (m.V(m.F(f, 0), 0) + m.V(m.F(f, 1), 0) + m.V(m.F(f, 2), 0)) / 3;
    group[f] = cx < 0.5 ? 0 : -1;
  }
  const InjectiveSpreadResult r = injective_spread(m.V, m.F, uv, boundary_of_grid(n), group);
  int moved = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (m.V(v, 0) >= 0.5 - 1e-12) EXPECT_EQ(r.uv.row(v), uv.row(v)) << "vertex " << v;
    moved += r.uv.row(v) != uv.row(v);
  }
  EXPECT_GT(moved, 0);
  EXPECT_EQ(area_figures(m, r.uv).nonpositive, 0);
}

TEST(InjectiveSpread, SizesAreChecked) {
  const Mesh m = test::planar_grid(4);
  const Eigen::MatrixX2d uv = m.V.leftCols(2);
  EXPECT_THROW(injective_spread(m.V, m.F, uv, std::vector<char>(3, 0)), InvalidInputError);
  EXPECT_THROW(injective_spread(m.V, m.F, uv, boundary_of_grid(4), Eigen::VectorXi::Zero(2)),
               InvalidInputError);
}

TEST(InjectiveSpread, ThinStripsAndProtrusionsStayAboveTheFloor) {
  // Generated brains with long thin strips and finger-like protrusions: without the spread the intrinsic map
  // crowds some region below 1e-3 of the median face; spread (always: the default spreads only below
  // kSpreadTriggerOfMedian) no face is below the floor and none flips.
  for (int nv : {1000, 20000}) {
    SynthOptions o;
    o.vertices = nv;
    o.regions = nv < 5000 ? 16 : 40;
    o.thin_strips = nv < 5000 ? 2 : 6;
    o.protrusions = nv < 5000 ? 2 : 6;
    const SynthSurface s = synth_hemisphere(o);
    const PreparedSurface p = prepare_labeled_surface(s.mesh, s.labels);
    for (MapMethod method : {MapMethod::Intrinsic, MapMethod::Area, MapMethod::Uniform}) {
      const std::string what = std::to_string(nv) + " " + map_method_name(method);
      MapOptions off;
      off.spread = MapSpread::Off;
      const SurfaceMap plain = map_labeled_surface(p.surface, method, off);
      MapOptions always;
      always.spread = MapSpread::Always;
      const SurfaceMap spread = map_labeled_surface(p.surface, method, always);
      if (method == MapMethod::Intrinsic && nv >= 20000)
        EXPECT_LT(plain.map.checks.min_face_area_ratio, 1e-3) << what;
      const AreaFigures a = area_figures(spread.surface.mesh, spread.map.uv);
      EXPECT_EQ(a.nonpositive, 0) << what;
      EXPECT_GT(a.min_over_median, kFaceAreaFloorOfMedian) << what;
      EXPECT_TRUE(spread.map.checks.ok(true)) << what;
      EXPECT_GE(a.min_over_median, plain.map.checks.min_face_area_ratio) << what;
      for (const RegionSpreadReport& r : spread.map.spread) {
        EXPECT_TRUE(r.valid) << what;
        // A crowded region's smallest face grows; an uncrowded one may trade a little of it for less
        // distortion elsewhere (the energy's optimum is not the max-min face), staying far above the floor.
        if (r.min_area_over_median_before < 1e-3)
          EXPECT_GE(r.min_area_over_median_after, r.min_area_over_median_before) << what;
        else
          EXPECT_GT(r.min_area_over_median_after, 1e3 * kFaceAreaFloorOfMedian) << what;
      }
    }
  }
}

TEST(InjectiveAttract, PullsPointsFarAcrossTheSquareWithoutFolding) {
  // Two interior points pulled 0.4 and 0.5 across a 20×20 grid, boundary held: a pull on single vertices that
  // a straight move would fold (their neighbours would be passed over); the flip-free steps keep it
  // one-to-one.
  const int n = 20;
  const Mesh m = test::planar_grid(n);
  Eigen::MatrixX2d uv = m.V.leftCols<2>();
  const std::vector<char> fixed = boundary_of_grid(n);
  const int a = test::nearest_vertex(m, 0.3, 0.3), b = test::nearest_vertex(m, 0.7, 0.7);
  const std::vector<PointTarget> goal{{a, Eigen::Vector2d(0.7, 0.3)}, {b, Eigen::Vector2d(0.25, 0.6)}};
  const InjectiveAttractResult r = injective_attract(m.V, m.F, uv, fixed, goal);
  EXPECT_NEAR(r.max_distance_before, std::hypot(0.45, 0.1), 1e-9);  // b's pull, the longer
  EXPECT_LT(r.max_distance_after, 1e-3);
  EXPECT_LT((r.uv.row(a) - Eigen::RowVector2d(0.7, 0.3)).norm(), 1e-3);
  EXPECT_EQ(area_figures(m, r.uv).nonpositive, 0);
  for (int v = 0; v < m.num_vertices(); ++v)
    if (fixed[v]) {
      EXPECT_EQ((r.uv.row(v) - uv.row(v)).norm(), 0.0) << v;
    }
  // A straight move of the two vertices alone folds the faces around them: the test is not trivial.
  Eigen::MatrixX2d moved = uv;
  moved.row(a) = goal[0].position.transpose(), moved.row(b) = goal[1].position.transpose();
  EXPECT_GT(area_figures(m, moved).nonpositive, 0);
}

TEST(InjectiveAttract, RenewedRestStaysOneToOneOnAPullOfHalfTheSquare) {
  // One vertex pulled from (0.25, 0.5) to (0.75, 0.5), past ten rings of its neighbours, against the map each
  // stage ended with: still one-to-one, and closer than the start.
  const int n = 20;
  const Mesh m = test::planar_grid(n);
  const Eigen::MatrixX2d uv = m.V.leftCols<2>();
  const int a = test::nearest_vertex(m, 0.25, 0.5);
  InjectiveAttractOptions o;
  o.renew_rest = true;
  const InjectiveAttractResult r =
      injective_attract(m.V, m.F, uv, boundary_of_grid(n), {{a, Eigen::Vector2d(0.75, 0.5)}}, o);
  EXPECT_EQ(area_figures(m, r.uv).nonpositive, 0);
  EXPECT_LT(r.max_distance_after, 0.1 * r.max_distance_before);
}

TEST(InjectiveAttract, RefusesAHeldTargetAndAFoldedStart) {
  const int n = 6;
  const Mesh m = test::planar_grid(n);
  Eigen::MatrixX2d uv = m.V.leftCols<2>();
  const std::vector<char> fixed = boundary_of_grid(n);
  EXPECT_THROW(injective_attract(m.V, m.F, uv, fixed, {{0, Eigen::Vector2d(0.5, 0.5)}}), InvalidInputError);
  EXPECT_THROW(injective_attract(m.V, m.F, uv, fixed, {{m.num_vertices(), Eigen::Vector2d(0.5, 0.5)}}),
               InvalidInputError);
  const int c = test::nearest_vertex(m, 0.5, 0.5);
  Eigen::MatrixX2d folded = uv;
  folded.row(c) << 0.9, 0.9;  // past its neighbours: faces turned over
  EXPECT_THROW(injective_attract(m.V, m.F, folded, fixed, {{c, Eigen::Vector2d(0.5, 0.5)}}),
               InvalidInputError);
}
