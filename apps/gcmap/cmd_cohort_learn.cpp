// gcmap cohort classify / plant: learning from the cohort store or a subject table (issue 10). This file only
// adds subcommands under a given `cohort` node, so that the cohort stage's own file can own that node.
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>

#include "cohort_pictures.hpp"
#include "common.hpp"
#include "gcmap/cohort/learn/classify.hpp"
#include "gcmap/cohort/learn/features.hpp"
#include "gcmap/cohort/learn/group_stats.hpp"
#include "gcmap/cohort/learn/learn_store_reader.hpp"
#include "gcmap/cohort/learn/plots.hpp"
#include "gcmap/cohort/learn/select.hpp"
#include "gcmap/cohort/learn/validate.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/output_set.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/io/text_table.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/map/map_surface.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/render/render_map.hpp"
#include "gcmap/util/number_format.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {

std::vector<Command> add_cohort_learn_commands(CLI::App* parent);

namespace {

using namespace gcmap::learn;

void make_dir(const std::string& out) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw IoError(out + ": cannot create folder: " + ec.message());
}

json metrics_json(const Metrics& m) {
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"n", m.n},
          {"accuracy", m.accuracy},
          {"balanced_accuracy", m.balanced_accuracy},
          {"sensitivity", m.sensitivity},
          {"specificity", m.specificity},
          {"auc", m.auc},
          {"auc_ci95", {num(m.auc_lo), num(m.auc_hi)}},
          {"balanced_accuracy_ci95", {num(m.balanced_accuracy_lo), num(m.balanced_accuracy_hi)}}};
}

std::string f4(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", v);
  return b;
}

// Documented maxima (docs/cohort-learn.md): each bounds one factor of the work; kMaxFits bounds their
// product.
constexpr int kMaxFolds = 1000, kMaxRepeats = 1000, kMaxPermutations = 100000;
constexpr double kMaxFits = 2e7;
// Without --permutations: a permutation test of this many rounds when the cohort has at most this many
// subjects.
constexpr int kAutoPermutations = 100, kAutoPermutationSubjects = 100;

struct ClassifyArgs {
  std::string store, table, covariates, group_column = "Dx", features = "type2-signed",
                                        attributes = "thickness", out;
  std::string classifiers = "svm-linear,svm-rbf,rf", folds = "10", select = "none", protocol = "both",
              predictions, groups;
  int smooth = 0, repeats = 1, permutations = -1, max_features = 20, curve = 0, threads = 2, knn_k = 5;
  bool grid = false, json_out = false;
  std::uint64_t seed = 1;
};

// The regions (type 2 and regional means: "region:attribute") or vertices (type 1: "attribute@vertex") a nested
// selection chose, by the share of outer folds that chose any of their features: class 2 in at least half the
// folds, class 1 in fewer, 0 never.
Labels selection_classes(const CohortView& c, const FeatureSet& fs, const Eigen::VectorXi& selected_count, int folds) {
  std::map<std::string, int> by_region;
  std::map<int, int> by_vertex;
  for (Eigen::Index j = 0; j < selected_count.size(); ++j) {
    if (selected_count(j) <= 0) continue;
    const std::string& n = fs.names[static_cast<size_t>(j)];
    if (const auto at = n.rfind('@'); at != std::string::npos) {
      int& x = by_vertex[std::stoi(n.substr(at + 1))];
      x = std::max(x, static_cast<int>(selected_count(j)));
    } else if (const auto colon = n.rfind(':'); colon != std::string::npos) {
      int& x = by_region[n.substr(0, colon)];
      x = std::max(x, static_cast<int>(selected_count(j)));
    }
  }
  Labels cls;
  cls.table.entries = {{0, "not selected", 225, 225, 225}, {1, "selected in fewer than half of the folds", 240, 160, 60},
                       {2, "selected in at least half of the folds", 200, 30, 30}};
  cls.ids = Eigen::VectorXi::Zero(c.vertices());
  auto cls_of = [&](int count) { return count <= 0 ? 0 : (2 * count >= folds ? 2 : 1); };
  std::map<int, int> region_class;
  for (size_t k = 0; k < c.label_ids.size() && k < c.label_names.size(); ++k)
    if (auto it = by_region.find(c.label_names[k]); it != by_region.end()) region_class[c.label_ids[k]] = cls_of(it->second);
  for (int v = 0; v < c.vertices(); ++v)
    if (auto it = region_class.find(c.template_labels(v)); it != region_class.end()) cls.ids(v) = it->second;
  for (const auto& [v, count] : by_vertex)
    if (v >= 0 && v < c.vertices()) cls.ids(v) = std::max(cls.ids(v), cls_of(count));
  return cls;
}

