#pragma once
// Feature selection for cohort classification (dissertation §5.4.3, Table 5.2): forward sequential selection
// (a wrapper around k-nearest neighbours), correlation-based feature selection (CFS) and a VSURF-like
// random-forest importance thresholding. Each runs on the rows it is given only: cross-validation calls it
// inside each training fold (nested) or once on all rows (the dissertation's protocol, which leaks the test
// rows into the selection).
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace gcmap::learn {

enum class Selector { None, Forward, Cfs, Vsurf };
const char* selector_name(Selector s);
/// "none", "forward", "cfs", "vsurf". Throws InvalidInputError.
Selector parse_selector(const std::string& s);

struct SelectionOptions {
  Selector method = Selector::None;
  int max_features =
      20;            ///< forward: steps taken (the best prefix is kept); cfs and vsurf: cap on the result
  int knn_k = 5;     ///< forward: the wrapped classifier, leave-one-out KNN (Euclidean, standardised rows)
  int patience = 5;  ///< cfs: stop after this many additions that do not raise the merit (Weka's best-first)
  int forests = 10;  ///< vsurf: forests grown for the importance mean and spread
  int trees = 100;   ///< vsurf: trees per forest
};

struct SelectionResult {
  std::vector<int> features;  ///< selected columns, in the order they were chosen
  std::vector<int>
      order;  ///< every column visited in order (forward: all steps; cfs: additions; vsurf: ranking)
  std::vector<double>
      criterion;  ///< per entry of `order`: forward LOO balanced accuracy, cfs merit, vsurf importance
};

/// Dispatches on options.method (None: every column). X: n×p finite, y: n labels in {0, 1}. Throws
/// InvalidInputError.
SelectionResult select_features(const Eigen::MatrixXd& X, const Eigen::VectorXi& y,
                                const SelectionOptions& options, std::uint64_t seed = 1);

/// Forward sequential selection: at each step the column whose addition gives the best leave-one-out KNN
/// balanced accuracy (ties: lower column); `max_features` steps; the kept subset is the shortest prefix
/// reaching the best value.
SelectionResult forward_selection(const Eigen::MatrixXd& X, const Eigen::VectorXi& y,
                                  const SelectionOptions& options);

/// CFS (Hall 1999) with Pearson correlations: merit(S) = k·mean|r(f, y)| / sqrt(k + k(k−1)·mean|r(f, g)|),
/// grown greedily; stops after `patience` non-improving additions and keeps the best subset seen.
SelectionResult cfs_selection(const Eigen::MatrixXd& X, const Eigen::VectorXi& y,
                              const SelectionOptions& options);

/// VSURF-like (Genuer et al. 2010): `forests` random forests give each column's importance mean and spread;
/// the columns ranked by mean importance are kept while their mean exceeds the threshold (the median spread
/// of the lower half of the ranking, the noise level); interpretation step: among the nested models of the
/// first 1..m kept columns (OOB error averaged over two forests each), the smallest whose OOB error is within
/// the curve's mean step of the minimum; prediction step: columns added in order only when they lower the OOB
/// error by more than that mean step.
SelectionResult vsurf_selection(const Eigen::MatrixXd& X, const Eigen::VectorXi& y,
                                const SelectionOptions& options, std::uint64_t seed = 1);

/// Leave-one-out KNN balanced accuracy from a squared-distance matrix (n×n); the wrapper's criterion.
double loo_knn_balanced_accuracy(const Eigen::MatrixXd& D2, const Eigen::VectorXi& y, int k);

}  // namespace gcmap::learn
