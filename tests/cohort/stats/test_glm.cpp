// The general linear model: formula and CSV designs, contrasts, t and F against closed forms and the older
// group model, TFCE extent by area, clusters, and the family-wise error of the F-test on null data.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <random>

#include "gcmap/cohort/learn/group_stats.hpp"
#include "gcmap/cohort/stats/glm.hpp"
#include "gcmap/errors.hpp"
#include "test_support.hpp"

using namespace gcmap;
using namespace gcmap::stats;

namespace {

struct Study {
  Eigen::MatrixXd Y, C;
  Eigen::VectorXi g;
  std::vector<std::pair<int, int>> edges;
};

// S subjects on a grid of (n+1)² vertices, a patient effect on the left third and an age effect everywhere.
Study study(int S, int n, double effect, std::uint64_t seed) {
  const Mesh grid = test::planar_grid(n);
  Study s;
  s.edges = learn::mesh_edges(grid.F, grid.num_vertices());
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0, 1);
  s.Y.resize(S, grid.num_vertices());
  s.g.resize(S);
  s.C.resize(S, 2);
  for (int i = 0; i < S; ++i) {
    s.g(i) = i % 2;
    s.C(i, 0) = 40 + 10 * N(rng);
    s.C(i, 1) = i % 3 == 0;
    for (int v = 0; v < grid.num_vertices(); ++v)
      s.Y(i, v) = 2.5 + N(rng) + 0.02 * s.C(i, 0) - (s.g(i) && grid.V(v, 0) < 0.34 ? effect : 0.0);
  }
  return s;
}

Eigen::MatrixXd design(const Study& s) {
  Eigen::MatrixXd X(s.Y.rows(), 4);
  X.col(0).setOnes();
  X.col(1) = s.g.cast<double>();
  X.rightCols(2) = s.C;
  return X;
}

}  // namespace

TEST(Glm, FormulaBuildsTheDesignAndNamesWhatIsWrong) {
  const std::vector<std::string> ids = {"a", "b", "c"}, groups = {"control", "patient", "control"};
  Eigen::MatrixXd cov(3, 2);
  cov << 40, 1, 50, 0, 60, 1;
  const Design d = design_from_formula("group + age + sex", groups, {"age", "sex"}, cov, ids, "st.h5");
  EXPECT_EQ(d.columns, (std::vector<std::string>{"intercept", "group", "age", "sex"}));
  Eigen::MatrixXd want(3, 4);
  want << 1, 0, 40, 1, 1, 1, 50, 0, 1, 0, 60, 1;
  EXPECT_EQ(d.X, want);
  EXPECT_EQ(design_from_formula("1 + age", groups, {"age", "sex"}, cov, ids, "st.h5").columns.size(), 2u);
  EXPECT_NE(test::error_of([&] {
              design_from_formula("group + iq", groups, {"age", "sex"}, cov, ids, "st.h5");
            }).find("no covariate 'iq' (known: group, age, sex)"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] {
              design_from_formula("age + age", groups, {"age", "sex"}, cov, ids, "st.h5");
            }).find("twice"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] {
              design_from_formula("group +", groups, {"age", "sex"}, cov, ids, "st.h5");
            }).find("empty term"),
            std::string::npos);
  cov(1, 0) = std::nan("");
  EXPECT_NE(test::error_of([&] {
              design_from_formula("age", groups, {"age", "sex"}, cov, ids, "st.h5");
            }).find("st.h5: covariate age is missing for subject b"),
            std::string::npos);
  EXPECT_NE(
      test::error_of([&] {
        design_from_formula("group", {"control", "ep", "control"}, {}, Eigen::MatrixXd(3, 0), ids, "st.h5");
      }).find("subject b is in group 'ep'"),
      std::string::npos);
}

