// Face-surface registration and morphing: the feature graph (non-crossing chains, 3-connected, isomorphic),
// the morph's end states (t = 0 is the source, t = 1 lies on the target), a known-truth synthetic pair, the
// shipped face pair and bad inputs through the CLI (one line, exit 1, nothing written).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "gcmap/errors.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/io/landmarks.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/morph/morph_surfaces.hpp"
#include "test_support.hpp"

using namespace gcmap;
namespace fs = std::filesystem;

namespace {

// A bumpy height field over the unit square (n×n cells) with the cells of [lo, hi)² removed (a hole: an
// "eye").
Mesh bumpy(int n, Eigen::Vector2d (*warp)(const Eigen::Vector2d&), double bump_x, int lo = -1, int hi = -1) {
  Mesh g = test::planar_grid(n);
  std::vector<int> keep;
  for (int f = 0; f < g.num_faces(); ++f) {
    const int cell = f / 2, i = cell / n, j = cell % n;
    if (!(i >= lo && i < hi && j >= lo && j < hi)) keep.push_back(f);
  }
  Mesh m;
  m.V = g.V;
  for (int v = 0; v < m.num_vertices(); ++v) {
    const Eigen::Vector2d p = warp(Eigen::Vector2d(g.V(v, 0), g.V(v, 1)));
    m.V.row(v) << p.x(), p.y(),
        0.3 * std::exp(-((p.x() - bump_x) * (p.x() - bump_x) + (p.y() - 0.5) * (p.y() - 0.5)) / 0.05);
  }
  m.F.resize(static_cast<int>(keep.size()), 3);
  for (size_t k = 0; k < keep.size(); ++k) m.F.row(static_cast<int>(k)) = g.F.row(keep[k]);
  return m;
}
Eigen::Vector2d identity(const Eigen::Vector2d& p) {
  return p;
}
Eigen::Vector2d swirl(const Eigen::Vector2d& p) {
  const Eigen::Vector2d c(0.5, 0.5), d = p - c;
  const double a = 0.6 * std::exp(-d.squaredNorm() / 0.08);
  return c + Eigen::Vector2d(std::cos(a) * d.x() - std::sin(a) * d.y(),
                             std::sin(a) * d.x() + std::cos(a) * d.y());
}
double height(const Eigen::Vector2d& p, double bump_x) {
  return 0.3 * std::exp(-((p.x() - bump_x) * (p.x() - bump_x) + (p.y() - 0.5) * (p.y() - 0.5)) / 0.05);
}

// Landmarks at parameter points (u, v) of the square, lifted through `warp` and the height field.
Eigen::MatrixX3d landmarks_at(const std::vector<Eigen::Vector2d>& uv,
                              Eigen::Vector2d (*warp)(const Eigen::Vector2d&), double bump_x) {
  Eigen::MatrixX3d l(static_cast<int>(uv.size()), 3);
  for (size_t i = 0; i < uv.size(); ++i) {
    const Eigen::Vector2d p = warp(uv[i]);
    l.row(static_cast<int>(i)) << p.x(), p.y(), height(p, bump_x);
  }
  return l;
}

std::vector<Eigen::Vector2d> landmark_params() {
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      p.emplace_back(0.2 + 0.2 * j + 0.013 * i, 0.2 + 0.2 * i + 0.007 * j);  // off the grid lines
  return p;
}

double point_triangle_distance(const Eigen::Vector3d& p, const Mesh& m, int f) {
  const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
  const Eigen::Vector3d w = closest_point_barycentric(p, a, b, c);
  return (w[0] * a + w[1] * b + w[2] * c - p).norm();
}
double distance_to_mesh(const Eigen::Vector3d& p, const Mesh& m) {
  double d = INFINITY;
  for (int f = 0; f < m.num_faces(); ++f) d = std::min(d, point_triangle_distance(p, m, f));
  return d;
}

// Independent checks of an embedded graph: chains are paths of mesh edges between their nodes whose inner
// vertices belong to no other chain and are no node.
std::string check_chains(const morph::SurfaceGraphPair& g, const morph::EmbeddedGraph& e) {
  std::set<std::pair<int, int>> edges;
  const Mesh& m = e.surface.mesh;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      edges.insert({std::min(m.F(f, k), m.F(f, (k + 1) % 3)), std::max(m.F(f, k), m.F(f, (k + 1) % 3))});
  std::set<int> nodes(e.node_vertex.begin(), e.node_vertex.end());
  std::map<int, int> inner;
  for (size_t c = 0; c < e.chains.size(); ++c) {
    const auto& ch = e.chains[c];
    if (ch.front() != e.node_vertex[g.edges[c][0]] || ch.back() != e.node_vertex[g.edges[c][1]])
      return "chain " + std::to_string(c) + " does not join its nodes";
    for (size_t i = 0; i + 1 < ch.size(); ++i)
      if (!edges.count({std::min(ch[i], ch[i + 1]), std::max(ch[i], ch[i + 1])}))
        return "chain " + std::to_string(c) + " leaves the mesh edges";
    for (size_t i = 1; i + 1 < ch.size(); ++i) {
      if (nodes.count(ch[i])) return "chain " + std::to_string(c) + " passes through a node";
      if (inner.count(ch[i]))
        return "chains " + std::to_string(inner[ch[i]]) + " and " + std::to_string(c) + " touch";
      inner[ch[i]] = static_cast<int>(c);
    }
  }
  return "";
}

}  // namespace

