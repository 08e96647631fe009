#pragma once
// The classification experiment of `gcmap cohort classify` (issue 10; issue 26 item 1: every pipeline once,
// in the library): features from a cohort store or a subject table, then every classifier × fold count ×
// selector × protocol cross-validated, with a permutation test when asked (or by default on small cohorts).
// The report (classify.json, classify.csv, the ROC and curve charts, the predictions CSV) is written from the
// result by classification_report.hpp; the command line only parses options, draws the template pictures and
// writes.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "gcmap/cohort/cohort_store.hpp"
#include "gcmap/cohort/learn/classify.hpp"
#include "gcmap/cohort/learn/features.hpp"
#include "gcmap/cohort/learn/select.hpp"
#include "gcmap/cohort/learn/validate.hpp"
#include "gcmap/mesh/labels.hpp"

namespace gcmap::learn {

/// Documented maxima (docs/cohort-learn.md): each bounds one factor of the work; kMaxClassificationFits
/// bounds their product (models fitted in one run).
constexpr int kMaxClassificationFolds = 1000, kMaxClassificationRepeats = 1000,
              kMaxClassificationPermutations = 100000;
constexpr double kMaxClassificationFits = 2e7;
/// Without an explicit permutation count: a permutation test of kAutoPermutations rounds when the cohort has
/// at most kAutoPermutationSubjects subjects (its p-value is exact for any n; the t interval only
/// approximate).
constexpr int kAutoPermutations = 100, kAutoPermutationSubjects = 100;

/// What `gcmap cohort classify` runs; each field is the option of the same name (docs/cohort-learn.md). The
/// error messages name the command-line options, since that is where a user meets them.
struct ClassificationOptions {
  std::string store;       ///< a cohort store (cohort.h5) ...
  std::string table;       ///< ... or a CSV of one row per subject (exactly one of the two)
  std::string covariates;  ///< CSV joined on the id holding the group column (table only)
  std::string group_column = "Dx";
  GroupNames groups;                      ///< further spellings of the two classes
  std::string features = "type2-signed";  ///< store features: type1, type2, type2-signed or means
  std::vector<std::string> attributes = {"thickness"};
  int smooth = 0;  ///< type 1: rounds of one-ring smoothing
  std::vector<Method> methods = {Method::SvmLinear, Method::SvmRbf, Method::RandomForest};
  std::vector<int> folds = {10};  ///< fold counts; the last one draws the ROC
  int repeats = 1;
  std::vector<Selector> selectors = {Selector::None};
  int max_features = 20;
  std::string protocol = "both";  ///< nested, all-subjects or both
  int knn_k = 5;                  ///< KNN neighbours without the grid
  bool grid = false;              ///< grid search inside each training fold
  int permutations = -1;          ///< rounds; −1: kAutoPermutations on small cohorts, else 0
  int curve = 0;                  ///< > 0: accuracy for the first 1..curve selected features
  int threads = 2;                ///< results do not depend on it
  std::uint64_t seed = 1;

  /// Every check that needs no data: one source, the lists non-empty, the names known, each count in its
  /// documented range. Throws InvalidInputError naming the option ("cohort classify: --knn-k 0 is outside
  /// ...").
  void validate() const;
};

/// One cell of the grid: a classifier, a fold count, a selector and a protocol.
struct ClassificationRow {
  std::string features;  ///< the feature kind ("table" for a subject table)
  Method method = Method::Knn;
  Selector selector = Selector::None;
  int folds = 0, repeats = 0;
  /// "cv" (nothing but the standardisation fitted inside the training folds), "nested" (a reference, a
  /// selection or a grid search fitted there too) or "all-subjects" (selection on every subject first:
  /// leaky).
  std::string protocol;
  std::string
      fitted_inside;  ///< what nested fitted inside each training fold, in words; "" standardisation only
  CvResult cv;
  double mean_selected = 0;  ///< features used, mean over the (repeat, fold) training sets
  std::string chosen;        ///< the grid search's most frequent choice (describe())
  std::optional<PermutationResult> permutation;
  /// Nested selection only: features by the number of (repeat, fold) training sets that selected them, most
  /// often first, at most 30.
  std::vector<std::pair<std::string, int>> selected_most_often;
  /// Store, nested selection, the first classifier: the regions (or vertices) chosen, as classes for a
  /// picture on the template (selection_classes).
  std::optional<Labels> selection_map;
  std::vector<int> fold_of_subject;  ///< repeat 0's fold of each subject (the predictions table)
  std::string selected_picture;      ///< set by the caller once it drew selection_map ("" none)
};

struct ClassificationResult {
  ClassificationOptions options;  ///< as run (permutations resolved below)
  std::string source;             ///< the store or the table read
  std::string feature_kind;       ///< options.features, or "table"
  int subjects = 0, feature_count = 0, patients = 0;
  int permutations = 0;                 ///< rounds actually run per row
  bool fold_reference = false;          ///< Type 2 reference recomputed from each training fold's controls
  std::vector<std::string> ids;         ///< per subject row
  Eigen::VectorXi y;                    ///< 0 control, 1 patient
  std::optional<CohortStore> cohort;    ///< a store's cohort (its template draws selection_map)
  std::vector<ClassificationRow> rows;  ///< in the order run: selector, protocol, method, folds
  double seconds = 0;                   ///< reading and cross-validation
};

/// Reads the store or table of `options` (validate() first), builds the features and cross-validates every
/// row of the grid. `on_row`, when given, sees each row as soon as it is done (progress). Throws
/// InvalidInputError (options; a fold count above the smaller group; KNN k above a fold's training rows; a
/// run of more than kMaxClassificationFits models) and IoError (the inputs), before any row runs.
ClassificationResult run_classification(const ClassificationOptions& options,
                                        const std::function<void(const ClassificationRow&)>& on_row = {});

/// The regions (type 2 and regional means: "region:attribute") or vertices (type 1: "attribute@vertex") a
/// nested selection chose, as per-vertex classes of c's template by the share of the `folds` training sets
/// that chose any of their features: 2 in at least half, 1 in fewer, 0 never. `names`: the feature names of
/// the columns counted in `selected_count`.
Labels selection_classes(const CohortStore& c, const std::vector<std::string>& names,
                         const Eigen::VectorXi& selected_count, int folds);

}  // namespace gcmap::learn
