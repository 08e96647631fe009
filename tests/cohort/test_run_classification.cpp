// learn::run_classification called directly (issue 26 item 1: the pipeline is the library's, the CLI only
// parses and writes): a strong planted effect is found and a null is not, the options' own checks name the
// option, the store path selects the planted region, and the report the library builds is byte for byte the
// one the CLI writes.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "gcmap/cohort/cohort_store.hpp"
#include "gcmap/cohort/learn/classification_report.hpp"
#include "gcmap/cohort/learn/run_classification.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/synth/plant_table.hpp"
#include "test_support.hpp"
#include "two_region_store.hpp"

using namespace gcmap;
using namespace gcmap::learn;

namespace {

// A planted subject table written to `path` (the CSV `gcmap cohort plant` writes).
std::string planted_table(const std::string& path, int subjects, int features, int planted, double effect,
                          std::uint64_t seed) {
  PlantTableOptions p;
  p.subjects = subjects;
  p.features = features;
  p.planted = planted;
  p.effect = effect;
  p.seed = seed;
  test::write_text(path, plant_table(p).csv);
  return path;
}

ClassificationOptions table_options(const std::string& table) {
  ClassificationOptions o;
  o.table = table;
  o.methods = {Method::SvmLinear};
  o.folds = {5};
  o.repeats = 3;
  o.permutations = 0;
  return o;
}

}  // namespace

TEST(RunClassification, StrongPlantedEffectIsFoundAndANullIsNot) {
  test::TempDir dir;
  const ClassificationResult strong =
      run_classification(table_options(planted_table(dir / "strong.csv", 60, 10, 4, 2.0, 3)));
  ASSERT_EQ(strong.rows.size(), 1u);
  EXPECT_EQ(strong.subjects, 60);
  EXPECT_EQ(strong.patients, 30);
  EXPECT_EQ(strong.feature_count, 10);
  EXPECT_EQ(strong.feature_kind, "table");
  EXPECT_EQ(strong.rows[0].protocol, "cv");  // nothing but the standardisation fitted inside the folds
  EXPECT_GT(strong.rows[0].cv.pooled.balanced_accuracy, 0.85);
  EXPECT_GT(strong.rows[0].cv.pooled.auc, 0.9);

  const ClassificationResult null =
      run_classification(table_options(planted_table(dir / "null.csv", 60, 10, 0, 0.0, 3)));
  ASSERT_EQ(null.rows.size(), 1u);
  EXPECT_NEAR(null.rows[0].cv.pooled.balanced_accuracy, 0.5, 0.2);
  EXPECT_NEAR(null.rows[0].cv.pooled.auc, 0.5, 0.2);
}

TEST(RunClassification, GridRowsPermutationsAndChecksNamingTheOption) {
  test::TempDir dir;
  ClassificationOptions o = table_options(planted_table(dir / "t.csv", 40, 8, 3, 1.5, 1));
  o.methods = {Method::Knn, Method::SvmLinear};
  o.folds = {4, 5};
  o.selectors = {Selector::None, Selector::Cfs};
  o.repeats = 1;
  o.permutations = -1;  // 40 subjects: the automatic permutation test
  int seen = 0;
  const ClassificationResult r = run_classification(o, [&](const ClassificationRow&) { ++seen; });
  // none: cv only; cfs: nested and all-subjects; each × 2 methods × 2 fold counts.
  ASSERT_EQ(r.rows.size(), 12u);
  EXPECT_EQ(seen, 12);
  EXPECT_EQ(r.permutations, kAutoPermutations);
  for (const ClassificationRow& row : r.rows) {
    ASSERT_TRUE(row.permutation.has_value());
    EXPECT_EQ(row.permutation->rounds, kAutoPermutations);
    EXPECT_EQ(row.fold_of_subject.size(), 40u);
    if (row.selector == Selector::Cfs && row.protocol == "nested") {
      ASSERT_FALSE(row.selected_most_often.empty());
      EXPECT_LT(std::stoi(row.selected_most_often[0].first.substr(1)), 3) << row.selected_most_often[0].first;
    }
  }

  auto refused = [&](const std::function<void(ClassificationOptions&)>& change) {
    ClassificationOptions bad = table_options(dir / "t.csv");
    change(bad);
    return test::error_of([&] { bad.validate(); });
  };
  EXPECT_NE(refused([](auto& b) { b.knn_k = 0; }).find("--knn-k 0 is outside 1 .. 1000"), std::string::npos);
  EXPECT_NE(refused([](auto& b) { b.folds = {1}; }).find("--folds 1"), std::string::npos);
  EXPECT_NE(refused([](auto& b) { b.folds.clear(); }).find("--folds is empty"), std::string::npos);
  EXPECT_NE(refused([](auto& b) { b.repeats = 100000000; }).find("--repeats"), std::string::npos);
  EXPECT_NE(refused([](auto& b) { b.protocol = "leaky"; }).find("'leaky'"), std::string::npos);
  EXPECT_NE(refused([](auto& b) { b.store = "x.h5"; }).find("one of them"), std::string::npos);
  // Checks that need the data: a fold count above the smaller group (20 patients, 20 controls).
  ClassificationOptions big = table_options(dir / "t.csv");
  big.folds = {30};
  EXPECT_NE(test::error_of([&] { run_classification(big); }).find("--folds 30 exceeds the smaller group"),
            std::string::npos);
}

