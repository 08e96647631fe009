// `gcmap cohort stats` end to end on small stores: two hemispheres corrected together, the cluster table
// naming the regions, a failed subject left out instead of blanking every vertex, a broken template refused
// before anything is written, bounded smoothing, -o, and a null truth that flags nothing as planted.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "gcmap/cohort/cohort_store.hpp"
#include "gcmap/cohort/learn/group_stats.hpp"
#include "gcmap/cohort/stats/cohort_glm.hpp"
#include "gcmap/errors.hpp"
#include "test_support.hpp"

using namespace gcmap;
using namespace gcmap::learn;

namespace {

// S subjects on a 40 mm square (11×11 vertices): patients thinner by `effect` on the left half ("left").
CohortStore grid_store(int S, double effect, std::uint64_t seed) {
  Mesh grid = test::planar_grid(10);
  grid.V *= 40;
  const int V = grid.num_vertices();
  CohortStore c;
  c.template_mesh.V = grid.V;
  c.template_mesh.F = grid.F;
  c.template_labels.ids.resize(V);
  for (int v = 0; v < V; ++v) c.template_labels.ids(v) = grid.V(v, 0) < 20 ? 1 : 2;
  c.template_labels.table.entries = {make_label_entry(1, "left"), make_label_entry(2, "right")};
  c.template_name = "grid";
  c.attributes = {"thickness"};
  c.covariates["age"].resize(S);
  c.covariates["sex"].resize(S);
  c.data.assign(1, Eigen::MatrixXf(S, V));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0, 1);
  for (int s = 0; s < S; ++s) {
    c.subject_ids.push_back("s" + std::to_string(s));
    c.groups.push_back(s % 2 ? "patient" : "control");
    c.covariates["age"][s] = 40 + 10 * N(rng);
    c.covariates["sex"][s] = s % 3 == 0;
    for (int v = 0; v < V; ++v)
      c.data[0](s, v) =
          static_cast<float>(2.5 + 0.2 * N(rng) - (s % 2 && c.template_labels.ids(v) == 1 ? effect : 0.0));
  }
  c.status = Eigen::VectorXi::Ones(S);
  return c;
}

nlohmann::json read_json(const std::string& path) {
  return nlohmann::json::parse(test::read_text(path));
}

}  // namespace

