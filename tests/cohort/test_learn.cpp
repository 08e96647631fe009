// Cohort learning: folds, metrics, classifiers, nested validation, selection leakage, group maps and their
// family-wise error on null cohorts, the store reader, features.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "gcmap/cohort/cohort_store.hpp"
#include "gcmap/cohort/learn/classify.hpp"
#include "gcmap/cohort/learn/features.hpp"
#include "gcmap/cohort/learn/group_stats.hpp"
#include "gcmap/cohort/learn/plots.hpp"
#include "gcmap/cohort/learn/select.hpp"
#include "gcmap/cohort/learn/validate.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/synth/synth_cohort.hpp"
#include "test_support.hpp"
#include "two_region_store.hpp"

using namespace gcmap;
using namespace gcmap::learn;

namespace {

// n subjects (half patients), p features of which the first `informative` are shifted by d in patients.
void planted(int n, int p, int informative, double d, std::uint64_t seed, Eigen::MatrixXd& X,
             Eigen::VectorXi& y) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0, 1);
  X.resize(n, p);
  y.resize(n);
  for (int i = 0; i < n; ++i) {
    y(i) = i % 2;
    for (int j = 0; j < p; ++j) X(i, j) = N(rng) + (j < informative && y(i) ? d : 0.0);
  }
}

}  // namespace

TEST(LearnValidate, StratifiedFoldsBalanceEachClass) {
  Eigen::VectorXi y(23);
  for (int i = 0; i < 23; ++i) y(i) = i < 13 ? 0 : 1;
  const auto f = stratified_folds(y, 5, 3);
  for (int k = 0; k < 5; ++k) {
    int c[2] = {0, 0};
    for (int i = 0; i < 23; ++i)
      if (f[static_cast<size_t>(i)] == k) ++c[y(i)];
    EXPECT_GE(c[0], 2);
    EXPECT_LE(c[0], 3);
    EXPECT_GE(c[1], 2);
    EXPECT_LE(c[1], 2);
  }
  EXPECT_THROW(stratified_folds(y, 11, 1), InvalidInputError);
}

TEST(LearnValidate, MetricsAndAuc) {
  Eigen::VectorXi y(6), p(6);
  y << 0, 0, 0, 1, 1, 1;
  p << 0, 0, 1, 1, 1, 0;
  Eigen::VectorXd s(6);
  s << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  Metrics m = evaluate(y, p, s);
  EXPECT_NEAR(m.sensitivity, 2.0 / 3, 1e-12);
  EXPECT_NEAR(m.specificity, 2.0 / 3, 1e-12);
  EXPECT_NEAR(m.auc, 1.0, 1e-12);
  m = evaluate(y, p, -s);
  EXPECT_NEAR(m.auc, 0.0, 1e-12);
  s << 0.1, 0.5, 0.3, 0.4, 0.2, 0.6;  // pos {0.4, 0.2, 0.6} vs neg {0.1, 0.5, 0.3}: 6 of 9 pairs
  m = evaluate(y, p, s);
  EXPECT_NEAR(m.auc, 6.0 / 9, 1e-12);
  EXPECT_TRUE(std::isnan(m.auc_lo));  // one set of scores gives no interval valid for cross-validation
  const RocCurve r = roc_curve(y, s);
  EXPECT_EQ(r.fpr.front(), 0.0);
  EXPECT_EQ(r.tpr.back(), 1.0);
}

TEST(LearnClassify, EveryMethodLearnsAPlantedEffectAndNotNoise) {
  Eigen::MatrixXd X, Xn;
  Eigen::VectorXi y, yn;
  planted(60, 20, 4, 1.2, 5, X, y);
  planted(60, 20, 0, 0.0, 6, Xn, yn);
  for (Method m : {Method::Knn, Method::SvmLinear, Method::SvmRbf, Method::SvmPoly, Method::RandomForest}) {
    ClassifierSpec s;
    s.method = m;
    s.trees = 100;
    s.degree = 2;
    CvOptions o;
    o.folds = 5;
    const CvResult r = cross_validate(X, y, s, o);
    EXPECT_GT(r.pooled.balanced_accuracy, 0.7) << method_name(m);
    EXPECT_GT(r.pooled.auc, 0.75) << method_name(m);
    const CvResult rn = cross_validate(Xn, yn, s, o);
    EXPECT_LT(std::abs(rn.pooled.balanced_accuracy - 0.5), 0.2) << method_name(m);
  }
  ClassifierSpec rf;
  rf.method = Method::RandomForest;
  rf.trees = 100;
  TrainedClassifier t(X, y, rf, 1);
  EXPECT_GT(t.oob_error(), 0.0);  // computed by OpenCV, not the 0 it returns when absent
  EXPECT_LT(t.oob_error(), 0.4);
  EXPECT_EQ(t.importance().size(), 20);
}

