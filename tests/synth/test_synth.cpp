#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <limits>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/mesh/validate.hpp"
#include "gcmap/synth/synth_cortex.hpp"
#include "test_support.hpp"

using namespace gcmap;

TEST(Synth, DeterministicFromSeed) {
  SynthOptions o;
  o.vertices = 5000;
  const SynthSurface a = synth_hemisphere(o), b = synth_hemisphere(o);
  EXPECT_TRUE(a.mesh.V == b.mesh.V);
  EXPECT_TRUE(a.labels.ids == b.labels.ids);
  o.seed = 2;
  const SynthSurface c = synth_hemisphere(o);
  EXPECT_FALSE(a.mesh.V == c.mesh.V);
}

TEST(Synth, ResolutionsAndTopology) {
  for (int n : {1000, 10000, 100000}) {
    SynthOptions o;
    o.vertices = n;
    const SynthSurface s = synth_hemisphere(o);
    EXPECT_NEAR(s.mesh.num_vertices(), n, 0.1 * n);
    Mesh m = s.mesh;
    EXPECT_TRUE(validate_and_repair(m).findings.empty()) << n;
    EXPECT_EQ(Topology(m).euler_characteristic(), 2);
    // Outward orientation: positive enclosed volume.
    double vol = 0;
    for (int f = 0; f < m.num_faces(); ++f)
      vol += Eigen::Vector3d(m.V.row(m.F(f, 0))).dot(Eigen::Vector3d(m.V.row(m.F(f, 1))).cross(Eigen::Vector3d(m.V.row(m.F(f, 2)))));
    EXPECT_GT(vol, 0);
    std::set<int> used(s.labels.ids.data(), s.labels.ids.data() + s.labels.ids.size());
    EXPECT_EQ(static_cast<int>(used.size()), o.regions + 1);
    EXPECT_TRUE(used.count(0));  // medial wall
  }
  SynthOptions bad;
  bad.vertices = 3;
  EXPECT_THROW(synth_hemisphere(bad), InvalidInputError);
}