TEST(SurfaceGraph, ThreeConnectedCheckIsIndependent) {
  // K4 is 3-connected; a 4-cycle is not; a wheel is (its rim joined to the outside node: even more so).
  EXPECT_TRUE(morph::is_three_connected(3, {{0, 1}, {1, 2}, {2, 0}}, {0, 1, 2}));
  EXPECT_FALSE(morph::is_three_connected(4, {{0, 1}, {1, 2}, {2, 3}, {3, 0}}, {0, 2}));
  EXPECT_TRUE(morph::is_three_connected(4, {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 2}, {1, 3}}, {0, 1, 2}));
  // A path through a cut vertex is not.
  EXPECT_FALSE(morph::is_three_connected(5, {{0, 1}, {1, 2}, {2, 0}, {2, 3}, {3, 4}, {4, 2}}, {0, 4}));
}

TEST(SurfaceGraph, SyntheticPairWithHoleIsPlaneThreeConnectedAndIsomorphic) {
  const Mesh a = bumpy(24, identity, 0.4, 11, 13), b = bumpy(30, swirl, 0.6, 14, 16);
  const auto params = landmark_params();
  const morph::PreparedFace pa = morph::prepare_face(a, landmarks_at(params, identity, 0.4), "a");
  const morph::PreparedFace pb = morph::prepare_face(b, landmarks_at(params, swirl, 0.6), "b");
  EXPECT_EQ(pa.scan.filled_loops, 1);
  EXPECT_LT(pa.landmarks.max_distance, 5e-3);  // the height field between the grid vertices
  const morph::SurfaceGraphDesign d = morph::automatic_design(16, 8);
  const morph::SurfaceGraphPair g = morph::build_surface_graphs(pa.scan.surface, pa.landmarks.vertex,
                                                                pb.scan.surface, pb.landmarks.vertex, d);
  EXPECT_EQ(check_chains(g, g.a), "");
  EXPECT_EQ(check_chains(g, g.b), "");
  EXPECT_TRUE(g.three_connected);
  EXPECT_TRUE(g.a.stats.three_connected());
  EXPECT_TRUE(g.comparison.consistent());
  EXPECT_EQ(g.a.stats.nodes, 16 + 8);
  // Euler for the plane graph with the outside face: V − E + F = 2.
  EXPECT_EQ(24 - static_cast<int>(g.edges.size()) + static_cast<int>(g.region_names.size()) + 1, 2);
  // Every region carries a name and both surfaces use the same label for the same nodes.
  EXPECT_EQ(g.a.surface.table.entries.size(), g.region_names.size());
}

