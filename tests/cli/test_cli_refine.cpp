// gcmap register on pairs only the fallback and label matching can register (issues 16, 17): generated
// non-local differences, renamed labels with a label map, the refusal that remains, and the real Glasser
// pair.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "gcmap/io/io.hpp"
#include "test_support.hpp"

using gcmap::test::run_cli;
using gcmap::test::TempDir;
using nlohmann::json;

namespace {
json report(const TempDir& d, const std::string& out) {
  return json::parse(gcmap::test::read_text(d / (out + "/report.json")));
}
}  // namespace

TEST(CliRefine, SynthNonLocalDifferencesRegisterWithWhatWasRelaxed) {
  TempDir d;
  auto r = run_cli("synth -o " + d.path +
                   " --vertices 5000 --regions 40 --subjects 1 --long-contacts 1 --splits 1 --missing 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json planted = json::parse(gcmap::test::read_text(d / "sub-001/differences.json"));
  ASSERT_EQ(planted.size(), 3u);
  r = run_cli("register " + d / "sub-001/surf/lh.white" + " " + d / "base/surf/lh.white" + " --labels-src " +
              d / "sub-001/label/lh.aparc.annot" + " --labels-tgt " + d / "base/label/lh.aparc.annot" +
              " -o " + d / "reg");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("relaxed (merged into one constraint region"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("refine: contract"), std::string::npos) << "a progress line without a terminal";
  const json j = report(d, "reg");
  EXPECT_EQ(j["flipped_faces"], 0);
  ASSERT_TRUE(j.contains("refinement"));
  EXPECT_TRUE(j["refinement"]["consistent"].get<bool>());
  EXPECT_FALSE(j["refinement"]["merged_regions"].empty());
  EXPECT_LE(j["refinement"]["attempts"].get<int>(), j["refinement"]["max_attempts"].get<int>());
  // Dice on every original label of the source, merged or not: the split region's two labels are scored
  // apart.
  for (const json& p : planted) {
    if (p["kind"] != "split") continue;
    for (const json& n : p["regions"])
      EXPECT_TRUE(j["dice"]["per_region"].contains(n.get<std::string>())) << n;
  }
  // The local-only refinement refuses the same pair, saying what it tried and the bound.
  r = run_cli("register " + d / "sub-001/surf/lh.white" + " " + d / "base/surf/lh.white" + " --labels-src " +
              d / "sub-001/label/lh.aparc.annot" + " --labels-tgt " + d / "base/label/lh.aparc.annot" +
              " --local-only -o " + d / "reg2");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("cannot be made consistent"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("region only in"), std::string::npos) << r.output;
}

TEST(CliRefine, LabelMapMatchesRenamedRegionsAndNoSharedNameIsRefused) {
  TempDir d;
  auto r = run_cli("synth -o " + d.path + " --vertices 3000 --regions 20");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The base's labels renamed: no name in common with the original.
  gcmap::Labels l = gcmap::io::read_labels(d / "base/label/lh.aparc.annot");
  std::string map = "source,target\n";
  for (auto& e : l.table.entries) {
    map += e.name + ",other-" + e.name + "\n";
    e.name = "other-" + e.name;
  }
  gcmap::io::write_labels(d / "renamed.annot", l);
  gcmap::test::write_text(d / "map.csv", map);
  const std::string pair = d / "base/surf/lh.white" + " " + d / "base/surf/lh.white" + " --labels-src " +
                           d / "base/label/lh.aparc.annot" + " --labels-tgt " + d / "renamed.annot";
  r = run_cli("register " + pair + " -o " + d / "refused");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("no region matches"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--label-map"), std::string::npos) << r.output;
  r = run_cli("register " + pair + " --label-map " + d / "map.csv" + " -o " + d / "mapped");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("(map)"), std::string::npos) << r.output;  // the table of what was matched
  const json j = report(d, "mapped");
  EXPECT_GE(j["label_matching"]["renamed"].size(), 20u);
  EXPECT_GT(j["dice"]["overall"].get<double>(), 0.99);  // the surface onto itself
}

TEST(CliRefine, RealGlasserFsaverage5OntoFsLRRegistersWithoutFlips) {
  GCMAP_DATA_OR_SKIP(root);
  TempDir d;
  const std::string pair =
      "register " + root + "/fsaverage5/surf/lh.white " + root + "/fsLR-32k/surfaces/fsLR-32k.L.surf.gii";
  const std::string dk = root + "/fsaverage5/label/lh.aparc_mics.annot",
                    dk_lr = root + "/fsLR-32k/parcellations/aparc-aseg_conte69_lh.label.gii";
  const auto r =
      run_cli(pair + " --labels-src " + root + "/fsaverage5/label/lh.glasser-360_mics.annot --labels-tgt " +
              root + "/fsLR-32k/parcellations/glasser-360_conte69_lh.label.gii --score-src " + dk +
              " --score-tgt " + dk_lr + " --json -o " + d / "reg");
  ASSERT_EQ(r.exit_code, 0) << r.output.substr(0, 2000);
  const json j = report(d, "reg");
  // Issue 16's figure: held-out DK Dice at least the DK-constrained registration's DK Dice minus 0.02.
  const auto r_dk =
      run_cli(pair + " --labels-src " + dk + " --labels-tgt " + dk_lr + " --json -o " + d / "dk");
  ASSERT_EQ(r_dk.exit_code, 0) << r_dk.output.substr(0, 2000);
  const double dk_dice = report(d, "dk")["dice"]["overall"], held = j["held_out_dice"]["overall"];
  EXPECT_GE(held, dk_dice - 0.02) << "DK-constrained " << dk_dice;
  EXPECT_EQ(j["flipped_faces"], 0);
  EXPECT_EQ(j["label_matching"]["matched"], 180);
  EXPECT_TRUE(j["label_matching"]["only_source"].empty());
  // V2 lies in a dorsal and a ventral half on both meshes (V1 between them at the pole): constrained part by
  // part, after which every conflict is local and nothing is merged (with V2 whole: 4 merges of 10 regions).
  const json& split = j["label_parts"]["split"];
  ASSERT_EQ(split.size(), 1u) << split;
  EXPECT_EQ(split[0]["label"], "V2");
  EXPECT_EQ(split[0]["parts"], 2);
  // fsaverage5's 3a, DVT and V3 lie in two pieces each (46 + 36, 19 + 19, 72 + 28 vertices), fs_LR's in one:
  // the piece kept is the one with fs_LR's neighbours — for 3a and DVT not the larger (DVT's beside POS1 and
  // V2, 3a's beside 43 and OP4).
  const json& kept = j["label_parts"]["kept"];
  ASSERT_EQ(kept.size(), 3u) << kept;
  for (const json& k : kept) {
    EXPECT_EQ(k["side"], "source");
    if (k["label"] == "3a" || k["label"] == "DVT")
      EXPECT_GT(k["similarity"].get<double>(), k["largest_similarity"].get<double>()) << k;
    else
      EXPECT_EQ(k["label"], "V3");
  }
  EXPECT_TRUE(j["refinement"]["merged_regions"].empty()) << j["refinement"]["merged_regions"];
  EXPECT_FALSE(j["dice"]["per_region"].contains("V2 (part 2)"));  // scored on the labels as given
  // Every original label is scored (180 regions, the medial wall, the unlabelled), the merged ones among
  // them.
  EXPECT_GE(j["dice"]["per_region"].size(), 180u);
  for (const json& m : j["refinement"]["merged_regions"])
    for (const json& n : m["members"])
      EXPECT_TRUE(j["dice"]["per_region"].contains(n.get<std::string>())) << n;
}

TEST(CliRefine, RealSchaefer400Fsaverage5OntoFsLRRegistersWithoutFlips) {
  // Issue 22 §2: the shared real pair with the finest parcellation (200 regions a hemisphere on fsaverage5,
  // 172 matched by name on fs_LR). Measured: 0 flips, Dice 0.791, held-out DK Dice 0.923, 27 regions merged.
  GCMAP_DATA_OR_SKIP(root);
  TempDir d;
  const auto r = run_cli("register " + root + "/fsaverage5/surf/lh.white " + root +
                         "/fsLR-32k/surfaces/fsLR-32k.L.surf.gii --labels-src " + root +
                         "/fsaverage5/label/lh.schaefer-400_mics.annot --labels-tgt " + root +
                         "/fsLR-32k/parcellations/schaefer-400_conte69_lh.label.gii --score-src " + root +
                         "/fsaverage5/label/lh.aparc_mics.annot --score-tgt " + root +
                         "/fsLR-32k/parcellations/aparc-aseg_conte69_lh.label.gii --json -o " + d / "reg");
  ASSERT_EQ(r.exit_code, 0) << r.output.substr(0, 2000);
  const json j = report(d, "reg");
  EXPECT_EQ(j["flipped_faces"], 0);
  EXPECT_GE(j["label_matching"]["matched"].get<int>(), 170);
  EXPECT_GT(j["held_out_dice"]["overall"].get<double>(), 0.9);
}

TEST(CliRefine, GeneratedPairWith160RegionsSplitsAndLongContactsRegisters) {
  // Issue 22 §2: a generated pair with 160 regions, 2 splits, 2 long contacts and 2 flips (its true
  // correspondence known). Measured: 0 flips, Dice 0.958, mean distance to the truth 0.75 (max 10.1).
  TempDir d;
  auto r = run_cli("synth -o " + d.path +
                   " --vertices 30000 --regions 160 --subjects 1 --long-contacts 2 --splits 2 --flips 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string s = d / "sub-001", b = d / "base";
  r = run_cli("register " + s + "/surf/lh.white " + b + "/surf/lh.white --labels-src " + s +
              "/label/lh.aparc.annot --labels-tgt " + b + "/label/lh.aparc.annot --truth " + s +
              "/truth.csv --json -o " + d / "reg");
  ASSERT_EQ(r.exit_code, 0) << r.output.substr(0, 2000);
  const json j = report(d, "reg");
  EXPECT_EQ(j["flipped_faces"], 0);
  EXPECT_GE(j["label_matching"]["matched"].get<int>(), 155);
  EXPECT_GT(j["dice"]["overall"].get<double>(), 0.9);
  EXPECT_LT(j["truth_error"]["mean"].get<double>(), 2.0);
}

TEST(CliRefine, SetWithNonLocalDifferencesReachesOneGraphByMergingOnEverySurface) {
  // Three surfaces, each subject with a long contact, a split and a missing region: the local passes alone
  // cannot make one graph (--local-only refuses); the set fallback merges each conflict on every surface
  // alike.
  TempDir d;
  auto r = run_cli("synth -o " + d.path +
                   " --vertices 5000 --regions 40 --subjects 2 --long-contacts 1 --splits 1 --missing 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::string items;
  for (const char* s : {"base", "sub-001", "sub-002"})
    items +=
        " " + d / (std::string(s) + "/surf/lh.white") + " " + d / (std::string(s) + "/label/lh.aparc.annot");
  r = run_cli("refine" + items + " --local-only -o " + d / "local");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("NOT consistent"), std::string::npos) << r.output;
  r = run_cli("refine" + items + " --json -o " + d / "set");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json j = report(d, "set");
  EXPECT_TRUE(j["consistent"].get<bool>());
  EXPECT_GT(j["merge_rounds"].get<int>(), 0);
  ASSERT_FALSE(j["merged_regions"].empty());
  // Each subject's missing region is merged away on every surface: no merged group keeps it apart.
  for (const char* s : {"sub-001", "sub-002"}) {
    const json planted = json::parse(gcmap::test::read_text(d / (std::string(s) + "/differences.json")));
    for (const json& p : planted) {
      if (p["kind"] != "missing") continue;
      const std::string gone = p["regions"][0];
      bool merged = false;
      for (const json& m : j["merged_regions"])
        for (const json& x : m["members"]) merged |= x.get<std::string>() == gone;
      EXPECT_TRUE(merged) << gone << " of " << s;
    }
  }
  // One common graph: the same node and edge counts on every refined surface.
  for (size_t i = 1; i < j["surfaces"].size(); ++i) {
    EXPECT_EQ(j["surfaces"][i]["graph"]["nodes"], j["surfaces"][0]["graph"]["nodes"]);
    EXPECT_EQ(j["surfaces"][i]["graph"]["edges"], j["surfaces"][0]["graph"]["edges"]);
  }
}
