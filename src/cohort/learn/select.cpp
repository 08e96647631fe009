#include "gcmap/cohort/learn/select.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "gcmap/cohort/learn/classify.hpp"
#include "gcmap/errors.hpp"

namespace gcmap::learn {

const char* selector_name(Selector s) {
  switch (s) {
    case Selector::None:
      return "none";
    case Selector::Forward:
      return "forward";
    case Selector::Cfs:
      return "cfs";
    case Selector::Vsurf:
      return "vsurf";
  }
  return "?";
}

Selector parse_selector(const std::string& s) {
  for (Selector m : {Selector::None, Selector::Forward, Selector::Cfs, Selector::Vsurf})
    if (s == selector_name(m)) return m;
  throw InvalidInputError("unknown feature selection '" + s + "' (none, forward, cfs, vsurf)");
}

namespace {

void check(const Eigen::MatrixXd& X, const Eigen::VectorXi& y) {
  if (X.rows() != y.size() || X.rows() < 3 || X.cols() == 0)
    throw InvalidInputError("feature selection: " + std::to_string(X.rows()) + "x" +
                            std::to_string(X.cols()) + " features for " + std::to_string(y.size()) +
                            " labels");
  if (!X.allFinite()) throw InvalidInputError("feature selection: the features hold a non-finite value");
  for (Eigen::Index i = 0; i < y.size(); ++i)
    if (y(i) != 0 && y(i) != 1)
      throw InvalidInputError("feature selection: label of row " + std::to_string(i) + " is not 0 or 1");
}

// Leave-one-out KNN balanced accuracy where the squared distance of (i, j) is D2(i, j) + (c(i) − c(j))² (c
// may be empty: D2 alone). `buf` is scratch.
double loo_bacc(const Eigen::MatrixXd& D2, const double* c, const Eigen::VectorXi& y, int k,
                std::vector<std::pair<double, int>>& buf) {
  const Eigen::Index n = y.size();
  k = std::min<int>(k, static_cast<int>(n) - 1);
  int tp = 0, tn = 0, np = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    buf.clear();
    for (Eigen::Index j = 0; j < n; ++j) {
      if (j == i) continue;
      double d = D2(i, j);
      if (c) d += (c[i] - c[j]) * (c[i] - c[j]);
      buf.emplace_back(d, static_cast<int>(j));
    }
    std::nth_element(buf.begin(), buf.begin() + (k - 1), buf.end());
    // Neighbours: the k smallest (pairs compare by distance, then index).
    int votes = 0;
    for (int t = 0; t < k; ++t) votes += y(buf[static_cast<size_t>(t)].second);
    const int pred = 2 * votes > k ? 1 : 0;
    if (y(i) == 1) {
      ++np;
      tp += pred;
    } else {
      tn += 1 - pred;
    }
  }
  const double nn = static_cast<double>(n - np);
  return 0.5 * (np ? tp / static_cast<double>(np) : 0.0) + 0.5 * (nn > 0 ? tn / nn : 0.0);
}

Eigen::MatrixXd standardized(const Eigen::MatrixXd& X) {
  return Standardizer::fit(X).apply(X);
}

}  // namespace

double loo_knn_balanced_accuracy(const Eigen::MatrixXd& D2, const Eigen::VectorXi& y, int k) {
  std::vector<std::pair<double, int>> buf;
  return loo_bacc(D2, nullptr, y, k, buf);
}