TEST(SurfaceGraph, RequiredEdgesThatCrossAreNamed) {
  const Mesh a = bumpy(16, identity, 0.4);
  const auto params = landmark_params();
  const morph::PreparedFace pa = morph::prepare_face(a, landmarks_at(params, identity, 0.4), "a");
  morph::SurfaceGraphDesign d = morph::automatic_design(16, 8);
  d.edges = {{0, 15}, {3, 12}};  // the two diagonals of the landmark grid cross
  const std::string e = test::error_of([&] {
    morph::build_surface_graphs(pa.scan.surface, pa.landmarks.vertex, pa.scan.surface, pa.landmarks.vertex,
                                d);
  });
  EXPECT_NE(e.find("graph edges landmark 0 – landmark 15 and landmark 3 – landmark 12 cross"),
            std::string::npos)
      << e;
  // A graph without completion that leaves a landmark with fewer than 3 edges.
  d.edges = {{0, 1}, {1, 2}, {2, 0}};
  d.complete = false;
  const std::string e2 = test::error_of([&] {
    morph::build_surface_graphs(pa.scan.surface, pa.landmarks.vertex, pa.scan.surface, pa.landmarks.vertex,
                                d);
  });
  EXPECT_NE(e2.find("leaves landmark"), std::string::npos) << e2;
  // Too few landmarks.
  morph::SurfaceGraphDesign few = morph::automatic_design(16, 8);
  few.nodes = {0, 1};
  EXPECT_NE(test::error_of([&] {
              morph::build_surface_graphs(pa.scan.surface, pa.landmarks.vertex, pa.scan.surface,
                                          pa.landmarks.vertex, few);
            }).find("too few landmarks"),
            std::string::npos);
}

TEST(SurfaceGraph, ALandmarkThatCannotBeDrawnInBothIsUnpinnedNotRefused) {
  // The target's landmark 5 (4 × 4 landmarks on a bumpy square) sits cells away from where the source has it:
  // no straight-line completion is planar in both disk maps with 3 edges at every landmark (the landmark left
  // short is 5 itself or a neighbour, with 0 to 2 edges). Taken out, the rest registers one-to-one.
  const Mesh a = bumpy(30, identity, 0.4);
  const morph::PreparedFace pa = morph::prepare_face(a, landmarks_at(landmark_params(), identity, 0.4), "a");
  for (const Eigen::Vector2d at : {Eigen::Vector2d(0.65, 0.65), Eigen::Vector2d(0.75, 0.75),
                                   Eigen::Vector2d(0.15, 0.35), Eigen::Vector2d(0.85, 0.35)}) {
    SCOPED_TRACE(std::to_string(at.x()) + ", " + std::to_string(at.y()));
    auto params = landmark_params();
    params[5] = at;
    const morph::PreparedFace pb = morph::prepare_face(a, landmarks_at(params, identity, 0.4), "b");
    morph::SurfaceGraphDesign d = morph::automatic_design(16, 8);
    const auto build = [&] {
      return morph::build_surface_graphs(pa.scan.surface, pa.landmarks.vertex, pb.scan.surface,
                                         pb.landmarks.vertex, d);
    };
    const std::string refused = test::error_of([&] { build(); });
    EXPECT_NE(refused.find("leaves landmark"), std::string::npos) << refused;
    d.unpin_short_landmarks = true;
    const morph::SurfaceGraphPair g = build();
    ASSERT_FALSE(g.unpinned_landmarks.empty());
    EXPECT_LE(g.unpinned_landmarks.size(), 3u);
    EXPECT_EQ(check_chains(g, g.a), "");
    EXPECT_EQ(check_chains(g, g.b), "");
    EXPECT_TRUE(g.three_connected);
    EXPECT_TRUE(g.comparison.consistent());
    EXPECT_EQ(g.a.stats.nodes, 16 - static_cast<int>(g.unpinned_landmarks.size()) + 8);
    const auto unpinned = [&](int k) {
      return std::find(g.unpinned_landmarks.begin(), g.unpinned_landmarks.end(), k) !=
             g.unpinned_landmarks.end();
    };
    for (int k = 0; k < 16; ++k) {
      EXPECT_EQ(g.a.node_vertex[k] < 0, unpinned(k)) << k;
      EXPECT_EQ(g.b.node_vertex[k] < 0, unpinned(k)) << k;
    }
    // The registration through that graph: one-to-one, pinned landmarks on their partners, and the unpinned
    // ones pulled onto theirs from where the graph alone left them (cells away: the surfaces are the same,
    // the landmark moved).
    const morph::FaceRegistration r = morph::register_faces(pa, pb, d);
    EXPECT_TRUE(r.registration.h_checks.bijective());
    EXPECT_GT(r.registration.h_pull.max_distance_before, 0.02);
    EXPECT_GT(r.registration.h_pull.free_vertices, 0);
    const Eigen::VectorXd res = morph::landmark_residuals(r);
    for (int k = 0; k < 16; ++k) EXPECT_LT(res[k], unpinned(k) ? 2e-3 : 1e-9) << k;
  }
}