TEST(LearnValidate, GridSearchRepeatsAndPermutationTest) {
  Eigen::MatrixXd X;
  Eigen::VectorXi y;
  planted(40, 10, 3, 1.5, 11, X, y);
  ClassifierSpec s;
  CvOptions o;
  o.folds = 5;
  o.repeats = 3;
  o.grid = default_grid(Method::Knn);
  const CvResult r = cross_validate(X, y, s, o);
  EXPECT_EQ(r.per_repeat.size(), 3u);
  EXPECT_EQ(r.folds.size(), 15u);
  EXPECT_GT(r.mean.balanced_accuracy, 0.7);
  o.repeats = 1;
  o.grid.clear();
  const PermutationResult p = permutation_test(X, y, s, o, 99, 3);
  EXPECT_LE(p.p_balanced_accuracy, 0.02);
  // Null data: p ≤ 0.05 should happen in about 5% of data sets; in 20 of them, at most 4 (binomial
  // tail 1.6%).
  int small = 0;
  double sum_p = 0;
  for (int d = 0; d < 20; ++d) {
    Eigen::MatrixXd Xn;
    Eigen::VectorXi yn;
    planted(30, 6, 0, 0.0, 100 + static_cast<std::uint64_t>(d), Xn, yn);
    const PermutationResult pn = permutation_test(Xn, yn, s, o, 99, 3 + static_cast<std::uint64_t>(d));
    small += pn.p_balanced_accuracy <= 0.05;
    sum_p += pn.p_balanced_accuracy;
  }
  EXPECT_LE(small, 4);
  EXPECT_GT(sum_p / 20, 0.3);  // null p-values are roughly uniform: mean near 0.5
}

TEST(LearnSelect, NestedSelectionIsHonestAndTheAllSubjectsProtocolLeaks) {
  Eigen::MatrixXd X;
  Eigen::VectorXi y;
  planted(40, 150, 0, 0.0, 21, X, y);  // pure noise: any accuracy above chance is leakage
  ClassifierSpec s;
  s.k = 3;
  CvOptions o;
  o.folds = 5;
  o.selection.method = Selector::Forward;
  o.selection.max_features = 8;
  o.selection.knn_k = 3;
  const CvResult nested = cross_validate(X, y, s, o);
  o.nested_selection = false;
  const CvResult leaky = cross_validate(X, y, s, o);
  EXPECT_LT(std::abs(nested.pooled.balanced_accuracy - 0.5), 0.2);
  EXPECT_GT(leaky.pooled.balanced_accuracy, nested.pooled.balanced_accuracy + 0.2);
}

TEST(LearnSelect, SelectorsFindThePlantedFeatures) {
  Eigen::MatrixXd X;
  Eigen::VectorXi y;
  planted(80, 60, 3, 1.5, 31, X, y);
  SelectionOptions o;
  o.max_features = 10;
  for (Selector m : {Selector::Forward, Selector::Cfs, Selector::Vsurf}) {
    o.method = m;
    const SelectionResult r = select_features(X, y, o, 2);
    ASSERT_FALSE(r.features.empty()) << selector_name(m);
    int hits = 0;
    for (int f : r.features) hits += f < 3;
    EXPECT_GE(hits, 2) << selector_name(m);
    if (m == Selector::Forward) {
      // The wrapper overfits its leave-one-out criterion with extra columns, but it takes the planted ones
      // first.
      ASSERT_GE(r.order.size(), 3u);
      for (int i = 0; i < 3; ++i) EXPECT_LT(r.order[static_cast<size_t>(i)], 3) << "step " << i;
    } else {
      EXPECT_GE(2.0 * hits, static_cast<double>(r.features.size()))
          << selector_name(m) << ": precision below 1/2";
    }
  }
}

