#pragma once
// What `gcmap cohort stats` reports and writes of a cohort_glm result: stats.json (counts of significant
// vertices per correction, the model, per-region mean d, clusters, and the recovery of planted regions when a
// synthetic study's truth is given), stats.csv and clusters.csv, the overlays (GIfTI .func.gii and FreeSurfer
// .mgh per map) and the pictures, and the printed summary. Written once, in the library.
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "gcmap/cohort/stats/cohort_glm.hpp"

namespace gcmap::stats {

/// The planted regions of a synthetic study's truth (truth/effects.csv: region, planted 0/1, and when present
/// the planted size effect_mm or cohen_d): a region counts only when its planted size is not 0, so that a
/// null cohort (--effect-scale 0) flags nothing. Throws InvalidInputError naming the missing column.
std::set<std::string> read_planted_regions(const std::string& path);

/// The file-name prefix of each store's outputs: "" for one store without hemispheres, else "lh." / "rh."
/// (or the given `hemis`). Throws InvalidInputError for no store, more than two, or a hemisphere count or
/// names that do not fit.
std::vector<std::string> cohort_glm_file_prefixes(const std::vector<std::string>& stores,
                                                  const std::vector<std::string>& hemis);

/// stats.json of `r` (fitted with `o`; `store_name` the first store, `seconds` the time taken): subjects,
/// patients, model, significant {uncorrected, fdr, max_t, tfce}, max_abs_t, regions, clusters, surfaces,
/// smoothing, cluster_forming, dropped_subjects, and with a truth (`truth_name` non-empty) recovery
/// {planted_regions, regions_found, region/vertex precision and recall}.
nlohmann::json cohort_glm_report(const CohortGlm& r, const CohortGlmOptions& o, const std::string& store_name,
                                 const std::set<std::string>& planted, const std::string& truth_name,
                                 double seconds);

/// stats.csv: per vertex d, t (or F), p, q_fdr, p_max_t, tfce, p_tfce, effect, cluster (and hemi for two
/// surfaces).
std::string cohort_glm_stats_csv(const CohortGlm& r);
/// clusters.csv: one row per cluster of the table.
std::string cohort_glm_clusters_csv(const CohortGlm& r);

/// Every surface's overlays and pictures into `dir`, named with `prefixes` (cohort_glm_file_prefixes).
/// Returns the significance picture's legend {classes, planted_not_found_vertices}; a template that cannot
/// be mapped adds a line to `warnings` instead of its planar picture.
nlohmann::json write_cohort_glm_maps(const std::string& dir, const std::vector<std::string>& prefixes,
                                     const CohortGlm& r, const CohortGlmOptions& o,
                                     const std::set<std::string>& planted,
                                     std::vector<std::string>& warnings);

/// The printed summary: counts per correction and the first ten clusters.
std::string cohort_glm_summary(const CohortGlm& r, const nlohmann::json& report);

}  // namespace gcmap::stats