TEST(MorphSurfaces, EndStatesAndKnownTruth) {
  const Mesh a = bumpy(24, identity, 0.4), b = bumpy(30, swirl, 0.6);
  const auto params = landmark_params();
  morph::PreparedFace pa = morph::prepare_face(a, landmarks_at(params, identity, 0.4), "a");
  morph::PreparedFace pb = morph::prepare_face(b, landmarks_at(params, swirl, 0.6), "b");
  const morph::FaceRegistration fr = morph::register_faces(pa, pb, morph::automatic_design(16, 8));
  const Registration& r = fr.registration;
  EXPECT_EQ(r.h_checks.flipped, 0);
  EXPECT_EQ(r.source.map.checks.crooked_edges, 0);
  EXPECT_EQ(r.target.map.checks.nonconvex_regions, 0);
  // t = 0 is the source: every original source vertex at its input position.
  const Eigen::MatrixX3d p0 = morph::morph_positions(r, 0.0);
  int originals = 0;
  for (int v = 0; v < p0.rows(); ++v) {
    const int in = r.source.surface.original_vertex(v);
    if (in < 0) continue;
    ++originals;
    ASSERT_LT((p0.row(v) - a.V.row(in)).norm(), 1e-12) << "vertex " << v;
  }
  EXPECT_EQ(originals, a.num_vertices());
  // t = 1 lies on the target surface (distance to the target input mesh, computed independently).
  const Eigen::MatrixX3d p1 = morph::morph_positions(r, 1.0);
  double worst = 0;
  for (int v = 0; v < p1.rows(); v += 7) worst = std::max(worst, distance_to_mesh(p1.row(v).transpose(), b));
  EXPECT_LT(worst, 1e-9);
  // Landmarks land on their counterparts exactly.
  for (int i = 0; i < 16; ++i)
    EXPECT_LT((p1.row(pa.landmarks.vertex[i]) - pb.scan.surface.mesh.V.row(pb.landmarks.vertex[i])).norm(),
              1e-9)
        << i;
  // Known truth: the target is the source's parameter square carried by the swirl, so source vertex (x, y)
  // belongs at swirl(x, y) (in the plane; heights differ). Inside the landmarks' square the graph-constrained
  // registration is closer to it than the unconstrained disk-map registration through the same graph's
  // boundary nodes.
  const morph::FaceRegistration disk =
      morph::register_faces(pa, pb, morph::automatic_design(16, 8), RegistrationMethod::Disk, false);
  const auto inner_error = [&](const Registration& reg) {
    double err = 0;
    int n = 0;
    for (int v = 0; v < reg.source.surface.mesh.num_vertices(); ++v) {
      const int in = reg.source.surface.original_vertex(v);
      if (in < 0) continue;
      const Eigen::Vector2d x(a.V(in, 0), a.V(in, 1));
      if (x.minCoeff() < 0.2 || x.maxCoeff() > 0.8) continue;
      err += (reg.deformed.row(v).head<2>().transpose() - swirl(x)).norm();
      ++n;
    }
    return err / n;
  };
  const double ours = inner_error(r), base = inner_error(disk.registration);
  EXPECT_LT(ours, base) << "graph-constrained " << ours << " vs disk map " << base;
}