SelectionResult forward_selection(const Eigen::MatrixXd& X, const Eigen::VectorXi& y,
                                  const SelectionOptions& o) {
  check(X, y);
  if (o.knn_k < 1) throw InvalidInputError("forward selection: knn_k must be >= 1");
  const Eigen::MatrixXd Z = standardized(X);
  const Eigen::Index n = Z.rows(), p = Z.cols();
  const int steps = static_cast<int>(std::min<Eigen::Index>(std::max(1, o.max_features), p));
  Eigen::MatrixXd D2 = Eigen::MatrixXd::Zero(n, n);
  std::vector<char> used(static_cast<size_t>(p), 0);
  std::vector<std::pair<double, int>> buf;
  buf.reserve(static_cast<size_t>(n));
  SelectionResult r;
  for (int s = 0; s < steps; ++s) {
    double best = -1;
    Eigen::Index best_j = -1;
    for (Eigen::Index j = 0; j < p; ++j) {
      if (used[static_cast<size_t>(j)]) continue;
      const double v = loo_bacc(D2, Z.col(j).data(), y, o.knn_k, buf);
      if (v > best) best = v, best_j = j;
    }
    used[static_cast<size_t>(best_j)] = 1;
    r.order.push_back(static_cast<int>(best_j));
    r.criterion.push_back(best);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j)
        D2(i, j) += (Z(i, best_j) - Z(j, best_j)) * (Z(i, best_j) - Z(j, best_j));
  }
  const size_t keep =
      static_cast<size_t>(std::max_element(r.criterion.begin(), r.criterion.end()) - r.criterion.begin()) + 1;
  r.features.assign(r.order.begin(), r.order.begin() + static_cast<std::ptrdiff_t>(keep));
  return r;
}

SelectionResult cfs_selection(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const SelectionOptions& o) {
  check(X, y);
  const Eigen::Index n = X.rows(), p = X.cols();
  Eigen::MatrixXd Z = X.rowwise() - X.colwise().mean();
  Eigen::RowVectorXd norms = Z.colwise().norm();
  for (Eigen::Index j = 0; j < p; ++j)
    Z.col(j) = norms(j) > 1e-12 ? Eigen::VectorXd(Z.col(j) / norms(j)) : Eigen::VectorXd::Zero(n);
  Eigen::VectorXd yc = y.cast<double>();
  yc.array() -= yc.mean();
  yc /= std::max(1e-12, yc.norm());
  const Eigen::VectorXd rcy = (Z.transpose() * yc).cwiseAbs();
  const Eigen::MatrixXd R = (Z.transpose() * Z).cwiseAbs();
  std::vector<char> used(static_cast<size_t>(p), 0);
  double sum_cy = 0, sum_ff = 0, best_merit = -1;
  size_t best_size = 0;
  int since_best = 0;
  SelectionResult r;
  const int cap = std::max(1, o.max_features);
  std::vector<int> chosen;
  while (static_cast<int>(chosen.size()) < std::min<Eigen::Index>(cap, p) &&
         since_best < std::max(1, o.patience)) {
    double best = -1;
    Eigen::Index best_j = -1;
    double best_ff = 0;
    const double k = static_cast<double>(chosen.size() + 1);
    for (Eigen::Index j = 0; j < p; ++j) {
      if (used[static_cast<size_t>(j)]) continue;
      double ff = sum_ff;
      for (int g : chosen) ff += R(j, g);
      const double merit = (sum_cy + rcy(j)) / std::sqrt(k + 2.0 * ff);
      if (merit > best) best = merit, best_j = j, best_ff = ff;
    }
    used[static_cast<size_t>(best_j)] = 1;
    chosen.push_back(static_cast<int>(best_j));
    sum_cy += rcy(best_j);
    sum_ff = best_ff;
    r.order.push_back(static_cast<int>(best_j));
    r.criterion.push_back(best);
    if (best > best_merit + 1e-12) {
      best_merit = best;
      best_size = chosen.size();
      since_best = 0;
    } else {
      ++since_best;
    }
  }
  r.features.assign(chosen.begin(), chosen.begin() + static_cast<std::ptrdiff_t>(best_size));
  return r;
}

namespace {

struct Oob {
  double error;
  Eigen::VectorXd importance;
};

Oob forest(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const std::vector<int>& cols, int trees,
           std::uint64_t seed) {
  Eigen::MatrixXd S(X.rows(), static_cast<Eigen::Index>(cols.size()));
  for (size_t c = 0; c < cols.size(); ++c) S.col(static_cast<Eigen::Index>(c)) = X.col(cols[c]);
  ClassifierSpec spec;
  spec.method = Method::RandomForest;
  spec.trees = trees;
  spec.max_depth = 20;
  spec.standardize = false;
  TrainedClassifier m(S, y, spec, seed);
  return {m.oob_error(), m.importance()};
}

}  // namespace

