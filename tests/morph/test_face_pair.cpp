// The face-pair pipeline (morph::register_face_pair, behind `gcmap morph` and gcmap.morph_faces): surfaces
// wound the other way round (issue 24 item 1: a segfault in build_surface_graphs), landmark rows of the file
// in messages (item 12), and the one-to-one refusal saying what failed (item 10).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <tuple>

#include "gcmap/io/io.hpp"
#include "gcmap/io/landmarks.hpp"
#include "gcmap/mesh/mesh.hpp"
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

// The landmarks of FACE.ljson (faces_menpo3d: james or template) at the given iBUG indices, as an x,y,z CSV
// at `out`.
void write_ibug_subset(const std::string& folder, const std::string& face, const std::vector<int>& ibug,
                       const std::string& out) {
  const auto j = nlohmann::json::parse(test::read_text(folder + face + ".ljson"));
  const auto& pts = j["groups"]["LJSON"]["landmarks"]["points"];
  // At full precision, as a script would write them (std::to_string's six decimals moved them by up to 5e-7
  // mm, which was enough to turn a refusal of the twelve-landmark pair into a registration, session 9).
  const auto number = [](const nlohmann::json& x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.17g", x.get<double>());
    return std::string(b);
  };
  std::string csv = "x,y,z\n";
  for (int i : ibug) csv += number(pts[i][0]) + "," + number(pts[i][1]) + "," + number(pts[i][2]) + "\n";
  test::write_text(out, csv);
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

TEST(FacePair, SameInputSameResultWhateverTheHeapLayout) {
  // gcmap morph gave a different cut (one vertex more or less), map and frames from run to run: CGAL's
  // completion of the graph was read in the order of its faces' addresses. Bit for bit the same under three
  // other heap layouts.
  const morph::FaceInput a = input(swirled(22, 0.0), landmarks(0.0), "a"),
                         b = input(swirled(26, 0.5), landmarks(0.5), "b");
  const morph::FacePairRegistration ref = morph::register_face_pair(a, b);
  const Registration& rr = ref.faces.registration;
  for (unsigned seed : {1u, 2u, 3u}) {
    const test::HeapShuffle shuffle(seed);
    const morph::FacePairRegistration r = morph::register_face_pair(a, b);
    EXPECT_EQ(r.faces.graphs.edges, ref.faces.graphs.edges) << seed;
    ASSERT_EQ(r.faces.registration.source.surface.mesh.F, rr.source.surface.mesh.F) << seed;
    EXPECT_EQ(r.faces.registration.h, rr.h) << seed;
    EXPECT_EQ(r.faces.registration.deformed, rr.deformed) << seed;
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

TEST(FacePair, AnyLandmarkCountFrom3To70OnAKnownWarp) {
  // The source: a bump over the unit square on a 28×28 grid; the target: the same surface carried by a swirl
  // about the centre (which keeps the bump's height), meshed on a 33×33 grid so that no vertices coincide.
  // Source vertex at parameter p belongs at swirl(p). Landmarks: L points of a sunflower spiral in the middle
  // of the square.
  const double turn = 0.5;
  const Mesh a = swirled(28, 0.0), b = swirled(33, turn);
  const auto swirl = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d d = p - Eigen::Vector2d(0.5, 0.5);
    const double t = turn * std::exp(-d.squaredNorm() / 0.08);
    return Eigen::Vector3d(0.5 + std::cos(t) * d.x() - std::sin(t) * d.y(),
                           0.5 + std::sin(t) * d.x() + std::cos(t) * d.y(),
                           0.3 * std::exp(-d.squaredNorm() / 0.05));
  };
  for (int L : {3, 4, 5, 8, 12, 20, 35, 50, 70}) {
    Eigen::MatrixX3d la(L, 3), lb(L, 3);
    for (int i = 0; i < L; ++i) {
      const double r = 0.33 * std::sqrt((i + 0.5) / L), th = 2.39996323 * i + 0.3;
      const Eigen::Vector2d p(0.5 + r * std::cos(th), 0.5 + r * std::sin(th));
      la.row(i) = swirl(p).transpose();
      la(i, 0) = p.x(), la(i, 1) = p.y();  // the source is the unswirled surface
      lb.row(i) = swirl(p).transpose();
    }
    morph::FacePairOptions o;
    o.align = false;
    morph::FacePairRegistration r;
    const std::string e =
        test::error_of([&] { r = morph::register_face_pair(input(a, la, "a"), input(b, lb, "b"), o); });
    ASSERT_EQ(e, "") << L << " landmarks";
    EXPECT_TRUE(r.faces.graphs.three_connected) << L;
    // Error to the truth over the source's input vertices inside the landmarks' disk (the rim is placed by
    // rule).
    const Registration& reg = r.faces.registration;
    double sum = 0;
    int n = 0;
    for (int v = 0; v < reg.source.surface.mesh.num_vertices(); ++v) {
      const int in = reg.source.surface.original_vertex(v);
      if (in < 0) continue;
      const Eigen::Vector2d p(a.V(in, 0), a.V(in, 1));
      if ((p - Eigen::Vector2d(0.5, 0.5)).norm() > 0.3) continue;
      sum += (reg.deformed.row(v).transpose() - swirl(p)).norm();
      ++n;
    }
    const double mean = sum / n;
    RecordProperty("mean_error_" + std::to_string(L), std::to_string(mean));
    std::printf("%d landmarks: mean error to the truth %.4f (of a unit square) over %d vertices\n", L, mean,
                n);
    EXPECT_LT(mean, L >= 20 ? 0.01 : 0.05) << L;  // measured 0.0186 at 3, 0.0067 at 20, 0.0017 at 70
  }
}

TEST(MorphCli, RealScanOntoTheTemplateWithFiveLandmarks) {
  // Issue 22 §2: the real pair with 5 landmarks (outer eye corners, nose tip, mouth corners) was refused:
  // with the automatic design's 8 boundary nodes, placed on each rim by its own arc length, no straight-line
  // graph planar in both disk maps kept an edge at boundary node 0. Fewer boundary nodes are tried before
  // refusing.
  GCMAP_DATA_OR_SKIP(root);
  test::TempDir d;
  const std::string f = root + "/faces_menpo3d/";
  for (const char* n : {"james", "template"})
    write_ibug_subset(f, n, {36, 45, 30, 48, 54}, d / (std::string(n) + "5.csv"));
  const auto r =
      test::run_cli("morph " + f + "james.obj " + f + "template.ply --landmarks-src " + d / "james5.csv" +
                    " --landmarks-tgt " + d / "template5.csv" + " -o " + d / "m --frames 2 -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(test::read_text(d / "m/report.json"));
  EXPECT_EQ(j["h"]["flipped_faces"].get<int>(), 0);
  EXPECT_EQ(j["h"]["degenerate_faces"].get<int>(), 0);
  // Which try registered is recorded, not asserted: 4 boundary nodes while the graph's completion followed
  // CGAL's address order, 8 (the first try) since it is read in node order (session 9).
  RecordProperty("boundary_nodes", j["graph"]["boundary_nodes"].get<int>());
}

TEST(MorphCli, RealScanOntoTheTemplateWithTwelveLandmarksInACommonDomain) {
  // Issue 22 §2: with 12 landmarks (eye corners, nose tip and wings, mouth, chin) the two disk maps order the
  // eye landmarks differently (james.obj's crowded map turns its eye line by 50° against its mouth line), so
  // no straight-line graph is planar in both at any boundary-node count. Drawn in a common domain — both disk
  // maps pulled one-to-one until the landmarks meet one layout — it registers.
  GCMAP_DATA_OR_SKIP(root);
  test::TempDir d;
  const std::string f = root + "/faces_menpo3d/";
  for (const char* n : {"james", "template"})
    write_ibug_subset(f, n, {36, 39, 42, 45, 30, 31, 35, 48, 54, 51, 57, 8}, d / (std::string(n) + "12.csv"));
  // Both ways, each with the plastic pull (measured: the elastic one stops 0.05–0.1 short of the layout, and
  // the graph drawn there loses edges), solved on the 80 point grid or the whole disk map.
  for (const auto& [src, tgt] : {std::pair{"james", "template"}, {"template", "james"}}) {
    const std::string sf = f + src + (std::string(src) == "james" ? ".obj" : ".ply");
    const std::string tf = f + tgt + (std::string(tgt) == "james" ? ".obj" : ".ply");
    const std::string out = d / (std::string("m_") + src);
    const auto r = test::run_cli("morph " + sf + " " + tf + " --landmarks-src " +
                                 d / (std::string(src) + "12.csv") + " --landmarks-tgt " +
                                 d / (std::string(tgt) + "12.csv") + " -o " + out + " --frames 2 -q");
    ASSERT_EQ(r.exit_code, 0) << src << ": " << r.output;
    const auto j = nlohmann::json::parse(test::read_text(out + "/report.json"));
    EXPECT_NE(j["graph"]["common_domain"].get<std::string>(), "off") << src;
    EXPECT_EQ(j["h"]["flipped_faces"].get<int>(), 0) << src;
    EXPECT_EQ(j["h"]["degenerate_faces"].get<int>(), 0) << src;
    for (const char* side : {"source", "target"}) {
      const double dist = j[side]["graph"]["common_domain_distance"].get<double>();
      EXPECT_GE(dist, 0.0) << src << side;
      EXPECT_LT(dist, 0.2) << src << side;  // disk radius 1
      EXPECT_FALSE(j[side]["graph"]["common_domain_warp"].get<std::string>().empty()) << src << side;
      RecordProperty(std::string(src) + "_" + side + "_warp",
                     j[side]["graph"]["common_domain_warp"].get<std::string>());
    }
  }
}

TEST(MorphCli, SeventeenLandmarksTemplateOntoJamesRegistersInTheMeanDrawing) {
  // Issue 22 §2: with 17 landmarks (the 12 above, the brows' ends, the nose bridge) template.ply onto
  // james.obj was refused at every try ("the feature graph leaves landmark 0 with 1 edge(s)"): james.obj's
  // crowded disk map stops 0.05–0.1 short of the 3D shape's layout even on the whole mesh. Pulled onto the
  // mean of the two drawings instead (plastic_mean, the last try) each map moves half their difference, and
  // it registers (measured 85 s on the 2-core machine: the slowest test, kept because no generated pair
  // crowds like this).
  GCMAP_DATA_OR_SKIP(root);
  test::TempDir d;
  const std::string f = root + "/faces_menpo3d/";
  for (const char* n : {"james", "template"})
    write_ibug_subset(f, n, {36, 39, 42, 45, 30, 31, 35, 48, 54, 51, 57, 8, 17, 21, 22, 26, 33},
                      d / (std::string(n) + "17.csv"));
  const auto r =
      test::run_cli("morph " + f + "template.ply " + f + "james.obj --landmarks-src " + d / "template17.csv" +
                    " --landmarks-tgt " + d / "james17.csv" + " -o " + d / "m" + " --frames 2 -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(test::read_text(d / "m/report.json"));
  EXPECT_EQ(j["h"]["flipped_faces"].get<int>(), 0);
  EXPECT_EQ(j["h"]["degenerate_faces"].get<int>(), 0);
  EXPECT_TRUE(j["graph"]["isomorphic"].get<bool>());
  RecordProperty("common_domain", j["graph"]["common_domain"].get<std::string>());
}

TEST(MorphCli, TwentySevenLandmarksRegisterWithTheUndrawableOnesUnpinned) {
  // Issue 22 §2: the eyes, brows, nose and lips (27 iBUG points) james.obj onto template.ply were refused at
  // every try: some landmark was always left with fewer than 3 edges that cross in neither drawing. Such
  // landmarks now leave the graph (fewest edges first) and are carried; the drawing whose landmarks land
  // nearest their partners on average is kept, each carried landmark named in a warning with its distance.
  GCMAP_DATA_OR_SKIP(root);
  test::TempDir d;
  const std::string f = root + "/faces_menpo3d/";
  std::vector<int> ids;
  for (int i = 27; i < 48; ++i) ids.push_back(i);
  for (int i : {48, 51, 54, 57, 62, 66}) ids.push_back(i);
  for (const char* n : {"james", "template"}) write_ibug_subset(f, n, ids, d / (std::string(n) + "27.csv"));
  const auto r =
      test::run_cli("morph " + f + "james.obj " + f + "template.ply --landmarks-src " + d / "james27.csv" +
                    " --landmarks-tgt " + d / "template27.csv" + " -o " + d / "m" + " --frames 2 -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(test::read_text(d / "m/report.json"));
  EXPECT_EQ(j["h"]["flipped_faces"].get<int>(), 0);
  EXPECT_EQ(j["h"]["degenerate_faces"].get<int>(), 0);
  EXPECT_TRUE(j["graph"]["isomorphic"].get<bool>());
  EXPECT_TRUE(j["graph"]["three_connected"].get<bool>());
  const auto& u = j["landmarks"]["unpinned"];
  ASSERT_GT(u.size(), 0u);
  EXPECT_LE(u.size(), 24u);  // 3 stay pinned at least
  EXPECT_EQ(j["landmarks"]["pinned"].get<int>() + static_cast<int>(u.size()), 27);
  EXPECT_LT(j["landmarks"]["pinned_distance_max"].get<double>(), 1e-6);
  for (const auto& x : u) {
    EXPECT_GT(x["distance"].get<double>(), 0.0);
    EXPECT_NE(r.output.find(x["name"].get<std::string>() + " could not be drawn"), std::string::npos)
        << r.output;
  }
  // Every try is on the record, the chosen one among them.
  EXPECT_EQ(j["graph"]["tries"].size(), 7u);
  RecordProperty("unpinned", static_cast<int>(u.size()));
  RecordProperty("common_domain", j["graph"]["common_domain"].get<std::string>());
}

TEST(MorphCli, TheTemplateOntoJamesRegisters) {
  // Issue 24 item 10 / issue 22 §2: the documented pair the other way round was refused for 2 faces of 2e-9
  // of the median area in left_eye_108. They were slivers the graph cut made itself (a straight graph edge
  // passing 1e-9 from a mesh vertex split the edges beside it); a segment that close to a vertex now goes
  // through it.
  GCMAP_DATA_OR_SKIP(root);
  test::TempDir d;
  const std::string f = root + "/faces_menpo3d/";
  const auto r =
      test::run_cli("morph " + f + "template.ply " + f + "james.obj --landmarks-src " + f +
                    "template.ljson --landmarks-tgt " + f + "james.ljson -o " + d / "m --frames 2 -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(test::read_text(d / "m/report.json"));
  EXPECT_EQ(j["h"]["flipped_faces"].get<int>(), 0);
  EXPECT_EQ(j["h"]["degenerate_faces"].get<int>(), 0);
  // The source with its graph cut in (frame 0): no sliver far below the input's own smallest face (0.019 of
  // the median; 1.5e-5 measured after the fix, 2e-9 before).
  const Mesh m = io::read_surface(d / "m/frames/frame_000.ply").mesh;
  Eigen::VectorXd a = face_areas(m);
  std::vector<double> s(a.data(), a.data() + a.size());
  std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
  EXPECT_GT(a.minCoeff() / s[s.size() / 2], 1e-6);
}