TEST(Glm, DesignCsvIsMatchedById) {
  test::TempDir dir;
  std::ofstream(dir / "X.csv") << "id,icpt,dose\nb,1,2.5\na,1,0.5\n";
  const Design d = read_design_csv(dir / "X.csv", {"a", "b"});
  EXPECT_EQ(d.columns, (std::vector<std::string>{"icpt", "dose"}));
  EXPECT_EQ(d.X(0, 1), 0.5);
  EXPECT_EQ(d.X(1, 1), 2.5);
  EXPECT_NE(test::error_of([&] {
              read_design_csv(dir / "X.csv", {"a", "z"});
            }).find("no row for subject z"),
            std::string::npos);
  std::ofstream(dir / "Y.csv") << "id,icpt,dose\na,1,x\n";
  EXPECT_NE(test::error_of([&] { read_design_csv(dir / "Y.csv", {"a"}); }).find("line 2, column dose"),
            std::string::npos);
}

TEST(Glm, ContrastsByNameNumbersAndFile) {
  Design d;
  d.columns = {"intercept", "group", "age", "sex"};
  EXPECT_EQ(parse_contrast("group", d), (Eigen::MatrixXd(1, 4) << 0, 1, 0, 0).finished());
  EXPECT_EQ(parse_contrast("-group", d), (Eigen::MatrixXd(1, 4) << 0, -1, 0, 0).finished());
  EXPECT_EQ(parse_contrast("age,sex", d), (Eigen::MatrixXd(2, 4) << 0, 0, 1, 0, 0, 0, 0, 1).finished());
  EXPECT_EQ(parse_contrast("0 1 -1 0", d), (Eigen::MatrixXd(1, 4) << 0, 1, -1, 0).finished());
  EXPECT_EQ(parse_contrast("0 0 1 0; 0,0,0,1", d).rows(), 2);
  test::TempDir dir;
  std::ofstream(dir / "c.mtx") << "0 0 1 0\n0 0 0 1\n";
  EXPECT_EQ(parse_contrast(dir / "c.mtx", d), parse_contrast("age,sex", d));
  EXPECT_NE(test::error_of([&] { parse_contrast("0 1 0", d); }).find("3 numbers for 4 design columns"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] { parse_contrast("0 0 0 0", d); }).find("all zero"), std::string::npos);
  EXPECT_NE(test::error_of([&] { parse_contrast("0 1 0 0; 0 2 0 0", d); }).find("linearly dependent"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] {
              parse_contrast("dx", d);
            }).find("no design column 'dx' (columns: intercept, group, age, sex)"),
            std::string::npos);
}