TEST(LearnGroupStats, GlmEqualsTwoSampleTAndFdr) {
  Eigen::MatrixXd X;
  Eigen::VectorXi y;
  planted(30, 5, 2, 1.0, 41, X, y);
  const GlmResult g = glm_group_t(X, y, Eigen::MatrixXd(30, 0));
  const Eigen::VectorXd d = cohen_d(X, y);
  // Pooled two-sample t = d / sqrt(1/n0 + 1/n1).
  for (int v = 0; v < 5; ++v) EXPECT_NEAR(g.t(v), d(v) / std::sqrt(2.0 / 15), 1e-9);
  EXPECT_EQ(g.dof, 28);
  EXPECT_NEAR(student_t_two_sided_p(2.048407, 28), 0.05, 1e-4);
  Eigen::VectorXd p(4);
  p << 0.01, 0.04, 0.03, 0.5;
  const Eigen::VectorXd q = fdr_bh(p);
  EXPECT_NEAR(q(0), 0.04, 1e-12);
  EXPECT_NEAR(q(1), 0.04 * 4 / 3, 1e-12);
  EXPECT_NEAR(q(2), 0.04 * 4 / 3, 1e-12);
  EXPECT_NEAR(q(3), 0.5, 1e-12);
  // A covariate that carries the whole difference removes it.
  Eigen::MatrixXd C = y.cast<double>() + 0.01 * Eigen::VectorXd::LinSpaced(30, -1, 1);
  Eigen::MatrixXd Y = 3.0 * C + 0.1 * X.col(4);
  const GlmResult gc = glm_group_t(Y, y, C);
  EXPECT_LT(std::abs(gc.t(0)), std::abs(glm_group_t(Y, y, Eigen::MatrixXd(30, 0)).t(0)));
}

TEST(LearnGroupStats, TfceOfAChainMatchesTheSum) {
  // Path of 5 vertices: values 0, 2, 2, 0, -1.
  std::vector<std::pair<int, int>> e{{0, 1}, {1, 2}, {2, 3}, {3, 4}};
  Eigen::VectorXd v(5);
  v << 0, 2, 2, 0, -1;
  TfceOptions o;
  o.steps = 4;
  const Eigen::VectorXd t = tfce(v, e, o);
  // Positive part: dh = 0.5, heights 0.5..2, extent 2 at every height: Σ 2·h²·0.5.
  double expect = 0;
  for (int k = 1; k <= 4; ++k) expect += 2.0 * std::pow(0.5 * k, 2) * 0.5;
  EXPECT_NEAR(t(1), expect, 1e-12);
  EXPECT_NEAR(t(2), expect, 1e-12);
  EXPECT_EQ(t(0), 0.0);
  double neg = 0;
  for (int k = 1; k <= 4; ++k) neg += std::pow(0.25 * k, 2) * 0.25;
  EXPECT_NEAR(t(4), -neg, 1e-12);
}

TEST(LearnGroupStats, NullCohortsKeepTheFamilyWiseRateAndPlantedRegionsComeOut) {
  // 100 null cohorts of 20 subjects on a 10×10 grid (121 vertices), spatially smooth noise, an age covariate;
  // 99 Freedman-Lane permutations each (smallest p = 0.01). Under the null, a cohort is a family-wise false
  // positive when any vertex has p ≤ 0.05; the exact permutation test gives rate ≤ 5% in expectation, and 100
  // cohorts then give ≤ 10 false positives with probability 0.989 (binomial), the bound asserted.
  const Mesh grid = test::planar_grid(10);
  const auto edges = mesh_edges(grid.F, grid.num_vertices());
  const int S = 20, V = grid.num_vertices();
  std::mt19937_64 rng(99);
  std::normal_distribution<double> N(0, 1);
  int fp_maxt = 0, fp_tfce = 0;
  GroupMapOptions o;
  o.permutations = 99;
  o.tfce_options.steps = 20;
  for (int c = 0; c < 100; ++c) {
    Eigen::MatrixXd noise(V, S);
    for (int i = 0; i < V; ++i)
      for (int s = 0; s < S; ++s) noise(i, s) = N(rng);
    Eigen::MatrixXd Y = smooth_on_mesh(noise, edges, 2).transpose();
    Eigen::VectorXi g(S);
    Eigen::MatrixXd age(S, 1);
    for (int s = 0; s < S; ++s) {
      g(s) = s % 2;
      age(s, 0) = 50 + 10 * N(rng);
      Y.row(s).array() += 0.05 * (age(s, 0) - 50);  // a covariate effect, not a group effect
    }
    o.seed = 1000 + static_cast<std::uint64_t>(c);
    const GroupMaps m = group_maps(Y, g, age, edges, o);
    fp_maxt += m.p_max_t.minCoeff() <= 0.05;
    fp_tfce += m.p_tfce.minCoeff() <= 0.05;
  }
  RecordProperty("null_fwer_maxt_percent", fp_maxt);
  RecordProperty("null_fwer_tfce_percent", fp_tfce);
  std::printf("null cohorts: family-wise false positives max-T %d/100, TFCE %d/100\n", fp_maxt, fp_tfce);
  EXPECT_LE(fp_maxt, 10);
  EXPECT_LE(fp_tfce, 10);
  EXPECT_GE(fp_maxt + fp_tfce, 1);  // not absurdly conservative (probability of 0 in 200 draws at 5%: 3.5e-5)
  // Planted: d = 1.5 over the grid's lower-left quarter.
  Eigen::MatrixXd noise(V, S);
  for (int i = 0; i < V; ++i)
    for (int s = 0; s < S; ++s) noise(i, s) = N(rng);
  Eigen::MatrixXd Y = smooth_on_mesh(noise, edges, 2).transpose();
  Eigen::VectorXi g(S);
  std::vector<char> in(static_cast<size_t>(V), 0);
  for (int v = 0; v < V; ++v) in[static_cast<size_t>(v)] = grid.V(v, 0) < 0.45 && grid.V(v, 1) < 0.45;
  const double sd = Y.col(0).array().square().mean() > 0 ? std::sqrt((Y.array().square()).mean()) : 1.0;
  for (int s = 0; s < S; ++s) {
    g(s) = s % 2;
    for (int v = 0; v < V; ++v)
      if (in[static_cast<size_t>(v)] && g(s)) Y(s, v) += 2.0 * sd;
  }
  const GroupMaps m = group_maps(Y, g, Eigen::MatrixXd(S, 0), edges, o);
  int hit = 0, inside = 0, false_pos = 0;
  for (int v = 0; v < V; ++v) {
    inside += in[static_cast<size_t>(v)];
    if (m.p_tfce(v) <= 0.05) (in[static_cast<size_t>(v)] ? hit : false_pos) += 1;
  }
  EXPECT_GE(hit, inside * 3 / 4);
  EXPECT_LE(false_pos, V / 10);
  EXPECT_GT(m.d.minCoeff(), -5);
}

