#pragma once
// Feature matrices for cohort classification (dissertation §5.4.2; METHOD §8): Type 1 (every template vertex
// × chosen attributes, optionally smoothed on the template), Type 2 (eq. 5.1 per region × attribute),
// regional means (the aparcstats2table baseline), and any external table of one row per subject.
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "gcmap/cohort/cohort_store.hpp"

namespace gcmap::learn {

/// n×p features with a name per column and an id per row.
struct FeatureSet {
  Eigen::MatrixXd X;
  std::vector<std::string> names, ids;
};

/// How group values name the two classes. Without an entry, a value is read case-insensitively as a control
/// ("control", "controls", "hc", "cn", "nc", "healthy", "ctrl", "0") or a patient ("patient", "patients",
/// "case", "cases", "ad", "pt", "1"). `names` maps further values (exact, case-insensitive): 0 control, 1
/// patient, −1 left out.
struct GroupNames {
  std::map<std::string, int> names;
  /// "control=HC,patient=EP,drop=MCI" (several values per class allowed: control=HC,control=CN). Throws
  /// InvalidInputError naming the option text.
  static GroupNames parse(const std::string& text);
};
/// 0 control, 1 patient, −1 left out, −2 not recognised.
int group_class(const std::string& value, const GroupNames& names = {});

/// Subjects usable for learning: status 1 and a group that names a control (0) or a patient (1); their rows
/// and labels. A group value that is neither (and not left out with drop=) is refused, naming each value, its
/// count and the option that maps it (--groups); so is a cohort without both classes.
struct Usable {
  std::vector<int> rows;
  Eigen::VectorXi y;
};
Usable usable_subjects(const CohortStore& c, const GroupNames& names = {});

/// `iterations` rounds of averaging each vertex with its one-ring neighbours (NaN values ignored). values:
/// V×k.
Eigen::MatrixXd smooth_on_mesh(const Eigen::MatrixXd& values, const std::vector<std::pair<int, int>>& edges,
                               int iterations);

/// Type 1: for the given rows and attributes, every template vertex whose values are finite in all those
/// rows; columns "attribute@v". `smoothing`: rounds of smooth_on_mesh per subject first. Throws
/// InvalidInputError.
FeatureSet type1_features(const CohortStore& c, const std::vector<int>& rows,
                          const std::vector<std::string>& attributes, int smoothing = 0);

/// Type 2 (eq. 5.1): per template region r (label ≥ 0 except the unknown/medial names) and attribute a, the
/// distance of the subject's attributes from a healthy reference brain A0 over the vertices finite in the
/// subject:
///  - squared (eq. 5.1): Σ_{v∈r} (a_0(v) − a_subject(v))²;
///  - signed: Σ_{v∈r} (a_subject(v) − a_0(v)), negative for a thinner region.
/// A squared distance from a reference that is not healthy (e.g. the mean of all subjects, patients included)
/// is the same for a thinner patient and a thicker control: it loses the sign of the effect. For the "region"
/// attribute both are the count of vertices of r whose carried label differs from the template's. A0 is the
/// template's own row when the store lists the template (id = template name), else the mean over
/// `reference_rows` (the training controls, so that no test subject enters it; empty: every usable control).
/// Columns "region:attribute".
enum class Type2Kind { Squared, Signed };
struct Type2Options {
  Type2Kind kind = Type2Kind::Squared;
  std::vector<int> reference_rows;  ///< store rows whose mean is A0 when the store holds no template row
};
FeatureSet type2_features(const CohortStore& c, const std::vector<int>& rows,
                          const std::vector<std::string>& attributes, const Type2Options& options = {});
/// True when the store lists its template as a subject (then A0 is that row and needs no training rows).
bool has_template_row(const CohortStore& c);

/// Regional means: per region and attribute (the region attribute excluded), the mean over the region's
/// finite vertices. Columns "region:attribute".
FeatureSet regional_means(const CohortStore& c, const std::vector<int>& rows,
                          const std::vector<std::string>& attributes);

/// A subject table (CSV, first column the id, a header row, then one numeric row per subject) and optionally
/// a covariate table joined on the id (its `group_column` gives the label, read by group_class with `groups`;
/// other columns are the covariates; an empty covariate cell is NaN, as patient-only variables are for
/// controls). Without `covariates_csv`, the features table must hold `group_column` itself. A missing or
/// unparsable feature or group value is refused, naming file, subject and column.
struct SubjectTable {
  FeatureSet features;
  Eigen::VectorXi y;
  std::vector<std::string> covariate_names;
  Eigen::MatrixXd covariates;
};
SubjectTable read_subject_table(const std::string& features_csv, const std::string& covariates_csv = "",
                                const std::string& group_column = "Dx", const GroupNames& groups = {});

/// Writes a FeatureSet (with labels) as CSV: id, group, features. Atomically. Throws IoError.
void write_feature_csv(const std::string& path, const FeatureSet& f, const Eigen::VectorXi& y);

}  // namespace gcmap::learn