TEST(CohortGlm, TwoStoresAreCorrectedTogether) {
  test::TempDir dir;
  CohortStore lh = grid_store(20, 0.3, 1), rh = grid_store(20, 0.0, 2);
  rh.covariates = lh.covariates;  // the same subjects
  write_cohort_store(dir / "lh.h5", lh);
  write_cohort_store(dir / "rh.h5", rh);
  stats::CohortGlmOptions o;
  o.formula = "group + age";
  o.glm.permutations = 50;
  const stats::CohortGlm l = stats::cohort_glm({dir / "lh.h5"}, o), r = stats::cohort_glm({dir / "rh.h5"}, o);
  const stats::CohortGlm two = stats::cohort_glm({dir / "lh.h5", dir / "rh.h5"}, o);
  ASSERT_EQ(two.surfaces.size(), 2u);
  EXPECT_EQ(two.surfaces[0].hemi, "lh");
  EXPECT_EQ(two.surfaces[1].hemi, "rh");
  EXPECT_LT((two.surfaces[0].stat - l.surfaces[0].stat).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((two.surfaces[1].stat - r.surfaces[0].stat).cwiseAbs().maxCoeff(), 1e-10);
  // Each permutation's maximum is taken over both surfaces, so the joint family-wise p is never below either
  // surface's own, and above it somewhere.
  int above = 0;
  for (int k = 0; k < 2; ++k) {
    const stats::SurfaceMaps& one = (k ? r : l).surfaces[0];
    for (Eigen::Index v = 0; v < one.p_fwe.size(); ++v) {
      EXPECT_GE(two.surfaces[static_cast<size_t>(k)].p_fwe(v), one.p_fwe(v) - 1e-12);
      above += two.surfaces[static_cast<size_t>(k)].p_fwe(v) > one.p_fwe(v) + 1e-12;
    }
  }
  EXPECT_GT(above, 0);
  // A subject missing from one store is left out of both, and said so.
  rh.subject_ids[5] = "other";
  write_cohort_store(dir / "rh.h5", rh);
  const stats::CohortGlm joined = stats::cohort_glm({dir / "lh.h5", dir / "rh.h5"}, o);
  EXPECT_EQ(joined.ids.size(), 19u);
  ASSERT_EQ(joined.dropped.size(), 1u);
  EXPECT_NE(joined.dropped[0].find("s5: not in"), std::string::npos) << joined.dropped[0];
  EXPECT_THROW(stats::cohort_glm({dir / "lh.h5", dir / "rh.h5", dir / "lh.h5"}, o), InvalidInputError);
  // Covariates that disagree between the stores are refused, naming the subject.
  rh.covariates["age"][2] += 1;
  write_cohort_store(dir / "rh.h5", rh);
  EXPECT_NE(test::error_of([&] {
              stats::cohort_glm({dir / "lh.h5", dir / "rh.h5"}, o);
            }).find("covariate age of subject s2"),
            std::string::npos);
}

TEST(CohortGlm, CliWritesOverlaysAndAClusterTableNamingRegions) {
  test::TempDir dir;
  const CohortStore lh = grid_store(24, 0.4, 3);
  CohortStore rh = grid_store(24, 0.0, 4);
  rh.covariates = lh.covariates;
  write_cohort_store(dir / "lh.h5", lh);
  write_cohort_store(dir / "rh.h5", rh);
  const auto r = test::run_cli(
      "cohort stats " + (dir / "lh.h5") + " " + (dir / "rh.h5") +
      " --formula 'group + age + sex' --contrast group --fwhm 6 --permutations 100 --cluster-p 0.01 -o " +
      (dir / "st"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"stats.csv", "stats.json", "clusters.csv", "lh.t.mgh", "lh.t.func.gii", "rh.sig.mgh",
                        "rh.p_tfce.func.gii", "lh.cluster.mgh", "lh.map_t.png", "rh.map_tfce.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / (std::string("st/") + f))) << f;
  const auto doc = read_json(dir / "st/stats.json");
  EXPECT_EQ(doc["model"]["columns"], (nlohmann::json{"intercept", "group", "age", "sex"}));
  EXPECT_EQ(doc["model"]["test"], "t");
  EXPECT_GT(doc["smoothing"]["steps"].get<int>(), 0);
  ASSERT_FALSE(doc["clusters"].empty()) << doc.dump(1);
  const auto& c = doc["clusters"][0];
  EXPECT_EQ(c["hemi"], "lh");
  EXPECT_EQ(c["peak_region"], "left");
  EXPECT_EQ(c["sign"], -1);
  EXPECT_GT(c["area_mm2"].get<double>(), 50);
  EXPECT_LE(c["p_cluster"].get<double>(), 0.05);
  EXPECT_NE(test::read_text(dir / "st/clusters.csv").find("\"left"), std::string::npos);
  // An F-test of age and sex writes F maps.
  const auto f = test::run_cli(
      "cohort stats " + (dir / "lh.h5") +
      " --formula 'group + age + sex' --contrast age,sex --permutations 20 --no-tfce -o " + (dir / "f"));
  ASSERT_EQ(f.exit_code, 0) << f.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "f/F.mgh"));
  EXPECT_EQ(test::read_text(dir / "f/stats.csv").rfind("vertex,d,F,p,q_fdr,p_max_F,", 0), 0u);
}

TEST(CohortGlm, AllNanSubjectIsLeftOutWithAWarning) {
  test::TempDir dir;
  CohortStore c = grid_store(16, 0.4, 5);
  c.data[0].row(3).setConstant(std::nanf(""));  // status 1, but no map at all
  write_cohort_store(dir / "c.h5", c);
  const auto r = test::run_cli("cohort stats " + (dir / "c.h5") + " --permutations 20 -o " + (dir / "st"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: subject s3: thickness is not finite at 121 of the 121 vertices"),
            std::string::npos)
      << r.output;
  const auto doc = read_json(dir / "st/stats.json");
  EXPECT_EQ(doc["subjects"], 15);
  EXPECT_EQ(doc["dropped_subjects"].size(), 1u);
  EXPECT_GT(doc["max_abs_t"].get<double>(), 0);
  const std::string csv = test::read_text(dir / "st/stats.csv");
  EXPECT_EQ(csv.find("nan"), std::string::npos) << "every vertex has a t";
}

TEST(CohortGlm, BrokenTemplateOrBadSmoothingWritesNothing) {
  test::TempDir dir;
  CohortStore c = grid_store(12, 0.4, 6);
  write_cohort_store(dir / "ok.h5", c);
  c.template_mesh.V(7, 1) = std::nan("");
  write_cohort_store(dir / "nan.h5", c);
  struct Case {
    std::string args, message;
  };
  const std::string p10 = " --permutations 10";
  for (const Case& k : std::vector<Case>{
           {(dir / "nan.h5") + p10, "template vertex 7 has a coordinate that is not finite"},
           {(dir / "ok.h5") + p10 + " --smooth -5",
            "--smooth (rounds of one-ring averaging) must lie in 0..1000"},
           {(dir / "ok.h5") + p10 + " --smooth 2000000000", "must lie in 0..1000"},
           {(dir / "ok.h5") + p10 + " --fwhm -1", "--fwhm must be a finite width"},
           {(dir / "ok.h5") + p10 + " --fwhm 2000000000", "wider than the template"},
           {(dir / "ok.h5") + " --permutations 100000000", "--permutations must lie in 0..1000000"},
           {(dir / "ok.h5") + p10 + " --formula 'group + iq'", "no covariate 'iq'"}}) {
    const auto r = test::run_cli("cohort stats " + k.args + " -o " + (dir / "out/st"));
    EXPECT_EQ(r.exit_code, 1) << k.args << "\n" << r.output;
    EXPECT_NE(r.output.find(k.message), std::string::npos) << k.args << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "out")) << k.args;
  }
  // --out is kept as an alias of -o.
  const auto r =
      test::run_cli("cohort stats " + (dir / "ok.h5") + " --permutations 10 --out " + (dir / "st"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "st/stats.json"));
}

