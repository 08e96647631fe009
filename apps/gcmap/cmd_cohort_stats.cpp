// gcmap cohort stats: vertex-wise statistics of one cohort store, or of two (left and right hemisphere)
// corrected together: option parsing, one library call (stats::cohort_glm) and the outputs, which appear
// together or not at all (io::OutputSet). This file only adds the subcommand under a given `cohort` node, so
// that the cohort stage's own file can own that node.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "common.hpp"
#include "gcmap/cohort/learn/plots.hpp"
#include "gcmap/cohort/stats/cohort_glm.hpp"
#include "gcmap/cohort/stats/cohort_glm_report.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/formats.hpp"
#include "gcmap/io/gifti.hpp"
#include "gcmap/io/output_set.hpp"
#include "gcmap/io/text_table.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/util/number_format.hpp"

namespace gcmap::cli {

std::vector<Command> add_cohort_stats_commands(CLI::App* parent);

namespace {

using stats::CohortGlm;
using stats::SurfaceMaps;

struct StatsArgs {
  std::vector<std::string> stores;
  std::string attribute = "thickness", covariates, formula, design, contrast, out, truth, hemis;
  int permutations = 1000, smooth = 0, threads = 2;
  double fwhm = 0, cluster_p = 0.001;
  bool no_tfce = false, json_out = false;
  std::uint64_t seed = 1;
};

int run_stats(const StatsArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  stats::CohortGlmOptions o;
  o.attribute = a.attribute;
  o.formula = a.formula;
  o.covariates = split(a.covariates);
  o.design_csv = a.design;
  o.contrast = a.contrast;
  o.fwhm = a.fwhm;
  o.smooth_rounds = a.smooth;
  o.hemis = split(a.hemis);
  o.glm.permutations = a.permutations;
  o.glm.seed = a.seed;
  o.glm.tfce = !a.no_tfce;
  o.glm.threads = a.threads;
  o.glm.cluster_p = a.cluster_p;
  const std::vector<std::string> prefixes = stats::cohort_glm_file_prefixes(a.stores, o.hemis);
  // Outputs staged in a hidden folder and moved into place together at the end (nothing is left after an
  // error).
  io::OutputSet set;
  std::string dir;
  if (!a.out.empty()) {
    std::vector<std::string> inputs = a.stores;
    inputs.insert(inputs.end(), {a.design, a.contrast, a.truth});
    guard_outputs(inputs, {a.out + "/stats.csv", a.out + "/stats.json", a.out + "/clusters.csv"});
    dir = set.folder(a.out);
  }
  const std::set<std::string> planted =
      a.truth.empty() ? std::set<std::string>() : stats::read_planted_regions(a.truth);
  const CohortGlm r = stats::cohort_glm(a.stores, o);
  for (const auto& d : r.dropped) std::cerr << "gcmap: warning: subject " << d << " (left out)\n";
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json doc = stats::cohort_glm_report(r, o, a.stores.front(), planted, a.truth, seconds);
  if (!a.out.empty()) {
    std::vector<std::string> warnings;
    doc["significance_picture"] = stats::write_cohort_glm_maps(dir, prefixes, r, o, planted, warnings);
    for (const std::string& w : warnings) std::cerr << "gcmap: warning: " << w << "\n";
    io::write_file_atomic(dir + "/stats.csv", stats::cohort_glm_stats_csv(r));
    io::write_file_atomic(dir + "/clusters.csv", stats::cohort_glm_clusters_csv(r));
    write_json(dir + "/stats.json", doc);
    set.commit();
  }
  if (a.json_out)
    std::cout << doc.dump(2) << "\n";
  else
    std::cout << stats::cohort_glm_summary(r, doc);
  return 0;
}

}  // namespace

std::vector<Command> add_cohort_stats_commands(CLI::App* parent) {
  std::vector<Command> cmds;
  auto a = std::make_shared<StatsArgs>();
  CLI::App* c = parent->add_subcommand(
      "stats",
      "vertex-wise linear model: t or F maps, FDR, max-statistic, TFCE and cluster-wise p (Freedman-Lane)");
  c->add_option("store", a->stores, "cohort store (cohort.h5); two stores (lh, rh) are corrected together")
      ->required()
      ->expected(1, 2);
  c->add_option("--attribute", a->attribute, "attribute mapped")->default_val("thickness");
  c->add_option("--formula", a->formula,
                "design terms joined by '+': group and store covariates (\"group + age + sex\")");
  c->add_option("--covariates", a->covariates,
                "covariates of the store in the model, comma-separated (formula group + these)");
  c->add_option("--design", a->design,
                "design-matrix CSV (id, then one column per regressor; give the intercept yourself)");
  c->add_option("--contrast", a->contrast,
                "design column names (\"group\", \"-group\", \"age,sex\" = F-test), numbers (\"0 1 0\"; rows "
                "joined by ';' = "
                "F-test) or a file of rows")
      ->default_val("");
  c->add_option("--permutations", a->permutations,
                "permutations for max-statistic, TFCE and cluster p (0..1000000)")
      ->default_val(1000);
  c->add_option("--fwhm", a->fwhm,
                "smoothing on the template first: full width at half maximum in mm (heat kernel)")
      ->default_val(0);
  c->add_option("--smooth", a->smooth, "older smoothing: rounds of one-ring averaging first (0..1000)")
      ->default_val(0);
  c->add_option("--cluster-p", a->cluster_p,
                "cluster-forming threshold as an uncorrected p (0: no cluster table)")
      ->default_val(0.001);
  c->add_flag("--no-tfce", a->no_tfce, "max-statistic (and clusters) only");
  c->add_option("--hemi", a->hemis,
                "names of the stores' hemispheres, comma-separated (default lh,rh for two stores)");
  c->add_option("--threads", a->threads, "threads over permutations")->default_val(2);
  c->add_option("--seed", a->seed, "seed of the permutations")->default_val(1);
  c->add_option("-o,--out", a->out,
                "folder for stats.csv/json, clusters.csv, overlays (.func.gii, .mgh) and pictures");
  c->add_option("--truth", a->truth,
                "planted regions (a synth study's truth/effects.csv): precision/recall in the JSON");
  c->add_flag("--json", a->json_out, "print the JSON on stdout");
  c->footer(
      "Example: gcmap cohort stats lh/cohort.h5 rh/cohort.h5 --formula \"group + age + sex\" --contrast "
      "group --fwhm 10 -o res");
  cmds.push_back({c, [a] { return run_stats(*a); }});
  return cmds;
}

}  // namespace gcmap::cli
