#include "gcmap/cohort/learn/validate.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numeric>
#include <random>
#include <thread>
#include <tuple>

#include "gcmap/errors.hpp"

namespace gcmap::learn {

std::vector<int> stratified_folds(const Eigen::VectorXi& y, int k, std::uint64_t seed) {
  if (k < 2) throw InvalidInputError("cross-validation: " + std::to_string(k) + " folds (need >= 2)");
  std::vector<int> idx[2];
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    if (y(i) != 0 && y(i) != 1)
      throw InvalidInputError("cross-validation: label of row " + std::to_string(i) + " is not 0 or 1");
    idx[y(i)].push_back(static_cast<int>(i));
  }
  for (int c = 0; c < 2; ++c)
    if (static_cast<int>(idx[c].size()) < k)
      throw InvalidInputError("cross-validation: class " + std::to_string(c) + " has " +
                              std::to_string(idx[c].size()) + " rows, fewer than the " + std::to_string(k) +
                              " folds");
  std::mt19937_64 rng(seed);
  std::vector<int> fold(static_cast<size_t>(y.size()), 0);
  int next = 0;  // continue the round-robin across classes so fold sizes stay balanced
  for (int c = 0; c < 2; ++c) {
    std::shuffle(idx[c].begin(), idx[c].end(), rng);
    for (int i : idx[c]) fold[static_cast<size_t>(i)] = next++ % k;
  }
  return fold;
}

namespace {

// AUC as the Mann-Whitney statistic (ties count one half).
double auc_of(const Eigen::VectorXi& y, const Eigen::VectorXd& s) {
  std::vector<double> pos, neg;
  for (Eigen::Index i = 0; i < y.size(); ++i) (y(i) == 1 ? pos : neg).push_back(s(i));
  if (pos.empty() || neg.empty()) return std::nan("");
  std::sort(neg.begin(), neg.end());
  double sum = 0;
  for (double p : pos) {
    const auto lo = std::lower_bound(neg.begin(), neg.end(), p),
               hi = std::upper_bound(neg.begin(), neg.end(), p);
    sum += static_cast<double>(lo - neg.begin()) + 0.5 * static_cast<double>(hi - lo);
  }
  return sum / (static_cast<double>(pos.size()) * static_cast<double>(neg.size()));
}

// Regularised incomplete beta I_x(a, b) by its continued fraction (modified Lentz).
double incomplete_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  if (x > (a + 1) / (a + b + 2)) return 1 - incomplete_beta(b, a, 1 - x);
  const double front =
      std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x)) /
      a;
  const double tiny = 1e-300;
  double f = 1, c = 1, d = 0;
  for (int i = 0; i <= 400; ++i) {
    const int m = i / 2;
    double num;
    if (i == 0)
      num = 1;
    else if (i % 2 == 0)
      num = (m * (b - m) * x) / ((a + 2 * m - 1) * (a + 2 * m));
    else
      num = -((a + m) * (a + b + m) * x) / ((a + 2 * m) * (a + 2 * m + 1));
    d = 1 + num * d;
    d = std::abs(d) < tiny ? tiny : d;
    d = 1 / d;
    c = 1 + num / c;
    c = std::abs(c) < tiny ? tiny : c;
    const double cd = c * d;
    f *= cd;
    if (std::abs(1 - cd) < 1e-14) break;
  }
  return front * (f - 1);
}

// P(T <= t) for Student's t with df degrees of freedom.
double student_t_cdf(double t, double df) {
  const double x = df / (df + t * t);
  const double tail = 0.5 * incomplete_beta(df / 2, 0.5, x);
  return t >= 0 ? 1 - tail : tail;
}

}  // namespace

Metrics evaluate(const Eigen::VectorXi& y, const Eigen::VectorXi& pred, const Eigen::VectorXd& scores) {
  if (y.size() != pred.size() || y.size() != scores.size())
    throw InvalidInputError("evaluate: label, prediction and score counts differ");
  Metrics m;
  m.n = static_cast<int>(y.size());
  int tp = 0, tn = 0, p = 0, correct = 0;
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    correct += y(i) == pred(i);
    if (y(i) == 1) {
      ++p;
      tp += pred(i) == 1;
    } else {
      tn += pred(i) == 0;
    }
  }
  const int nneg = m.n - p;
  m.accuracy = m.n ? correct / static_cast<double>(m.n) : 0;
  m.sensitivity = p ? tp / static_cast<double>(p) : 0;
  m.specificity = nneg ? tn / static_cast<double>(nneg) : 0;
  m.balanced_accuracy = 0.5 * (m.sensitivity + m.specificity);
  m.auc = auc_of(y, scores);
  if (std::isnan(m.auc)) m.auc = 0.5;
  return m;
}