TEST(CohortGlm, NullTruthFlagsNothingAsPlanted) {
  test::TempDir dir;
  write_cohort_store(dir / "c.h5", grid_store(16, 0.0, 7));
  // A synth --effect-scale 0 truth: the table's regions marked 1 but nothing (0 mm) planted.
  std::ofstream(dir / "effects.csv") << "region,cohen_d,planted,effect_mm\nleft,-0.5,1,0\nright,0.1,0,0\n";
  auto r = test::run_cli("cohort stats " + (dir / "c.h5") + " --permutations 20 --truth " +
                         (dir / "effects.csv") + " -o " + (dir / "st"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto doc = read_json(dir / "st/stats.json");
  EXPECT_EQ(doc["recovery"]["planted_regions"], 0);
  EXPECT_EQ(doc["significance_picture"]["planted_not_found_vertices"], 0);
  for (const auto& name : doc["significance_picture"]["classes"]) EXPECT_NE(name, "planted, not found");
  // With the effect planted (0.3 mm) the same region is planted and, on a null store, reported missed.
  std::ofstream(dir / "effects.csv") << "region,cohen_d,planted,effect_mm\nleft,-0.5,1,-0.3\nright,0.1,0,0\n";
  r = test::run_cli("cohort stats " + (dir / "c.h5") + " --permutations 20 --truth " + (dir / "effects.csv") +
                    " -o " + (dir / "st"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  doc = read_json(dir / "st/stats.json");
  EXPECT_EQ(doc["recovery"]["planted_regions"], 1);
  EXPECT_GT(doc["significance_picture"]["planted_not_found_vertices"].get<int>(), 0);
}