TEST(LearnStore, RoundTripFeaturesAndBadInput) {
  test::TempDir dir;
  const Mesh grid = test::planar_grid(3);
  CohortStore c;
  c.template_mesh.V = grid.V;
  c.template_mesh.F = grid.F;
  c.template_labels.ids = Eigen::VectorXi::Zero(grid.num_vertices());
  for (int v = 8; v < grid.num_vertices(); ++v) c.template_labels.ids(v) = 1;
  c.template_labels.table.entries = {make_label_entry(0, "alpha"), make_label_entry(1, "beta")};
  c.template_name = "tmpl";
  c.attributes = {"thickness", "region"};
  c.subject_ids = {"tmpl", "s1", "s2"};
  c.groups = {"", "control", "patient"};
  c.status = Eigen::VectorXi::Ones(3);
  c.covariates["age"] = {60, 70, 80};
  const int V = grid.num_vertices();
  c.data.assign(2, Eigen::MatrixXf(3, V));
  for (int s = 0; s < 3; ++s)
    for (int v = 0; v < V; ++v) {
      c.data[0](s, v) = static_cast<float>(2.0 + s * 0.5);
      c.data[1](s, v) = static_cast<float>(c.template_labels.ids(v));
    }
  c.data[1](2, 0) = 1.0f;  // subject s2 carries a wrong label at vertex 0
  c.data[0](1, 5) = std::nanf("");
  write_cohort_store(dir / "cohort.h5", c);
  const CohortStore r = read_cohort_store(dir / "cohort.h5");
  EXPECT_EQ(r.subject_ids, c.subject_ids);
  EXPECT_EQ(r.groups, c.groups);
  EXPECT_EQ(r.template_name, "tmpl");
  ASSERT_EQ(r.template_labels.table.entries.size(), 2u);
  EXPECT_EQ(r.template_labels.table.entries[1].name, "beta");
  ASSERT_EQ(r.covariates.size(), 1u);
  EXPECT_EQ(r.covariates.at("age")[2], 80);
  EXPECT_TRUE(r.template_mesh.F == c.template_mesh.F);
  EXPECT_TRUE(std::isnan(r.data[0](1, 5)));
  EXPECT_EQ(r.data[0](2, 3), 3.0f);
  const Usable u = usable_subjects(r);
  ASSERT_EQ(u.rows, (std::vector<int>{1, 2}));
  EXPECT_EQ(u.y(1), 1);
  // Type 2 against the template row: thickness Σ (2 − 3)² over region alpha's 8 vertices for s2; region: 1
  // mismatch.
  const FeatureSet t2 = type2_features(r, u.rows, {"thickness", "region"});
  ASSERT_EQ(t2.names.size(), 4u);
  EXPECT_EQ(t2.names[0], "alpha:thickness");
  EXPECT_NEAR(t2.X(1, 0), 8.0, 1e-6);
  EXPECT_NEAR(t2.X(0, 0), 7 * 0.25, 1e-6);  // s1: one NaN vertex left out
  EXPECT_EQ(t2.X(1, 1), 1.0);
  EXPECT_EQ(t2.X(0, 1), 0.0);
  const FeatureSet t1 = type1_features(r, u.rows, {"thickness"});
  EXPECT_EQ(t1.X.cols(), V - 1);  // vertex 5 is NaN in s1
  const FeatureSet rm = regional_means(r, u.rows, {"all"});
  EXPECT_EQ(rm.X.cols(), 2);
  EXPECT_NEAR(rm.X(1, 1), 3.0, 1e-6);
  io::write_file_atomic(dir / "bad.h5", "not hdf5");
  EXPECT_THROW(read_cohort_store(dir / "bad.h5"), IoError);
  EXPECT_THROW(read_cohort_store(dir / "missing.h5"), IoError);
}

