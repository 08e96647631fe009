// Image landmark graphs for any valid landmark set (issue 22 §4): one triangulation for both images, regions
// merged where a triangle flips (the nose tip below the nostril line in one image, above it in the other),
// registration through it, a flip no merge can hold named by its landmarks, names and lines read from the
// file, and images of different aspect ratios padded or cropped instead of stretched.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "gcmap/errors.hpp"
#include "gcmap/morph/feature_graph.hpp"
#include "gcmap/morph/register_image_pair.hpp"
#include "gcmap/morph/register_images.hpp"
#include "gcmap/morph/triangulate_image.hpp"
#include "test_support.hpp"

using namespace gcmap;
using namespace gcmap::morph;

namespace {

// Eleven face landmarks in a 400×400 image: pupils, eye corners, nostrils, nose tip, mouth, forehead.
io::ImageLandmarks face11(double nose_tip_y) {
  io::ImageLandmarks l;
  l.points.resize(11, 2);
  l.points << 140, 150, 260, 150, 110, 152, 170, 152, 230, 152, 290, 152,  //
      180, 250, 220, 250, 200, nose_tip_y, 200, 300, 200, 80;
  l.names = {"right pupil",    "left pupil",     "right eye outer", "right eye inner",
             "left eye inner", "left eye outer", "right nostril",   "left nostril",
             "nose tip",       "mouth",          "forehead"};
  return l;
}

RgbImage gradient(int w, int h) {
  RgbImage im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = im.at(x, y);
      p[0] = static_cast<std::uint8_t>(255 * x / w), p[1] = static_cast<std::uint8_t>(255 * y / h),
      p[2] = 128;
    }
  return im;
}

}  // namespace

TEST(LandmarkGraph, NoseTipCrossingTheNostrilLineRegisters) {
  // A: the tip well above the nostril line; B: just below it. The mean triangulation has the triangle
  // (right nostril, nose tip, left nostril), which B turns over.
  const io::ImageLandmarks la = face11(215), lb = face11(262);
  const FeatureGraphPair g = pair_landmark_graph(la, 400, 400, lb, 400, 400);
  EXPECT_GE(g.flipped_triangles, 1);
  EXPECT_GE(g.dropped_edges, 1);
  EXPECT_EQ(g.a.edges, g.b.edges);
  ImageMesh ma = triangulate_image(g.a), mb = triangulate_image(g.b);
  EXPECT_EQ(ma.region_keys, mb.region_keys);  // the same regions in both drawings
  const ImageRegistration r = register_images(std::move(ma), std::move(mb));
  EXPECT_TRUE(r.h_checks.ok(true));
  // The landmarks land on their partners.
  const Eigen::MatrixX2d carried = carry_points(r, la.points);
  EXPECT_LT((carried - lb.points).cwiseAbs().maxCoeff(), 1e-6);
  // Not asserted: the composed map f sampled at A's vertices still folds a few triangles at the tip here
  // (docs).
}

TEST(LandmarkGraph, UnflippedSetKeepsTheWholeTriangulation) {
  const io::ImageLandmarks la = face11(235), lb = face11(240);
  const FeatureGraphPair g = pair_landmark_graph(la, 400, 400, lb, 400, 400);
  EXPECT_EQ(g.flipped_triangles, 0);
  EXPECT_EQ(g.dropped_edges, 0);
  // Euler: a triangulation of the 11 + 4 + 12 points with the 16 border points on the hull has 3n − 3 − h
  // edges.
  const int n = 11 + 4 + 12, hull = 16;
  EXPECT_EQ(static_cast<int>(g.a.edges.size()), 3 * n - 3 - hull);  // the border segments included
}

TEST(LandmarkGraph, MirroredLandmarksStillGiveEqualRegions) {
  // B lists its points mirrored left to right: many triangles flip; the merged graph has the same regions in
  // both.
  const io::ImageLandmarks la = face11(235);
  io::ImageLandmarks lb = la;
  lb.points.col(0) = 400 - 1 - la.points.col(0).array();
  for (int i = 0; i < 11; ++i) lb.points(i, 1) += 3 * i;  // not exactly symmetric: no two means coincide
  const FeatureGraphPair g = pair_landmark_graph(la, 400, 400, lb, 400, 400);
  EXPECT_GT(g.flipped_triangles, 2);
  EXPECT_EQ(triangulate_image(g.a).region_keys, triangulate_image(g.b).region_keys);
}

TEST(LandmarkGraph, NamesAndLinesAreReadFromTheFile) {
  test::TempDir dir;
  test::write_text(dir / "a.csv",
                   "# a comment\nx,y,name\n10,20,nose tip\n30.5;40\n50,60,mouth corner, left\n");
  const io::ImageLandmarks a = io::read_image_landmarks(dir / "a.csv");
  ASSERT_EQ(a.points.rows(), 3);
  ASSERT_EQ(a.names.size(), 3u);
  EXPECT_EQ(a.names[0], "nose tip");
  EXPECT_EQ(a.names[1], "");
  EXPECT_EQ(a.names[2], "mouth corner, left");
  EXPECT_EQ(a.lines, (std::vector<int>{3, 4, 5}));
  EXPECT_NE(a.describe(2).find("'mouth corner, left' (line 5 of"), std::string::npos) << a.describe(2);
  test::write_text(dir / "b.csv", "name,x,y\nchin,1,2\neye,3,4\n");
  const io::ImageLandmarks b = io::read_image_landmarks(dir / "b.csv");
  ASSERT_EQ(b.points.rows(), 2);
  EXPECT_EQ(b.points(1, 0), 3);
  EXPECT_EQ(b.names[1], "eye");
  test::write_text(dir / "c.json", "{\"points\": [[1, 2], [3, 4]], \"names\": [\"p\", \"q\"]}");
  EXPECT_EQ(io::read_image_landmarks(dir / "c.json").names[1], "q");
  test::write_text(dir / "d.json", "{\"points\": [[1, 2], [3, 4]], \"names\": [\"p\"]}");
  EXPECT_THROW(io::read_image_landmarks(dir / "d.json"), IoError);
}

