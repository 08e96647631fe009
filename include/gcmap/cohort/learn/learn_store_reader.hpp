#pragma once
// The learning helper's own minimal reader (and a small writer, for tests and planted-effect demos) of the cohort
// store layout agreed in issue 9 (cohort.h5: template mesh and labels, attribute names, subjects with group and
// covariates, data S×V×A). It reads only what learning needs; the cohort stage's full store API supersedes it.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace gcmap::learn {

struct CohortView {
  Eigen::MatrixXd template_vertices;  ///< V×3
  Eigen::MatrixX3i template_faces;    ///< F×3
  Eigen::VectorXi template_labels;    ///< V, -1 unlabelled
  std::vector<int> label_ids;
  std::vector<std::string> label_names;
  std::string template_name;
  std::vector<std::string> attributes;  ///< A names
  std::vector<std::string> ids, groups;  ///< S each
  std::vector<std::string> covariate_names;
  Eigen::MatrixXd covariates;            ///< S×C, NaN when missing
  Eigen::VectorXi status;                ///< S, 1 done
  std::vector<std::string> diagnostic_names;  ///< /diagnostics/<name> in name order (empty when the store has none)
  Eigen::MatrixXd diagnostics;           ///< S×D (NaN when not measured)
  std::vector<Eigen::MatrixXf> data;     ///< A matrices S×V (NaN where a template vertex has no image)

  int subjects() const { return static_cast<int>(ids.size()); }
  int vertices() const { return static_cast<int>(template_vertices.rows()); }
  /// Index of an attribute by name; throws InvalidInputError listing the names when absent.
  int attribute(const std::string& name) const;
};

/// Reads OUT/cohort.h5. Throws IoError naming the file and the dataset (missing, wrong type or shape, version ≠ 1).
CohortView read_cohort_store_for_learning(const std::string& path);

/// Writes `c` in the same layout (atomically: a temporary file renamed). For tests and synthetic cohorts only.
void write_cohort_store_for_learning(const std::string& path, const CohortView& c);

}  // namespace gcmap::learn