TEST(LearnFeatures, EnigmaTableReads) {
  const auto root = test::data_root();
  if (!root) {
    if (test::data_required()) FAIL() << test::data_hint();
    GTEST_SKIP() << test::data_hint();
  }
  const std::string x = *root + "/enigma_toolbox/xdata/";
  const SubjectTable t = read_subject_table(x + "metr2_CortThick.csv", x + "cov.csv", "Dx");
  EXPECT_EQ(t.features.X.rows(), 20);
  EXPECT_EQ(t.features.X.cols(), 73);  // 68 regions, then L/R mean thickness, L/R surface area, ICV
  EXPECT_EQ(t.y.sum(), 10);
  EXPECT_EQ(t.covariate_names.size(), 7u);
  test::TempDir dir;
  io::write_file_atomic(dir / "f.csv", "id,a,b\ns1,1,2\ns2,3,x\n");
  io::write_file_atomic(dir / "c.csv", "id,Dx\ns1,0\ns2,1\n");
  try {
    read_subject_table(dir / "f.csv", dir / "c.csv");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("subject s2, column b"), std::string::npos) << e.what();
  }
}

TEST(LearnCli, ClassifyAndStatsWriteTablesAndPictures) {
  test::TempDir dir;
  const CohortStore c = test::two_region_store();  // planted on the left half
  write_cohort_store(dir / "cohort.h5", c);
  auto r = test::run_cli("cohort stats " + (dir / "cohort.h5") +
                         " --covariates age --permutations 50 --out " + (dir / "st"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"stats.csv", "stats.json", "map_d.png", "map_t.png", "map_tfce.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / (std::string("st/") + f))) << f;
  EXPECT_NE(r.output.find("TFCE"), std::string::npos);
  r = test::run_cli("cohort classify " + (dir / "cohort.h5") +
                    " --features means --classifiers knn,svm-linear --folds 4 --knn-k 3 "
                    "--select none,cfs --permutations 20 --json --out " +
                    (dir / "cl"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"auc\""), std::string::npos);
  EXPECT_NE(r.output.find("all-subjects"), std::string::npos);
  for (const char* f : {"classify.csv", "classify.json", "roc.png", "roc.svg"})
    EXPECT_TRUE(std::filesystem::exists(dir / (std::string("cl/") + f))) << f;
  // The nested CFS selection finds the planted region in every outer fold; where the template can be mapped
  // the selected regions are drawn on it (this two-region grid cannot: not 3-connected, so no picture is
  // promised).
  {
    const auto doc = nlohmann::json::parse(test::read_text(dir / "cl/classify.json"));
    bool seen = false;
    for (const auto& row : doc["results"]) {
      if (row["selection"] != "cfs" || row["protocol"] != "nested" || row["classifier"] != "knn") continue;
      seen = true;
      ASSERT_FALSE(row["selected_most_often"].empty());
      EXPECT_EQ(row["selected_most_often"][0]["feature"].get<std::string>().rfind("left:", 0), 0u)
          << row["selected_most_often"];
      EXPECT_EQ(row["selected_most_often"][0]["folds_selected"], 4);
      if (row.contains("selected_picture")) {
        EXPECT_TRUE(std::filesystem::exists(row["selected_picture"].get<std::string>()));
      }
    }
    EXPECT_TRUE(seen);
  }
  r = test::run_cli("cohort stats " + (dir / "missing.h5"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("missing.h5"), std::string::npos) << r.output;
  r = test::run_cli("cohort classify " + (dir / "cohort.h5") + " --features means --classifiers tree");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("unknown classifier 'tree'"), std::string::npos) << r.output;
}

// ---- issue 23: Type 2 against a healthy reference, intervals valid for CV, reproducibility; issue 24: group
// names.

namespace {

// An in-memory cohort on a strip of `regions` regions × 10 vertices: control thickness 2.5 + subject offset +
// noise; patients thinner by `thin` mm in region 0. Half patients; the groups spelled `control` / `patient`
// unless given.
CohortStore strip_cohort(int n, double thin, std::uint64_t seed, int regions = 3,
                         const std::string& control = "control", const std::string& patient = "patient") {
  CohortStore c;
  const int V = 10 * regions;
  c.template_mesh.V = Eigen::MatrixXd::Zero(V, 3);
  for (int v = 0; v < V; ++v) c.template_mesh.V(v, 0) = v;
  c.template_mesh.F.resize(0, 3);
  c.template_labels.ids.resize(V);
  for (int v = 0; v < V; ++v) c.template_labels.ids(v) = 1 + v / 10;
  for (int r = 1; r <= regions; ++r)
    c.template_labels.table.entries.push_back(make_label_entry(r, "r" + std::to_string(r)));
  c.template_name = "tmpl";  // not a subject: A0 comes from the controls
  c.attributes = {"thickness"};
  c.data.assign(1, Eigen::MatrixXf(n, V));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0, 1);
  for (int s = 0; s < n; ++s) {
    const bool p = s % 2 == 1;
    c.subject_ids.push_back("s" + std::to_string(s));
    c.groups.push_back(p ? patient : control);
    const double offset = 0.3 * N(rng);
    for (int v = 0; v < V; ++v)
      c.data[0](s, v) = static_cast<float>(2.5 + offset + 0.05 * N(rng) - (p && v < 10 ? thin : 0.0));
  }
  c.status = Eigen::VectorXi::Ones(n);
  return c;
}

}  // namespace

TEST(LearnFeatures, Type2ReferenceIsTheTrainingControlsAndTheSignedVariantKeepsTheSign) {
  const CohortStore c = strip_cohort(60, 0.4, 3);
  const Usable u = usable_subjects(c);
  ASSERT_EQ(u.rows.size(), 60u);
  EXPECT_FALSE(has_template_row(c));
  // Explicit reference rows: A0 is their mean, nothing else.
  Type2Options o;
  o.kind = Type2Kind::Signed;
  o.reference_rows = {0};
  const FeatureSet one = type2_features(c, {0, 1}, {"thickness"}, o);
  EXPECT_NEAR(one.X(0, 0), 0.0, 1e-5);  // subject 0 against itself
  double d01 = 0;
  for (int v = 0; v < 10; ++v) d01 += c.data[0](1, v) - c.data[0](0, v);
  EXPECT_NEAR(one.X(1, 0), d01, 1e-4);
  // Cross-validated with A0 = the training controls' mean per fold: the signed distance finds the thinning;
  // the squared distance from the mean of all subjects (the old default) loses its sign and stays near
  // chance.
  auto fold_features = [&](Type2Kind kind) {
    return [&c, &u, kind](const std::vector<int>& train, const Eigen::VectorXi& ytr) {
      Type2Options t;
      t.kind = kind;
      for (size_t i = 0; i < train.size(); ++i)
        if (ytr(static_cast<Eigen::Index>(i)) == 0)
          t.reference_rows.push_back(u.rows[static_cast<size_t>(train[i])]);
      return type2_features(c, u.rows, {"thickness"}, t).X;
    };
  };
  ClassifierSpec knn;
  knn.k = 7;
  CvOptions cv;
  cv.folds = 5;
  cv.repeats = 2;
  Type2Options all;
  all.kind = Type2Kind::Signed;
  cv.fold_features = fold_features(Type2Kind::Signed);
  const CvResult s = cross_validate(type2_features(c, u.rows, {"thickness"}, all).X, u.y, knn, cv);
  EXPECT_GT(s.pooled.auc, 0.9);
  Type2Options grand;
  grand.reference_rows = u.rows;  // every subject, patients included
  cv.fold_features = nullptr;
  const CvResult g = cross_validate(type2_features(c, u.rows, {"thickness"}, grand).X, u.y, knn, cv);
  EXPECT_LT(g.pooled.auc, 0.75);
  EXPECT_GT(s.pooled.auc, g.pooled.auc + 0.2);
  // The fold features see only the training rows' labels: a callback that peeks at a test row fails the test.
  cv.fold_features = [&](const std::vector<int>& train, const Eigen::VectorXi& ytr) {
    EXPECT_EQ(static_cast<Eigen::Index>(train.size()), ytr.size());
    EXPECT_LT(train.size(), u.rows.size());
    return fold_features(Type2Kind::Signed)(train, ytr);
  };
  cross_validate(type2_features(c, u.rows, {"thickness"}, all).X, u.y, knn, cv);
}

TEST(LearnFeatures, GroupSpellingsAreReadOrRefusedNamingTheOption) {
  EXPECT_EQ(group_class("Patient"), 1);
  EXPECT_EQ(group_class("AD"), 1);
  EXPECT_EQ(group_class("case"), 1);
  EXPECT_EQ(group_class("1"), 1);
  EXPECT_EQ(group_class("HC"), 0);
  EXPECT_EQ(group_class("CN"), 0);
  EXPECT_EQ(group_class("Control"), 0);
  EXPECT_EQ(group_class("0"), 0);
  EXPECT_EQ(group_class("EP"), -2);
  EXPECT_EQ(usable_subjects(strip_cohort(10, 0, 1, 1, "Control", "Patient")).rows.size(), 10u);
  const CohortStore ep = strip_cohort(10, 0, 1, 1, "HC", "EP");
  try {
    usable_subjects(ep);
    FAIL() << "EP accepted";
  } catch (const InvalidInputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'EP' (5 subjects)"), std::string::npos) << m;
    EXPECT_NE(m.find("--groups"), std::string::npos) << m;
  }
  const Usable u = usable_subjects(ep, GroupNames::parse("control=HC,patient=EP"));
  EXPECT_EQ(u.rows.size(), 10u);
  EXPECT_EQ(u.y.sum(), 5);
  EXPECT_THROW(usable_subjects(ep, GroupNames::parse("patient=EP,drop=HC")),
               InvalidInputError);  // no control left
  EXPECT_THROW(GroupNames::parse("healthy:HC"), InvalidInputError);
}

TEST(LearnValidate, StudentTQuantileMatchesScipy) {
  // scipy.stats.t.ppf(0.975, df) for df = 1, 9, 29.
  EXPECT_NEAR(student_t_quantile(0.95, 1), 12.706204736432095, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.95, 9), 2.2621571627409915, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.95, 29), 2.045229642132703, 1e-8);
  // The corrected interval is wider than the naive one by sqrt(1 + J·n_test/n_train).
  const std::vector<double> v = {0.6, 0.7, 0.8, 0.5, 0.9, 0.65, 0.75, 0.7, 0.6, 0.8};
  const auto naive = corrected_t_interval(v, 0.0), corr = corrected_t_interval(v, 1.0 / 9);
  EXPECT_NEAR((corr.second - corr.first) / (naive.second - naive.first), std::sqrt(1 + 10.0 / 9), 1e-9);
}