TEST(RunClassification, NestedSelectionOnAStoreMarksThePlantedRegion) {
  test::TempDir dir;
  const CohortStore c = test::two_region_store();  // planted on the left half
  const int V = c.vertices();
  write_cohort_store(dir / "cohort.h5", c);
  ClassificationOptions o;
  o.store = dir / "cohort.h5";
  o.features = "means";
  o.methods = {Method::Knn};
  o.knn_k = 3;
  o.folds = {4};
  o.selectors = {Selector::Cfs};
  o.protocol = "nested";
  o.permutations = 0;
  const ClassificationResult r = run_classification(o);
  ASSERT_EQ(r.rows.size(), 1u);
  ASSERT_TRUE(r.cohort.has_value());
  const ClassificationRow& row = r.rows[0];
  EXPECT_EQ(row.protocol, "nested");
  ASSERT_FALSE(row.selected_most_often.empty());
  EXPECT_EQ(row.selected_most_often[0].first, "left:thickness");
  EXPECT_EQ(row.selected_most_often[0].second, 4);  // every outer fold
  ASSERT_TRUE(row.selection_map.has_value());
  for (int v = 0; v < V; ++v) {
    if (c.template_labels.ids(v) == 1) {
      EXPECT_EQ(row.selection_map->ids(v), 2) << v;  // chosen in at least half of the folds
    }
  }
}

TEST(RunClassification, TheReportIsTheOneTheCliWrites) {
  test::TempDir dir;
  const std::string t = planted_table(dir / "t.csv", 40, 8, 3, 1.5, 2);
  const auto cli =
      test::run_cli("cohort classify --table " + t +
                    " --classifiers knn,rf --folds 4,5 --select none,forward --permutations 3 --curve 2"
                    " --predictions " +
                    (dir / "pred.csv") + " -o " + (dir / "out"));
  ASSERT_EQ(cli.exit_code, 0) << cli.output;
  ClassificationOptions o = table_options(t);
  o.methods = {Method::Knn, Method::RandomForest};
  o.folds = {4, 5};
  o.selectors = {Selector::None, Selector::Forward};
  o.repeats = 1;
  o.permutations = 3;
  o.curve = 2;
  const ClassificationResult r = run_classification(o);
  EXPECT_EQ(classification_csv(r), test::read_text(dir / "out/classify.csv"));
  EXPECT_EQ(predictions_csv(r), test::read_text(dir / "pred.csv"));
  nlohmann::json mine = classification_to_json(r),
                 written = nlohmann::json::parse(test::read_text(dir / "out/classify.json"));
  ASSERT_TRUE(written["seconds"]["total"].is_number());
  mine.erase("seconds");
  written.erase("seconds");
  EXPECT_EQ(mine, written);
}

TEST(PlantTable, DeterministicPlantedAndChecked) {
  PlantTableOptions p;
  p.subjects = 6;
  p.features = 7;
  p.planted = 2;
  const PlantedTable a = plant_table(p), b = plant_table(p);
  EXPECT_EQ(a.csv, b.csv);
  EXPECT_EQ(a.truth, "feature,planted,cohen_d\nf0,1,0.8\nf1,1,0.8\nf2,0,0\nf3,0,0\nf4,0,0\nf5,0,0\nf6,0,0\n");
  EXPECT_EQ(a.csv.substr(0, a.csv.find('\n')), "id,Dx,f0,f1,f2,f3,f4,f5,f6");
  p.seed = 2;
  EXPECT_NE(plant_table(p).csv, a.csv);
  p.effect = std::nan("");
  EXPECT_NE(test::error_of([&] { plant_table(p); }).find("--effect"), std::string::npos);
  p.effect = 1;
  p.planted = 8;
  EXPECT_NE(test::error_of([&] { p.validate(); }).find("0 <= planted <= features"), std::string::npos);
}
