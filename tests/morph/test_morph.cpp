// Image registration and morphing (gcmap_morph): triangulation constraints, rectangle maps checked
// independently, morph end states, flip-free in-between meshes against the piecewise-affine recipe, ground
// truth, writers, bad input.
#include <gif_lib.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/morph/feature_graph.hpp"
#include "gcmap/morph/image_io.hpp"
#include "gcmap/morph/known_warp.hpp"
#include "gcmap/morph/morph_images.hpp"
#include "gcmap/morph/register_images.hpp"
#include "gcmap/morph/triangulate_image.hpp"
#include "gcmap/render/animation.hpp"
#include "test_support.hpp"

using namespace gcmap;
using namespace gcmap::morph;
namespace fs = std::filesystem;

namespace {

std::string shipped(const std::string& name) {
  return std::string(GCMAP_TEST_DATA) + "/morph/" + name;
}

// nx × ny landmarks, every other row shifted, so the Delaunay graph has no four co-circular points.
io::ImageLandmarks grid_landmarks(int w, int h, int nx, int ny) {
  io::ImageLandmarks l;
  l.points.resize(nx * ny, 2);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      l.points.row(j * nx + i) << (i + 1.0 + 0.3 * (j % 2)) * (w - 1) / (nx + 1.3),
          (j + 1.0) * (h - 1) / (ny + 1);
  return l;
}

// A colourful synthetic image: gradients and a checkerboard.
RgbImage pattern(int w, int h, int seed) {
  RgbImage im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = im.at(x, y);
      p[0] = static_cast<std::uint8_t>(255 * x / (w - 1));
      p[1] = static_cast<std::uint8_t>(255 * y / (h - 1));
      p[2] = ((x / (8 + seed)) + (y / (8 + seed))) % 2 ? 220 : 30;
    }
  return im;
}

double cross2(const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  return u.x() * v.y() - u.y() * v.x();
}

struct Diff {
  int max = 0;
  double mean = 0;
};
Diff diff(const RgbImage& a, const RgbImage& b) {
  Diff d;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const int e = std::abs(int(a.pixels[i]) - int(b.pixels[i]));
    d.max = std::max(d.max, e);
    d.mean += e;
  }
  d.mean /= a.pixels.size();
  return d;
}

// The swirled pair of a synthetic or real image with grid landmarks carried by the swirl.
struct SwirlPair {
  RgbImage a, b;
  SwirlWarp warp;
  FeatureGraphPair graphs;
};
SwirlPair swirl_pair(const RgbImage& a, double strength, int nx = 6, int ny = 5) {
  SwirlPair p;
  p.a = a;
  p.warp = SwirlWarp::for_image(a.width, a.height, strength);
  p.b = warp_image(a, p.warp);
  const io::ImageLandmarks la = grid_landmarks(a.width, a.height, nx, ny);
  io::ImageLandmarks lb;
  lb.points = p.warp.apply(la.points);
  p.graphs = pair_landmark_graph(la, a.width, a.height, lb, a.width, a.height);
  return p;
}

}  // namespace