TEST(LandmarkGraph, SameInputSameResultWhateverTheHeapLayout) {
  // The graph's regions and the image meshes are read out of CGAL's triangulations in index order, not in the
  // order of their faces' addresses: bit for bit the same under three other heap layouts.
  const RgbImage a = gradient(400, 400), b = gradient(400, 400);
  ImagePairFeatures f;
  f.landmarks_a = face11(235), f.landmarks_b = face11(262);
  const ImagePairRegistration ref = register_image_pair(a, b, f);
  for (unsigned seed : {1u, 2u, 3u}) {
    const test::HeapShuffle shuffle(seed);
    const ImagePairRegistration r = register_image_pair(a, b, f);
    ASSERT_EQ(r.registration.a.image.mesh.F, ref.registration.a.image.mesh.F) << seed;
    EXPECT_EQ(r.registration.h, ref.registration.h) << seed;
    EXPECT_EQ(r.registration.warped, ref.registration.warped) << seed;
  }
}

TEST(LandmarkGraph, DifferentAspectRatiosArePaddedOrCroppedNotStretched) {
  // A is square, B twice as wide with the same face in its middle: padded, B's face is not squeezed.
  const RgbImage a = gradient(400, 400), b = gradient(800, 400);
  ImagePairFeatures f;
  f.landmarks_a = face11(235);
  f.landmarks_b = face11(235);
  f.landmarks_b.points.col(0).array() += 200;
  ImagePairOptions o;
  o.fit = AspectFit::Pad;
  const ImagePairRegistration pad = register_image_pair(a, b, f, o);
  ASSERT_FALSE(pad.b_image.empty());
  EXPECT_EQ(pad.b_image.width, 800);
  EXPECT_EQ(pad.b_image.height, 800);  // 800 × 400 framed to 1:1 with bars above and below
  EXPECT_EQ(pad.report["b"]["fit"]["offset_y"].get<int>(), 200);
  EXPECT_EQ(pad.b_image.at(400, 10)[2], 0);  // a bar
  // At t = 1 the landmarks sit where B's are after the uniform scale 400/800: B's pupil (340, 150) padded to
  // (340, 350) is at (170, 175); stretching would have put it at (170, 150).
  const Eigen::MatrixX2d end = inbetween_positions(pad.registration, 1.0);
  const int v0 = pad.registration.a.image.point_vertex[0];
  EXPECT_NEAR(end(v0, 0), 340 * 399.0 / 799, 1e-6);
  EXPECT_NEAR(end(v0, 1), 350 * 399.0 / 799, 1e-6);
  o.fit = AspectFit::Crop;
  const ImagePairRegistration crop = register_image_pair(a, b, f, o);
  EXPECT_EQ(crop.b_image.width, 400);
  EXPECT_EQ(crop.b_image.height, 400);
  EXPECT_EQ(crop.report["b"]["fit"]["offset_x"].get<int>(), 200);
  EXPECT_EQ(crop.landmarks_b.points.rows(), 11);
  // A landmark the crop cuts off is named.
  f.landmarks_b.points(10, 0) = 780;
  const std::string e = test::error_of([&] { register_image_pair(a, b, f, o); });
  EXPECT_NE(e.find("'forehead'"), std::string::npos) << e;
  EXPECT_NE(e.find("--fit pad"), std::string::npos) << e;
  o.fit = AspectFit::Stretch;
  f.landmarks_b.points(10, 0) = 400;
  EXPECT_TRUE(register_image_pair(a, b, f, o).b_image.empty());
}

// The case of the issue: 11 hand-placed points, the astronaut's nose tip above her nostril line and the cat's
// below.
TEST(LandmarkGraph, AstronautToCatWithNostrilsAndNoseTip) {
  GCMAP_DATA_OR_SKIP(root);
  test::TempDir dir;
  const std::string lm = std::string(GCMAP_TEST_DATA) + "/morph/";
  const auto r = test::run_cli("morph-image " + root + "/images/astronaut.png " + root +
                               "/images/chelsea.png --landmarks-a " + lm + "astronaut11.csv --landmarks-b " +
                               lm + "chelsea11.csv -o " + (dir / "out") + " --frames 3 -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(dir / "out/report.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_GE(j["graph"]["flipped_triangles"].get<int>(), 1);
  EXPECT_EQ(j["composed_folded_triangles"].get<int>(), 0);
  EXPECT_EQ(j["b"]["fit"]["mode"], "pad");  // 451×300 framed to 1:1
  EXPECT_EQ(j["b"]["fit"]["height"].get<int>(), 451);
}