TEST(LearnValidate, CorrectedIntervalCoversChanceOnNullCohorts) {
  // 200 null cohorts (40 subjects, 5 noise features), KNN, 3 x 5-fold CV: the 95% corrected resampled t
  // interval of the AUC should hold 0.5 in about 95% of them (the DeLong interval on pooled out-of-fold
  // scores held it in far fewer).
  int covered = 0, naive_covered = 0;
  const int cohorts = 200;
  for (int d = 0; d < cohorts; ++d) {
    Eigen::MatrixXd X;
    Eigen::VectorXi y;
    planted(40, 5, 0, 0.0, 5000 + static_cast<std::uint64_t>(d), X, y);
    ClassifierSpec s;
    s.k = 5;
    CvOptions o;
    o.folds = 5;
    o.repeats = 3;
    o.seed = 11 + static_cast<std::uint64_t>(d);
    const CvResult r = cross_validate(X, y, s, o);
    ASSERT_TRUE(std::isfinite(r.pooled.auc_lo) && std::isfinite(r.pooled.auc_hi));
    covered += r.pooled.auc_lo <= 0.5 && 0.5 <= r.pooled.auc_hi;
    // The uncorrected resampled t (variance s²/J, as if the 15 folds were independent) for contrast.
    std::vector<double> aucs;
    for (const FoldRecord& f : r.folds) aucs.push_back(f.auc);
    const auto naive = corrected_t_interval(aucs, 0.0);
    naive_covered += naive.first <= 0.5 && 0.5 <= naive.second;
  }
  const double coverage = covered / static_cast<double>(cohorts),
               naive = naive_covered / static_cast<double>(cohorts);
  std::printf(
      "null cohorts: the 95%% corrected t interval holds AUC 0.5 in %.3f of %d, the uncorrected one in "
      "%.3f\n",
      coverage, cohorts, naive);
  EXPECT_GE(coverage, 0.9) << coverage;
  EXPECT_LE(coverage, 0.995) << coverage;
  EXPECT_LT(naive, coverage - 0.05) << naive;
}

