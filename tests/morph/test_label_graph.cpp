// Label-image graphs (issue 12): junction nodes, boundary edges as mesh-edge chains, nodes matched between
// images, islands split, flip-free registration of a label pair, and the bad inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/morph/image_io.hpp"
#include "gcmap/morph/label_graph.hpp"
#include "gcmap/morph/morph_images.hpp"
#include "gcmap/morph/register_images.hpp"
#include "gcmap/render/animation.hpp"
#include "test_support.hpp"

using namespace gcmap;
using namespace gcmap::morph;

namespace {

// A label image from a rule label(x, y) in 0..n−1 (colours: distinct greys).
LabelImage make(int w, int h, int n, const std::function<int(int, int)>& rule) {
  LabelImage im;
  im.width = w, im.height = h;
  for (int l = 0; l < n; ++l) {
    const auto g = static_cast<std::uint8_t>(40 * l);
    im.colours.push_back({g, g, g});
    char buf[8];
    std::snprintf(buf, sizeof buf, "#%02x%02x%02x", g, g, g);
    im.names.push_back(buf);
  }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) im.labels.push_back(rule(x, y));
  return im;
}

// Background (0), a disc (1) inside it, and a block (2) on the top right border: the disc is an island.
LabelImage scene(int shift) {
  return make(200, 150, 3, [shift](int x, int y) {
    if (x >= 130 && y <= 70 + shift) return 2;
    const double dx = x - (65 + shift), dy = y - 65;
    return dx * dx + dy * dy <= 35 * 35 ? 1 : 0;
  });
}

}  // namespace

TEST(LabelGraph, JunctionsAreNodesAndNodesMatch) {
  const LabelGraphPair p = label_graph_pair(scene(0), scene(12), "a", "b");
  // The island split adds "#000000|right of #282828"; junctions: the block meets the border twice and the
  // background (both parts) once... every node of A has its partner in B at a nearby place.
  EXPECT_EQ(p.table.entries.size(), 2u + 6u);  // the background replaced by its 6 sectors
  EXPECT_EQ(p.cleanup_a.islands_split, 1);
  EXPECT_EQ(p.a.point_vertex.size(), p.b.point_vertex.size());
  ASSERT_EQ(p.nodes_a.points.rows(), p.nodes_b.points.rows());
  for (int i = 0; i < p.nodes_a.points.rows(); ++i)
    EXPECT_LT((p.nodes_a.points.row(i) - p.nodes_b.points.row(i)).norm(), 40) << "node " << i;
  // Each face lies in one label; each label one region whose key lists its nodes.
  EXPECT_EQ(p.a.regions, 8);
  EXPECT_EQ(p.a.region_keys, p.b.region_keys);
}

TEST(LabelGraph, RegistrationIsOneToOne) {
  LabelGraphPair p = label_graph_pair(scene(0), scene(12), "a", "b");
  const ImageRegistration r = register_images(std::move(p.a), std::move(p.b));
  EXPECT_EQ(r.h_checks.flipped, 0);
  EXPECT_EQ(r.warped_flips, 0);
  EXPECT_EQ(folds_between(r.a.image.mesh.F, r.a.image.mesh.V.leftCols<2>(), inbetween_positions(r, 1.0)), 0);
}

TEST(LabelGraph, FacesFollowTheLabelsAndJunctionsAreWhereThreeMeet) {
  const LabelImage im = scene(0);
  LabelImage cleaned = im;
  clean_label_image(cleaned, "a");
  const LabelGraphPair p = label_graph_pair(scene(0), scene(12), "a", "b");
  // Each face carries the label under its centroid (faces are inside one label region, not across a
  // boundary).
  int wrong = 0;
  for (int f = 0; f < p.a.mesh.num_faces(); ++f) {
    const Eigen::RowVector3d c = (p.a.mesh.V.row(p.a.mesh.F(f, 0)) + p.a.mesh.V.row(p.a.mesh.F(f, 1)) +
                                  p.a.mesh.V.row(p.a.mesh.F(f, 2))) /
                                 3;
    wrong += cleaned.at(static_cast<int>(std::lround(c.x())), static_cast<int>(std::lround(c.y()))) !=
             p.a.face_regions[f];
  }
  EXPECT_LT(wrong, p.a.mesh.num_faces() / 100) << wrong << " of " << p.a.mesh.num_faces();
  // Every junction node (not a corner, not an edge point) has at least three labels (or the outside) among
  // the pixels around it, counted independently of the tracer.
  const int W = cleaned.width, H = cleaned.height;
  auto lab = [&](int x, int y) { return x >= 0 && y >= 0 && x < W && y < H ? cleaned.at(x, y) : -1; };
  EXPECT_GT(p.junctions, 0);
  for (int n = 4; n < 4 + p.junctions; ++n) {
    const double x = p.nodes_a.points(n, 0), y = p.nodes_a.points(n, 1);
    std::set<int> around;
    for (int dy : {-1, 0})
      for (int dx : {-1, 0})
        around.insert(
            lab(static_cast<int>(std::floor(x + 0.5)) + dx, static_cast<int>(std::floor(y + 0.5)) + dy));
    for (int dy : {-1, 1})
      for (int dx : {-1, 1})
        if (x <= 0 || y <= 0 || x >= W - 1 || y >= H - 1)
          around.insert(lab(static_cast<int>(std::lround(x + dx)), static_cast<int>(std::lround(y + dy))));
    EXPECT_GE(around.size(), 3u) << "junction " << n << " at (" << x << ", " << y << ")";
  }
}

