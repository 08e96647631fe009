// The face-pair pipeline (morph::register_face_pair, behind `gcmap morph` and gcmap.morph_faces): surfaces
// wound the other way round (issue 24 item 1: a segfault in build_surface_graphs), landmark rows of the file
// in messages (item 12), and the one-to-one refusal saying what failed (item 10).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "gcmap/io/io.hpp"
#include "gcmap/io/landmarks.hpp"
#include "gcmap/morph/register_face_pair.hpp"
#include "test_support.hpp"

using namespace gcmap;
namespace fs = std::filesystem;

namespace {

// A height field over the unit square (n×n cells), turned about its centre by `turn` radians at the middle.
Mesh swirled(int n, double turn) {
  Mesh m = test::planar_grid(n);
  for (int v = 0; v < m.num_vertices(); ++v) {
    const Eigen::Vector2d d(m.V(v, 0) - 0.5, m.V(v, 1) - 0.5);
    const double a = turn * std::exp(-d.squaredNorm() / 0.08);
    m.V.row(v) << 0.5 + std::cos(a) * d.x() - std::sin(a) * d.y(),
        0.5 + std::sin(a) * d.x() + std::cos(a) * d.y(), 0.3 * std::exp(-d.squaredNorm() / 0.05);
  }
  return m;
}
Eigen::MatrixX3d landmarks(double turn) {
  Eigen::MatrixX3d l(16, 3);
  for (int i = 0; i < 16; ++i) {
    const Eigen::Vector2d d(0.2 + 0.2 * (i % 4) + 0.013 * (i / 4) - 0.5,
                            0.2 + 0.2 * (i / 4) + 0.007 * (i % 4) - 0.5);
    const double a = turn * std::exp(-d.squaredNorm() / 0.08);
    l.row(i) << 0.5 + std::cos(a) * d.x() - std::sin(a) * d.y(),
        0.5 + std::sin(a) * d.x() + std::cos(a) * d.y(), 0.3 * std::exp(-d.squaredNorm() / 0.05);
  }
  return l;
}
Mesh reversed(Mesh m) {
  m.F.col(1).swap(m.F.col(2));
  return m;
}
morph::FaceInput input(const Mesh& m, const Eigen::MatrixX3d& l, const std::string& name) {
  morph::FaceInput in;
  in.mesh = m, in.landmarks = l, in.name = name, in.landmarks_name = name + ".csv";
  return in;
}

}  // namespace

TEST(FacePair, EitherSideWoundTheOtherWayRegistersAsTheOriginal) {
  const Mesh a = swirled(22, 0.0), b = swirled(26, 0.5);
  const Eigen::MatrixX3d la = landmarks(0.0), lb = landmarks(0.5);
  const morph::FacePairRegistration ref = morph::register_face_pair(input(a, la, "a"), input(b, lb, "b"));
  EXPECT_FALSE(ref.target_turned);
  EXPECT_GT(ref.orientation_agreement, 0.9);
  for (int side = 0; side < 2; ++side) {
    const morph::FacePairRegistration r =
        side == 0 ? morph::register_face_pair(input(reversed(a), la, "a"), input(b, lb, "b"))
                  : morph::register_face_pair(input(a, la, "a"), input(reversed(b), lb, "b"));
    EXPECT_TRUE(r.target_turned) << side;
    EXPECT_LT(r.orientation_agreement, -0.9) << side;
    EXPECT_EQ(r.faces.registration.h_checks.flipped, 0) << side;
    EXPECT_TRUE(r.faces.graphs.three_connected) << side;
    // The same correspondence up to the solver's rounding: every source vertex on the same target face.
    ASSERT_EQ(r.correspondence.target_face.size(), ref.correspondence.target_face.size());
    int same = 0, mapped = 0;
    for (size_t v = 0; v < ref.correspondence.target_face.size(); ++v) {
      if (ref.correspondence.target_face[v] < 0) continue;
      ++mapped;
      same += r.correspondence.target_face[v] == ref.correspondence.target_face[v];
    }
    EXPECT_GT(mapped, 400);
    EXPECT_GE(same, mapped * 99 / 100) << side;
  }
}

TEST(FacePair, LandmarkMessagesNameTheFileRow) {
  // An LJSON file whose iBUG groups are stored in another order: its points are reordered, and a message
  // about the reordered landmark 0 names the row of the file it came from.
  io::Landmarks3d l;
  l.points = Eigen::MatrixX3d::Zero(68, 3);
  l.file_row.resize(68);
  for (int i = 0; i < 68; ++i) l.file_row[i] = (i + 17) % 68;
  EXPECT_EQ(io::landmark_label(l, 0, "/x/y/james.ljson"), "point 17 of james.ljson, from 0");
  io::Landmarks3d plain;
  plain.points = Eigen::MatrixX3d::Zero(3, 3);
  EXPECT_EQ(io::landmark_label(plain, 1, "a.csv"), "");
  morph::FaceInput a = input(swirled(16, 0.0), landmarks(0.0), "a"),
                   b = input(swirled(16, 0.3), landmarks(0.3), "b");
  a.landmark_labels.assign(16, "");
  a.landmark_labels[7] = "point 30 of a.ljson, from 0";
  a.landmarks(7, 2) += 5.0;  // far off the surface
  morph::FacePairOptions o;
  o.align = false;
  const std::string e = test::error_of([&] { morph::register_face_pair(a, b, o); });
  EXPECT_NE(e.find("a: landmark 7 (point 30 of a.ljson, from 0) is "), std::string::npos) << e;
}

TEST(MorphCli, ReversedWindingOfTheRealScan) {
  GCMAP_DATA_OR_SKIP(root);
  test::TempDir d;
  const std::string f = root + "/faces_menpo3d/";
  const io::SurfaceFile james = io::read_surface(f + "james.obj");
  io::SurfaceFile flip;
  flip.mesh = reversed(james.mesh);
  io::write_surface(d / "flip.ply", flip);
  const auto r =
      test::run_cli("morph " + d / "flip.ply" + " " + f + "template.ply --landmarks-src " + f +
                    "james.ljson --landmarks-tgt " + f + "template.ljson -o " + d / "m --frames 2 -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;  // was 139 (SIGSEGV in build_surface_graphs)
  const auto j = nlohmann::json::parse(test::read_text(d / "m/report.json"));
  EXPECT_TRUE(j["orientation"]["target_turned"].get<bool>());
  EXPECT_EQ(j["h"]["flipped_faces"].get<int>(), 0);
  EXPECT_TRUE(j["graph"]["three_connected"].get<bool>());
}
