#pragma once
// The general linear model of a vertex-wise study (FreeSurfer mri_glmfit, BrainStat, PALM): a design matrix
// from a small formula over the store's covariates or from a CSV, a t-contrast (one row) or an F-contrast
// (several rows), the fit at every vertex, and family-wise inference by permutation (Freedman-Lane, Winkler
// et al. 2014) of the maximum statistic, of TFCE with the extent measured in mm² (vertex areas) and of the
// cluster area above a cluster-forming threshold (mri_glmfit-sim's cluster-wise p, here by permutation
// instead of Monte-Carlo simulation).
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "gcmap/cohort/learn/group_stats.hpp"

namespace gcmap::stats {

/// S×p design matrix with a name per column.
struct Design {
  Eigen::MatrixXd X;
  std::vector<std::string> columns;
};

/// A design from a formula of terms joined by '+' ("group + age + sex"): an intercept column first
/// ("intercept"), then per term `group` (1 for "patient", 0 for "control"; `groups` holds one per subject) or
/// a covariate named in `covariate_names` (the columns of `covariates`, S×C). "1" names the intercept and may
/// be left out. `source` and `ids` name the file and subject in errors: an unknown term (the known ones
/// listed), a repeated term, a missing covariate value, another group than control/patient. Throws
/// InvalidInputError.
Design design_from_formula(const std::string& formula, const std::vector<std::string>& groups,
                           const std::vector<std::string>& covariate_names, const Eigen::MatrixXd& covariates,
                           const std::vector<std::string>& ids, const std::string& source);

/// A design-matrix CSV (mri_glmfit --X): a header "id,NAME,..." and one numeric row per subject, taken as it
/// is (give the intercept column yourself). Rows are matched to `ids` by their id; every subject needs a row.
/// Throws IoError naming the file, the line and the column.
Design read_design_csv(const std::string& path, const std::vector<std::string>& ids);

/// A contrast k×p for `d`: column names ("group"; "-group" for the opposite sign; "group,age" an F-test of
/// both), numbers ("0 1 0" or "0,1,0"; rows separated by ';' make an F-contrast), or a file holding the
/// numbers one row a line (mri_glmfit's .mtx). Throws InvalidInputError: a wrong length, an all-zero row,
/// dependent rows.
Eigen::MatrixXd parse_contrast(const std::string& text, const Design& d);

/// The fit at every column of Y (S×V). t (one contrast row): effect = c·b, stat = t, p two-sided (Student t
/// with df2 degrees). F (k rows): effect empty, stat = F, p upper tail (F with df1 = k, df2). Columns of Y
/// holding a non-finite value get NaN. Throws InvalidInputError (shapes, a rank-deficient design, no degrees
/// of freedom left).
struct GlmFit {
  Eigen::MatrixXd beta;  ///< p×V coefficients
  Eigen::VectorXd effect, stat, p;
  int df1 = 1, df2 = 0;
  bool f_test = false;
};
GlmFit glm_fit(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& X, const Eigen::MatrixXd& contrast);

/// The statistic's critical value for a p: two-sided t (df2) or upper-tail F (df1, df2).
double critical_value(double p, bool f_test, int df1, int df2);

struct Cluster {
  int sign = 1;  ///< +1 (t > threshold, or F), −1 (t < −threshold)
  std::vector<int> vertices;
  double area = 0;  ///< summed vertex area (mm²)
  int peak = -1;    ///< vertex of the largest |stat|
  double peak_stat = 0;
  double p_fwe = 1;  ///< cluster-wise family-wise p (permutation distribution of the largest cluster area)
};

/// Clusters of `stat` above `threshold` over the graph `edges`: connected vertices with stat > threshold
/// (and, when `two_sided`, separately those with stat < −threshold). Largest area first. area: V (empty: 1
/// per vertex).
std::vector<Cluster> find_clusters(const Eigen::VectorXd& stat, double threshold, bool two_sided,
                                   const std::vector<std::pair<int, int>>& edges,
                                   const Eigen::VectorXd& area);

struct GlmOptions {
  int permutations = 1000;  ///< at most 1,000,000
  std::uint64_t seed = 1;
  bool tfce = true;
  learn::TfceOptions tfce_options;
  double cluster_p = 0.001;  ///< cluster-forming threshold as an uncorrected p (0: no clusters)
  int threads = 1;
};

struct GlmMaps {
  GlmFit fit;
  Eigen::VectorXd q_fdr, p_fwe;  ///< Benjamini-Hochberg q; family-wise p of the maximum |t| (or F)
  Eigen::VectorXd tfce, p_tfce;  ///< TFCE (of t, or of √F) and its family-wise p; empty without options.tfce
  double cluster_threshold = 0;  ///< the statistic's value at options.cluster_p
  std::vector<Cluster> clusters;
  std::vector<double> null_max_stat, null_max_tfce, null_max_cluster;
  int permutations = 0;
};
/// Fit plus inference. Y: S×V, X: S×p, contrast: k×p, edges over the V vertices (several surfaces' graphs may
/// be joined, offset, to correct across them), area: V (mm²; empty: 1 per vertex). Freedman-Lane: the
/// residuals of the model under the null (X restricted to contrast·b = 0, i.e. X·null(contrast)) are permuted
/// and the full model refitted; the permutations are drawn up front, so the result does not depend on the
/// thread count. p-values count the unpermuted statistic once: (1 + #{null ≥ observed}) / (1 + permutations).
/// Throws InvalidInputError.
GlmMaps glm_maps(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& X, const Eigen::MatrixXd& contrast,
                 const std::vector<std::pair<int, int>>& edges, const Eigen::VectorXd& area,
                 const GlmOptions& options);

}  // namespace gcmap::stats