TEST(MorphSurfaces, SimilarityFit) {
  Eigen::MatrixX3d p(4, 3);
  p << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  morph::Similarity s;
  s.scale = 2.5;
  s.R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  s.t = Eigen::Vector3d(3, -1, 2);
  const morph::Similarity f = morph::fit_similarity(p, s.apply(p));
  EXPECT_NEAR(f.scale, 2.5, 1e-12);
  EXPECT_LT((f.R - s.R).norm(), 1e-12);
  EXPECT_LT((f.t - s.t).norm(), 1e-12);
}

namespace {
std::string csv_of(const Eigen::MatrixX3d& l) {
  std::string s = "x,y,z\n";
  for (int i = 0; i < l.rows(); ++i)
    s += std::to_string(l(i, 0)) + "," + std::to_string(l(i, 1)) + "," + std::to_string(l(i, 2)) + "\n";
  return s;
}
}  // namespace

// Issue 24 item 5 for `gcmap morph` (morph-image has its own): the frames of one run replace the other's
// whole, two runs into one folder at once leave one run's frames with its own report, a SIGTERM leaves all or
// none.
TEST(MorphCli, RunsIntoOneFolderNeverMixFrames) {
  test::TempDir d;
  const auto params = landmark_params();
  io::write_surface(d / "a.ply", bumpy(20, identity, 0.4, 9, 11));
  io::write_surface(d / "b.ply", bumpy(22, swirl, 0.6));
  test::write_text(d / "a.csv", csv_of(landmarks_at(params, identity, 0.4)));
  test::write_text(d / "b.csv", csv_of(landmarks_at(params, swirl, 0.6)));
  const auto frames = [](const std::string& dir) {
    std::vector<std::string> out;
    if (fs::is_directory(dir + "/frames"))
      for (const auto& e : fs::directory_iterator(dir + "/frames"))
        out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  };
  const std::string args = "morph " + d / "a.ply" + " " + d / "b.ply" + " --landmarks-src " + d / "a.csv" +
                           " --landmarks-tgt " + d / "b.csv" + " -q -o " + d / "out";
  ASSERT_EQ(test::run_cli(args + " --frames 6").exit_code, 0);
  ASSERT_EQ(frames(d / "out").size(), 6u);
  ASSERT_EQ(test::run_cli(args + " --frames 3").exit_code, 0);
  EXPECT_EQ(frames(d / "out"), (std::vector<std::string>{"frame_000.ply", "frame_001.ply", "frame_002.ply"}));
  const int p1 = test::start_cli(args + " --frames 7"), p2 = test::start_cli(args + " --frames 4");
  const int s1 = test::wait_child(p1), s2 = test::wait_child(p2);
  // The second may be refused while the first holds the folder, never both written into it.
  const bool ok1 = WIFEXITED(s1) && WEXITSTATUS(s1) == 0, ok2 = WIFEXITED(s2) && WEXITSTATUS(s2) == 0;
  ASSERT_TRUE(ok1 || ok2);
  const size_t n = frames(d / "out").size();
  EXPECT_TRUE((n == 7 && ok1) || (n == 4 && ok2)) << n;
  const auto rep = nlohmann::json::parse(test::read_text(d / "out/report.json"));
  EXPECT_EQ(rep["frames"].size(), n) << "report.json of one run, frames of the other";
  const std::string killed = d / "killed";
  const int pid =
      test::start_cli("morph " + d / "a.ply" + " " + d / "b.ply" + " --landmarks-src " + d / "a.csv" +
                      " --landmarks-tgt " + d / "b.csv" + " -q --frames 40 -o " + killed);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  kill(pid, SIGTERM);
  const int status = test::wait_child(pid);
  const size_t k = frames(killed).size();
  EXPECT_TRUE(k == 0 || (k == 40 && WIFEXITED(status))) << k << " frames";
  for (const auto& e : fs::directory_iterator(d.path))
    EXPECT_NE(e.path().filename().string().rfind(".", 0), 0u) << "hidden staging left: " << e.path();
}