// A whole number for `option` (e.g. "--folds 5,7"): a message naming the option instead of std::stoi's
// "stoi".
int whole_number(const std::string& option, const std::string& text) {
  int v = 0;
  const char* b = text.data();
  const auto r = std::from_chars(b, b + text.size(), v);
  if (text.empty() || r.ec != std::errc() || r.ptr != b + text.size())
    throw InvalidInputError("cohort classify: " + option + " '" + text + "' is not a whole number");
  return v;
}

void check_range(const std::string& option, long long v, long long lo, long long hi,
                 const std::string& why = "") {
  if (v < lo || v > hi)
    throw InvalidInputError("cohort classify: " + option + " " + std::to_string(v) + " is outside " +
                            std::to_string(lo) + " .. " + std::to_string(hi) +
                            (why.empty() ? "" : " (" + why + ")"));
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

int run_classify(const ClassifyArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  if (a.store.empty() == a.table.empty()) throw InvalidInputError("cohort classify: give a STORE or --table CSV (one of them)");
  // Every option is checked before any data is read or any output staged.
  std::vector<int> folds;
  for (const auto& f : split(a.folds)) folds.push_back(whole_number("--folds", f));
  if (folds.empty()) throw InvalidInputError("cohort classify: --folds is empty");
  for (int k : folds) check_range("--folds", k, 2, kMaxFolds);
  std::vector<Method> methods;
  for (const auto& m : split(a.classifiers)) methods.push_back(parse_method(m));
  if (methods.empty()) throw InvalidInputError("cohort classify: --classifiers is empty");
  std::vector<Selector> selectors;
  for (const auto& s : split(a.select)) selectors.push_back(parse_selector(s));
  if (selectors.empty()) throw InvalidInputError("cohort classify: --select is empty");
  if (a.protocol != "nested" && a.protocol != "all-subjects" && a.protocol != "both")
    throw InvalidInputError("cohort classify: --protocol is nested, all-subjects or both, not '" +
                            a.protocol + "'");
  if (a.features != "type1" && a.features != "type2" && a.features != "type2-signed" && a.features != "means")
    throw InvalidInputError("cohort classify: --features is type1, type2, type2-signed or means, not '" +
                            a.features + "'");
  check_range("--knn-k", a.knn_k, 1, 1000, "neighbours of KNN");
  check_range("--repeats", a.repeats, 1, kMaxRepeats);
  check_range("--permutations", a.permutations, -1, kMaxPermutations);
  check_range("--max-features", a.max_features, 1, 100000);
  check_range("--curve", a.curve, 0, 1000);
  check_range("--threads", a.threads, 1, 256);
  check_range("--smooth", a.smooth, 0, 1000);
  const GroupNames groups = GroupNames::parse(a.groups);

  // Outputs: staged and moved into place together at the end (nothing is left after an error or a kill); none
  // may be an input.
  const std::string out = a.out;
  std::vector<std::string> outputs;
  if (!out.empty()) {
    for (const char* f : {"classify.csv", "classify.json", "roc.png", "roc.svg", "accuracy_vs_features.png"})
      outputs.push_back(out + "/" + f);
    for (Selector sel : selectors)
      for (int k : folds)
        outputs.push_back(out + "/selected_" + selector_name(sel) + "_" + std::to_string(k) + "fold.png");
  }
  if (!a.predictions.empty()) outputs.push_back(a.predictions);
  const std::vector<std::string> inputs = {a.store, a.table, a.covariates};
  guard_outputs(inputs, outputs);
  io::OutputSet set;
  std::map<std::string, std::string> staged;
  for (const auto& o : outputs) staged[o] = set.file(o);

  FeatureSet fs_;
  Eigen::VectorXi y;
  std::string source;
  std::optional<CohortView> view;  // a store's template, for the pictures of the selected regions
  FoldFeatures fold_features;      // Type 2 without a template row: A0 from each training fold's controls
  if (!a.table.empty()) {
    const SubjectTable t = read_subject_table(a.table, a.covariates, a.group_column, groups);
    fs_ = t.features;
    y = t.y;
    source = a.table;
  } else {
    view = read_cohort_store_for_learning(a.store);
    const CohortView& c = *view;
    Usable u;
    naming_file(a.store, [&] { u = usable_subjects(c, groups); });
    const auto attrs = split(a.attributes);
    if (a.features == "type1")
      fs_ = type1_features(c, u.rows, attrs, a.smooth);
    else if (a.features == "means") fs_ = regional_means(c, u.rows, attrs);
    else {
      Type2Options t2;
      t2.kind = a.features == "type2" ? Type2Kind::Squared : Type2Kind::Signed;
      for (size_t i = 0; i < u.rows.size(); ++i)
        if (u.y(static_cast<Eigen::Index>(i)) == 0) t2.reference_rows.push_back(u.rows[i]);
      fs_ = type2_features(c, u.rows, attrs,
                           t2);  // A0 from every control: the all-subjects protocol's features
      if (!has_template_row(c)) {
        const std::vector<int> rows = u.rows;
        fold_features = [view = &*view, rows, attrs, t2](const std::vector<int>& train,
                                                         const Eigen::VectorXi& ytr) {
          Type2Options o = t2;
          o.reference_rows.clear();
          for (size_t i = 0; i < train.size(); ++i)
            if (ytr(static_cast<Eigen::Index>(i)) == 0)
              o.reference_rows.push_back(rows[static_cast<size_t>(train[i])]);
          return type2_features(*view, rows, attrs, o).X;
        };
      }
    }
    y = u.y;
    source = a.store;
  }
  const int n = static_cast<int>(y.size()), patients = y.sum();
  for (int k : folds)
    if (k > std::min(patients, n - patients))
      throw InvalidInputError("cohort classify: --folds " + std::to_string(k) +
                              " exceeds the smaller group (" + std::to_string(patients) + " patients, " +
                              std::to_string(n - patients) + " controls)");
  for (Method m : methods)
    if (m == Method::Knn && !a.grid && a.knn_k > n - n / std::min(folds.front(), n))
      throw InvalidInputError("cohort classify: --knn-k " + std::to_string(a.knn_k) +
                              " exceeds the training rows of a fold");
  // The permutation test by default when the cohort is small (its p-value is exact for any n; the t interval
  // is only approximate there).
  const int permutations =
      a.permutations >= 0 ? a.permutations : (n <= kAutoPermutationSubjects ? kAutoPermutations : 0);
  // A work estimate: models fitted, refused beyond kMaxFits (the options above bound each factor; this bounds
  // them all).
  {
    double fits = 0;
    for (Selector sel : selectors)
      for (int prot = 0; prot < 2; ++prot)
        for (Method m : methods)
          for (int k : folds) {
            if ((prot == 0 && a.protocol == "all-subjects") ||
                (prot == 1 && (a.protocol == "nested" || sel == Selector::None)))
              continue;
            const double per_fold = a.grid ? 1.0 + 5.0 * static_cast<double>(default_grid(m).size()) : 1.0;
            fits +=
                per_fold * k * (static_cast<double>(a.repeats) + (a.curve > 0 ? a.repeats * a.curve : 0)) +
                per_fold * k * a.repeats * permutations;
          }
    if (fits > kMaxFits) {
      char b[96];
      std::snprintf(b, sizeof b, "%.3g", fits);
      throw InvalidInputError("cohort classify: this run fits " + std::string(b) +
                              " models, more than the limit of " +
                              std::to_string(static_cast<long long>(kMaxFits)) +
                              ": lower --repeats, --permutations, --folds or the grid");
    }
  }

  json rows = json::array();
  std::string csv =
      "features,classifier,selection,protocol,folds,repeats,n,accuracy,balanced_accuracy,sensitivity,"
      "specificity,auc,auc_lo,auc_hi,"
      "fold_auc_mean,mean_selected,chosen,p_balanced_accuracy,p_auc,fitted_inside_training_folds\n";
  std::vector<Series> roc_series, curve_series;
  std::string pred_csv = "classifier,selection,protocol,folds,id,fold,group,predicted,score\n";
  const std::string feature_kind = a.table.empty() ? a.features : "table";
  for (Selector sel : selectors)
    for (const std::string& prot : std::vector<std::string>{"nested", "all-subjects"}) {
      if (a.protocol != "both" && a.protocol != prot) continue;
      if (sel == Selector::None && prot == "all-subjects") continue;  // nothing to leak without selection
      for (Method m : methods)
        for (int k : folds) {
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
          const std::string inside =
              o.nested_selection ? fitted_inside(bool(fold_features), sel, a.grid, m) : "";
          // "nested" only when something is chosen or fitted from the data inside the training folds.
          const std::string label = prot == "all-subjects" ? "all-subjects"
                                    : inside.empty()       ? "cv"
                                                           : "nested";
          const CvResult r = cross_validate(fs_.X, y, spec, o);
          if (!a.predictions.empty()) {
            const std::vector<int> fold = stratified_folds(y, k, a.seed);  // repeat 0's assignment
            for (Eigen::Index i = 0; i < y.size(); ++i)
              pred_csv += std::string(method_name(m)) + "," + selector_name(sel) + "," + label + "," +
                          std::to_string(k) + "," + fs_.ids[static_cast<size_t>(i)] + "," +
                          std::to_string(fold[static_cast<size_t>(i)]) + "," + std::to_string(y(i)) + "," +
                          std::to_string(r.predicted(i, 0)) + "," + util::format_double(r.scores(i, 0)) +
                          "\n";
          }
          double mean_sel = 0;
          for (const auto& f : r.folds) mean_sel += static_cast<double>(f.features.size()) / static_cast<double>(r.folds.size());
          std::map<std::string, int> chosen;
          for (const auto& f : r.folds) ++chosen[describe(f.chosen)];
          std::string chosen_top;
          int best = 0;
          for (auto& [d, cnt] : chosen)
            if (cnt > best) best = cnt, chosen_top = d;
          json row = {{"features", feature_kind},
                      {"classifier", method_name(m)},
                      {"selection", selector_name(sel)},
                      {"protocol", label},
                      {"fitted_inside_training_folds",
                       inside.empty() ? "standardisation only" : "standardisation; " + inside},
                      {"folds", k},
                      {"repeats", a.repeats},
                      {"pooled", metrics_json(r.pooled)},
                      {"fold_auc_mean", r.fold_auc_mean},
                      {"fold_balanced_accuracy_mean", r.fold_balanced_accuracy_mean},
                      {"mean_selected", mean_sel},
                      {"chosen", chosen_top},
                      {"mean_over_repeats", metrics_json(r.mean)},
                      {"sd_over_repeats", metrics_json(r.sd)}};
          if (a.curve > 0) row["curve_balanced_accuracy"] = r.curve;
          double pb = std::nan(""), pa = std::nan("");
          if (permutations > 0) {
            const PermutationResult p = permutation_test(fs_.X, y, spec, o, permutations, a.seed + 17, &r);
            pb = p.p_balanced_accuracy;
            pa = p.p_auc;
            row["permutation"] = {{"rounds", p.rounds}, {"p_balanced_accuracy", pb}, {"p_auc", pa},
                                  {"observed_balanced_accuracy", p.balanced_accuracy}, {"observed_auc", p.auc}};
          }
          if (sel != Selector::None && prot == "nested") {
            json top = json::array();
            std::vector<std::pair<int, int>> cnt;
            for (Eigen::Index j = 0; j < r.selected_count.size(); ++j)
              if (r.selected_count(j) > 0) cnt.emplace_back(-r.selected_count(j), static_cast<int>(j));
            std::sort(cnt.begin(), cnt.end());
            for (size_t i = 0; i < cnt.size() && i < 30; ++i) top.push_back({{"feature", fs_.names[static_cast<size_t>(cnt[i].second)]}, {"folds_selected", -cnt[i].first}});
            row["selected_most_often"] = top;
            // The first classifier's nested selection drawn on the template, once per selection method and fold count.
            const std::string pic =
                out + "/selected_" + selector_name(sel) + "_" + std::to_string(k) + "fold.png";
            if (view && !out.empty() && m == methods.front()) {
              draw_on_template(
                  staged.at(pic), *view, selection_classes(*view, fs_, r.selected_count, k * a.repeats),
                  "planar map; red: chosen in at least half of the folds, orange: fewer",
                  std::string("regions chosen by nested ") + selector_name(sel) + " selection (" +
                      std::to_string(k) + " outer folds, " + method_name(m) + ") on " + view->template_name);
              if (std::filesystem::exists(staged.at(pic))) row["selected_picture"] = pic;
            }
          }
          rows.push_back(row);
          const Metrics& pm = r.pooled;
          auto opt = [](double v) { return std::isnan(v) ? std::string() : f4(v); };
          csv += feature_kind + "," + method_name(m) + "," + selector_name(sel) + "," + label + "," +
                 std::to_string(k) + "," + std::to_string(a.repeats) + "," + std::to_string(pm.n) + "," +
                 f4(pm.accuracy) + "," + f4(pm.balanced_accuracy) + "," + f4(pm.sensitivity) + "," +
                 f4(pm.specificity) + "," + f4(pm.auc) + "," + opt(pm.auc_lo) + "," + opt(pm.auc_hi) + "," +
                 opt(r.fold_auc_mean) + "," + f4(mean_sel) + ",\"" + chosen_top + "\"," + opt(pb) + "," +
                 opt(pa) + ",\"" + (inside.empty() ? "standardisation only" : inside) + "\"\n";
          if (k == folds.back()) {
            char lab[200];
            std::snprintf(lab, sizeof lab, "%s%s%s %s AUC %.3f (folds %.2f [%.2f, %.2f])", method_name(m),
                          sel == Selector::None ? "" : " ", sel == Selector::None ? "" : selector_name(sel), label.c_str(),
                          pm.auc, r.fold_auc_mean, pm.auc_lo, pm.auc_hi);
            roc_series.push_back({lab, r.roc.fpr, r.roc.tpr});
            if (a.curve > 0) {
              Series s{std::string(method_name(m)) + " " + selector_name(sel) + " " + label, {}, r.curve};
              for (int i = 1; i <= static_cast<int>(r.curve.size()); ++i) s.x.push_back(i);
              curve_series.push_back(s);
            }
          }
          if (!a.json_out)
            std::printf(
                "%-12s %-10s %-8s %-12s %2d-fold: acc %.3f  bacc %.3f  sens %.3f  spec %.3f  AUC %.3f  fold "
                "AUC %.3f [%.3f, %.3f]  features %.1f%s\n",
                feature_kind.c_str(), method_name(m), selector_name(sel), label.c_str(), k, pm.accuracy,
                pm.balanced_accuracy, pm.sensitivity, pm.specificity, pm.auc, r.fold_auc_mean, pm.auc_lo,
                pm.auc_hi, mean_sel,
                std::isnan(pb) ? "" : ("  p(bacc) " + f4(pb) + "  p(AUC) " + f4(pa)).c_str());
        }
    }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json doc = {
      {"source", source},
      {"subjects", fs_.X.rows()},
      {"features", fs_.X.cols()},
      {"patients", y.sum()},
      {"permutations", permutations},
      {"interval",
       "95% corrected resampled t interval (Nadeau & Bengio 2003) of the mean test-fold AUC and balanced "
       "accuracy over repeats x folds test folds"},
      {"protocols",
       {{"cv",
         "cross-validation with fixed hyper-parameters: only the standardisation is fitted inside each "
         "training fold"},
        {"nested",
         "the reference, selection and/or grid search named in fitted_inside_training_folds run inside each "
         "training fold only"},
        {"all-subjects",
         "the dissertation's protocol: features and selection from every subject once, then "
         "cross-validation (the test rows leak into the selection)"}}},
      {"results", rows},
      {"seconds", {{"total", secs}}}};
  if (!out.empty()) {
    io::write_file_atomic(staged.at(out + "/classify.csv"), csv);
    write_json(staged.at(out + "/classify.json"), doc);
    ChartOptions co;
    co.title = "ROC (" + std::to_string(folds.back()) +
               "-fold, out-of-fold scores; folds: mean fold AUC, 95% corrected t)";
    co.xlabel = "false positive rate";
    co.ylabel = "true positive rate";
    co.diagonal = true;
    plot_lines(staged.at(out + "/roc.png"), roc_series, co);
    plot_lines(staged.at(out + "/roc.svg"), roc_series, co);
    if (!curve_series.empty()) {
      ChartOptions cc;
      cc.title = "balanced accuracy vs number of selected features";
      cc.xlabel = "number of features";
      cc.ylabel = "balanced accuracy";
      cc.x0 = 1;
      cc.x1 = std::max(2, a.curve);
      plot_lines(staged.at(out + "/accuracy_vs_features.png"), curve_series, cc);
    }
  }
  if (!a.predictions.empty()) io::write_file_atomic(staged.at(a.predictions), pred_csv);
  set.commit();
  if (a.json_out) std::cout << doc.dump(2) << "\n";
  else {
    std::printf(
        "cv: fixed hyper-parameters; nested: %s inside each training fold; all-subjects: selection on every "
        "subject first (leaky)\n",
        fold_features ? "A0 (training controls' mean) and any selection or grid search"
                      : "selection or grid search");
    std::printf(
        "%ld subjects (%d patients), %ld features, %.1f s; AUC intervals: corrected resampled t over %d x %d "
        "test folds%s\n",
        static_cast<long>(fs_.X.rows()), y.sum(), static_cast<long>(fs_.X.cols()), secs, a.repeats,
        folds.back(),
        permutations > 0
            ? ("; permutation p from " + std::to_string(permutations) + " label shuffles").c_str()
            : "");
  }
  return 0;
}

struct PlantArgs {
  std::string out;
  int subjects = 100, features = 595, planted = 20;
  double effect = 0.8;
  std::uint64_t seed = 1;
};

// A subject table with planted effects (features 0..planted−1 shifted by `effect` standard deviations in patients,
// correlated in blocks of 5 as regional features are) and its truth.
int run_plant(const PlantArgs& a) {
  if (a.subjects < 4 || a.subjects > 1000000 || a.features < 1 || a.features > 1000000 || a.planted < 0 ||
      a.planted > a.features)
    throw InvalidInputError(
        "cohort plant: needs 4 .. 1000000 subjects, 1 .. 1000000 features and 0 <= planted <= features");
  if (!std::isfinite(a.effect) || std::abs(a.effect) > 100)
    throw InvalidInputError("cohort plant: --effect " + std::to_string(a.effect) +
                            " is not a finite Cohen's d in -100 .. 100");
  io::OutputSet set;
  const std::string out_s = set.file(a.out), truth_s = set.file(a.out + ".truth.csv");
  std::mt19937_64 rng(a.seed);
  std::normal_distribution<double> N(0, 1);
  std::string csv = "id,Dx";
  for (int j = 0; j < a.features; ++j) csv.append(",f").append(std::to_string(j));
  csv += "\n";
  for (int i = 0; i < a.subjects; ++i) {
    const int g = i % 2;
    char id[32];
    std::snprintf(id, sizeof id, "sub-%03d", i + 1);
    csv += std::string(id) + "," + std::to_string(g);
    double block = 0;
    for (int j = 0; j < a.features; ++j) {
      if (j % 5 == 0) block = N(rng);
      const double x = 0.6 * block + 0.8 * N(rng) + (j < a.planted && g ? a.effect : 0.0);
      csv += "," + util::format_double(x);
    }
    csv += "\n";
  }
  io::write_file_atomic(out_s, csv);
  std::string truth = "feature,planted,cohen_d\n";
  for (int j = 0; j < a.features; ++j)
    truth.append("f")
        .append(std::to_string(j))
        .append(j < a.planted && a.effect != 0 ? ",1," + util::format_double(a.effect) : ",0,0")
        .append("\n");
  io::write_file_atomic(truth_s, truth);
  set.commit();
  std::printf("%s: %d subjects, %d features, %d planted at d = %g\n", a.out.c_str(), a.subjects, a.features, a.planted, a.effect);
  return 0;
}

struct PlantStoreArgs {
  std::string out, surface, labels, effects;
  int subjects = 100;
  double scale = 1.0, noise_sd = 0.25;
  std::uint64_t seed = 1;
};

// A cohort store on a real template (e.g. fsaverage5 with its per-vertex Desikan-Killiany indices) whose patients'
// thickness is shifted per region by the ENIGMA case-control Cohen's d (× scale) in units of the vertex noise,
// with an age effect; the medial wall (index 0) is NaN as in a cut template.
int run_plant_store(const PlantStoreArgs& a) {
  static const char* kDk[] = {"unknown", "bankssts", "caudalanteriorcingulate", "caudalmiddlefrontal", "corpuscallosum", "cuneus",
                              "entorhinal", "fusiform", "inferiorparietal", "inferiortemporal", "isthmuscingulate", "lateraloccipital",
                              "lateralorbitofrontal", "lingual", "medialorbitofrontal", "middletemporal", "parahippocampal", "paracentral",
                              "parsopercularis", "parsorbitalis", "parstriangularis", "pericalcarine", "postcentral", "posteriorcingulate",
                              "precentral", "precuneus", "rostralanteriorcingulate", "rostralmiddlefrontal", "superiorfrontal",
                              "superiorparietal", "superiortemporal", "supramarginal", "frontalpole", "temporalpole", "transversetemporal",
                              "insula"};
  if (a.subjects < 4 || a.subjects > 100000)
    throw InvalidInputError("cohort plant-store: --subjects must be in 4 .. 100000");
  if (!std::isfinite(a.scale) || std::abs(a.scale) > 100)
    throw InvalidInputError("cohort plant-store: --scale " + std::to_string(a.scale) +
                            " is not a finite number in -100 .. 100");
  if (!std::isfinite(a.noise_sd) || !(a.noise_sd > 0) || a.noise_sd > 10)
    throw InvalidInputError("cohort plant-store: --noise " + std::to_string(a.noise_sd) +
                            " is not in (0, 10] mm");
  // Neither output may replace an input (the store written over --surface, say).
  const std::vector<std::string> inputs = {a.surface, a.labels, a.effects};
  guard_outputs(inputs, {a.out, a.out + ".truth.csv"});
  for (const auto& o : {a.out, a.out + ".truth.csv"})
    for (const auto& in : inputs)
      if (fs::absolute(o).lexically_normal() == fs::absolute(in).lexically_normal())
        throw InvalidInputError(o + ": output would overwrite the input " + in);
  io::OutputSet set;
  const std::string out_s = set.file(a.out), truth_s = set.file(a.out + ".truth.csv");
  const io::SurfaceFile sf = io::read_surface(a.surface);
  const int V = sf.mesh.num_vertices();
  CohortView c;
  c.template_vertices = sf.mesh.V;
  c.template_faces = sf.mesh.F;
  c.template_labels.resize(V);
  {
    std::istringstream in(io::read_file_bytes(a.labels));
    std::string line;
    for (int v = 0; v < V; ++v) {
      if (!std::getline(in, line)) throw IoError(a.labels + ": fewer than " + std::to_string(V) + " lines");
      int l = -1;
      const std::string t = line.substr(0, line.find_last_not_of(" \t\r") + 1);
      const auto r = std::from_chars(t.data(), t.data() + t.size(), l);
      if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size() || l < 0 || l > 35)
        throw IoError(a.labels + ": line " + std::to_string(v + 1) + ": index " + line + " outside 0..35");
      c.template_labels(v) = l;
    }
  }
  for (int i = 0; i <= 35; ++i) c.label_ids.push_back(i), c.label_names.push_back(kDk[i]);
  std::map<std::string, double> d_of;
  {
    std::istringstream in(io::read_file_bytes(a.effects));
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::vector<std::string> cells = split(line);
      if (cells.size() < 3 || cells[1].rfind("L_", 0) != 0) continue;
      char* end = nullptr;
      const double d = std::strtod(cells[2].c_str(), &end);
      if (cells[2].empty() || *end || !std::isfinite(d))
        throw IoError(a.effects + ": " + cells[1] + ": Cohen's d '" + cells[2] + "' is not a number");
      d_of[cells[1].substr(2)] = d;
    }
  }
  Eigen::VectorXd dv = Eigen::VectorXd::Zero(V);
  for (int v = 0; v < V; ++v) {
    const auto it = d_of.find(kDk[c.template_labels(v)]);
    if (it != d_of.end()) dv(v) = it->second * a.scale;
  }
  const auto edges = mesh_edges(c.template_faces, V);
  std::mt19937_64 rng(a.seed);
  std::normal_distribution<double> N(0, 1);
  const int S = a.subjects;
  Eigen::MatrixXd noise(V, S);
  for (int v = 0; v < V; ++v)
    for (int s = 0; s < S; ++s) noise(v, s) = N(rng);
  noise = smooth_on_mesh(noise, edges, 3);
  noise /= std::sqrt(noise.array().square().mean());
  c.attributes = {"thickness", "region"};
  c.data.assign(2, Eigen::MatrixXf(S, V));
  c.covariate_names = {"age", "sex"};
  c.covariates.resize(S, 2);
  for (int s = 0; s < S; ++s) {
    char id[32];
    std::snprintf(id, sizeof id, "sub-%03d", s + 1);
    c.ids.push_back(id);
    const int g = s % 2;
    c.groups.push_back(g ? "patient" : "control");
    c.covariates(s, 0) = 50 + 10 * N(rng);
    c.covariates(s, 1) = s % 3 == 0;
    for (int v = 0; v < V; ++v) {
      const bool wall = c.template_labels(v) == 0;
      c.data[0](s, v) = wall ? std::nanf("")
                             : static_cast<float>(2.5 + a.noise_sd * (noise(v, s) + (g ? dv(v) : 0.0)) - 0.005 * (c.covariates(s, 0) - 50));
      c.data[1](s, v) = wall ? std::nanf("") : static_cast<float>(c.template_labels(v));
    }
  }
  c.status = Eigen::VectorXi::Ones(S);
  c.template_name = "fsaverage5";
  write_cohort_store_for_learning(out_s, c);
  std::string truth = "region,cohen_d,planted\n";
  for (int i = 1; i <= 35; ++i) {
    const auto it = d_of.find(kDk[i]);
    const double d = it == d_of.end() ? 0.0 : it->second * a.scale;
    truth.append(kDk[i])
        .append(",")
        .append(util::format_double(d))
        .append(std::abs(d) >= 0.2 ? ",1\n" : ",0\n");
  }
  io::write_file_atomic(truth_s, truth);
  set.commit();
  std::printf("%s: %d subjects on %d vertices, ENIGMA d x %g (planted |d| >= 0.2 marked in %s.truth.csv)\n", a.out.c_str(), S, V,
              a.scale, a.out.c_str());
  return 0;
}

}  // namespace

