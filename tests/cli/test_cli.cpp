// The command line as a user meets it: help, exit codes, one-line errors, no partial or overwritten files.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "gcmap/io/io.hpp"
#include "test_support.hpp"

using gcmap::test::run_cli;
using gcmap::test::TempDir;
namespace fs = std::filesystem;

namespace {
int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }
}  // namespace

TEST(Cli, HelpListsCommandsWithExamples) {
  const auto r = run_cli("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* c : {"info", "convert", "prepare", "synth", "render", "dump"}) {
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
  auto r = run_cli("synth -o " + (d / "s") + " --vertices 4000 --regions 16 --subjects 1 --render " + (d / "base.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"s/base/surf/lh.white", "s/base/label/lh.aparc.annot", "s/sub-001/surf/lh.sphere.reg",
                        "s/sub-001/truth.csv", "s/synth.json", "base.png"})
    EXPECT_TRUE(fs::exists(d / f)) << f;
  EXPECT_EQ(gcmap::test::read_text(d / "base.png").substr(1, 3), "PNG");
  r = run_cli("prepare " + (d / "s/base/surf/lh.white") + " --labels " + (d / "s/base/label/lh.aparc.annot") + " -o " +
              (d / "disk.ply"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"disk.ply", "disk.annot", "disk.json", "disk.vertex_map.csv"}) EXPECT_TRUE(fs::exists(d / f)) << f;
  r = run_cli("info " + (d / "disk.ply") + " --labels " + (d / "disk.annot") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["topology"]["is_disk"], true);
  EXPECT_EQ(j["labels"]["used"], 16);
  r = run_cli("render " + (d / "s/base/surf/lh.white") + " --labels " + (d / "s/base/label/lh.aparc.annot") + " -o " +
              (d / "r.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_cli("synth -o " + (d / "c") + " --vertices 2000 --cohort 4");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "c/sub-004/surf/lh.thickness"));
  EXPECT_EQ(lines(gcmap::test::read_text(d / "c/cohort.csv")), 5);
}

TEST(Cli, ConvertEmbedsLabels) {
  GCMAP_DATA_OR_SKIP(root);
  TempDir d;
  const auto r = run_cli("convert " + root + "/fsaverage5/surf/lh.white " + (d / "w.ply") + " --labels " + root +
                         "/fsaverage5/label/lh.aparc_mics.annot");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = gcmap::io::read_surface(d / "w.ply");
  EXPECT_EQ(s.labels.size(), 10242);
  EXPECT_EQ(s.colors.rows(), 10242);
  const auto c = run_cli("convert " + root + "/fsaverage5/label/lh.aparc_mics.annot " + (d / "dk.label.gii"));
  ASSERT_EQ(c.exit_code, 0) << c.output;
  EXPECT_TRUE(gcmap::io::read_labels(d / "dk.label.gii").ids == gcmap::io::read_labels(root + "/fsaverage5/label/lh.aparc_mics.annot").ids);
}
