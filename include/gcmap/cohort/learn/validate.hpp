#pragma once
// Honest validation of cohort classifiers (dissertation §5.4.3, Tables 5.1–5.5): stratified k-fold
// cross-validation repeated over seeds, hyper-parameters chosen by a grid search inside each training fold,
// feature selection inside each training fold (nested) or once on all rows (the dissertation's protocol, for
// comparison), balanced accuracy, sensitivity, specificity, AUC with a 95% interval valid for
// cross-validation (the corrected resampled t of Nadeau & Bengio 2003 over the test folds of repeated CV),
// ROC curves and a label-permutation test.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "gcmap/cohort/learn/classify.hpp"
#include "gcmap/cohort/learn/select.hpp"

namespace gcmap::learn {

/// Fold index (0..k−1) of each row: each class is shuffled with `seed` and dealt round-robin, so every fold
/// holds ⌊n_c/k⌋ or ⌈n_c/k⌉ rows of class c. Throws InvalidInputError when k < 2 or a class has fewer than k
/// rows.
std::vector<int> stratified_folds(const Eigen::VectorXi& y, int k, std::uint64_t seed);

struct Metrics {
  int n = 0;
  double accuracy = 0, balanced_accuracy = 0, sensitivity = 0, specificity = 0;
  double auc = 0;
  /// 95% intervals. From evaluate(): NaN (one set of scores gives none that is valid for cross-validation).
  /// From cross_validate(): the corrected resampled t interval over the J = repeats × folds test folds (see
  /// CvResult).
  double auc_lo = std::nan(""), auc_hi = std::nan("");
  double balanced_accuracy_lo = std::nan(""), balanced_accuracy_hi = std::nan("");
};
/// Class 1 is the positive class. `scores`: larger means more likely class 1.
Metrics evaluate(const Eigen::VectorXi& y, const Eigen::VectorXi& predicted, const Eigen::VectorXd& scores);

/// The corrected resampled t interval (Nadeau & Bengio 2003; Bouckaert & Frank 2004 for repeated k-fold) of
/// the mean of `values` (one per train/test split): mean ± t_{J−1, 1−α/2} · sqrt((1/J + n_test/n_train) ·
/// s²), clipped to [lo, hi]. The correction term n_test/n_train accounts for the overlap of the training
/// sets, which makes the naive 1/J variance far too small. Returns {NaN, NaN} for fewer than two values.
std::pair<double, double> corrected_t_interval(const std::vector<double>& values, double test_over_train,
                                               double level = 0.95, double lo = 0.0, double hi = 1.0);
/// Student t quantile (two-sided level, e.g. 0.95 → t_{0.975}) for `df` degrees of freedom.
double student_t_quantile(double level, int df);

struct RocCurve {
  std::vector<double> fpr, tpr;  ///< from (0, 0) to (1, 1), one point per distinct score
};
RocCurve roc_curve(const Eigen::VectorXi& y, const Eigen::VectorXd& scores);

/// Features recomputed from each training set: given its rows and their labels (the labels of no other row),
/// the n×p matrix of every row, e.g. Type 2 distances from the training controls' mean (features.hpp). The
/// columns must match those of the X given to cross_validate.
using FoldFeatures =
    std::function<Eigen::MatrixXd(const std::vector<int>& train_rows, const Eigen::VectorXi& train_labels)>;

struct CvOptions {
  int folds = 10;
  int repeats = 1;  ///< fold assignments drawn with seeds seed, seed+1, ...
  std::uint64_t seed = 1;
  SelectionOptions selection;
  bool nested_selection =
      true;  ///< false: select once on all rows, then cross-validate (leaks the test rows)
  /// Candidates searched by an inner stratified CV on each training fold (best inner balanced accuracy, ties:
  /// first); empty: the given spec is used as it is.
  std::vector<ClassifierSpec> grid;
  int inner_folds = 5;
  int curve_max =
      0;  ///< > 0: also the balanced accuracy of the first 1..curve_max selected features (Fig. 5.3)
  int threads = 1;  ///< outer folds run in this many threads; results do not depend on it
  /// Nested protocol only: the features of each outer fold from its training rows (the all-subjects protocol
  /// and the inner grid search use X, resp. the outer fold's matrix). Empty: X throughout.
  FoldFeatures fold_features;
};

struct FoldRecord {
  int repeat = 0, fold = 0;
  std::vector<int> features;  ///< columns used in this fold
  ClassifierSpec chosen;      ///< the grid search's choice
  int n_train = 0, n_test = 0;
  double auc = std::nan(""), balanced_accuracy = std::nan("");  ///< on this fold's test rows
};

struct CvResult {
  /// Over the out-of-fold predictions of every repeat together; its intervals are the corrected resampled t
  /// intervals of the mean test-fold AUC and balanced accuracy (fold_auc_mean, fold_balanced_accuracy_mean).
  Metrics pooled;
  double fold_auc_mean = std::nan(""),
         fold_balanced_accuracy_mean = std::nan("");  ///< mean over the J test folds
  Metrics mean, sd;                                   ///< across repeats
  std::vector<Metrics> per_repeat;
  Eigen::MatrixXd scores;     ///< n × repeats, out-of-fold scores
  Eigen::MatrixXi predicted;  ///< n × repeats
  RocCurve roc;               ///< of the pooled out-of-fold scores
  std::vector<FoldRecord> folds;
  std::vector<double> curve;       ///< balanced accuracy for 1..curve_max features, pooled over repeats
  Eigen::VectorXi selected_count;  ///< per column: in how many (repeat, fold) training sets it was selected
};

/// Cross-validates `spec` (or the grid) on X (n×p finite) and y (n labels in {0, 1}). Throws
/// InvalidInputError.
CvResult cross_validate(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const ClassifierSpec& spec,
                        const CvOptions& options);

struct PermutationResult {
  int rounds = 0;
  double balanced_accuracy = 0,
         auc =
             0;  ///< observed: the pooled values of the run given (or of cross_validate(X, y, spec, options))
  double p_balanced_accuracy = 1, p_auc = 1;  ///< (1 + #{null ≥ observed}) / (1 + rounds)
  std::vector<double> null_balanced_accuracy, null_auc;
};
/// The whole protocol of cross_validate (features per fold, selection and grid search included, the same
/// repeats and fold seeds) rerun on `rounds` label shuffles. `observed`: the run being tested (its pooled
/// values are the observed ones, so the p-value is about the numbers reported); null: cross_validate(X, y,
/// spec, options).
PermutationResult permutation_test(const Eigen::MatrixXd& X, const Eigen::VectorXi& y,
                                   const ClassifierSpec& spec, const CvOptions& options, int rounds,
                                   std::uint64_t seed = 7, const CvResult* observed = nullptr);

/// A small grid for a method: KNN k ∈ {1, 3, 5, 7, 9} × {Euclidean, cosine}; SVM C ∈ {0.1, 1, 10} (× γ ∈
/// {0.1, 1, 10}/p for RBF and polynomial, degree 2 and 3 for polynomial); RF trees ∈ {100, 300} × depth ∈ {3,
/// 10}.
std::vector<ClassifierSpec> default_grid(Method m);

}  // namespace gcmap::learn