TEST(Glm, GroupContrastEqualsTheOlderGroupModelAndItsPermutations) {
  const Study s = study(24, 6, 0.8, 3);
  learn::GroupMapOptions go;
  go.permutations = 60;
  go.seed = 9;
  const learn::GroupMaps old = learn::group_maps(s.Y, s.g, s.C, s.edges, go);
  Design d;
  d.columns = {"intercept", "group", "age", "sex"};
  GlmOptions o;
  o.permutations = 60;
  o.seed = 9;
  o.threads = 2;
  const GlmMaps m = glm_maps(s.Y, design(s), parse_contrast("group", d), s.edges, {}, o);
  EXPECT_LT((m.fit.stat - old.t).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((m.fit.p - old.p).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((m.p_fwe - old.p_max_t).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((m.tfce - old.tfce).cwiseAbs().maxCoeff(), 1e-9 * old.tfce.cwiseAbs().maxCoeff());
  EXPECT_LT((m.p_tfce - old.p_tfce).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(m.fit.df2, 20);
}

TEST(Glm, TAndFAgreeWithTheirClosedForms) {
  const Study s = study(20, 4, 0.5, 4);
  const Eigen::MatrixXd X = design(s);
  const auto rss = [&](const Eigen::MatrixXd& A, Eigen::Index v) {
    const Eigen::VectorXd b = (A.transpose() * A).ldlt().solve(A.transpose() * s.Y.col(v));
    return (s.Y.col(v) - A * b).squaredNorm();
  };
  // t of a continuous effect (age): b / se, se² = σ² (XᵀX)⁻¹_aa.
  const GlmFit t = glm_fit(s.Y, X, (Eigen::MatrixXd(1, 4) << 0, 0, 1, 0).finished());
  const Eigen::MatrixXd XtXi = (X.transpose() * X).inverse();
  // F of age and sex: ((RSS_reduced − RSS_full) / 2) / (RSS_full / df), the reduced model without both.
  const GlmFit f = glm_fit(s.Y, X, (Eigen::MatrixXd(2, 4) << 0, 0, 1, 0, 0, 0, 0, 1).finished());
  EXPECT_TRUE(f.f_test);
  EXPECT_EQ(f.df1, 2);
  EXPECT_EQ(f.df2, 16);
  for (Eigen::Index v = 0; v < s.Y.cols(); ++v) {
    const Eigen::VectorXd b = XtXi * X.transpose() * s.Y.col(v);
    const double full = rss(X, v), s2 = full / 16;
    EXPECT_NEAR(t.effect(v), b(2), 1e-9);
    EXPECT_NEAR(t.stat(v), b(2) / std::sqrt(s2 * XtXi(2, 2)), 1e-8);
    EXPECT_NEAR(t.p(v), learn::student_t_two_sided_p(t.stat(v), 16), 1e-15);
    const double F = ((rss(X.leftCols(2), v) - full) / 2) / s2;
    EXPECT_NEAR(f.stat(v), F, 1e-8 * std::max(1.0, F));
    EXPECT_NEAR(f.p(v), learn::f_upper_p(F, 2, 16), 1e-9);
  }
  // F(1, d) is t² (d): the same p.
  EXPECT_NEAR(learn::f_upper_p(t.stat(0) * t.stat(0), 1, 16), t.p(0), 1e-10);
}

TEST(Glm, CriticalValueInvertsTheTail) {
  EXPECT_NEAR(critical_value(0.05, false, 1, 1000), 1.962339, 1e-5);  // scipy.stats.t.ppf(0.975, 1000)
  EXPECT_NEAR(critical_value(0.001, true, 2, 30), 8.773, 1e-3);  // scipy.stats.f.isf(0.001, 2, 30) = 8.7728
  EXPECT_NEAR(learn::f_upper_p(critical_value(0.01, true, 3, 12), 3, 12), 0.01, 1e-9);
}

TEST(Glm, TfceExtentIsTheSummedVertexArea) {
  // A chain 0-1-2 with values 2, 2, 0 and areas 1, 3, 1, two steps (h = 1, 2), H = 2, E = 1: vertices 0 and 1
  // form one cluster of area 4 at both heights, so TFCE = 4·1²·1 + 4·2²·1 = 20 (by vertex count: 2·1 + 2·4 =
  // 10).
  const std::vector<std::pair<int, int>> e = {{0, 1}, {1, 2}};
  learn::TfceOptions o;
  o.steps = 2;
  const Eigen::VectorXd v = (Eigen::VectorXd(3) << 2, 2, 0).finished();
  const Eigen::VectorXd area = (Eigen::VectorXd(3) << 1, 3, 1).finished();
  EXPECT_NEAR(learn::tfce(v, e, o, area)(0), 20, 1e-12);
  EXPECT_NEAR(learn::tfce(v, e, o)(0), 10, 1e-12);
  // In the model: doubling every area doubles TFCE (E = 1) and leaves its family-wise p unchanged.
  const Study s = study(16, 5, 1.0, 6);
  GlmOptions go;
  go.permutations = 30;
  Design d;
  d.columns = {"intercept", "group", "age", "sex"};
  const Eigen::MatrixXd c = parse_contrast("group", d);
  const GlmMaps a = glm_maps(s.Y, design(s), c, s.edges, Eigen::VectorXd::Constant(s.Y.cols(), 1.0), go);
  const GlmMaps b = glm_maps(s.Y, design(s), c, s.edges, Eigen::VectorXd::Constant(s.Y.cols(), 2.0), go);
  EXPECT_LT((b.tfce - 2 * a.tfce).cwiseAbs().maxCoeff(), 1e-9 * a.tfce.cwiseAbs().maxCoeff());
  EXPECT_EQ(a.p_tfce, b.p_tfce);
}

TEST(Glm, ClustersAreConnectedSupraThresholdAreas) {
  // A path 0-1-2-3-4-5: values 3, 4, 0, -5, -3, 3.5 at threshold 2 make clusters {0,1} (+), {3,4} (−) and {5}
  // (+).
  std::vector<std::pair<int, int>> e;
  for (int i = 0; i < 5; ++i) e.emplace_back(i, i + 1);
  const Eigen::VectorXd v = (Eigen::VectorXd(6) << 3, 4, 0, -5, -3, 3.5).finished();
  const Eigen::VectorXd area = (Eigen::VectorXd(6) << 1, 1, 1, 2, 2, 0.5).finished();
  const auto c = find_clusters(v, 2, true, e, area);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].sign, -1);
  EXPECT_EQ(c[0].area, 4);
  EXPECT_EQ(c[0].peak, 3);
  EXPECT_EQ(c[1].vertices, (std::vector<int>{0, 1}));
  EXPECT_EQ(c[1].peak_stat, 4);
  EXPECT_EQ(c[2].area, 0.5);
  EXPECT_EQ(find_clusters(v, 2, false, e, area).size(), 2u);  // one-sided (F): the positive ones only
}

TEST(Glm, PlantedEffectGivesASignificantClusterWithItsArea) {
  const Study s = study(30, 8, 1.5, 7);
  Design d;
  d.columns = {"intercept", "group", "age", "sex"};
  GlmOptions o;
  o.permutations = 100;
  o.cluster_p = 0.01;
  const Mesh grid = test::planar_grid(8);
  const GlmMaps m = glm_maps(s.Y, design(s), parse_contrast("group", d), s.edges,
                             Eigen::VectorXd::Constant(s.Y.cols(), 1.0 / 64), o);
  ASSERT_FALSE(m.clusters.empty());
  const Cluster& c = m.clusters.front();
  EXPECT_EQ(c.sign, -1);  // patients are thinner
  EXPECT_LE(c.p_fwe, 0.05);
  for (int v : c.vertices)
    EXPECT_LT(grid.V(v, 0), 0.6) << v;  // inside the planted third (or a column or two beyond)
  EXPECT_NEAR(c.area, static_cast<double>(c.vertices.size()) / 64, 1e-12);
}

TEST(Glm, NullFTestKeepsTheFamilyWiseErrorRate) {
  // 60 null cohorts, an F-test of age and sex (no effect planted): the max-F family-wise p at 0.05 rejects
  // about 5%.
  int fp = 0, fp_tfce = 0;
  const int R = 60;
  for (int r = 0; r < R; ++r) {
    Study s = study(20, 5, 0.0, 100 + static_cast<std::uint64_t>(r));
    // No age effect either.
    std::mt19937_64 rng(500 + static_cast<std::uint64_t>(r));
    std::normal_distribution<double> N(0, 1);
    for (Eigen::Index i = 0; i < s.Y.rows(); ++i)
      for (Eigen::Index v = 0; v < s.Y.cols(); ++v) s.Y(i, v) = N(rng);
    Design d;
    d.columns = {"intercept", "group", "age", "sex"};
    GlmOptions o;
    o.permutations = 99;
    o.seed = static_cast<std::uint64_t>(r) + 1;
    o.tfce_options.steps = 20;
    const GlmMaps m = glm_maps(s.Y, design(s), parse_contrast("age,sex", d), s.edges, {}, o);
    fp += m.p_fwe.minCoeff() <= 0.05;
    fp_tfce += m.p_tfce.minCoeff() <= 0.05;
  }
  std::printf("null F-tests: family-wise false positives max-F %d/%d, TFCE %d/%d\n", fp, R, fp_tfce, R);
  EXPECT_LE(fp, 8);  // P(X ≥ 9 | Binomial(60, 0.05)) ≈ 0.006
  EXPECT_LE(fp_tfce, 8);
  EXPECT_GE(fp + fp_tfce, 1);  // not absurdly conservative
}