TEST(ImageMesh, EveryGraphEdgeIsAChainOfMeshEdges) {
  const io::ImageLandmarks l = grid_landmarks(300, 200, 5, 4);
  const FeatureGraphPair g = pair_landmark_graph(l, 300, 200, l, 300, 200);
  ImageMeshOptions o;
  o.max_edge = 12;
  const ImageMesh m = triangulate_image(g.a, o);
  ASSERT_GT(m.mesh.num_vertices(), 300);
  // Mesh edges as a set.
  std::set<std::pair<int, int>> edges;
  for (int f = 0; f < m.mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.mesh.F(f, k), b = m.mesh.F(f, (k + 1) % 3);
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  // Every graph point is a vertex at its position.
  for (int p = 0; p < g.a.points.rows(); ++p)
    EXPECT_LT((m.mesh.V.row(m.point_vertex[p]).head<2>() - g.a.points.row(p)).norm(), 1e-12) << "point " << p;
  // Every graph edge: the mesh vertices on its segment, in order, are joined by mesh edges.
  for (const auto& e : g.a.edges) {
    const Eigen::Vector2d p = g.a.points.row(e[0]), q = g.a.points.row(e[1]);
    const Eigen::Vector2d d = q - p;
    std::vector<std::pair<double, int>> on;
    for (int v = 0; v < m.mesh.num_vertices(); ++v) {
      const Eigen::Vector2d x = m.mesh.V.row(v).head<2>();
      const double t = (x - p).dot(d) / d.squaredNorm();
      if (t < -1e-12 || t > 1 + 1e-12) continue;
      if (std::fabs(cross2(d, x - p)) / d.norm() < 1e-7) on.push_back({t, v});
    }
    std::sort(on.begin(), on.end());
    ASSERT_GE(on.size(), 2u);
    EXPECT_EQ(on.front().second, m.point_vertex[e[0]]);
    EXPECT_EQ(on.back().second, m.point_vertex[e[1]]);
    for (size_t k = 1; k < on.size(); ++k) {
      const int a = on[k - 1].second, b = on[k].second;
      EXPECT_TRUE(edges.count({std::min(a, b), std::max(a, b)}))
          << "graph edge " << e[0] << "-" << e[1] << " broken";
    }
  }
  // Counter-clockwise faces, the size bound and (away from small input angles) the angle bound.
  int small_angle = 0;
  for (int f = 0; f < m.mesh.num_faces(); ++f) {
    const Eigen::Vector2d a = m.mesh.V.row(m.mesh.F(f, 0)).head<2>(),
                          b = m.mesh.V.row(m.mesh.F(f, 1)).head<2>(),
                          c = m.mesh.V.row(m.mesh.F(f, 2)).head<2>();
    EXPECT_GT(cross2(b - a, c - a), 0) << "face " << f;
    EXPECT_LE((b - a).norm(), 12 + 1e-9);
    double mn = M_PI;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d p0 = m.mesh.V.row(m.mesh.F(f, k)).head<2>(),
                            p1 = m.mesh.V.row(m.mesh.F(f, (k + 1) % 3)).head<2>(),
                            p2 = m.mesh.V.row(m.mesh.F(f, (k + 2) % 3)).head<2>();
      mn = std::min(mn, std::acos(std::clamp((p1 - p0).normalized().dot((p2 - p0).normalized()), -1.0, 1.0)));
    }
    small_angle += mn < 20.0 * M_PI / 180;
  }
  EXPECT_LT(small_angle, m.mesh.num_faces() / 50) << "faces with an angle under 20°";
  // Regions: one per graph face; the key of each is its boundary points.
  EXPECT_EQ(m.regions, static_cast<int>(m.region_keys.size()));
  EXPECT_EQ(m.face_regions.maxCoeff() + 1, m.regions);
}

TEST(ImageMesh, CrossingEdgesAreRefused) {
  FeatureGraph g;
  g.width = 100, g.height = 100, g.landmarks = 4;
  g.points.resize(8, 2);
  g.points << 20, 20, 80, 80, 20, 80, 80, 20, 0, 0, 99, 0, 99, 99, 0, 99;
  g.corners = {4, 5, 6, 7};
  g.edges = {{4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 1}, {2, 3}};
  EXPECT_THROW(triangulate_image(g), InvalidInputError);
}