TEST(MorphCli, SyntheticPairAndBadInputs) {
  test::TempDir d;
  const auto params = landmark_params();
  io::write_surface(d / "a.ply", bumpy(20, identity, 0.4, 9, 11));
  io::write_surface(d / "b.ply", bumpy(22, swirl, 0.6));
  const Eigen::MatrixX3d la = landmarks_at(params, identity, 0.4), lb = landmarks_at(params, swirl, 0.6);
  test::write_text(d / "a.csv", csv_of(la));
  test::write_text(d / "b.csv", csv_of(lb));
  const std::string pair =
      d / "a.ply" + " " + d / "b.ply" + " --landmarks-src " + d / "a.csv" + " --landmarks-tgt ";
  const auto r = test::run_cli("morph " + pair + d / "b.csv" + " -o " + d / "out --frames 4 -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f :
       {"report.json", "correspondence.gcmcorr", "deformed.ply", "contact_sheet.png", "morph.gif",
        "map_source.png", "map_target.png", "frames/frame_000.ply", "frames/frame_003.ply"})
    EXPECT_TRUE(fs::is_regular_file(d / "out/" + f)) << f;
  const auto j = nlohmann::json::parse(test::read_text(d / "out/report.json"));
  EXPECT_TRUE(j["graph"]["three_connected"].get<bool>());
  EXPECT_TRUE(j["graph"]["isomorphic"].get<bool>());
  EXPECT_EQ(j["h"]["flipped_faces"].get<int>(), 0);
  EXPECT_EQ(j["source"]["disk"]["filled_loops"].get<int>(), 1);
  // Frame 0 is the source without the fill: its faces are the input's.
  const auto f0 = io::read_surface(d / "out/frames/frame_000.ply");
  EXPECT_NEAR(face_areas(f0.mesh).sum(), face_areas(bumpy(20, identity, 0.4, 9, 11)).sum(), 1e-9);
  EXPECT_EQ(f0.colors.rows(), f0.mesh.num_vertices());
  EXPECT_EQ(test::read_text(d / "out/morph.gif").substr(0, 6), "GIF89a");

  // Bad inputs: one line, exit 1, nothing written.
  const auto bad = [&](const std::string& args, const std::string& expect) {
    const auto b = test::run_cli("morph " + args + " -o " + d / "bad");
    EXPECT_EQ(b.exit_code, 1) << b.output;
    EXPECT_NE(b.output.find(expect), std::string::npos) << b.output;
    EXPECT_EQ(std::count(b.output.begin(), b.output.end(), '\n'), 1) << b.output;
    EXPECT_FALSE(fs::exists(d / "bad")) << args;
  };
  test::write_text(d / "three.csv", csv_of(lb.topRows(3)));
  bad(pair + d / "three.csv", "has 16 landmarks");
  test::write_text(d / "two_a.csv", csv_of(la.topRows(2)));
  test::write_text(d / "two_b.csv", csv_of(lb.topRows(2)));
  bad(d / "a.ply" + " " + d / "b.ply" + " --landmarks-src " + d / "two_a.csv" + " --landmarks-tgt " +
          d / "two_b.csv",
      "at least 3");
  Eigen::MatrixX3d dup = lb;
  dup.row(5) = dup.row(4);
  test::write_text(d / "dup.csv", csv_of(dup));
  bad(pair + d / "dup.csv", "coincide");
  Eigen::MatrixX3d far = lb;
  far(7, 2) += 5.0;
  test::write_text(d / "far.csv", csv_of(far));
  bad(pair + d / "far.csv" + " --no-align", "landmark 7 is");
  Mesh o;
  o.V.resize(6, 3);
  o.V << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  o.F.resize(8, 3);
  o.F << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  io::write_surface(d / "closed.ply", o);
  test::write_text(d / "o.csv", "1,0,0\n0,1,0\n0,0,1\n");
  bad(d / "closed.ply" + " " + d / "closed.ply" + " --landmarks-src " + d / "o.csv" + " --landmarks-tgt " +
          d / "o.csv",
      "closed surface");
}