double student_t_quantile(double level, int df) {
  if (df < 1 || !(level > 0 && level < 1))
    throw InvalidInputError("t quantile: needs df >= 1 and a level in (0, 1)");
  const double target = 0.5 + level / 2;
  double lo = 0, hi = 1;
  while (student_t_cdf(hi, df) < target) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-12; ++i) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, df) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::pair<double, double> corrected_t_interval(const std::vector<double>& values, double test_over_train,
                                               double level, double lo, double hi) {
  std::vector<double> v;
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x);
  const double nan = std::nan("");
  if (v.size() < 2) return {nan, nan};
  const double J = static_cast<double>(v.size());
  double mean = 0, ss = 0;
  for (double x : v) mean += x / J;
  for (double x : v) ss += (x - mean) * (x - mean);
  const double var = ss / (J - 1);
  const double h =
      student_t_quantile(level, static_cast<int>(v.size()) - 1) * std::sqrt((1 / J + test_over_train) * var);
  return {std::max(lo, mean - h), std::min(hi, mean + h)};
}

RocCurve roc_curve(const Eigen::VectorXi& y, const Eigen::VectorXd& s) {
  std::vector<int> order(static_cast<size_t>(y.size()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return s(a) > s(b); });
  const double P = static_cast<double>(y.sum()), N = static_cast<double>(y.size()) - P;
  RocCurve r{{0.0}, {0.0}};
  double tp = 0, fp = 0;
  for (size_t i = 0; i < order.size(); ++i) {
    (y(order[i]) == 1 ? tp : fp) += 1;
    if (i + 1 == order.size() || s(order[i + 1]) != s(order[i])) {
      r.fpr.push_back(N > 0 ? fp / N : 0);
      r.tpr.push_back(P > 0 ? tp / P : 0);
    }
  }
  return r;
}

std::vector<ClassifierSpec> default_grid(Method m) {
  std::vector<ClassifierSpec> g;
  ClassifierSpec s;
  s.method = m;
  switch (m) {
    case Method::Knn:
      for (bool cosine : {false, true})
        for (int k : {1, 3, 5, 7, 9}) {
          s.k = k;
          s.cosine = cosine;
          g.push_back(s);
        }
      break;
    case Method::SvmLinear:
      for (double C : {0.1, 1.0, 10.0}) {
        s.C = C;
        g.push_back(s);
      }
      break;
    case Method::SvmRbf:
    case Method::SvmPoly:
      for (int degree : m == Method::SvmPoly ? std::vector<int>{2, 3} : std::vector<int>{3})
        for (double C : {0.1, 1.0, 10.0})
          for (double gs : {0.1, 1.0, 10.0}) {
            s.C = C;
            s.gamma = -gs;  // negative: a multiple of 1/p, resolved when the feature count is known
            s.degree = degree;
            g.push_back(s);
          }
      break;
    case Method::RandomForest:
      for (int trees : {100, 300})
        for (int depth : {3, 10}) {
          s.trees = trees;
          s.max_depth = depth;
          g.push_back(s);
        }
      break;
  }
  return g;
}