TEST(LearnValidate, ResultsDoNotDependOnThreadsOrOnWhatRanBefore) {
  Eigen::MatrixXd X;
  Eigen::VectorXi y;
  planted(40, 12, 3, 0.8, 77, X, y);
  ClassifierSpec rf;
  rf.method = Method::RandomForest;
  rf.trees = 50;
  CvOptions o;
  o.folds = 5;
  o.threads = 1;
  const CvResult a = cross_validate(X, y, rf, o);
  const CvResult b = cross_validate(X, y, rf, o);  // the same thread again: OpenCV's thread RNG has moved on
  o.threads = 3;
  const CvResult c = cross_validate(X, y, rf, o);
  EXPECT_TRUE(a.scores == b.scores);
  EXPECT_TRUE(a.scores == c.scores);
  EXPECT_EQ(a.pooled.auc, c.pooled.auc);
  // The permutation test's observed values are the reported ones, with repeats too.
  o.repeats = 2;
  const CvResult r = cross_validate(X, y, rf, o);
  const PermutationResult p = permutation_test(X, y, rf, o, 3, 5, &r);
  EXPECT_EQ(p.auc, r.pooled.auc);
  EXPECT_EQ(p.balanced_accuracy, r.pooled.balanced_accuracy);
  const PermutationResult q = permutation_test(X, y, rf, o, 3, 5);
  EXPECT_EQ(q.auc, r.pooled.auc);
  EXPECT_EQ(q.null_auc, p.null_auc);
}