TEST(MorphCli, JamesOntoTheTemplate) {
  GCMAP_DATA_OR_SKIP(root);
  test::TempDir d;
  const std::string f = root + "/faces_menpo3d/";
  const auto r =
      test::run_cli("morph " + f + "james.obj " + f + "template.ply --landmarks-src " + f +
                    "james.ljson --landmarks-tgt " + f + "template.ljson -o " + d / "m --frames 3 -q --html");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(test::read_text(d / "m/report.json"));
  EXPECT_TRUE(j["graph"]["three_connected"].get<bool>());
  EXPECT_TRUE(j["graph"]["isomorphic"].get<bool>());
  EXPECT_EQ(j["graph"]["dropped_crossing_edges"].get<int>(), 0);
  EXPECT_EQ(j["h"]["flipped_faces"].get<int>(), 0);
  EXPECT_EQ(j["source"]["map"]["crooked_edges"].get<int>(), 0);
  EXPECT_EQ(j["target"]["map"]["nonconvex_regions"].get<int>(), 0);
  EXPECT_TRUE(j["landmarks"]["source_reordered_to_ibug68"].get<bool>());
  EXPECT_EQ(j["source"]["color_source"].get<std::string>().rfind("texture", 0), 0u);
  EXPECT_EQ(j["target"]["color_source"].get<std::string>(), "vertex colours");
  EXPECT_EQ(j["target"]["disk"]["filled_loops"].get<int>(), 1);
  // The last frame lies on the (aligned) target: its vertices are the deformed source.
  const auto last = io::read_surface(d / "m/frames/frame_002.ply"),
             def = io::read_surface(d / "m/deformed.ply");
  EXPECT_EQ((last.mesh.V - def.mesh.V).cwiseAbs().maxCoeff(), 0.0);
  // The page: the slider over the 3 frames, both maps with the graph's region names, the report (a browser
  // test of the same page type is html_result_pages_in_chromium).
  const std::string page = test::read_text(d / "m/report.html");
  EXPECT_NE(page.find("frames over t"), std::string::npos);
  EXPECT_NE(page.find("t = 0.500"), std::string::npos);
  EXPECT_NE(page.find("target map"), std::string::npos);
  for (const auto& name : j["graph"]["region_names"])
    EXPECT_NE(page.find(name.get<std::string>()), std::string::npos) << name;
}