namespace {

Eigen::MatrixXd rows_cols(const Eigen::MatrixXd& X, const std::vector<int>& rows,
                          const std::vector<int>& cols) {
  Eigen::MatrixXd S(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(cols.size()));
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t j = 0; j < cols.size(); ++j)
      S(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = X(rows[i], cols[j]);
  return S;
}

Eigen::VectorXi take(const Eigen::VectorXi& y, const std::vector<int>& rows) {
  Eigen::VectorXi s(static_cast<Eigen::Index>(rows.size()));
  for (size_t i = 0; i < rows.size(); ++i) s(static_cast<Eigen::Index>(i)) = y(rows[i]);
  return s;
}

ClassifierSpec resolve(ClassifierSpec s, Eigen::Index p) {
  if (s.gamma < 0) s.gamma = -s.gamma / static_cast<double>(p);
  return s;
}

// Best candidate by inner stratified CV balanced accuracy on (X, y).
ClassifierSpec grid_search(const Eigen::MatrixXd& X, const Eigen::VectorXi& y,
                           const std::vector<ClassifierSpec>& grid, int inner_folds, std::uint64_t seed) {
  const int n1 = y.sum(), n0 = static_cast<int>(y.size()) - n1;
  const int k = std::min({inner_folds, n0, n1});
  if (k < 2) return resolve(grid.front(), X.cols());
  const std::vector<int> fold = stratified_folds(y, k, seed);
  double best = -1;
  ClassifierSpec chosen = resolve(grid.front(), X.cols());
  std::vector<int> all(static_cast<size_t>(X.cols()));
  std::iota(all.begin(), all.end(), 0);
  for (const ClassifierSpec& cand : grid) {
    const ClassifierSpec s = resolve(cand, X.cols());
    Eigen::VectorXi pred(y.size());
    bool ok = true;
    for (int f = 0; f < k && ok; ++f) {
      std::vector<int> tr, te;
      for (Eigen::Index i = 0; i < y.size(); ++i)
        (fold[static_cast<size_t>(i)] == f ? te : tr).push_back(static_cast<int>(i));
      if (s.method == Method::Knn && s.k > static_cast<int>(tr.size())) {
        ok = false;
        break;
      }
      TrainedClassifier m(rows_cols(X, tr, all), take(y, tr), s, seed + static_cast<std::uint64_t>(f));
      const Prediction p = m.predict(rows_cols(X, te, all));
      for (size_t i = 0; i < te.size(); ++i) pred(te[i]) = p.labels(static_cast<Eigen::Index>(i));
    }
    if (!ok) continue;
    const Metrics mt = evaluate(y, pred, pred.cast<double>());
    if (mt.balanced_accuracy > best + 1e-12) {
      best = mt.balanced_accuracy;
      chosen = s;
    }
  }
  return chosen;
}

// The corrected resampled t intervals of the test-fold AUC and balanced accuracy, into m; the means into
// *auc, *bacc.
void fold_intervals(const std::vector<FoldRecord>& folds, Metrics& m, double* auc, double* bacc) {
  std::vector<double> a, b;
  double ratio = 0;
  for (const FoldRecord& f : folds) {
    a.push_back(f.auc);
    b.push_back(f.balanced_accuracy);
    ratio += static_cast<double>(f.n_test) / std::max(1, f.n_train) / static_cast<double>(folds.size());
  }
  std::tie(m.auc_lo, m.auc_hi) = corrected_t_interval(a, ratio);
  std::tie(m.balanced_accuracy_lo, m.balanced_accuracy_hi) = corrected_t_interval(b, ratio);
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    int k = 0;
    for (double x : v)
      if (std::isfinite(x)) s += x, ++k;
    return k ? s / k : std::nan("");
  };
  if (auc) *auc = mean(a);
  if (bacc) *bacc = mean(b);
}

struct FoldOutput {
  FoldRecord record;
  std::vector<int> test;
  Prediction prediction;
  std::vector<Eigen::VectorXi> curve_pred;  // per prefix length
};

}  // namespace