SelectionResult vsurf_selection(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const SelectionOptions& o,
                                std::uint64_t seed) {
  check(X, y);
  const Eigen::Index p = X.cols();
  const int nf = std::max(2, o.forests);
  std::vector<int> all(static_cast<size_t>(p));
  std::iota(all.begin(), all.end(), 0);
  Eigen::MatrixXd imp(p, nf);
  for (int f = 0; f < nf; ++f) {
    Eigen::VectorXd v =
        forest(X, y, all, o.trees, seed * 1000003ULL + static_cast<std::uint64_t>(f)).importance;
    if (v.size() != p)
      throw SolverError("vsurf: the forest gave " + std::to_string(v.size()) + " importances for " +
                        std::to_string(p) + " features");
    imp.col(f) = v;
  }
  const Eigen::VectorXd mean = imp.rowwise().mean();
  const Eigen::VectorXd sd = ((imp.colwise() - mean).array().square().rowwise().sum() / (nf - 1)).sqrt();
  std::vector<int> rank = all;
  std::stable_sort(rank.begin(), rank.end(), [&](int a, int b) { return mean(a) > mean(b); });
  SelectionResult r;
  r.order = rank;
  for (int j : rank) r.criterion.push_back(mean(j));
  // Threshold: the noise level, the median spread of the lower half of the ranking.
  std::vector<double> low;
  for (size_t i = rank.size() / 2; i < rank.size(); ++i) low.push_back(sd(rank[i]));
  std::nth_element(low.begin(), low.begin() + static_cast<std::ptrdiff_t>(low.size() / 2), low.end());
  const double threshold = low.empty() ? 0.0 : low[low.size() / 2];
  std::vector<int> kept;
  for (int j : rank)
    if (mean(j) > threshold && static_cast<int>(kept.size()) < std::max(1, o.max_features)) kept.push_back(j);
  if (kept.empty()) kept.push_back(rank.front());
  // Interpretation: nested models of the first 1..m kept columns.
  std::vector<double> err;
  std::vector<int> prefix;
  for (size_t m = 0; m < kept.size(); ++m) {
    prefix.push_back(kept[m]);
    double e = 0;
    for (int f = 0; f < 2; ++f)
      e += forest(X, y, prefix, o.trees, seed * 7919ULL + 31ULL * m + static_cast<std::uint64_t>(f)).error;
    err.push_back(e / 2);
  }
  const size_t arg = static_cast<size_t>(std::min_element(err.begin(), err.end()) - err.begin());
  double spread =
      0;  // spread of the OOB error at the minimum: that of the two forests' mean, from the curve's noise
  for (size_t m = 1; m < err.size(); ++m) spread += std::abs(err[m] - err[m - 1]);
  const double mean_jump = err.size() > 1 ? spread / static_cast<double>(err.size() - 1) : 0.0;
  size_t interp = arg + 1;
  for (size_t m = 0; m <= arg; ++m)
    if (err[m] <= err[arg] + mean_jump) {
      interp = m + 1;
      break;
    }
  // Prediction: add columns in order when they lower the OOB error by more than the mean jump.
  std::vector<int> model{kept[0]};
  double cur = err[0];
  for (size_t m = 1; m < interp; ++m) {
    std::vector<int> trial = model;
    trial.push_back(kept[m]);
    const double e = forest(X, y, trial, o.trees, seed * 104729ULL + m).error;
    if (e < cur - mean_jump) {
      model = trial;
      cur = e;
    }
  }
  r.features = model;
  return r;
}

SelectionResult select_features(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const SelectionOptions& o,
                                std::uint64_t seed) {
  switch (o.method) {
    case Selector::Forward:
      return forward_selection(X, y, o);
    case Selector::Cfs:
      return cfs_selection(X, y, o);
    case Selector::Vsurf:
      return vsurf_selection(X, y, o, seed);
    case Selector::None:
      break;
  }
  SelectionResult r;
  r.features.resize(static_cast<size_t>(X.cols()));
  std::iota(r.features.begin(), r.features.end(), 0);
  r.order = r.features;
  r.criterion.assign(r.features.size(), 0.0);
  return r;
}

}  // namespace gcmap::learn