TEST(Synth, SubjectGroundTruth) {
  SynthOptions base;
  base.vertices = 8000;
  SubjectOptions so;
  so.vertices = 6000;
  const SynthSubject s = synth_subject(base, so);
  ASSERT_EQ(s.truth_sphere.rows(), s.surface.mesh.num_vertices());
  EXPECT_NEAR((s.truth_sphere.rowwise().norm().array() - 1).abs().maxCoeff(), 0, 1e-12);
  EXPECT_NEAR(s.sphere_reg.rowwise().norm().mean(), 100.0, 1e-9);
  // The warp moves points, but smoothly and not too far.
  const double moved = (s.truth_sphere - s.surface.sphere).rowwise().norm().maxCoeff();
  EXPECT_GT(moved, 0.01);
  EXPECT_LT(moved, 0.5);
  // Without seed perturbation the parcellation is the base's pulled back: the same region adjacency up to
  // sampling at a different resolution near four-region corners.
  EXPECT_LE(s.flips_measured, 1);
  // The true corresponding points lie on the base surface (within an edge of one of its vertices), while the
  // subject's own 3D shape differs from them.
  const SynthSurface b = synth_hemisphere(base);
  double longest_edge = 0;
  for (int f = 0; f < b.mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      longest_edge = std::max(longest_edge, (b.mesh.V.row(b.mesh.F(f, k)) - b.mesh.V.row(b.mesh.F(f, (k + 1) % 3))).norm());
  for (int v = 0; v < s.truth_points.rows(); v += 37) {
    const double nearest = (b.mesh.V.rowwise() - s.truth_points.row(v)).rowwise().norm().minCoeff();
    ASSERT_LE(nearest, longest_edge) << "truth point of subject vertex " << v << " is off the base surface";
  }
  EXPECT_GT((s.truth_points - s.surface.mesh.V).rowwise().norm().mean(), 0.5);
}

TEST(Synth, PlantedFlipsChangeTheGraph) {
  SynthOptions base;
  base.vertices = 20000;
  for (int flips : {1, 3}) {
    SubjectOptions so;
    so.flips = flips;
    const SynthSubject s = synth_subject(base, so);
    EXPECT_EQ(s.flips_requested, flips);
    EXPECT_GE(s.flips_measured, flips) << "requested " << flips;
    EXPECT_LE(s.flips_measured, 3 * flips) << "requested " << flips;
  }
}

TEST(Synth, CohortEffectIsPlanted) {
  SynthOptions base;
  base.vertices = 6000;
  CohortOptions co;
  co.effect = 0.5;
  const SynthSubject s = synth_subject(base, co.subject);
  const Eigen::VectorXd control = synth_thickness(base, s, 0, co, 7), patient = synth_thickness(base, s, 1, co, 7);
  double diff_effect = 0, diff_other = 0;
  int ne = 0, no = 0;
  const std::set<int> eff(co.effect_regions.begin(), co.effect_regions.end());
  for (int v = 0; v < control.size(); ++v) {
    const int l = s.surface.labels.ids[v];
    if (l == 0) continue;
    if (eff.count(l)) diff_effect += control[v] - patient[v], ++ne;
    else diff_other += control[v] - patient[v], ++no;
  }
  ASSERT_GT(ne, 0);
  EXPECT_NEAR(diff_effect / ne, 0.5, 0.1);
  EXPECT_NEAR(diff_other / no, 0.0, 0.05);
}

TEST(Synth, WritesFreeSurferSubject) {
  test::TempDir d;
  SynthOptions base;
  base.vertices = 3000;
  const SynthSubject s = synth_subject(base, {});
  const auto files = write_synth_subject(d.path, s.surface, &s);
  EXPECT_EQ(files.size(), 6u);
  const auto white = io::read_surface(d / "surf/lh.white");
  EXPECT_EQ(white.mesh.num_vertices(), s.surface.mesh.num_vertices());
  const Labels l = io::read_labels(d / "label/lh.aparc.annot", white.mesh.num_vertices());
  EXPECT_TRUE(l.ids == s.surface.labels.ids);
  EXPECT_EQ(l.table.find(0)->name, "unknown");
}

TEST(Synth, HeldOutParcellationFollowsTheTruthNotTheFlips) {
  SynthOptions base;
  base.vertices = 6000;
  const SynthSurface b = synth_hemisphere(base);
  std::set<int> used(b.held_out.ids.data(), b.held_out.ids.data() + b.held_out.ids.size());
  EXPECT_EQ(static_cast<int>(used.size()), 2 * base.regions + 1);  // finer than the constraint parcellation
  SubjectOptions plain, flipped;
  flipped.flips = 3;
  const SynthSubject s0 = synth_subject(base, plain), s3 = synth_subject(base, flipped);
  // Planted flips change the constraint labels, never the held-out ones.
  EXPECT_FALSE(s0.surface.labels.ids == s3.surface.labels.ids);
  EXPECT_TRUE(s0.surface.held_out.ids == s3.surface.held_out.ids);
  // The medial wall is the same label 0 in both parcellations.
  for (int v = 0; v < b.labels.ids.size(); ++v) EXPECT_EQ(b.labels.ids[v] == 0, b.held_out.ids[v] == 0);
  test::TempDir d;
  write_synth_subject(d.path, s3.surface, &s3);
  EXPECT_TRUE(io::read_labels(d / "label/lh.heldout.annot").ids == s3.surface.held_out.ids);
}

// Issue 15, item 10: options that would make the generator write NaN/Inf coordinates (or nothing) are refused, naming
// the option; the command line refuses them too, writing nothing.
TEST(Synth, OptionsAreValidated) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  auto message = [](auto fn) -> std::string {
    try {
      fn();
    } catch (const InvalidInputError& e) {
      return e.what();
    }
    return "";
  };
  SynthOptions b;
  b.vertices = 2000;
  for (double bad : {nan, inf, 1e308, -0.1}) {
    SynthOptions o = b;
    o.fold_depth = bad;
    EXPECT_NE(message([&] { synth_hemisphere(o); }).find("--fold-depth"), std::string::npos) << bad;
    SubjectOptions so;
    so.warp = bad;
    EXPECT_NE(message([&] { synth_subject(b, so); }).find("--warp"), std::string::npos) << bad;
    CohortOptions co;
    co.effect = bad == -0.1 ? 11 : bad;
    EXPECT_NE(message([&] { check_cohort_options(co); }).find("--effect"), std::string::npos) << bad;
  }
  SubjectOptions so;
  so.flips = -1;
  EXPECT_NE(message([&] { check_subject_options(so); }).find("--flips -1"), std::string::npos);
  gcmap::test::TempDir d;
  for (const char* opt : {"--warp nan", "--fold-depth 1e308", "--subjects -1", "--effect nan --cohort 2",
                          "--cohort -3", "--warp inf", "--sphere-reg-error -1"}) {
    const auto r = gcmap::test::run_cli("synth -o " + (d / "s") + " --vertices 2000 --regions 8 " + opt);
    EXPECT_NE(r.exit_code, 0) << opt << ": " << r.output;
    EXPECT_FALSE(std::filesystem::exists(d / "s")) << opt;
  }
}