TEST(ImageGraph, DropsEdgesThatCrossInEitherImageAndStaysPlane) {
  // A landmark moves past its neighbour: the edges that then cross in B are removed.
  const io::ImageLandmarks la = grid_landmarks(200, 200, 4, 4);
  io::ImageLandmarks lb = la;
  lb.points.row(5) = la.points.row(6) + 0.5 * (la.points.row(6) - la.points.row(5));  // past its neighbour
  const FeatureGraphPair g = pair_landmark_graph(la, 200, 200, lb, 200, 200);
  EXPECT_GT(g.dropped_edges, 0);
  EXPECT_NO_THROW(triangulate_image(g.a));
  EXPECT_NO_THROW(triangulate_image(g.b));
  io::ImageLandmarks short_b;
  short_b.points = la.points.topRows(10);
  EXPECT_THROW(pair_landmark_graph(la, 200, 200, short_b, 200, 200), InvalidInputError);
  io::ImageLandmarks outside = la;
  outside.points(3, 0) = 250;
  EXPECT_THROW(pair_landmark_graph(la, 200, 200, outside, 200, 200), InvalidInputError);
}

// The rectangle map checked without MapChecks: corners, sides, orientation, straight edges, convex regions.
TEST(RectangleMap, IndependentChecksOnAnImageMesh) {
  const SwirlPair p = swirl_pair(pattern(240, 160, 0), 1.0);
  for (const FeatureGraph* g : {&p.graphs.a, &p.graphs.b}) {
    const ImageMap m = map_image(triangulate_image(*g));
    const double a = 239.0 / 159.0;
    EXPECT_TRUE(m.map.checks.ok(true));
    const Eigen::RowVector2d corner[4] = {{0, 0}, {a, 0}, {a, 1}, {0, 1}};
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(m.map.corners[k], m.image.corners[k]);
      EXPECT_LT((m.map.uv.row(m.image.corners[k]) - corner[k]).norm(), 1e-12) << "corner " << k;
    }
    for (int v : m.topology.boundary_loops()[0]) {
      const double x = m.map.uv(v, 0), y = m.map.uv(v, 1);
      const double side = std::min({std::fabs(x), std::fabs(x - a), std::fabs(y), std::fabs(y - 1)});
      EXPECT_LT(side, 1e-12) << "boundary vertex " << v << " off the rectangle";
    }
    const Mesh& mesh = m.image.mesh;
    for (int f = 0; f < mesh.num_faces(); ++f)
      EXPECT_GT(cross2(m.map.uv.row(mesh.F(f, 1)) - m.map.uv.row(mesh.F(f, 0)),
                       m.map.uv.row(mesh.F(f, 2)) - m.map.uv.row(mesh.F(f, 0))),
                0)
          << "face " << f;
    // Straight graph edges: the mesh vertices of each graph edge of the input graph (found geometrically in
    // the image) are collinear in the map.
    for (const auto& e : g->edges) {
      const Eigen::Vector2d p0 = g->points.row(e[0]), p1 = g->points.row(e[1]);
      const Eigen::Vector2d q0 = m.map.uv.row(m.image.point_vertex[e[0]]),
                            q1 = m.map.uv.row(m.image.point_vertex[e[1]]);
      for (int v = 0; v < mesh.num_vertices(); ++v) {
        const Eigen::Vector2d x = mesh.V.row(v).head<2>();
        const double t = (x - p0).dot(p1 - p0) / (p1 - p0).squaredNorm();
        if (t <= 0 || t >= 1 || std::fabs(cross2(p1 - p0, x - p0)) / (p1 - p0).norm() > 1e-7) continue;
        const Eigen::Vector2d y = m.map.uv.row(v);
        EXPECT_LT(std::fabs(cross2(q1 - q0, y - q0)) / (q1 - q0).norm(), 1e-9)
            << "edge " << e[0] << "-" << e[1];
      }
    }
    // Convex regions: every region's graph points (its key) in the map lie on its convex hull... tested as:
    // every region face's vertices lie inside the polygon of the key points (convex ⇔ no key point inside the
    // hull of the others would be weaker); here: each key point is a hull vertex or on a hull edge of the key
    // points.
    for (const auto& key : m.image.region_keys) {
      std::vector<Eigen::Vector2d> pts;
      for (int q : key) pts.push_back(m.map.uv.row(m.image.point_vertex[q]));
      const Eigen::Vector2d c = std::accumulate(pts.begin(), pts.end(), Eigen::Vector2d(0, 0)) / pts.size();
      std::sort(pts.begin(), pts.end(), [&](const auto& u, const auto& w) {
        return std::atan2((u - c).y(), (u - c).x()) < std::atan2((w - c).y(), (w - c).x());
      });
      const int n = static_cast<int>(pts.size());
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector2d u = pts[(i + 1) % n] - pts[i], w = pts[(i + 2) % n] - pts[(i + 1) % n];
        EXPECT_GE(cross2(u, w) / (u.norm() * w.norm()), -1e-7) << "region turns right";
      }
    }
  }
}

