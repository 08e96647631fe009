#pragma once
// The report of a classification run (run_classification.hpp) as `gcmap cohort classify` writes it:
// classify.json, classify.csv, the predictions CSV and the ROC / accuracy-curve charts. Keys, columns and
// file names are those of docs/reports.md and docs/cohort-learn.md (tests/reports/test_report_keys.py checks
// them).
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gcmap/cohort/learn/run_classification.hpp"

namespace gcmap::learn {

/// classify.json: source, subjects, features, patients, permutations, interval, protocols, results (one
/// object per row, with "selected_picture" where the row's selected_picture is set) and seconds {"total"}.
nlohmann::json classification_to_json(const ClassificationResult& r);

/// classify.csv: a header and one line per row (pooled metrics to 4 decimals; empty cells for NaN intervals).
std::string classification_csv(const ClassificationResult& r);

/// Every out-of-fold prediction of the first repeat: classifier, selection, protocol, folds, id, fold, group,
/// predicted, score.
std::string predictions_csv(const ClassificationResult& r);

/// The ROC curves of the rows of the last fold count (PNG and SVG) and, when options.curve > 0, their
/// balanced accuracy against the number of selected features (curve_png). Atomic writes; throws IoError.
void write_classification_charts(const ClassificationResult& r, const std::string& roc_png,
                                 const std::string& roc_svg, const std::string& curve_png);

/// The file name (without folder) of the template picture of the nested `selector`'s choices at `folds`
/// outer folds: selected_<selector>_<folds>fold.png.
std::string selection_picture_name(Selector selector, int folds);

/// The template pictures of the nested selections (draw_on_template): for every row with a selection map, its
/// picture at `path_of(file name)`; rows whose picture was written get selected_picture = the file name under
/// `folder`. A template that cannot be mapped leaves no picture and adds a line to `warnings`.
void draw_selection_pictures(ClassificationResult& r, const std::string& folder,
                             const std::function<std::string(const std::string&)>& path_of,
                             std::vector<std::string>& warnings);

/// One printed line per row: features, classifier, selection, protocol, folds, pooled metrics, the AUC
/// interval, the mean number of features and the permutation p-values when run.
std::string classification_row_line(const ClassificationRow& r);

/// The printed closing lines: what each protocol means, the subject and feature counts, time and intervals.
std::string classification_summary(const ClassificationResult& r, const ClassificationOptions& options);

}  // namespace gcmap::learn
