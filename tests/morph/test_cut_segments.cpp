// The insertion of straight segments into a planar mesh (src/morph/cut_segments.hpp, internal to
// gcmap_morph): segments through vertices, along edges and past corners at a hair's breadth are edge paths of
// the cut mesh, no face of it turns over, and the real case that met one face in three points registers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "gcmap/io/io.hpp"
#include "gcmap/io/landmarks.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/morph/known_warp.hpp"
#include "gcmap/morph/morph_surfaces.hpp"
#include "morph/cut_segments.hpp"
#include "test_support.hpp"

using namespace gcmap;

TEST(CutSegments, FansThroughGridVerticesAndPastCornersAreEdgePathsWithNoFaceTurned) {
  // From the centre of a grid to vertices on its rim, so that the segments run along edges and diagonals and
  // through vertices (slopes 0, 1, 1/2, 1/3, ...), and in half the trials the centre moved by 1e-9 to 1e-6 of
  // the grid so that they pass corners at a hair's breadth instead: the cases where a segment meets one face
  // in more than two points (it used to be refused as "numerically degenerate").
  const int n = 24, kTrials = 100;
  int trials = 0, cut_vertices = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    LabeledSurface s = test::planar_labelled_grid(n);
    std::vector<Eigen::Vector2d> uv(s.mesh.num_vertices());
    for (int v = 0; v < s.mesh.num_vertices(); ++v) uv[v] = s.mesh.V.row(v).leftCols<2>().transpose();
    const int centre = test::nearest_vertex(s.mesh, 0.5, 0.5);
    std::mt19937 rng(trial);
    if (trial % 2) {
      std::uniform_real_distribution<double> eps(-1.0, 1.0);
      uv[centre] += Eigen::Vector2d(eps(rng), eps(rng)) * std::pow(10.0, -3.0 - (trial / 2) % 10);
    }
    std::vector<morph::detail::Segment> segs;
    std::vector<std::string> names;
    std::set<int> ends;
    // The rim vertices at slopes 0, 1, 1/2, 1/3, ... from the centre, and after the first trials random ones.
    std::vector<std::pair<double, double>> rim = {{0, 0.5},  {1, 0.5},     {0.5, 0},     {0.5, 1},
                                                  {0, 0},    {1, 1},       {0, 0.25},    {1, 0.75},
                                                  {0.25, 1}, {1, 1.0 / 3}, {0, 2.0 / 3}, {0.75, 0}};
    if (trial >= 24) {
      std::uniform_int_distribution<int> k(0, n);
      for (auto& [x, y] : rim) {
        const int side = k(rng) % 4, t = k(rng);
        x = side == 0 ? 0 : side == 1 ? 1 : double(t) / n;
        y = side == 2 ? 0 : side == 3 ? 1 : double(t) / n;
      }
    }
    for (const auto& [x, y] : rim) {
      const int v = test::nearest_vertex(s.mesh, x, y);
      if (v == centre || !ends.insert(v).second) continue;
      segs.push_back({centre, v, static_cast<int>(segs.size())});
      names.push_back("edge " + std::to_string(segs.size()));
    }
    int inserted = 0;
    std::vector<std::vector<int>> chains;
    ASSERT_NO_THROW(chains = morph::detail::cut_segments(s, uv, segs, names, inserted)) << "trial " << trial;
    std::set<std::pair<int, int>> edges;
    for (int f = 0; f < s.mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = s.mesh.F(f, k), b = s.mesh.F(f, (k + 1) % 3);
        edges.insert({std::min(a, b), std::max(a, b)});
        const Eigen::Vector2d p = uv[s.mesh.F(f, 0)], q = uv[s.mesh.F(f, 1)], r = uv[s.mesh.F(f, 2)];
        if (k == 0) {
          const double area = (q - p).x() * (r - p).y() - (q - p).y() * (r - p).x();
          EXPECT_GT(area, 0) << "trial " << trial << ": face " << f << " turned or flat";
        }
      }
    ASSERT_EQ(chains.size(), segs.size());
    for (size_t i = 0; i < chains.size(); ++i) {
      EXPECT_EQ(chains[i].front(), segs[i].a);
      EXPECT_EQ(chains[i].back(), segs[i].b);
      for (size_t k = 0; k + 1 < chains[i].size(); ++k)
        EXPECT_TRUE(
            edges.count({std::min(chains[i][k], chains[i][k + 1]), std::max(chains[i][k], chains[i][k + 1])}))
            << "trial " << trial << ": " << names[i] << " is not an edge path at its point " << k;
    }
    ++trials, cut_vertices += inserted;
  }
  EXPECT_EQ(trials, kTrials);
  EXPECT_GT(cut_vertices, 0);  // the segments did cross edges (not only run along them)
}

TEST(CutSegments, TheNoseWithEveryFourthLandmarkAndArcLengthRimRegisters) {
  // The real case the fan above stands for: shortnose onto itself lengthened by the thin-plate spline of its
  // landmarks onto longnose's, 156 of its 623 landmarks as nodes, boundary nodes by rim arc length. A graph
  // edge met one mesh face in three points there, and the whole registration was refused ("numerically
  // degenerate"); docs/morph.md measures this pair (1.25 mm mean error to the known truth).
  GCMAP_DATA_OR_SKIP(root);
  const std::string n = root + "/nose_morpho/converted/";
  const Mesh src = io::read_surface(n + "shortnose.mesh.ply").mesh;
  const Eigen::MatrixX3d ls = io::read_landmarks_3d(n + "shortnose.lm.csv").points,
                         ll = io::read_landmarks_3d(n + "longnose.lm.csv").points;
  Mesh tgt = src;
  tgt.V = morph::ThinPlateSpline3(ls, ll)(src.V);
  const morph::PreparedFace ps = morph::prepare_face(src, ls, "shortnose"),
                            pt = morph::prepare_face(tgt, ll, "longnose");
  const Topology ts(ps.scan.surface.mesh), tt(pt.scan.surface.mesh);
  morph::SurfaceGraphDesign design = morph::automatic_design(static_cast<int>(ls.rows()), 12);
  design.boundary_placement = morph::BoundaryPlacement::ArcLength;
  design.nodes.clear();
  for (int i = 0; i < ls.rows(); i += 4)
    if (!ts.is_boundary_vertex(ps.landmarks.vertex[i]) && !tt.is_boundary_vertex(pt.landmarks.vertex[i]))
      design.nodes.push_back(i);
  design.reference = design.nodes[0];
  ASSERT_EQ(design.nodes.size(), 156u);
  morph::FaceRegistration r;
  ASSERT_NO_THROW(r = morph::register_faces(ps, pt, design, RegistrationMethod::Intrinsic, false));
  EXPECT_TRUE(r.registration.h_checks.bijective());
  // Every kept source vertex lands near its true image (the mean measured 1.25 mm; the nose is 118 mm
  // across).
  double mean = 0;
  int count = 0;
  for (int v = 0; v < r.registration.source.surface.mesh.num_vertices(); ++v) {
    const int in = r.registration.source.surface.original_vertex(v);
    if (in < 0) continue;
    mean += (r.registration.deformed.row(v) - tgt.V.row(in)).norm(), ++count;
  }
  EXPECT_LT(mean / count, 2.0);
}
