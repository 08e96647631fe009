#pragma once
// Honest validation of cohort classifiers (dissertation §5.4.3, Tables 5.1–5.5): stratified k-fold cross-validation
// repeated over seeds, hyper-parameters chosen by a grid search inside each training fold, feature selection inside
// each training fold (nested) or once on all rows (the dissertation's protocol, for comparison), balanced accuracy,
// sensitivity, specificity, AUC with a 95% interval (DeLong), ROC curves and a label-permutation test.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "gcmap/cohort/learn/classify.hpp"
#include "gcmap/cohort/learn/select.hpp"

namespace gcmap::learn {

/// Fold index (0..k−1) of each row: each class is shuffled with `seed` and dealt round-robin, so every fold holds
/// ⌊n_c/k⌋ or ⌈n_c/k⌉ rows of class c. Throws InvalidInputError when k < 2 or a class has fewer than k rows.
std::vector<int> stratified_folds(const Eigen::VectorXi& y, int k, std::uint64_t seed);

struct Metrics {
  int n = 0;
  double accuracy = 0, balanced_accuracy = 0, sensitivity = 0, specificity = 0;
  double auc = 0, auc_lo = 0, auc_hi = 0;  ///< AUC and its 95% interval (DeLong variance, normal, clipped to [0, 1])
};
/// Class 1 is the positive class. `scores`: larger means more likely class 1.
Metrics evaluate(const Eigen::VectorXi& y, const Eigen::VectorXi& predicted, const Eigen::VectorXd& scores);

struct RocCurve {
  std::vector<double> fpr, tpr;  ///< from (0, 0) to (1, 1), one point per distinct score
};
RocCurve roc_curve(const Eigen::VectorXi& y, const Eigen::VectorXd& scores);

struct CvOptions {
  int folds = 10;
  int repeats = 1;  ///< fold assignments drawn with seeds seed, seed+1, ...
  std::uint64_t seed = 1;
  SelectionOptions selection;
  bool nested_selection = true;  ///< false: select once on all rows, then cross-validate (leaks the test rows)
  /// Candidates searched by an inner stratified CV on each training fold (best inner balanced accuracy, ties: first);
  /// empty: the given spec is used as it is.
  std::vector<ClassifierSpec> grid;
  int inner_folds = 5;
  int curve_max = 0;  ///< > 0: also the balanced accuracy of the first 1..curve_max selected features (Fig. 5.3)
  int threads = 1;    ///< outer folds run in this many threads
};

struct FoldRecord {
  int repeat = 0, fold = 0;
  std::vector<int> features;  ///< columns used in this fold
  ClassifierSpec chosen;      ///< the grid search's choice
};

struct CvResult {
  Metrics pooled;                  ///< over the out-of-fold predictions of every repeat together
  Metrics mean, sd;                ///< across repeats
  std::vector<Metrics> per_repeat;
  Eigen::MatrixXd scores;          ///< n × repeats, out-of-fold scores
  Eigen::MatrixXi predicted;       ///< n × repeats
  RocCurve roc;                    ///< of the pooled out-of-fold scores
  std::vector<FoldRecord> folds;
  std::vector<double> curve;       ///< balanced accuracy for 1..curve_max features, pooled over repeats
  Eigen::VectorXi selected_count;  ///< per column: in how many (repeat, fold) training sets it was selected
};

/// Cross-validates `spec` (or the grid) on X (n×p finite) and y (n labels in {0, 1}). Throws InvalidInputError.
CvResult cross_validate(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const ClassifierSpec& spec,
                        const CvOptions& options);

struct PermutationResult {
  int rounds = 0;
  double balanced_accuracy = 0, auc = 0;  ///< observed (pooled over options.repeats)
  double p_balanced_accuracy = 1, p_auc = 1;  ///< (1 + #{null ≥ observed}) / (1 + rounds)
  std::vector<double> null_balanced_accuracy, null_auc;
};
/// The whole protocol of cross_validate (selection and grid search included) rerun on `rounds` label shuffles.
PermutationResult permutation_test(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const ClassifierSpec& spec,
                                   const CvOptions& options, int rounds, std::uint64_t seed = 7);

/// A small grid for a method: KNN k ∈ {1, 3, 5, 7, 9} × {Euclidean, cosine}; SVM C ∈ {0.1, 1, 10} (× γ ∈ {0.1, 1,
/// 10}/p for RBF and polynomial, degree 2 and 3 for polynomial); RF trees ∈ {100, 300} × depth ∈ {3, 10}.
std::vector<ClassifierSpec> default_grid(Method m);

}  // namespace gcmap::learn
