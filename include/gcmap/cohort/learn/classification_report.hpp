#pragma once
// The report of a classification run (run_classification.hpp) as `gcmap cohort classify` writes it:
// classify.json, classify.csv, the predictions CSV and the ROC / accuracy-curve charts. Keys, columns and
// file names are those of docs/reports.md and docs/cohort-learn.md (tests/reports/test_report_keys.py checks
// them).
#include <nlohmann/json.hpp>
#include <string>

#include "gcmap/cohort/learn/run_classification.hpp"

namespace gcmap::learn {

/// classify.json: source, subjects, features, patients, permutations, interval, protocols, results (one
/// object per row, with "selected_picture" where the row's selected_picture is set) and seconds {"total"}.
nlohmann::json classification_json(const ClassificationResult& r);

/// classify.csv: a header and one line per row (pooled metrics to 4 decimals; empty cells for NaN intervals).
std::string classification_csv(const ClassificationResult& r);

/// Every out-of-fold prediction of the first repeat: classifier, selection, protocol, folds, id, fold, group,
/// predicted, score.
std::string predictions_csv(const ClassificationResult& r);

/// The ROC curves of the rows of the last fold count (PNG and SVG) and, when options.curve > 0, their
/// balanced accuracy against the number of selected features (curve_png). Atomic writes; throws IoError.
void write_classification_charts(const ClassificationResult& r, const std::string& roc_png,
                                 const std::string& roc_svg, const std::string& curve_png);

}  // namespace gcmap::learn
