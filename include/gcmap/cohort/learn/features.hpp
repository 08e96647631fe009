#pragma once
// Feature matrices for cohort classification (dissertation §5.4.2; METHOD §8): Type 1 (every template vertex × chosen
// attributes, optionally smoothed on the template), Type 2 (eq. 5.1 per region × attribute), regional means (the
// aparcstats2table baseline), and any external table of one row per subject.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "gcmap/cohort/learn/learn_store_reader.hpp"

namespace gcmap::learn {

/// n×p features with a name per column and an id per row.
struct FeatureSet {
  Eigen::MatrixXd X;
  std::vector<std::string> names, ids;
};

/// Subjects usable for learning: status 1 and group "control" (0) or "patient" (1); their rows and labels.
struct Usable {
  std::vector<int> rows;
  Eigen::VectorXi y;
};
Usable usable_subjects(const CohortView& c);

/// `iterations` rounds of averaging each vertex with its one-ring neighbours (NaN values ignored). values: V×k.
Eigen::MatrixXd smooth_on_mesh(const Eigen::MatrixXd& values, const std::vector<std::pair<int, int>>& edges, int iterations);

/// Type 1: for the given rows and attributes, every template vertex whose values are finite in all those rows;
/// columns "attribute@v". `smoothing`: rounds of smooth_on_mesh per subject first. Throws InvalidInputError.
FeatureSet type1_features(const CohortView& c, const std::vector<int>& rows, const std::vector<std::string>& attributes,
                          int smoothing = 0);

/// Type 2 (eq. 5.1): per template region r (label ≥ 0 except the unknown/medial names) and attribute a,
/// Σ_{v∈r} (a_ref(v) − a_subject(v))² over the vertices finite in the subject; for the "region" attribute, the count of
/// vertices of r whose carried label differs from the template's. The reference a_ref is the template's own row
/// when the store lists the template (id = template name) and else the mean over all the store's done subjects
/// (unsupervised: it uses no label). Columns "region:attribute".
FeatureSet type2_features(const CohortView& c, const std::vector<int>& rows, const std::vector<std::string>& attributes);

/// Regional means: per region and attribute (the region attribute excluded), the mean over the region's finite
/// vertices. Columns "region:attribute".
FeatureSet regional_means(const CohortView& c, const std::vector<int>& rows, const std::vector<std::string>& attributes);

/// A subject table (CSV, first column the id, a header row, then one numeric row per subject) and optionally a
/// covariate table joined on the id (its `group_column` gives the label: 0 control, 1 patient; other columns are the
/// covariates; an empty covariate cell is NaN, as patient-only variables are for controls). Without
/// `covariates_csv`, the features table must hold `group_column` itself. A missing or unparsable feature or group
/// value is refused, naming file, subject and column.
struct SubjectTable {
  FeatureSet features;
  Eigen::VectorXi y;
  std::vector<std::string> covariate_names;
  Eigen::MatrixXd covariates;
};
SubjectTable read_subject_table(const std::string& features_csv, const std::string& covariates_csv = "",
                                const std::string& group_column = "Dx");

/// Writes a FeatureSet (with labels) as CSV: id, group, features. Atomically. Throws IoError.
void write_feature_csv(const std::string& path, const FeatureSet& f, const Eigen::VectorXi& y);

}  // namespace gcmap::learn