TEST(RectangleMap, DiskMapOfAGridFindsTheCornersAndKeepsTheCircleDefault) {
  const Mesh m = test::planar_grid(10);
  const Topology t(m);
  MapOptions o;
  o.domain = MapDomain::Rectangle;
  const PlanarMap r = disk_map(m, t, MapMethod::Disk, o);
  EXPECT_TRUE(r.checks.bijective());
  // The grid is the unit square: corners (0,0), (1,0), (1,1), (0,1) are vertices 0, 10, 120, 110.
  EXPECT_EQ(r.corners[0], 0);
  EXPECT_EQ(r.corners[1], 10);
  EXPECT_EQ(r.corners[2], 120);
  EXPECT_EQ(r.corners[3], 110);
  for (int v = 0; v < m.num_vertices(); ++v)
    EXPECT_LT((r.uv.row(v) - m.V.row(v).head<2>()).norm(), 1e-9) << v;
  const PlanarMap c = disk_map(m, t);
  for (int v : t.boundary_loops()[0]) EXPECT_NEAR(c.uv.row(v).norm(), 1.0, 1e-12);
  o.corners = {0, 120, 10, 110};  // not in boundary order
  EXPECT_THROW(disk_map(m, t, MapMethod::Disk, o), InvalidInputError);
}

TEST(ImageMorph, EndStatesReproduceBothImages) {
  const RgbImage a = pattern(160, 120, 0), b0 = pattern(200, 130, 3);
  const io::ImageLandmarks la = grid_landmarks(160, 120, 4, 3);
  io::ImageLandmarks lb = grid_landmarks(200, 130, 4, 3);
  lb.points.col(0).array() += 4.0 * (lb.points.col(1).array() / 130.0).sin();
  const FeatureGraphPair g = pair_landmark_graph(la, 160, 120, lb, 200, 130);
  const ImageRegistration r = register_images(triangulate_image(g.a), triangulate_image(g.b));
  EXPECT_TRUE(r.h_checks.ok(true));
  EXPECT_EQ(r.warped_flips, 0);
  WarpStats s0, s1;
  const RgbImage f0 = morph_frame(r, a, b0, 0.0, &s0), f1 = morph_frame(r, a, b0, 1.0, &s1);
  EXPECT_EQ(s0.uncovered, 0);
  EXPECT_EQ(s1.uncovered, 0);
  const Diff d0 = diff(f0, a), d1 = diff(f1, resize_bilinear(b0, 160, 120));
  EXPECT_LE(d0.max, 1);
  EXPECT_LE(d1.max, 2);
  EXPECT_LT(d1.mean, 0.05);
  // Half way is neither.
  const Diff dh = diff(morph_frame(r, a, b0, 0.5), a);
  EXPECT_GT(dh.mean, 5);
}

TEST(ImageMorph, FlipFreeAtEveryTWhereThePiecewiseAffineRecipeFolds) {
  const RgbImage a = pattern(200, 160, 1);
  int classic_folds = 0;
  for (double s : {1.0, 2.0, 3.0}) {
    const SwirlPair p = swirl_pair(a, s);
    const ImageRegistration r = register_images(triangulate_image(p.graphs.a), triangulate_image(p.graphs.b));
    EXPECT_EQ(r.h_checks.flipped, 0) << s;
    EXPECT_EQ(r.warped_flips, 0) << s;
    EXPECT_EQ(folds_between(r.a.image.mesh.F, r.a.image.mesh.V.leftCols<2>(), inbetween_positions(r, 1.0)), 0)
        << s;
    classic_folds = classic_morph(p.graphs.a, p.graphs.b).folded;
  }
  EXPECT_GT(classic_folds, 0) << "the piecewise-affine recipe folds at the strongest swirl";
}