// Issue 23 item 3: a synthetic Alzheimer's cohort (`gcmap synth --cohort 40 --effects ad`, the literature's d
// at scale 1) is told from controls by KNN and SVM on regional mean thickness (as FreeSurfer's aparc stats
// give them: each subject's own parcellation, no registration), under cross-validation; the same cohort with
// the effects scaled by 0 is not.
TEST(LearnClassify, AlzheimerShapedSyntheticCohortIsFoundAndItsNullIsNot) {
  auto regional_table = [](double scale, Eigen::MatrixXd& X, Eigen::VectorXi& y) {
    test::TempDir dir;
    SynthOptions base;
    base.vertices = 1500;
    SynthCohortOptions co;
    co.subjects = 40;
    co.effects = read_effect_table("ad");
    co.effect_scale = scale;
    write_synth_cohort(dir.path, base, co);
    const auto& dk = desikan_killiany_names();
    X.setZero(co.subjects, static_cast<Eigen::Index>(dk.size()));
    y.resize(co.subjects);
    for (int s = 0; s < co.subjects; ++s) {
      char id[32];
      std::snprintf(id, sizeof id, "sub-%03d", s + 1);
      const std::string sub = dir / id;
      const Labels l = io::read_labels(sub + "/label/lh.aparc.annot");
      const Eigen::VectorXd th = io::read_values(sub + "/surf/lh.thickness", static_cast<int>(l.ids.size()));
      Eigen::VectorXd count = Eigen::VectorXd::Zero(X.cols());
      for (int v = 0; v < th.size(); ++v) {
        const auto it = std::find(dk.begin(), dk.end(), l.table.name_of(l.ids[v]));
        if (it == dk.end()) continue;  // the medial wall
        const auto j = it - dk.begin();
        X(s, j) += th[v], count[j] += 1;
      }
      for (Eigen::Index j = 0; j < X.cols(); ++j) X(s, j) /= std::max(1.0, count[j]);
      y(s) = s >= co.subjects / 2;  // the last half are the patients
    }
  };
  Eigen::MatrixXd X;
  Eigen::VectorXi y;
  CvOptions o;
  o.folds = 5;
  ClassifierSpec knn, svm;
  svm.method = Method::SvmLinear;
  regional_table(1.0, X, y);
  const double knn_auc = cross_validate(X, y, knn, o).pooled.auc,
               svm_auc = cross_validate(X, y, svm, o).pooled.auc;
  EXPECT_GT(knn_auc, 0.85);
  EXPECT_GT(svm_auc, 0.85);
  regional_table(0.0, X, y);
  const double knn_null = cross_validate(X, y, knn, o).pooled.auc,
               svm_null = cross_validate(X, y, svm, o).pooled.auc;
  // Chance-level AUCs of 40 subjects scatter widely (docs/cohort-learn.md: 0.30–0.72 on nulls); 0.8 is
  // outside.
  EXPECT_LT(knn_null, 0.8);
  EXPECT_LT(svm_null, 0.8);
  std::printf("AD-shaped cohort, 40 subjects: AUC KNN %.3f SVM-linear %.3f; null KNN %.3f SVM-linear %.3f\n",
              knn_auc, svm_auc, knn_null, svm_null);
}
