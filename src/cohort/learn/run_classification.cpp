#include "gcmap/cohort/learn/run_classification.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>

#include "gcmap/errors.hpp"

namespace gcmap::learn {

namespace {

void check_range(const std::string& option, long long v, long long lo, long long hi,
                 const std::string& why = "") {
  if (v < lo || v > hi)
    throw InvalidInputError("cohort classify: " + option + " " + std::to_string(v) + " is outside " +
                            std::to_string(lo) + " .. " + std::to_string(hi) +
                            (why.empty() ? "" : " (" + why + ")"));
}

// Whether `prot` ("nested" or "all-subjects") runs for selector `sel`: as asked, and never all-subjects
// without a selection (nothing would leak, it would be the cv row again).
bool protocol_runs(const std::string& asked, const std::string& prot, Selector sel) {
  if (asked != "both" && asked != prot) return false;
  return !(sel == Selector::None && prot == "all-subjects");
}

// What the nested protocol fitted inside each training fold, in words (also in the JSON), or "" when nothing
// but the standardisation was.
std::string fitted_inside(bool fold_reference, Selector sel, bool grid, Method m) {
  std::vector<std::string> parts;
  if (fold_reference) parts.push_back("Type 2 reference A0 = mean of the training controls");
  if (sel != Selector::None) parts.push_back(std::string(selector_name(sel)) + " feature selection");
  if (grid)
    parts.push_back("grid search over " + std::to_string(default_grid(m).size()) + " " + method_name(m) +
                    " settings (inner 5-fold CV)");
  std::string s;
  for (const auto& p : parts) s += (s.empty() ? "" : "; ") + p;
  return s;
}

// Models fitted by the whole grid (the per-option maxima bound each factor; this bounds them all).
double fits_of(const ClassificationOptions& o, int permutations) {
  double fits = 0;
  for (Selector sel : o.selectors)
    for (const char* prot : {"nested", "all-subjects"}) {
      if (!protocol_runs(o.protocol, prot, sel)) continue;
      for (Method m : o.methods)
        for (int k : o.folds) {
          const double per_fold = o.grid ? 1.0 + 5.0 * static_cast<double>(default_grid(m).size()) : 1.0;
          fits += per_fold * k * (static_cast<double>(o.repeats) + (o.curve > 0 ? o.repeats * o.curve : 0)) +
                  per_fold * k * o.repeats * permutations;
        }
    }
  return fits;
}

}  // namespace

void ClassificationOptions::validate() const {
  if (store.empty() == table.empty())
    throw InvalidInputError("cohort classify: give a STORE or --table CSV (one of them)");
  if (folds.empty()) throw InvalidInputError("cohort classify: --folds is empty");
  for (int k : folds) check_range("--folds", k, 2, kMaxClassificationFolds);
  if (methods.empty()) throw InvalidInputError("cohort classify: --classifiers is empty");
  if (selectors.empty()) throw InvalidInputError("cohort classify: --select is empty");
  if (protocol != "nested" && protocol != "all-subjects" && protocol != "both")
    throw InvalidInputError("cohort classify: --protocol is nested, all-subjects or both, not '" + protocol +
                            "'");
  if (features != "type1" && features != "type2" && features != "type2-signed" && features != "means")
    throw InvalidInputError("cohort classify: --features is type1, type2, type2-signed or means, not '" +
                            features + "'");
  check_range("--knn-k", knn_k, 1, 1000, "neighbours of KNN");
  check_range("--repeats", repeats, 1, kMaxClassificationRepeats);
  check_range("--permutations", permutations, -1, kMaxClassificationPermutations);
  check_range("--max-features", max_features, 1, 100000);
  check_range("--curve", curve, 0, 1000);
  check_range("--threads", threads, 1, 256);
  check_range("--smooth", smooth, 0, 1000);
}

Labels selection_classes(const CohortStore& c, const std::vector<std::string>& names,
                         const Eigen::VectorXi& selected_count, int folds) {
  // A region (or vertex) counts as often as its most often chosen feature: one attribute of a region chosen
  // in every fold makes the region a steady choice.
  std::map<std::string, int> by_region;
  std::map<int, int> by_vertex;
  for (Eigen::Index j = 0; j < selected_count.size(); ++j) {
    if (selected_count(j) <= 0) continue;
    const std::string& n = names[static_cast<size_t>(j)];
    if (const auto at = n.rfind('@'); at != std::string::npos) {
      int& x = by_vertex[std::stoi(n.substr(at + 1))];
      x = std::max(x, static_cast<int>(selected_count(j)));
    } else if (const auto colon = n.rfind(':'); colon != std::string::npos) {
      int& x = by_region[n.substr(0, colon)];
      x = std::max(x, static_cast<int>(selected_count(j)));
    }
  }
  Labels cls;
  cls.table.entries = {{0, "not selected", 225, 225, 225},
                       {1, "selected in fewer than half of the folds", 240, 160, 60},
                       {2, "selected in at least half of the folds", 200, 30, 30}};
  cls.ids = Eigen::VectorXi::Zero(c.vertices());
  auto cls_of = [&](int count) { return count <= 0 ? 0 : (2 * count >= folds ? 2 : 1); };
  std::map<int, int> region_class;
  for (const LabelEntry& e : c.template_labels.table.entries)
    if (auto it = by_region.find(e.name); it != by_region.end()) region_class[e.id] = cls_of(it->second);
  for (int v = 0; v < c.vertices(); ++v)
    if (auto it = region_class.find(c.template_labels.ids(v)); it != region_class.end())
      cls.ids(v) = it->second;
  for (const auto& [v, count] : by_vertex)
    if (v >= 0 && v < c.vertices()) cls.ids(v) = std::max(cls.ids(v), cls_of(count));
  return cls;
}

ClassificationResult run_classification(const ClassificationOptions& options,
                                        const std::function<void(const ClassificationRow&)>& on_row) {
  const auto t0 = std::chrono::steady_clock::now();
  options.validate();
  const ClassificationOptions& a = options;
  ClassificationResult res;
  res.options = options;

  FeatureSet fs;
  Eigen::VectorXi y;
  FoldFeatures fold_features;  // Type 2 without a template row: A0 from each training fold's controls
  if (!a.table.empty()) {
    const SubjectTable t = read_subject_table(a.table, a.covariates, a.group_column, a.groups);
    fs = t.features;
    y = t.y;
    res.source = a.table;
  } else {
    res.cohort = read_cohort_store(a.store);
    const CohortStore& c = *res.cohort;
    Usable u;
    try {
      u = usable_subjects(c, a.groups);
    } catch (const InvalidInputError& e) {  // name the store, as every message about a file does
      const std::string m = e.what();
      throw InvalidInputError(m.rfind(a.store, 0) == 0 ? m : a.store + ": " + m);
    }
    const std::vector<std::string>& attrs = a.attributes;
    if (a.features == "type1")
      fs = type1_features(c, u.rows, attrs, a.smooth);
    else if (a.features == "means")
      fs = regional_means(c, u.rows, attrs);
    else {
      Type2Options t2;
      t2.kind = a.features == "type2" ? Type2Kind::Squared : Type2Kind::Signed;
      for (size_t i = 0; i < u.rows.size(); ++i)
        if (u.y(static_cast<Eigen::Index>(i)) == 0) t2.reference_rows.push_back(u.rows[i]);
      fs = type2_features(c, u.rows, attrs,
                          t2);  // A0 from every control: the all-subjects protocol's features
      if (!has_template_row(c)) {
        // The nested protocol recomputes A0 from each training fold's controls, so no test subject enters it.
        // The store lives in res, which outlives every call (the lambda is used inside this function only).
        const std::vector<int> rows = u.rows;
        fold_features = [cohort = &*res.cohort, rows, attrs, t2](const std::vector<int>& train,
                                                                 const Eigen::VectorXi& ytr) {
          Type2Options o = t2;
          o.reference_rows.clear();
          for (size_t i = 0; i < train.size(); ++i)
            if (ytr(static_cast<Eigen::Index>(i)) == 0)
              o.reference_rows.push_back(rows[static_cast<size_t>(train[i])]);
          return type2_features(*cohort, rows, attrs, o).X;
        };
      }
    }
    y = u.y;
    res.source = a.store;
  }
  const int n = static_cast<int>(y.size()), patients = y.sum();
  for (int k : a.folds)
    if (k > std::min(patients, n - patients))
      throw InvalidInputError("cohort classify: --folds " + std::to_string(k) +
                              " exceeds the smaller group (" + std::to_string(patients) + " patients, " +
                              std::to_string(n - patients) + " controls)");
  for (Method m : a.methods)
    if (m == Method::Knn && !a.grid && a.knn_k > n - n / std::min(a.folds.front(), n))
      throw InvalidInputError("cohort classify: --knn-k " + std::to_string(a.knn_k) +
                              " exceeds the training rows of a fold");
  const int permutations =
      a.permutations >= 0 ? a.permutations : (n <= kAutoPermutationSubjects ? kAutoPermutations : 0);
  if (const double fits = fits_of(a, permutations); fits > kMaxClassificationFits) {
    char b[96];
    std::snprintf(b, sizeof b, "%.3g", fits);
    throw InvalidInputError("cohort classify: this run fits " + std::string(b) +
                            " models, more than the limit of " +
                            std::to_string(static_cast<long long>(kMaxClassificationFits)) +
                            ": lower --repeats, --permutations, --folds or the grid");
  }
  res.feature_kind = a.table.empty() ? a.features : "table";
  res.subjects = static_cast<int>(fs.X.rows());
  res.feature_count = static_cast<int>(fs.X.cols());
  res.patients = patients;
  res.permutations = permutations;
  res.fold_reference = bool(fold_features);
  res.ids = fs.ids;
  res.y = y;

  for (Selector sel : a.selectors)
    for (const std::string prot : {"nested", "all-subjects"}) {
      if (!protocol_runs(a.protocol, prot, sel)) continue;
      for (Method m : a.methods)
        for (int k : a.folds) {
          ClassifierSpec spec;
          spec.method = m;
          spec.k = a.knn_k;
          CvOptions o;
          o.folds = k;
          o.repeats = a.repeats;
          o.seed = a.seed;
          o.selection.method = sel;
          o.selection.max_features = a.max_features;
          o.nested_selection = prot == "nested";
          o.threads = a.threads;
          o.curve_max = a.curve;
          if (o.nested_selection) o.fold_features = fold_features;
          if (a.grid) o.grid = default_grid(m);
          ClassificationRow row;
          row.features = res.feature_kind;
          row.method = m;
          row.selector = sel;
          row.folds = k;
          row.repeats = a.repeats;
          row.fitted_inside = o.nested_selection ? fitted_inside(bool(fold_features), sel, a.grid, m) : "";
          // "nested" only when something is chosen or fitted from the data inside the training folds.
          row.protocol = prot == "all-subjects"      ? "all-subjects"
                         : row.fitted_inside.empty() ? "cv"
                                                     : "nested";
          row.cv = cross_validate(fs.X, y, spec, o);
          const CvResult& r = row.cv;
          row.fold_of_subject = stratified_folds(y, k, a.seed);  // repeat 0's assignment
          for (const auto& f : r.folds)
            row.mean_selected += static_cast<double>(f.features.size()) / static_cast<double>(r.folds.size());
          std::map<std::string, int> chosen;
          for (const auto& f : r.folds) ++chosen[describe(f.chosen)];
          int best = 0;
          for (auto& [d, cnt] : chosen)
            if (cnt > best) best = cnt, row.chosen = d;
          if (permutations > 0)
            row.permutation = permutation_test(fs.X, y, spec, o, permutations, a.seed + 17, &r);
          if (sel != Selector::None && prot == "nested") {
            std::vector<std::pair<int, int>> cnt;
            for (Eigen::Index j = 0; j < r.selected_count.size(); ++j)
              if (r.selected_count(j) > 0) cnt.emplace_back(-r.selected_count(j), static_cast<int>(j));
            std::sort(cnt.begin(), cnt.end());
            for (size_t i = 0; i < cnt.size() && i < 30; ++i)
              row.selected_most_often.emplace_back(fs.names[static_cast<size_t>(cnt[i].second)],
                                                   -cnt[i].first);
            // The first classifier's nested selection is what the template picture shows, once per selection
            // method and fold count.
            if (res.cohort && m == a.methods.front())
              row.selection_map = selection_classes(*res.cohort, fs.names, r.selected_count, k * a.repeats);
          }
          res.rows.push_back(std::move(row));
          if (on_row) on_row(res.rows.back());
        }
    }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace gcmap::learn