TEST(ImageMorph, FoldCountIsExactOverT) {
  // One triangle turned by 180° about its centroid: positive at both ends, zero area half way.
  Eigen::MatrixX3i F(1, 3);
  F << 0, 1, 2;
  Eigen::MatrixX2d P0(3, 2), P1(3, 2);
  P0 << 0, 0, 1, 0, 0, 1;
  const Eigen::RowVector2d c = P0.colwise().mean();
  for (int i = 0; i < 3; ++i) P1.row(i) = 2 * c - P0.row(i);
  EXPECT_EQ(folded_triangles(F, P0), 0);
  EXPECT_EQ(folded_triangles(F, P1), 0);
  EXPECT_EQ(folds_between(F, P0, P1), 1);
  EXPECT_EQ(folds_between(F, P0, P0 * 2.0), 0);
}

TEST(ImageMorph, HorseGroundTruth) {
  GCMAP_DATA_OR_SKIP(root);
  const SwirlPair p = swirl_pair(read_image(root + "/images/horse.png"), 1.0);
  const ImageRegistration r = register_images(triangulate_image(p.graphs.a), triangulate_image(p.graphs.b));
  double mean = 0, mx = 0;
  for (int v = 0; v < r.a.image.mesh.num_vertices(); ++v) {
    const double e = (p.warp.apply(Eigen::Vector2d(r.a.image.mesh.V.row(v).head<2>().transpose())) -
                      Eigen::Vector2d(r.warped.row(v).transpose()))
                         .norm();
    mean += e, mx = std::max(mx, e);
  }
  mean /= r.a.image.mesh.num_vertices();
  // Landmarks land exactly on their partners.
  const Eigen::MatrixX2d carried = carry_points(r, p.graphs.a.points.topRows(p.graphs.a.landmarks));
  EXPECT_LT((carried - p.graphs.b.points.topRows(p.graphs.b.landmarks)).rowwise().norm().maxCoeff(), 1e-6);
  // Regression bounds (this code's own figures at strength 1: mean 4.9 px, max 22 px), not an independent
  // reference.
  EXPECT_LT(mean, 6.0);
  EXPECT_LT(mx, 30.0);
}

TEST(Animation, GifDecodesToTheFramesAndSheetHasTheGrid) {
  std::vector<RgbImage> frames;
  for (int i = 0; i < 4; ++i) frames.push_back(pattern(40, 30, i));
  const std::vector<std::uint8_t> gif = encode_gif(frames);
  ASSERT_GT(gif.size(), 6u);
  EXPECT_EQ(std::string(gif.begin(), gif.begin() + 6), "GIF89a");
  test::TempDir dir;
  write_gif(dir / "m.gif", frames);
  int err = 0;
  GifFileType* g = DGifOpenFileName((dir / "m.gif").c_str(), &err);
  ASSERT_NE(g, nullptr);
  ASSERT_EQ(DGifSlurp(g), GIF_OK);
  EXPECT_EQ(g->ImageCount, 4);
  EXPECT_EQ(g->SWidth, 40);
  EXPECT_EQ(g->SHeight, 30);
  // Frame 2's first pixel through its palette: the frame's colour to within quantisation.
  const SavedImage& s = g->SavedImages[2];
  const GifColorType col = s.ImageDesc.ColorMap->Colors[s.RasterBits[0]];
  EXPECT_NEAR(col.Red, frames[2].at(0, 0)[0], 16);
  EXPECT_NEAR(col.Blue, frames[2].at(0, 0)[2], 16);
  DGifCloseFile(g, &err);
  const RgbImage sheet = contact_sheet(frames, 2, 20, 4);
  EXPECT_EQ(sheet.width, 2 * 20 + 3 * 4);
  EXPECT_EQ(sheet.height, 2 * 15 + 3 * 4);
  EXPECT_THROW(encode_gif({frames[0], pattern(10, 10, 0)}), InvalidInputError);
}

