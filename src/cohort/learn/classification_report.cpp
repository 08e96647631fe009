#include "gcmap/cohort/learn/classification_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gcmap/cohort/learn/plots.hpp"
#include "gcmap/util/number_format.hpp"

namespace gcmap::learn {

namespace {

using nlohmann::json;

json metrics_json(const Metrics& m) {
  // NaN is not JSON: an interval that could not be computed is null.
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

}  // namespace

json classification_to_json(const ClassificationResult& res) {
  json rows = json::array();
  for (const ClassificationRow& r : res.rows) {
    const std::string& inside = r.fitted_inside;
    json row = {{"features", r.features},
                {"classifier", method_name(r.method)},
                {"selection", selector_name(r.selector)},
                {"protocol", r.protocol},
                {"fitted_inside_training_folds",
                 inside.empty() ? "standardisation only" : "standardisation; " + inside},
                {"folds", r.folds},
                {"repeats", r.repeats},
                {"pooled", metrics_json(r.cv.pooled)},
                {"fold_auc_mean", r.cv.fold_auc_mean},
                {"fold_balanced_accuracy_mean", r.cv.fold_balanced_accuracy_mean},
                {"mean_selected", r.mean_selected},
                {"chosen", r.chosen},
                {"mean_over_repeats", metrics_json(r.cv.mean)},
                {"sd_over_repeats", metrics_json(r.cv.sd)}};
    if (res.options.curve > 0) row["curve_balanced_accuracy"] = r.cv.curve;
    if (r.permutation) {
      const PermutationResult& p = *r.permutation;
      row["permutation"] = {{"rounds", p.rounds},
                            {"p_balanced_accuracy", p.p_balanced_accuracy},
                            {"p_auc", p.p_auc},
                            {"observed_balanced_accuracy", p.balanced_accuracy},
                            {"observed_auc", p.auc}};
    }
    if (r.selector != Selector::None && r.protocol == "nested") {  // a selection inside the training folds
      json top = json::array();
      for (const auto& [feature, count] : r.selected_most_often)
        top.push_back({{"feature", feature}, {"folds_selected", count}});
      row["selected_most_often"] = top;
    }
    if (!r.selected_picture.empty()) row["selected_picture"] = r.selected_picture;
    rows.push_back(row);
  }
  return {
      {"source", res.source},
      {"subjects", res.subjects},
      {"features", res.feature_count},
      {"patients", res.patients},
      {"permutations", res.permutations},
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
      {"seconds", {{"total", res.seconds}}}};
}

std::string classification_csv(const ClassificationResult& res) {
  std::string csv =
      "features,classifier,selection,protocol,folds,repeats,n,accuracy,balanced_accuracy,sensitivity,"
      "specificity,auc,auc_lo,auc_hi,"
      "fold_auc_mean,mean_selected,chosen,p_balanced_accuracy,p_auc,fitted_inside_training_folds\n";
  auto opt = [](double v) { return std::isnan(v) ? std::string() : f4(v); };
  for (const ClassificationRow& r : res.rows) {
    const Metrics& pm = r.cv.pooled;
    const double pb = r.permutation ? r.permutation->p_balanced_accuracy : std::nan("");
    const double pa = r.permutation ? r.permutation->p_auc : std::nan("");
    csv += r.features + "," + method_name(r.method) + "," + selector_name(r.selector) + "," + r.protocol +
           "," + std::to_string(r.folds) + "," + std::to_string(r.repeats) + "," + std::to_string(pm.n) +
           "," + f4(pm.accuracy) + "," + f4(pm.balanced_accuracy) + "," + f4(pm.sensitivity) + "," +
           f4(pm.specificity) + "," + f4(pm.auc) + "," + opt(pm.auc_lo) + "," + opt(pm.auc_hi) + "," +
           opt(r.cv.fold_auc_mean) + "," + f4(r.mean_selected) + ",\"" + r.chosen + "\"," + opt(pb) + "," +
           opt(pa) + ",\"" + (r.fitted_inside.empty() ? "standardisation only" : r.fitted_inside) + "\"\n";
  }
  return csv;
}

std::string predictions_csv(const ClassificationResult& res) {
  std::string csv = "classifier,selection,protocol,folds,id,fold,group,predicted,score\n";
  for (const ClassificationRow& r : res.rows)
    for (Eigen::Index i = 0; i < res.y.size(); ++i)
      csv += std::string(method_name(r.method)) + "," + selector_name(r.selector) + "," + r.protocol + "," +
             std::to_string(r.folds) + "," + res.ids[static_cast<size_t>(i)] + "," +
             std::to_string(r.fold_of_subject[static_cast<size_t>(i)]) + "," + std::to_string(res.y(i)) +
             "," + std::to_string(r.cv.predicted(i, 0)) + "," + util::format_double(r.cv.scores(i, 0)) + "\n";
  return csv;
}

void write_classification_charts(const ClassificationResult& res, const std::string& roc_png,
                                 const std::string& roc_svg, const std::string& curve_png) {
  const int last_folds = res.options.folds.back(), curve = res.options.curve;
  std::vector<Series> roc_series, curve_series;
  for (const ClassificationRow& r : res.rows) {
    if (r.folds != last_folds) continue;  // one curve per classifier, selector and protocol
    const Metrics& pm = r.cv.pooled;
    const bool none = r.selector == Selector::None;
    char lab[200];
    std::snprintf(lab, sizeof lab, "%s%s%s %s AUC %.3f (folds %.2f [%.2f, %.2f])", method_name(r.method),
                  none ? "" : " ", none ? "" : selector_name(r.selector), r.protocol.c_str(), pm.auc,
                  r.cv.fold_auc_mean, pm.auc_lo, pm.auc_hi);
    roc_series.push_back({lab, r.cv.roc.fpr, r.cv.roc.tpr});
    if (curve > 0) {
      Series s{std::string(method_name(r.method)) + " " + selector_name(r.selector) + " " + r.protocol,
               {},
               r.cv.curve};
      for (int i = 1; i <= static_cast<int>(r.cv.curve.size()); ++i) s.x.push_back(i);
      curve_series.push_back(s);
    }
  }
  ChartOptions co;
  co.title = "ROC (" + std::to_string(last_folds) +
             "-fold, out-of-fold scores; folds: mean fold AUC, 95% corrected t)";
  co.xlabel = "false positive rate";
  co.ylabel = "true positive rate";
  co.diagonal = true;
  plot_lines(roc_png, roc_series, co);
  plot_lines(roc_svg, roc_series, co);
  if (!curve_series.empty()) {
    ChartOptions cc;
    cc.title = "balanced accuracy vs number of selected features";
    cc.xlabel = "number of features";
    cc.ylabel = "balanced accuracy";
    cc.x0 = 1;
    cc.x1 = std::max(2, curve);
    plot_lines(curve_png, curve_series, cc);
  }
}

std::string selection_picture_name(Selector selector, int folds) {
  return std::string("selected_") + selector_name(selector) + "_" + std::to_string(folds) + "fold.png";
}

void draw_selection_pictures(ClassificationResult& res, const std::string& folder,
                             const std::function<std::string(const std::string&)>& path_of,
                             std::vector<std::string>& warnings) {
  if (!res.cohort) return;
  for (ClassificationRow& r : res.rows) {
    if (!r.selection_map) continue;
    const std::string name = selection_picture_name(r.selector, r.folds), path = path_of(name);
    const std::string warning =
        draw_on_template(path, res.cohort->template_mesh, res.cohort->template_labels, *r.selection_map,
                         "planar map; red: chosen in at least half of the folds, orange: fewer",
                         std::string("regions chosen by nested ") + selector_name(r.selector) +
                             " selection (" + std::to_string(r.folds) + " outer folds, " +
                             method_name(r.method) + ") on " + res.cohort->template_name);
    if (warning.empty())
      r.selected_picture = folder + "/" + name;
    else
      warnings.push_back(warning);
  }
}

std::string classification_row_line(const ClassificationRow& r) {
  const Metrics& pm = r.cv.pooled;
  char line[512], p[96] = "";
  if (r.permutation)
    std::snprintf(p, sizeof p, "  p(bacc) %.4f  p(AUC) %.4f", r.permutation->p_balanced_accuracy,
                  r.permutation->p_auc);
  std::snprintf(line, sizeof line,
                "%-12s %-10s %-8s %-12s %2d-fold: acc %.3f  bacc %.3f  sens %.3f  spec %.3f  AUC %.3f  fold "
                "AUC %.3f [%.3f, %.3f]  features %.1f%s\n",
                r.features.c_str(), method_name(r.method), selector_name(r.selector), r.protocol.c_str(),
                r.folds, pm.accuracy, pm.balanced_accuracy, pm.sensitivity, pm.specificity, pm.auc,
                r.cv.fold_auc_mean, pm.auc_lo, pm.auc_hi, r.mean_selected, p);
  return line;
}

std::string classification_summary(const ClassificationResult& res, const ClassificationOptions& opts) {
  char a[512], b[512], p[96] = "";
  std::snprintf(
      a, sizeof a,
      "cv: fixed hyper-parameters; nested: %s inside each training fold; all-subjects: selection on "
      "every subject first (leaky)\n",
      res.fold_reference ? "A0 (training controls' mean) and any selection or grid search"
                         : "selection or grid search");
  if (res.permutations > 0)
    std::snprintf(p, sizeof p, "; permutation p from %d label shuffles", res.permutations);
  std::snprintf(
      b, sizeof b,
      "%d subjects (%d patients), %d features, %.1f s; AUC intervals: corrected resampled t over %d x "
      "%d test folds%s\n",
      res.subjects, res.patients, res.feature_count, res.seconds, opts.repeats, opts.folds.back(), p);
  return std::string(a) + b;
}

}  // namespace gcmap::learn