TEST(SurfaceGraph, GraphFile) {
  test::TempDir d;
  const Mesh a = bumpy(20, identity, 0.4), b = bumpy(22, swirl, 0.6);
  const auto params = landmark_params();
  const morph::PreparedFace pa = morph::prepare_face(a, landmarks_at(params, identity, 0.4), "a");
  const morph::PreparedFace pb = morph::prepare_face(b, landmarks_at(params, swirl, 0.6), "b");
  // Landmarks 5, 6, 9, 10 (the inner square) left out; a required edge to boundary node 2; completed by
  // Delaunay.
  test::write_text(d / "g.json", R"({"nodes": [0, 1, 2, 3, 4, 7, 8, 11, 12, 13, 14, 15], "boundary_nodes": 6,
    "reference": 1, "edges": [[0, 1], [1, 2], [3, "b2"]], "complete": true,
    "groups": {"low": [0, 1, 2, 3], "high": [12, 13, 14, 15]}})");
  const morph::SurfaceGraphDesign des = morph::read_graph_design(d / "g.json", 16);
  EXPECT_EQ(des.nodes.size(), 12u);
  EXPECT_EQ(des.edges[2][1], 16 + 2);
  const morph::SurfaceGraphPair g = morph::build_surface_graphs(pa.scan.surface, pa.landmarks.vertex,
                                                                pb.scan.surface, pb.landmarks.vertex, des);
  EXPECT_TRUE(g.comparison.consistent());
  EXPECT_TRUE(g.three_connected);
  EXPECT_EQ(g.a.stats.nodes, 12 + 6);
  EXPECT_EQ(g.a.node_vertex[5], -1);  // left out
  bool required_kept = std::find(g.edges.begin(), g.edges.end(), std::array<int, 2>{3, 18}) != g.edges.end();
  EXPECT_TRUE(required_kept);
  bool named = false;
  for (const auto& n : g.region_names) named = named || n.rfind("low_", 0) == 0 || n.rfind("outer_", 0) == 0;
  EXPECT_TRUE(named);
  // The same graph drawn in a common domain (asked for by the file): both disk maps pulled onto one landmark
  // layout stay one-to-one, the graphs agree, and the landmarks end near the layout.
  for (const char* mode : {"elastic", "plastic", "plastic_mean"}) {
    test::write_text(d / "gc.json", std::string(R"({"nodes": [0, 1, 2, 3, 4, 7, 8, 11, 12, 13, 14, 15],
      "boundary_nodes": 6, "reference": 1, "edges": [[0, 1]], "complete": true, "common_domain": ")") +
                                        mode + "\"}");
    const morph::SurfaceGraphDesign dc = morph::read_graph_design(d / "gc.json", 16);
    EXPECT_EQ(morph::common_domain_name(dc.common_domain), std::string(mode));
    const morph::SurfaceGraphPair gc = morph::build_surface_graphs(pa.scan.surface, pa.landmarks.vertex,
                                                                   pb.scan.surface, pb.landmarks.vertex, dc);
    EXPECT_TRUE(gc.comparison.consistent()) << mode;
    for (const morph::EmbeddedGraph* e : {&gc.a, &gc.b}) {
      EXPECT_GE(e->common_domain_distance, 0.0) << mode;
      EXPECT_LT(e->common_domain_distance, 0.05) << mode;
    }
  }
  test::write_text(d / "bad0.json", R"({"common_domain": true})");
  EXPECT_NE(test::error_of([&] {
              morph::read_graph_design(d / "bad0.json", 16);
            }).find("common_domain true is not"),
            std::string::npos);
  // Bad files name the element.
  test::write_text(d / "bad1.json", R"({"edges": [[0, 1], [2, 99]]})");
  EXPECT_NE(test::error_of([&] {
              morph::read_graph_design(d / "bad1.json", 16);
            }).find("edges[1]: 99 is no landmark"),
            std::string::npos);
  test::write_text(d / "bad2.json", R"({"edges": [["b0", "b1"]]})");
  EXPECT_NE(
      test::error_of([&] { morph::read_graph_design(d / "bad2.json", 16); }).find("joins two boundary nodes"),
      std::string::npos);
  test::write_text(d / "bad3.json", R"({"nodes": [0, 1, 2], "edges": [[0, 5]]})");
  EXPECT_NE(test::error_of([&] {
              morph::read_graph_design(d / "bad3.json", 16);
            }).find("landmark 5 is not in \"nodes\""),
            std::string::npos);
  test::write_text(d / "bad4.json", R"({"edges": [[0, "b9"]]})");
  EXPECT_NE(
      test::error_of([&] { morph::read_graph_design(d / "bad4.json", 16); }).find("'b9' is no boundary node"),
      std::string::npos);
}