std::vector<Command> add_cohort_learn_commands(CLI::App* parent) {
  std::vector<Command> cmds;
  {
    auto a = std::make_shared<ClassifyArgs>();
    CLI::App* c = parent->add_subcommand("classify", "tell patients from controls: features, classifiers, nested cross-validation");
    c->add_option("store", a->store, "cohort store (cohort.h5)");
    c->add_option("--table", a->table, "instead of a store: a CSV with one row per subject (id first)");
    c->add_option("--covariates", a->covariates, "CSV joined on the id holding the group column (and covariates)");
    c->add_option("--group-column", a->group_column, "column of the group (0/1, control/patient, HC/AD, ...)")
        ->default_val("Dx");
    c->add_option(
        "--groups", a->groups,
        "group values naming the classes beyond the common spellings, e.g. control=HC,patient=EP,drop=MCI");
    c->add_option("--features", a->features,
                  "store features: type2-signed, type2 (squared, eq. 5.1), type1 or means")
        ->default_val("type2-signed");
    c->add_option("--attributes", a->attributes, "attributes, comma-separated, or all")
        ->default_val("thickness");
    c->add_option("--smooth", a->smooth, "type 1: rounds of one-ring smoothing on the template (0 .. 1000)")
        ->default_val(0);
    c->add_option("--classifiers", a->classifiers, "knn, svm-linear, svm-rbf, svm-poly, rf (comma-separated)")
        ->default_val("svm-linear,svm-rbf,rf");
    c->add_option("--folds", a->folds, "fold counts, comma-separated (e.g. 5,7,9,10; 2 .. 1000)")
        ->default_val("10");
    c->add_option("--repeats", a->repeats, "fold assignments repeated over seeds (1 .. 1000)")
        ->default_val(1);
    c->add_option("--select", a->select, "none, forward, cfs, vsurf (comma-separated)")->default_val("none");
    c->add_option("--max-features", a->max_features, "selection cap (forward: steps)")->default_val(20);
    c->add_option("--protocol", a->protocol, "nested, all-subjects (the dissertation's, leaky) or both")->default_val("both");
    c->add_option("--knn-k", a->knn_k, "KNN neighbours without --grid (>= 1)")->default_val(5);
    c->add_flag("--grid", a->grid, "grid search of the hyper-parameters inside each training fold");
    c->add_option("--permutations", a->permutations,
                  "label-permutation rounds for a p-value (0: none; 0 .. 100000; default: 100 when at most "
                  "100 subjects, else 0)");
    c->add_option("--curve", a->curve, "accuracy for the first 1..N selected features")->default_val(0);
    c->add_option("--threads", a->threads, "threads over folds (results do not depend on it)")
        ->default_val(2);
    c->add_option("--seed", a->seed, "seed of the folds and forests")->default_val(1);
    c->add_option("-o,--out", a->out, "folder for classify.csv/json, roc.png/svg, accuracy_vs_features.png");
    c->add_flag("--json", a->json_out, "print the JSON on stdout");
    c->add_option("--predictions", a->predictions, "CSV of every out-of-fold prediction of the first repeat, with its fold");
    c->footer(
        "Example: gcmap cohort classify --table metr2_CortThick.csv --covariates cov.csv --folds 5 "
        "--permutations 1000 -o res");
    cmds.push_back({c, [a] { return run_classify(*a); }});
  }
  {
    auto a = std::make_shared<PlantArgs>();
    CLI::App* c = parent->add_subcommand("plant", "a subject table with planted effects and its truth (for measurements)");
    c->add_option("out", a->out, "CSV written (and OUT.truth.csv)")->required();
    c->add_option("--subjects", a->subjects, "subjects, half patients")->default_val(100);
    c->add_option("--features", a->features, "features")->default_val(595);
    c->add_option("--planted", a->planted, "features with an effect (the first ones)")->default_val(20);
    c->add_option("--effect", a->effect, "Cohen's d of the planted features")->default_val(0.8);
    c->add_option("--seed", a->seed, "seed")->default_val(1);
    cmds.push_back({c, [a] { return run_plant(*a); }});
  }
  {
    auto a = std::make_shared<PlantStoreArgs>();
    CLI::App* c = parent->add_subcommand("plant-store", "a cohort store on a real template with ENIGMA effect sizes planted per region");
    c->add_option("out", a->out, "cohort.h5 written (and OUT.truth.csv)")->required();
    c->add_option("--surface", a->surface, "template surface (e.g. enigma_toolbox/surfaces/fsa5_lh.gii)")->required();
    c->add_option("--labels", a->labels, "per-vertex Desikan-Killiany index 0..35, one a line (aparc_fsa5.csv)")->required();
    c->add_option("--effects", a->effects, "ENIGMA case-control table (Structure, d_icv): L_ rows are used")->required();
    c->add_option("--subjects", a->subjects, "subjects, half patients")->default_val(100);
    c->add_option("--scale", a->scale, "multiplies every d (1, 0.5, 0.25)")->default_val(1.0);
    c->add_option("--noise", a->noise_sd, "vertex noise sd (mm)")->default_val(0.25);
    c->add_option("--seed", a->seed, "seed")->default_val(1);
    cmds.push_back({c, [a] { return run_plant_store(*a); }});
  }
  return cmds;
}

}  // namespace gcmap::cli