CvResult cross_validate(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const ClassifierSpec& spec,
                        const CvOptions& o) {
  if (X.rows() != y.size() || X.rows() == 0 || X.cols() == 0)
    throw InvalidInputError("cross-validation: " + std::to_string(X.rows()) + "x" + std::to_string(X.cols()) +
                            " features for " + std::to_string(y.size()) + " labels");
  if (!X.allFinite()) throw InvalidInputError("cross-validation: the features hold a non-finite value");
  if (o.repeats < 1) throw InvalidInputError("cross-validation: repeats must be >= 1");
  const Eigen::Index n = X.rows();
  CvResult res;
  res.scores.resize(n, o.repeats);
  res.predicted.resize(n, o.repeats);
  res.selected_count = Eigen::VectorXi::Zero(X.cols());
  const int curve_max = std::max(0, o.curve_max);
  std::vector<std::vector<int>> curve_correct;  // unused placeholder for clarity
  Eigen::MatrixXi curve_pred = Eigen::MatrixXi::Zero(n * o.repeats, std::max(1, curve_max));
  std::vector<int> curve_valid(static_cast<size_t>(std::max(1, curve_max)), 1);

  // The dissertation's protocol: one selection on every row.
  SelectionResult global;
  if (!o.nested_selection) global = select_features(X, y, o.selection, o.seed);

  std::vector<int> all_rows(static_cast<size_t>(n));
  std::iota(all_rows.begin(), all_rows.end(), 0);
  for (int rep = 0; rep < o.repeats; ++rep) {
    const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(rep);
    const std::vector<int> fold = stratified_folds(y, o.folds, seed);
    std::vector<FoldOutput> outs(static_cast<size_t>(o.folds));
    auto run_fold = [&](int f) {
      FoldOutput& out = outs[static_cast<size_t>(f)];
      std::vector<int> tr;
      for (Eigen::Index i = 0; i < n; ++i)
        (fold[static_cast<size_t>(i)] == f ? out.test : tr).push_back(static_cast<int>(i));
      std::vector<int> all_cols(static_cast<size_t>(X.cols()));
      std::iota(all_cols.begin(), all_cols.end(), 0);
      const Eigen::VectorXi ytr = take(y, tr);
      Eigen::MatrixXd Xfold;
      if (o.nested_selection && o.fold_features) {
        Xfold = o.fold_features(tr, ytr);
        if (Xfold.rows() != n || Xfold.cols() != X.cols() || !Xfold.allFinite())
          throw InvalidInputError("cross-validation: the features of fold " + std::to_string(f) + " are " +
                                  std::to_string(Xfold.rows()) + "x" + std::to_string(Xfold.cols()) +
                                  (Xfold.allFinite() ? "" : " with a non-finite value") + ", expected " +
                                  std::to_string(n) + "x" + std::to_string(X.cols()));
      }
      const Eigen::MatrixXd& XF = Xfold.size() ? Xfold : X;
      const Eigen::MatrixXd Xtr_all = rows_cols(XF, tr, all_cols);
      const SelectionResult sel =
          o.nested_selection
              ? select_features(Xtr_all, ytr, o.selection, seed * 131ULL + static_cast<std::uint64_t>(f))
              : global;
      out.record.repeat = rep;
      out.record.fold = f;
      out.record.features = sel.features;
      const Eigen::MatrixXd Xtr = rows_cols(XF, tr, sel.features),
                            Xte = rows_cols(XF, out.test, sel.features);
      out.record.chosen = o.grid.empty() ? resolve(spec, Xtr.cols())
                                         : grid_search(Xtr, ytr, o.grid, o.inner_folds,
                                                       seed * 977ULL + static_cast<std::uint64_t>(f));
      TrainedClassifier m(Xtr, ytr, out.record.chosen, seed + static_cast<std::uint64_t>(f));
      out.prediction = m.predict(Xte);
      out.record.n_train = static_cast<int>(tr.size());
      out.record.n_test = static_cast<int>(out.test.size());
      {
        const Eigen::VectorXi yte = take(y, out.test);
        const Metrics fm = evaluate(yte, out.prediction.labels, out.prediction.scores);
        out.record.auc = auc_of(yte, out.prediction.scores);
        out.record.balanced_accuracy = fm.balanced_accuracy;
      }
      const std::vector<int>& ord = o.selection.method == Selector::None ? sel.features : sel.order;
      for (int c = 1; c <= curve_max; ++c) {
        if (c > static_cast<int>(ord.size())) {
          out.curve_pred.emplace_back();
          continue;
        }
        const std::vector<int> cols(ord.begin(), ord.begin() + c);
        TrainedClassifier mc(rows_cols(XF, tr, cols), ytr, resolve(out.record.chosen, c),
                             seed + static_cast<std::uint64_t>(f));
        out.curve_pred.push_back(mc.predict(rows_cols(XF, out.test, cols)).labels);
      }
    };
    const int threads = std::max(1, std::min(o.threads, o.folds));
    if (threads == 1) {
      for (int f = 0; f < o.folds; ++f) run_fold(f);
    } else {
      std::vector<std::thread> pool;
      std::mutex mu;
      int next = 0;
      std::exception_ptr err;
      for (int t = 0; t < threads; ++t)
        pool.emplace_back([&] {
          for (;;) {
            int f;
            {
              std::lock_guard<std::mutex> lock(mu);
              if (next >= o.folds || err) return;
              f = next++;
            }
            try {
              run_fold(f);
            } catch (...) {
              std::lock_guard<std::mutex> lock(mu);
              if (!err) err = std::current_exception();
            }
          }
        });
      for (auto& t : pool) t.join();
      if (err) std::rethrow_exception(err);
    }
    for (const FoldOutput& out : outs) {
      for (size_t i = 0; i < out.test.size(); ++i) {
        res.scores(out.test[i], rep) = out.prediction.scores(static_cast<Eigen::Index>(i));
        res.predicted(out.test[i], rep) = out.prediction.labels(static_cast<Eigen::Index>(i));
      }
      for (int c = 0; c < curve_max; ++c) {
        if (out.curve_pred[static_cast<size_t>(c)].size() == 0) {
          curve_valid[static_cast<size_t>(c)] = 0;
          continue;
        }
        for (size_t i = 0; i < out.test.size(); ++i)
          curve_pred(rep * n + out.test[i], c) =
              out.curve_pred[static_cast<size_t>(c)](static_cast<Eigen::Index>(i));
      }
      for (int j : out.record.features) ++res.selected_count(j);
      res.folds.push_back(out.record);
    }
    Metrics pr = evaluate(y, res.predicted.col(rep), res.scores.col(rep));
    fold_intervals(std::vector<FoldRecord>(res.folds.end() - o.folds, res.folds.end()), pr, nullptr, nullptr);
    res.per_repeat.push_back(pr);
  }
  // Pooled over repeats.
  Eigen::VectorXi yy(n * o.repeats), pp(n * o.repeats);
  Eigen::VectorXd ss(n * o.repeats);
  for (int r = 0; r < o.repeats; ++r) {
    yy.segment(r * n, n) = y;
    pp.segment(r * n, n) = res.predicted.col(r);
    ss.segment(r * n, n) = res.scores.col(r);
  }
  res.pooled = evaluate(yy, pp, ss);
  fold_intervals(res.folds, res.pooled, &res.fold_auc_mean, &res.fold_balanced_accuracy_mean);
  res.roc = roc_curve(yy, ss);
  for (int c = 0; c < curve_max; ++c)
    res.curve.push_back(
        curve_valid[static_cast<size_t>(c)]
            ? evaluate(yy, curve_pred.col(c), curve_pred.col(c).cast<double>()).balanced_accuracy
            : std::nan(""));
  auto field = [](Metrics& m, int i) -> double& {
    double* f[] = {&m.accuracy, &m.balanced_accuracy, &m.sensitivity, &m.specificity, &m.auc};
    return *f[i];
  };
  res.mean.n = res.sd.n = static_cast<int>(n);
  for (int i = 0; i < 5; ++i) {
    double s = 0, s2 = 0;
    for (Metrics& m : res.per_repeat) s += field(m, i);
    const double mu = s / o.repeats;
    for (Metrics& m : res.per_repeat) s2 += (field(m, i) - mu) * (field(m, i) - mu);
    field(res.mean, i) = mu;
    field(res.sd, i) = o.repeats > 1 ? std::sqrt(s2 / (o.repeats - 1)) : 0.0;
  }
  return res;
}

