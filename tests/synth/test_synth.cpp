#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <limits>
#include <map>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/io/text_table.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/mesh/validate.hpp"
#include "gcmap/synth/synth_cohort.hpp"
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
      vol += Eigen::Vector3d(m.V.row(m.F(f, 0)))
                 .dot(Eigen::Vector3d(m.V.row(m.F(f, 1))).cross(Eigen::Vector3d(m.V.row(m.F(f, 2)))));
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
      longest_edge = std::max(longest_edge,
                              (b.mesh.V.row(b.mesh.F(f, k)) - b.mesh.V.row(b.mesh.F(f, (k + 1) % 3))).norm());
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
  const Eigen::VectorXd control = synth_thickness(base, s, 0, co, 7),
                        patient = synth_thickness(base, s, 1, co, 7);
  double diff_effect = 0, diff_other = 0;
  int ne = 0, no = 0;
  const std::set<int> eff(co.effect_regions.begin(), co.effect_regions.end());
  for (int v = 0; v < control.size(); ++v) {
    const int l = s.surface.labels.ids[v];
    if (l == 0) continue;
    if (eff.count(l))
      diff_effect += control[v] - patient[v], ++ne;
    else
      diff_other += control[v] - patient[v], ++no;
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

// Issue 15, item 10: options that would make the generator write NaN/Inf coordinates (or nothing) are
// refused, naming the option; the command line refuses them too, writing nothing.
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

// Issue 23 item 3: the compiled-in Alzheimer's table (`gcmap synth --effects ad`) is the shipped CSV byte for
// byte, parses, and names only Desikan–Killiany regions of the generator's atlas, among them the medial
// temporal regions and the precuneus the issue names, all thinner in AD; comments are skipped and errors keep
// the file's line numbers.
TEST(Synth, AlzheimerEffectTableIsTheShippedCsvOfDkRegions) {
  const std::string text = builtin_effect_table("ad");
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text, test::read_text(std::string(GCMAP_SOURCE_DIR) + "/" + builtin_effect_table_source("ad")));
  EXPECT_EQ(builtin_effect_table("enigma"), "");
  const std::vector<EffectSize> table = read_effect_table("ad");
  const auto& dk = desikan_killiany_names();
  std::map<std::string, double> d;
  for (const auto& e : table) {
    EXPECT_NE(std::find(dk.begin(), dk.end(), e.region), dk.end()) << e.region << " is not a DK region";
    EXPECT_TRUE(e.d < 0 && e.d > -3) << e.region << " " << e.d;
    EXPECT_TRUE(d.emplace(e.region, e.d).second) << e.region << " twice";
  }
  EXPECT_EQ(d.size(), 20u);
  for (const char* r :
       {"entorhinal", "parahippocampal", "temporalpole", "inferiortemporal", "middletemporal", "precuneus"})
    EXPECT_EQ(d.count(r), 1u) << r;
  EXPECT_NEAR(d["entorhinal"], -0.99, 1e-12);  // (2.51 − 2.85) / pooled SD 0.343 of the source's Table 2
  EXPECT_NEAR(d["inferiortemporal"], -1.46, 1e-12);
  // The same table with a right-hemisphere prefix: plain names are kept for either hemisphere.
  EXPECT_EQ(read_effect_table("ad", "R_").size(), table.size());
  try {
    parse_effect_table("# a comment\nregion,cohen_d\n\n# another\nentorhinal,-1\nprecuneus,abc\n", "t.csv");
    ADD_FAILURE() << "a bad cell was accepted";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("t.csv: line 6: Cohen's d 'abc' of precuneus"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(parse_effect_table("# c\nregion,cohen_d\nentorhinal,-1\n", "t.csv").size(), 1u);
}

// `--effects ad` plants effects in exactly the table's regions: the truth flags them and no other region, the
// patient's planted vertices lie in them (by its own atlas labels), every one of them has some, the control
// has none, and the patients' thickness there is lower by about d × thickness SD.
TEST(Synth, AlzheimerTablePlantsExactlyItsRegions) {
  test::TempDir dir;
  SynthOptions base;
  base.vertices = 3000;
  SynthCohortOptions co;
  co.subjects = 2;  // sub-001 control, sub-002 patient
  co.effects = read_effect_table("ad");
  write_synth_cohort(dir.path, base, co);
  std::set<std::string> table;
  for (const auto& e : co.effects) table.insert(e.region);
  const io::TextTable truth = io::read_text_table(dir / "truth/effects.csv");
  std::set<std::string> flagged;
  for (const auto& row : truth.rows)
    if (row[static_cast<size_t>(truth.column("planted"))] == "1") flagged.insert(row[0]);
  EXPECT_EQ(flagged, table);
  const Labels own = io::read_labels(dir / "sub-002/label/lh.aparc.annot");
  const Eigen::VectorXd planted = io::read_values(dir / "truth/sub-002.planted.csv");
  ASSERT_EQ(planted.size(), own.ids.size());
  std::set<std::string> reached;
  int inside = 0, total = 0;
  for (int v = 0; v < planted.size(); ++v) {
    if (planted[v] == 0) continue;
    ++total;
    const std::string name = own.table.name_of(own.ids[v]);
    inside += table.count(name) > 0;
    reached.insert(name);
  }
  ASSERT_GT(total, 0);
  // Vertices near a boundary may carry their true base region's effect under a neighbouring own label.
  EXPECT_GE(static_cast<double>(inside) / total, 0.95) << inside << " of " << total;
  for (const auto& r : table) EXPECT_EQ(reached.count(r), 1u) << r << " has no planted vertex";
  EXPECT_EQ(io::read_values(dir / "truth/sub-001.planted.csv").sum(), 0.0);
}
