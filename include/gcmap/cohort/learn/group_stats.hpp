#pragma once
// Vertex-wise group maps on the template (dissertation Chapter 5; METHOD §8): Cohen's d, the group t of a
// linear model with covariates, Benjamini-Hochberg FDR, and permutation family-wise correction by max-T and
// by threshold-free cluster enhancement (TFCE) on the template mesh, with Freedman-Lane permutation under the
// covariates.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

namespace gcmap::learn {

/// Undirected edges (i < j, each once) of the triangles F (#F×3).
std::vector<std::pair<int, int>> mesh_edges(const Eigen::MatrixX3i& F, int vertex_count);

/// Per column of Y (S×V): (mean of group 1 − mean of group 0) / pooled standard deviation; NaN where a column
/// holds a non-finite value or has no spread. group: S labels in {0, 1}, both present.
Eigen::VectorXd cohen_d(const Eigen::MatrixXd& Y, const Eigen::VectorXi& group);

struct GlmResult {
  Eigen::VectorXd t, p;  ///< per column: t of the group coefficient, two-sided p (Student t, `dof` degrees)
  Eigen::VectorXd beta;  ///< the group coefficient (group 1 − group 0, adjusted for the covariates)
  int dof = 0;
};
/// Y_v = b0 + b_g·group + C·b_c + e per column v. covariates: S×C (C may be 0), finite. Columns of Y holding
/// a non-finite value get NaN. Throws InvalidInputError (shapes, a rank-deficient design).
GlmResult glm_group_t(const Eigen::MatrixXd& Y, const Eigen::VectorXi& group,
                      const Eigen::MatrixXd& covariates);

/// Benjamini-Hochberg adjusted p-values (q); NaN entries stay NaN and do not count.
Eigen::VectorXd fdr_bh(const Eigen::VectorXd& p);

/// Two-sided p of Student's t with `dof` degrees of freedom.
double student_t_two_sided_p(double t, double dof);
/// Upper-tail p of Fisher's F with (df1, df2) degrees of freedom: P(F_{df1,df2} ≥ f).
double f_upper_p(double f, double df1, double df2);

/// The template's vertex neighbours from its edge list, compressed (neighbours of v: nbr[start[v] ..
/// start[v+1])).
struct VertexAdjacency {
  std::vector<int> start, nbr;
};
/// Throws InvalidInputError when an edge names a vertex outside 0..n−1.
VertexAdjacency vertex_adjacency(const std::vector<std::pair<int, int>>& edges, Eigen::Index n);

/// `count` permutations of 0..n−1 drawn up front from one seed, so that a permutation test's result does not
/// depend on how many threads run it.
std::vector<std::vector<int>> draw_permutations(int count, int n, std::uint64_t seed);

/// Runs body(lo, hi) over [0, count) split into `threads` contiguous ranges (one per thread; 1: in the
/// caller).
void for_ranges(int count, int threads, const std::function<void(int, int)>& body);

/// Family-wise p per vertex from the permutation null distribution of the maximum |statistic|: (1 + #{null ≥
/// |s|}) / (1 + #null), with a relative 1e-12 tie margin; NaN where the statistic is not finite.
Eigen::VectorXd family_wise_p(const Eigen::VectorXd& stat, std::vector<double> null_max);

struct TfceOptions {
  double H = 2.0, E = 1.0;  ///< height and extent exponents (2 and 1: the usual surface setting)
  int steps = 50;           ///< thresholds from max|t|/steps up to max|t|
};
/// TFCE of a per-vertex map over the graph `edges` (values ≤ 0 and > 0 enhanced separately, the sign kept;
/// NaN vertices left out and given NaN). `area` (optional, V): the extent is the summed area instead of the
/// vertex count.
Eigen::VectorXd tfce(const Eigen::VectorXd& values, const std::vector<std::pair<int, int>>& edges,
                     const TfceOptions& o = {}, const Eigen::VectorXd& area = {});

struct GroupMapOptions {
  int permutations = 1000;
  std::uint64_t seed = 1;
  bool tfce = true;
  TfceOptions tfce_options;
  int threads = 1;
};

struct GroupMaps {
  Eigen::VectorXd d, t, p, q_fdr;  ///< Cohen's d, GLM t, uncorrected p, FDR q
  Eigen::VectorXd p_max_t;         ///< family-wise p by the permutation distribution of max |t|
  Eigen::VectorXd tfce,
      p_tfce;  ///< TFCE of t and its family-wise p (max |TFCE|); empty when options.tfce is false
  std::vector<double> null_max_t, null_max_tfce;
  int permutations = 0, dof = 0;
};
/// All maps at once. Y: S×V (columns with a non-finite value are left out and get NaN), group: S labels in
/// {0, 1}, covariates: S×C. Freedman-Lane: the residuals of the covariates-only model are permuted, and the
/// full model is refitted (here as the equivalent refit of those residuals on the row-permuted design).
/// p-values count the unpermuted statistic once: (1 + #{null ≥ observed}) / (1 + permutations). Throws
/// InvalidInputError.
GroupMaps group_maps(const Eigen::MatrixXd& Y, const Eigen::VectorXi& group,
                     const Eigen::MatrixXd& covariates, const std::vector<std::pair<int, int>>& edges,
                     const GroupMapOptions& options = {}, const Eigen::VectorXd& area = {});

/// The largest |v_i| over the finite entries of `v` (0 when there is none): a permutation's maximum
/// statistic.
double max_abs_finite(const Eigen::VectorXd& v);

}  // namespace gcmap::learn