TEST(Landmarks, CsvAndJsonFormsAndMalformedFiles) {
  test::TempDir dir;
  test::write_text(dir / "a.csv", "# comment\nx,y,name\n10,20,eye\n30.5;40\n");
  const io::ImageLandmarks a = io::read_image_landmarks(dir / "a.csv");
  ASSERT_EQ(a.points.rows(), 2);
  EXPECT_EQ(a.points(1, 0), 30.5);
  test::write_text(dir / "b.json", "{\"landmarks\": {\"points\": [[1, 2], [3, 4], [5, 6]]}}");
  EXPECT_EQ(io::read_image_landmarks(dir / "b.json").points.rows(), 3);
  test::write_text(dir / "c.json", "[[1, 2], [3]]");
  EXPECT_THROW(io::read_image_landmarks(dir / "c.json"), IoError);
  test::write_text(dir / "d.csv", "x,y\n1,2\n3,oops\n");
  try {
    io::read_image_landmarks(dir / "d.csv");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("d.csv:3"), std::string::npos) << e.what();
  }
  EXPECT_EQ(io::read_image_landmarks(shipped("astronaut.csv")).points.rows(),
            io::read_image_landmarks(shipped("chelsea.csv")).points.rows());
}

TEST(MorphImageCli, AstronautToCatWritesFramesSheetGifAndMaps) {
  GCMAP_DATA_OR_SKIP(root);
  test::TempDir dir;
  const auto r =
      test::run_cli("morph-image " + root + "/images/astronaut.png " + root +
                    "/images/chelsea.png --landmarks-a " + shipped("astronaut.csv") + " --landmarks-b " +
                    shipped("chelsea.csv") + " -o " + (dir / "out") + " --frames 5 -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / "out")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  const std::vector<std::string> expected = {
      "contact_sheet.png", "frame_000.png", "frame_001.png", "frame_002.png", "frame_003.png",
      "frame_004.png",     "map_a.png",     "map_b.png",     "morph.gif",     "report.json"};
  EXPECT_EQ(names, expected);
  const RgbImage f0 = read_image(dir / "out/frame_000.png"), a = read_image(root + "/images/astronaut.png");
  EXPECT_LE(diff(f0, a).max, 1);
  const std::string rep = test::read_text(dir / "out/report.json");
  EXPECT_NE(rep.find("\"inbetween_folds_any_t\": 0"), std::string::npos) << rep;
}

TEST(MorphImageCli, BadInputOneLineExitOneNothingWritten) {
  GCMAP_DATA_OR_SKIP(root);
  test::TempDir dir;
  const std::string img = root + "/images/";
  test::write_text(dir / "short.csv", "10,10\n20,20\n");
  test::write_text(dir / "broken.png", "not a png");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"morph-image " + img + "astronaut.png " + img + "chelsea.png --landmarks-a " +
           shipped("astronaut.csv") + " --landmarks-b " + (dir / "short.csv"),
       "landmarks"},
      {"morph-image " + (dir / "broken.png") + " " + img + "chelsea.png --landmarks-a " +
           shipped("astronaut.csv") + " --landmarks-b " + shipped("chelsea.csv"),
       "broken.png"},
      {"morph-image " + (dir / "missing.png") + " " + img + "chelsea.png --landmarks-a " +
           shipped("astronaut.csv") + " --landmarks-b " + shipped("chelsea.csv"),
       "missing.png"},
      {"morph-image " + img + "chelsea.png " + img + "astronaut.png --detect-faces", "no face found in"},
  };
  for (const auto& [args, needle] : cases) {
    const auto r = test::run_cli(args + " -o " + (dir / "out"));
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out")) << args;
  }
}
