#pragma once
// `gcmap cohort stats` as one library call: a vertex-wise linear model over one cohort store, or over two
// stores of the same subjects (left and right hemisphere) with the family-wise correction taken across both
// (the maximum statistic, TFCE and cluster area of a permutation are the largest over both surfaces, as
// PALM's -corrmod and mri_glmfit-sim's --2spaces do). The store holds one template surface; the two
// hemispheres are two stores.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "gcmap/cohort/cohort_store.hpp"
#include "gcmap/cohort/stats/glm.hpp"
#include "gcmap/mesh/mesh.hpp"

namespace gcmap::stats {

struct CohortGlmOptions {
  std::string attribute = "thickness";
  std::string formula;                  ///< "group + age + sex"; empty: "group" plus `covariates`
  std::vector<std::string> covariates;  ///< the older form of the formula (group + these)
  std::string design_csv;               ///< instead of the formula: a design-matrix CSV (read_design_csv)
  std::string contrast;                 ///< parse_contrast; empty: "group" (or, with a design CSV, required)
  double fwhm = 0;                      ///< smoothing on each template first (smooth_fwhm), mm
  int smooth_rounds = 0;                ///< the older smoothing: rounds of one-ring averaging (0..1000)
  std::vector<std::string>
      hemis;  ///< a name per store ("lh", "rh"); empty: none for one store, lh/rh for two
  GlmOptions glm;
};

/// One surface's maps (its template and the maps restricted to its vertices).
struct SurfaceMaps {
  std::string store, hemi, template_name;
  Mesh mesh;
  Eigen::VectorXi labels;
  std::vector<int> label_ids;
  std::vector<std::string> label_names;
  Eigen::VectorXd area;  ///< vertex areas (mm²)
  Eigen::VectorXd d;     ///< Cohen's d (patients − controls) when both groups are present, else NaN
  Eigen::VectorXd effect, stat, p, q_fdr,
      p_fwe;                                  ///< effect c·b (t only), t or F, p, FDR q, max-statistic FWE p
  Eigen::VectorXd tfce, p_tfce;               ///< empty without TFCE
  Eigen::VectorXi cluster;                    ///< 0, or the 1-based row of the cluster table
  std::string region_name(int vertex) const;  ///< the atlas region at a vertex ("" when unlabelled)
};

struct ClusterRow {
  int number = 0;  ///< 1-based, largest area first
  std::string hemi;
  int sign = 1, vertices = 0, peak_vertex = -1;  ///< peak_vertex: on its own surface
  double area = 0, peak_stat = 0, peak_p = 1, p_fwe = 1;
  std::string peak_region, regions;  ///< regions: "name 62%; name 38%" by area
};

struct CohortGlm {
  std::string formula;  ///< as used ("group + age"), or the design CSV
  Design design;
  Eigen::MatrixXd contrast;
  bool f_test = false;
  int df1 = 1, df2 = 0, permutations = 0, smoothing_steps = 0, patients = -1;
  std::vector<std::string> ids;      ///< subjects in the model, in row order
  std::vector<std::string> dropped;  ///< "ID: reason" for every subject of the stores left out
  std::vector<SurfaceMaps> surfaces;
  std::vector<ClusterRow> clusters;
  double cluster_p = 0, cluster_threshold = 0;
};

/// Reads the stores, validates everything (template coordinates finite, the attribute present, the design,
/// the contrast, the smoothing) before any computation, joins the subjects by id (status 1 in every store;
/// with a `group` term only controls and patients), leaves out — into `dropped` — a subject whose map is not
/// finite at more than half of the vertices that most subjects cover (a failed registration must not blank
/// every vertex), smooths, fits and permutes. Throws InvalidInputError / IoError naming the store, subject or
/// vertex.
CohortGlm cohort_glm(const std::vector<std::string>& stores, const CohortGlmOptions& options);

}  // namespace gcmap::stats