PermutationResult permutation_test(const Eigen::MatrixXd& X, const Eigen::VectorXi& y,
                                   const ClassifierSpec& spec, const CvOptions& o, int rounds,
                                   std::uint64_t seed, const CvResult* observed) {
  if (rounds < 1) throw InvalidInputError("permutation test: rounds must be >= 1");
  PermutationResult r;
  r.rounds = rounds;
  CvOptions inner = o;
  inner.curve_max = 0;
  CvResult own;
  if (!observed) own = cross_validate(X, y, spec, inner);
  const CvResult& obs = observed ? *observed : own;
  r.balanced_accuracy = obs.pooled.balanced_accuracy;
  r.auc = obs.pooled.auc;
  std::mt19937_64 rng(seed);
  Eigen::VectorXi yp = y;
  int ge_b = 0, ge_a = 0;
  for (int t = 0; t < rounds; ++t) {
    std::shuffle(yp.data(), yp.data() + yp.size(), rng);
    const CvResult cv = cross_validate(X, yp, spec, inner);
    r.null_balanced_accuracy.push_back(cv.pooled.balanced_accuracy);
    r.null_auc.push_back(cv.pooled.auc);
    ge_b += cv.pooled.balanced_accuracy >= r.balanced_accuracy - 1e-12;
    ge_a += cv.pooled.auc >= r.auc - 1e-12;
  }
  r.p_balanced_accuracy = (1.0 + ge_b) / (1.0 + rounds);
  r.p_auc = (1.0 + ge_a) / (1.0 + rounds);
  return r;
}

}  // namespace gcmap::learn
