// The command line as a user meets it: help, exit codes, one-line errors, no partial or overwritten files.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "gcmap/io/correspondence.hpp"
#include "gcmap/io/formats.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/io/read_file.hpp"
#include "test_support.hpp"

using gcmap::test::run_cli;
using gcmap::test::TempDir;
namespace fs = std::filesystem;

namespace {
int lines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}
}  // namespace

TEST(Cli, HelpListsCommandsWithExamples) {
  const auto r = run_cli("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* c : {"info", "convert", "prepare", "synth", "render", "dump", "graph", "map"}) {
    EXPECT_NE(r.output.find(c), std::string::npos) << c;
    const auto h = run_cli(std::string(c) + " --help");
    EXPECT_EQ(h.exit_code, 0) << c;
    EXPECT_NE(h.output.find("Example: gcmap "), std::string::npos) << c;
  }
}

TEST(Cli, UsageErrorsExitWithTwo) {
  EXPECT_EQ(run_cli("").exit_code, 2);
  EXPECT_EQ(run_cli("frobnicate").exit_code, 2);
  EXPECT_EQ(run_cli("info").exit_code, 2);
  EXPECT_EQ(run_cli("synth -o x --vertices 1").exit_code, 2);
}

TEST(Cli, BadInputGivesOneLineAndNoOutput) {
  TempDir d;
  gcmap::test::write_text(d / "bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n");
  const auto r = run_cli("convert " + (d / "bad.obj") + " " + (d / "out.ply"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(lines(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("bad.obj"), std::string::npos);
  EXPECT_FALSE(fs::exists(d / "out.ply"));
  EXPECT_EQ(d.entries().size(), 1u);  // nothing but the input
  const auto missing = run_cli("info " + (d / "nope.ply"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("no such file"), std::string::npos);
}

TEST(Cli, NeverOverwritesAnInput) {
  TempDir d;
  gcmap::test::write_text(d / "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string before = gcmap::test::read_text(d / "m.obj");
  const auto r = run_cli("convert " + (d / "m.obj") + " " + (d / "m.obj"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("overwrite"), std::string::npos) << r.output;
  EXPECT_EQ(gcmap::test::read_text(d / "m.obj"), before);
}

TEST(Cli, SynthPrepareRenderEndToEnd) {
  TempDir d;
  auto r = run_cli("synth -o " + (d / "s") + " --vertices 4000 --regions 16 --subjects 1 --render " +
                   (d / "base.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"s/base/surf/lh.white", "s/base/label/lh.aparc.annot", "s/sub-001/surf/lh.sphere.reg",
                        "s/sub-001/truth.csv", "s/synth.json", "base.png"})
    EXPECT_TRUE(fs::exists(d / f)) << f;
  EXPECT_EQ(gcmap::test::read_text(d / "base.png").substr(1, 3), "PNG");
  r = run_cli("prepare " + (d / "s/base/surf/lh.white") + " --labels " + (d / "s/base/label/lh.aparc.annot") +
              " -o " + (d / "disk.ply"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"disk.ply", "disk.annot", "disk.json", "disk.vertex_map.csv"})
    EXPECT_TRUE(fs::exists(d / f)) << f;
  r = run_cli("info " + (d / "disk.ply") + " --labels " + (d / "disk.annot") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["topology"]["is_disk"], true);
  EXPECT_EQ(j["labels"]["used"], 16);
  r = run_cli("render " + (d / "s/base/surf/lh.white") + " --labels " + (d / "s/base/label/lh.aparc.annot") +
              " -o " + (d / "r.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_cli("synth -o " + (d / "c") + " --vertices 2000 --cohort 4");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "c/sub-004/surf/lh.thickness"));
  EXPECT_EQ(lines(gcmap::test::read_text(d / "c/cohort.csv")), 5);
}

TEST(Cli, ConvertEmbedsLabels) {
  GCMAP_DATA_OR_SKIP(root);
  TempDir d;
  const auto r = run_cli("convert " + root + "/fsaverage5/surf/lh.white " + (d / "w.ply") + " --labels " +
                         root + "/fsaverage5/label/lh.aparc_mics.annot");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = gcmap::io::read_surface(d / "w.ply");
  EXPECT_EQ(s.labels.size(), 10242);
  EXPECT_EQ(s.colors.rows(), 10242);
  const auto c = run_cli("convert " + root + "/fsaverage5/label/lh.aparc_mics.annot " + (d / "dk.label.gii"));
  ASSERT_EQ(c.exit_code, 0) << c.output;
  EXPECT_TRUE(gcmap::io::read_labels(d / "dk.label.gii").ids ==
              gcmap::io::read_labels(root + "/fsaverage5/label/lh.aparc_mics.annot").ids);
}

TEST(Cli, GraphAndMapCommands) {
  TempDir d;
  ASSERT_EQ(run_cli("synth -o " + (d / "s") + " --vertices 6000 --regions 20").exit_code, 0);
  const std::string surf = d / "s/base/surf/lh.white", lab = d / "s/base/label/lh.aparc.annot";
  auto r = run_cli("graph " + surf + " --labels " + lab + " -o " + (d / "g.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("20 regions"), std::string::npos) << r.output;
  const auto g = nlohmann::json::parse(gcmap::test::read_text(d / "g.json"));
  EXPECT_EQ(g["statistics"]["regions"], 20);
  EXPECT_GT(g["statistics"]["nodes"].get<int>(), 20);
  for (const char* method : {"uniform", "intrinsic", "disk"}) {
    const std::string out = d / (std::string(method) + ".obj");
    r = run_cli("map " + surf + " --labels " + lab + " --method " + method + " -o " + out +
                (std::string(method) == "intrinsic" ? " --figure " + (d / "fig.svg") : ""));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto s = gcmap::io::read_surface(out);
    EXPECT_EQ(s.uv.rows(), s.mesh.num_vertices());
    EXPECT_EQ(s.mesh.V.col(2).cwiseAbs().maxCoeff(), 0.0);
    const auto rep = nlohmann::json::parse(gcmap::test::read_text(d / (std::string(method) + ".json")));
    EXPECT_EQ(rep["ok"], true);
    EXPECT_EQ(rep["map"]["flipped_faces"], 0);
    // The stage profile (issue 27): the stages add up to the command, the map stage holds the map's own
    // total, and the peak memory never decreases from one stage to the next.
    double stages = 0, last_peak = 0;
    for (const char* stage : {"read_and_prepare", "map", "distortion", "write", "pictures"}) {
      ASSERT_TRUE(rep["seconds"].contains(stage)) << stage;
      stages += rep["seconds"][stage].get<double>();
      const double peak = rep["peak_memory_mb"][stage].get<double>();
      EXPECT_GE(peak, last_peak) << stage;
      last_peak = peak;
    }
    EXPECT_GT(last_peak, 1.0);
    EXPECT_NEAR(stages, rep["seconds"]["command"].get<double>(),
                0.05 + 0.01 * stages);  // the report itself between
    EXPECT_LE(rep["seconds"]["total"].get<double>(), rep["seconds"]["map"].get<double>() + 1e-6);
    for (const char* ext : {".png", ".svg", ".graph.json", ".input_uv.csv", ".annot"})
      EXPECT_TRUE(fs::exists(d / (std::string(method) + ext))) << method << ext;
  }
  EXPECT_NE(gcmap::test::read_text(d / "fig.svg").find("<svg"), std::string::npos);
  // A label file with one region cannot give a graph: a clear error, exit 1.
  const auto n = gcmap::io::read_surface(surf).mesh.num_vertices();
  std::string one = "label\n";
  for (int i = 0; i < n; ++i) one += (i < 50 ? "0\n" : "1\n");
  gcmap::test::write_text(d / "one.csv", one);
  r = run_cli("map " + surf + " --labels " + (d / "one.csv") + " --cut 0 -o " + (d / "one.obj"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(lines(r.output), 1) << r.output;
}

TEST(Cli, MapMethodsDiffer) {
  // harmonic (cotangent weights) and disk (mean-value weights) are both unconstrained disk maps with the same
  // boundary: they must agree on the boundary and differ inside; an unknown method is a usage error.
  TempDir d;
  ASSERT_EQ(run_cli("synth -o " + (d / "s") + " --vertices 3000 --regions 10").exit_code, 0);
  const std::string in = d / "s/base/surf/lh.white", lab = d / "s/base/label/lh.aparc.annot";
  for (const char* m : {"disk", "harmonic"})
    ASSERT_EQ(
        run_cli("map " + in + " --labels " + lab + " --method " + m + " -o " + (d / m) + ".obj").exit_code, 0)
        << m;
  const auto a = gcmap::io::read_surface(d / "disk.obj"), b = gcmap::io::read_surface(d / "harmonic.obj");
  ASSERT_EQ(a.uv.rows(), b.uv.rows());
  EXPECT_GT((a.uv - b.uv).rowwise().norm().maxCoeff(), 1e-3);
  const auto rep = nlohmann::json::parse(gcmap::test::read_text(d / "harmonic.json"));
  EXPECT_EQ(rep["map"]["method"], "harmonic");
  EXPECT_EQ(run_cli("map " + in + " --labels " + lab + " --method cotangent -o " + (d / "x.obj")).exit_code,
            2);
}

TEST(Cli, CompareCommand) {
  TempDir d;
  ASSERT_EQ(run_cli("synth -o " + (d / "s") + " --vertices 8000 --subjects 1 --flips 2").exit_code, 0);
  const std::string b = d / "s/base", s = d / "s/sub-001";
  // A surface against itself: consistent, every node matched.
  auto r = run_cli("compare " + b + "/surf/lh.white " + b + "/surf/lh.white --labels-a " + b +
                   "/label/lh.aparc.annot --labels-b " + b + "/label/lh.aparc.annot -o " + (d / "same.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.rfind("consistent: 34 shared regions", 0), 0u) << r.output;
  auto j = nlohmann::json::parse(gcmap::test::read_text(d / "same.json"));
  EXPECT_EQ(j["consistent"], true);
  // The subject with two planted flips: not consistent, and the JSON names the unmatched edges.
  r = run_cli("compare " + s + "/surf/lh.white " + b + "/surf/lh.white --labels-a " + s +
              "/label/lh.aparc.annot --labels-b " + b + "/label/lh.aparc.annot --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["consistent"], false);
  EXPECT_GE(j["edges"]["unmatched_a"].size(), 2u);
  const int flips =
      nlohmann::json::parse(gcmap::test::read_text(d / "s/synth.json"))["subjects"][0]["flips_measured"];
  EXPECT_GE(flips, 2);
}

TEST(Cli, SynthWritesGiftiAndPly) {
  TempDir d;
  auto r = run_cli("synth -o " + (d / "g") + " --vertices 3000 --regions 10 --cohort 2 --format gifti");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_cli("prepare " + (d / "g/base/surf/lh.white.surf.gii") + " --labels " +
              (d / "g/base/label/lh.aparc.label.gii") + " -o " + (d / "g.ply"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(gcmap::io::read_values(d / "g/sub-002/surf/lh.thickness.shape.gii").size(),
            gcmap::io::read_surface(d / "g/sub-002/surf/lh.white.surf.gii").mesh.num_vertices());
  r = run_cli("synth -o " + (d / "p") + " --vertices 3000 --regions 10 --format ply");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // PLY carries labels but no names: the medial wall is named by id.
  r = run_cli("prepare " + (d / "p/base/surf/lh.white.ply") + " --labels " +
              (d / "p/base/surf/lh.white.ply") + " --cut 0 -o " + (d / "p.obj"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

TEST(Cli, RegisterAlignAndReferenceDistance) {
  // --align adds the in-region alignment (a row before and after it, no flip);
  // --reference-src/--reference-tgt with an error-free generated sphere.reg is the truth itself, so our
  // distance to the reference must equal our distance to the truth up to interpolation on the base mesh (0.05
  // mm measured for the sphere.reg baseline above).
  TempDir d;
  ASSERT_EQ(run_cli("synth -o " + (d / "s") + " --vertices 8000 --seed 2 --subjects 1 --sphere-reg-error 0")
                .exit_code,
            0);
  const std::string sub = d / "s/sub-001", base = d / "s/base";
  auto r = run_cli("register " + sub + "/surf/lh.white " + base + "/surf/lh.white --labels-src " + sub +
                   "/label/lh.aparc.annot --labels-tgt " + base + "/label/lh.aparc.annot --reference-src " +
                   sub + "/surf/lh.sphere.reg --reference-tgt " + base + "/surf/lh.sphere.reg --truth " +
                   sub + "/truth.csv --align sulc,curv -o " + (d / "reg"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rep = nlohmann::json::parse(gcmap::test::read_text(d / "reg/report.json"));
  EXPECT_EQ(rep["flipped_faces"], 0);
  EXPECT_EQ(rep["alignment"]["flipped"], 0);
  EXPECT_GT(rep["alignment"]["moved_vertices"].get<int>(), 0);
  EXPECT_LT(rep["alignment"]["mismatch_after"].get<double>(),
            rep["alignment"]["mismatch_before"].get<double>());
  ASSERT_TRUE(rep.contains("without_alignment"));
  const auto& rd = rep["reference_distance"];
  EXPECT_NEAR(rd["mean"].get<double>(), rep["truth_error"]["mean"].get<double>(), 0.2);
  EXPECT_LE(rd["median"].get<double>(), rd["p90"].get<double>());
  EXPECT_LE(rd["p90"].get<double>(), rd["max"].get<double>());
  EXPECT_GT(rd["vertices"].get<int>(), 1000);
  EXPECT_NEAR(rep["reference_distance_without_alignment"]["mean"].get<double>(),
              rep["without_alignment"]["truth_error"]["mean"].get<double>(), 0.2);
  std::set<std::string> rows;
  for (const auto& e : rep["comparison"]) rows.insert(e["method"].get<std::string>());
  // "intrinsic" (this pair needs no refinement, so nothing relaxes), the same + alignment, and the reference.
  for (const char* m : {"intrinsic", "intrinsic + alignment", "reference"}) EXPECT_TRUE(rows.count(m)) << m;
  // An unknown feature and unpaired feature maps are refused before any work.
  r = run_cli("register " + sub + "/surf/lh.white " + base + "/surf/lh.white --labels-src " + sub +
              "/label/lh.aparc.annot --labels-tgt " + base + "/label/lh.aparc.annot --align depth -o " +
              (d / "bad"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("unknown alignment feature 'depth'"), std::string::npos) << r.output;
}

TEST(Cli, RegisterWithBaselinesAndGroundTruth) {
  TempDir d;
  // Seed 2 gives a pair whose graphs are consistent after refinement (measured).
  ASSERT_EQ(run_cli("synth -o " + (d / "s") +
                    " --vertices 20000 --seed 2 --subjects 1 --subject-vertices 16000 "
                    "--sphere-reg-error 0")
                .exit_code,
            0);
  const std::string sub = d / "s/sub-001", base = d / "s/base";
  auto r = run_cli("register " + sub + "/surf/lh.white " + base + "/surf/lh.white --labels-src " + sub +
                   "/label/lh.aparc.annot --labels-tgt " + base + "/label/lh.aparc.annot --sphere-src " +
                   sub + "/surf/lh.sphere.reg --sphere-tgt " + base +
                   "/surf/lh.sphere.reg --sphere-label 'truth + 0 rad noise' --truth " + sub +
                   "/truth.csv --baselines -o " + (d / "reg"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rep = nlohmann::json::parse(gcmap::test::read_text(d / "reg/report.json"));
  EXPECT_EQ(rep["flipped_faces"], 0);
  EXPECT_GT(rep["dice"]["overall"].get<double>(), 0.95);     // regression bound: this code measured 0.979
  EXPECT_LT(rep["truth_error"]["mean"].get<double>(), 2.0);  // regression bound: this code measured 1.04 mm
  // The generated sphere.reg is the truth plus the chosen angular error, here none: how it compares with ours
  // depends only on that choice (docs/register.md), so no ordering is asserted. With no error it must
  // reproduce the truth up to interpolation on the base mesh (reference: truth.csv; 0.05 mm measured, against
  // about 1 mm for ours).
  EXPECT_LT(rep["sphere_reg_baseline"]["truth_error"]["mean"].get<double>(), 0.2);
  // --baselines: every method scored the same way; the unconstrained disk map is far worse on the labels.
  std::map<std::string, nlohmann::json> rows;
  for (const auto& e : rep["comparison"]) rows[e["method"].get<std::string>()] = e;
  for (const char* m : {"disk", "uniform", "truth + 0 rad noise"}) ASSERT_TRUE(rows.count(m)) << m;
  EXPECT_LT(rows["disk"]["dice"].get<double>(), rep["dice"]["overall"].get<double>() - 0.1);
  EXPECT_GT(rows["uniform"]["dice"].get<double>(), 0.9);
  EXPECT_TRUE(rows["disk"].contains("truth_error_mean"));
  for (const char* f : {"reg/correspondence.gcmcorr", "reg/correspondence.csv", "reg/deformed.ply",
                        "reg/transferred.annot", "reg/registration.png", "reg/carried.png"})
    EXPECT_TRUE(fs::exists(d / f)) << f;
  // The correspondence names a face of the target input mesh and convex weights for every kept source vertex.
  {
    const auto target = gcmap::io::read_surface(base + "/surf/lh.white").mesh;
    std::set<std::array<int, 3>> faces;
    for (int f = 0; f < target.num_faces(); ++f) {
      std::array<int, 3> k{target.F(f, 0), target.F(f, 1), target.F(f, 2)};
      std::sort(k.begin(), k.end());
      faces.insert(k);
    }
    const auto c =
        gcmap::io::parse_csv(gcmap::io::read_file_bytes(d / "reg/correspondence.csv"), "correspondence");
    int rows_kept = 0;
    for (size_t i = 0; i < c.columns[0].size(); ++i) {
      if (std::isnan(c.columns[0][i])) continue;
      ++rows_kept;
      std::array<int, 3> k{int(c.columns[0][i]), int(c.columns[1][i]), int(c.columns[2][i])};
      std::sort(k.begin(), k.end());
      ASSERT_TRUE(faces.count(k)) << "row " << i;
      EXPECT_NEAR(c.columns[3][i] + c.columns[4][i] + c.columns[5][i], 1.0, 1e-12);
      for (int k = 3; k < 6; ++k) EXPECT_GE(c.columns[k][i], 0.0);
    }
    EXPECT_GT(rows_kept, 10000);
  }
  // transfer: the target's original labels through the saved correspondence (binary and CSV export) are
  // exactly the transferred labels written by register (both use the target's input labels, not the refined
  // ones).
  const auto t2 = gcmap::io::read_labels(d / "reg/transferred.annot");
  for (const char* corr : {"reg/correspondence.gcmcorr", "reg/correspondence.csv"}) {
    r = run_cli("transfer " + (d / corr) + " " + base + "/label/lh.aparc.annot -o " + (d / "t.annot"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto t1 = gcmap::io::read_labels(d / "t.annot");
    ASSERT_EQ(t1.ids.size(), t2.ids.size());
    int differ = 0;
    for (int i = 0; i < t1.ids.size(); ++i) differ += t1.ids[i] != t2.ids[i];
    EXPECT_EQ(differ, 0) << corr;
    fs::remove(d / "t.annot");
  }
  // Values through the correspondence: the target's x coordinate carried over is the deformed source's x.
  {
    const auto target = gcmap::io::read_surface(base + "/surf/lh.white").mesh;
    gcmap::io::write_values(d / "tx.csv", target.V.col(0));
    r = run_cli("transfer " + (d / "reg/correspondence.gcmcorr") + " " + (d / "tx.csv") + " -o " +
                (d / "sx.csv"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Eigen::VectorXd sx = gcmap::io::read_values(d / "sx.csv");
    const auto c = gcmap::io::read_correspondence(d / "reg/correspondence.gcmcorr");
    ASSERT_EQ(sx.size(), c.source_vertices);
    int mapped = 0;
    for (int v = 0; v < sx.size(); ++v) {
      if (!c.is_mapped(v)) {
        EXPECT_TRUE(std::isnan(sx[v])) << v;
        continue;
      }
      ++mapped;
      double x = 0;
      for (int k = 0; k < 3; ++k) x += c.weights(v, k) * target.V(c.corners(v, k), 0);
      ASSERT_NEAR(sx[v], x, 1e-9) << v;
    }
    EXPECT_EQ(mapped, c.mapped_count());
    EXPECT_GT(mapped, 10000);
  }
}

TEST(Cli, RefineASetToOneCommonGraph) {
  TempDir d;
  ASSERT_EQ(run_cli("synth -o " + (d / "s") + " --vertices 8000 --subjects 2 --flips 2").exit_code, 0);
  std::string items;
  for (const char* who : {"base", "sub-001", "sub-002"})
    items += " " + (d / "s/") + who + "/surf/lh.white " + (d / "s/") + who + "/label/lh.aparc.annot";
  auto r = run_cli("refine" + items + " -o " + (d / "common"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rep = nlohmann::json::parse(gcmap::test::read_text(d / "common/report.json"));
  EXPECT_TRUE(rep["consistent"].get<bool>());
  ASSERT_EQ(rep["surfaces"].size(), 3u);
  int contracted = 0;
  for (const auto& s : rep["surfaces"]) {
    contracted += s["contracted"].get<int>();
    EXPECT_EQ(s["graph"]["nodes"], rep["surfaces"][0]["graph"]["nodes"]);  // one common graph
    EXPECT_TRUE(fs::exists(s["output"].get<std::string>()));
    EXPECT_TRUE(fs::exists(s["face_labels"].get<std::string>()));
  }
  EXPECT_GT(contracted, 0);
  // Surfaces and labels come in pairs.
  r = run_cli("refine " + (d / "s/base/surf/lh.white") + " -o " + (d / "bad"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("in pairs"), std::string::npos) << r.output;
}

TEST(Cli, RegisterRefusesParcellationsWithDifferentRegions) {
  // The two shipped Schaefer-100 files name seven regions differently: no local refinement can make them
  // consistent, and the error says which regions (the merge fallback, on by default, registers them:
  // test_cli_refine.cpp).
  GCMAP_DATA_OR_SKIP(root);
  TempDir d;
  const auto r = run_cli(
      "register " + root + "/fsaverage5/surf/lh.white " + root + "/fsLR-32k/surfaces/fsLR-32k.L.surf.gii" +
      " --labels-src " + root + "/fsaverage5/label/lh.schaefer-100_mics.annot --labels-tgt " + root +
      "/fsLR-32k/parcellations/schaefer-100_conte69_lh.label.gii --local-only -o " + (d / "reg"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("cannot be made consistent"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("region only in A: 7Networks_LH_"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "reg/correspondence.csv"));
}