TEST(LabelGraph, BadPairsAreRefusedNamingTheFiles) {
  // Different sizes.
  LabelImage small = make(100, 75, 3, [](int x, int) { return x < 50 ? 0 : 1; });
  EXPECT_NE(test::error_of([&] {
              label_graph_pair(scene(0), small, "a.png", "b.png");
            }).find("a.png is 200×150, b.png is 100×75"),
            std::string::npos);
  // Different label sets: B has a fourth colour.
  LabelImage four = make(200, 150, 4, [](int x, int y) { return x < 20 && y < 20 ? 3 : (x < 100 ? 0 : 1); });
  const std::string msg = test::error_of([&] { label_graph_pair(scene(0), four, "a.png", "b.png"); });
  EXPECT_NE(msg.find("different label sets"), std::string::npos) << msg;
  EXPECT_NE(msg.find("only in b.png: #787878"), std::string::npos) << msg;
}

TEST(LabelGraphCli, MorphsALabelPairAndRefusesBadPairsWritingNothing) {
  test::TempDir dir;
  // Photos: the scene in colours; label images: the same scene in flat colours.
  const std::uint8_t photo[3][3] = {{40, 90, 160}, {230, 200, 40}, {200, 40, 60}};
  const std::uint8_t flat[3][3] = {{0, 0, 255}, {255, 255, 0}, {255, 0, 0}};
  for (int k = 0; k < 2; ++k) {
    const LabelImage s = scene(k * 12);
    RgbImage ph(s.width, s.height), lb(s.width, s.height);
    for (int y = 0; y < s.height; ++y)
      for (int x = 0; x < s.width; ++x)
        for (int c = 0; c < 3; ++c)
          ph.at(x, y)[c] = photo[s.at(x, y)][c], lb.at(x, y)[c] = flat[s.at(x, y)][c];
    write_png(dir / (k ? "b.png" : "a.png"), ph);
    write_png(dir / (k ? "lb.png" : "la.png"), lb);
  }
  RgbImage other(120, 90), green = read_image(dir / "lb.png");
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 10; ++x) green.at(x, y)[0] = 0, green.at(x, y)[1] = 255, green.at(x, y)[2] = 0;
  write_png(dir / "other.png", other);
  write_png(dir / "lother.png", other);
  write_png(dir / "lgreen.png", green);
  const std::string base = "morph-image " + (dir / "a.png") + " ";
  const auto ok = test::run_cli(base + (dir / "b.png") + " --labels-a " + (dir / "la.png") + " --labels-b " +
                                (dir / "lb.png") + " -o " + (dir / "out") + " --frames 3 -q --html");
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  // The page names the maps' regions by their labels (the disc, the block, the sectors of the background).
  const std::string page = test::read_text(dir / "out/report.html");
  for (const char* name :
       {"data-name=\"#ffff00\"", "data-name=\"#ff0000\"", "data-name=\"#0000ff|sector 0 of #ffff00\""})
    EXPECT_NE(page.find(name), std::string::npos) << name;
  const std::string rep = test::read_text(dir / "out/report.json");
  EXPECT_NE(rep.find("\"islands_split\": 1"), std::string::npos);
  EXPECT_NE(rep.find("\"inbetween_folds_any_t\": 0"), std::string::npos);
  // t = 0 reproduces A.
  const RgbImage f0 = read_image(dir / "out/frame_000.png"), a = read_image(dir / "a.png");
  double diff = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) diff += std::abs(int(f0.pixels[i]) - int(a.pixels[i]));
  EXPECT_LT(diff / a.pixels.size(), 2.0);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {base + (dir / "other.png") + " --labels-a " + (dir / "la.png") + " --labels-b " + (dir / "lother.png"),
       "la.png is 200×150, " + (dir / "lother.png") + " is 120×90"},
      {base + (dir / "b.png") + " --labels-a " + (dir / "la.png") + " --labels-b " + (dir / "lgreen.png"),
       "different label sets"},
      {base + (dir / "b.png") + " --labels-a " + (dir / "la.png") + " --labels-b " + (dir / "lother.png"),
       "its image " + (dir / "b.png") + " 200×150"},
  };
  for (const auto& [args, needle] : bad) {
    const auto r = test::run_cli(args + " -o " + (dir / "bad"));
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "bad")) << args;
  }
}
