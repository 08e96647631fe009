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

#include "cohort_pictures.hpp"
#include "common.hpp"
#include "gcmap/cohort/learn/plots.hpp"
#include "gcmap/cohort/stats/cohort_glm.hpp"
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

// The planted regions of a synthetic study's truth (region, planted 0/1, and when present the planted size:
// effect_mm or cohen_d): a region counts only when its planted size is not 0, so that a null cohort
// (--effect-scale 0) flags nothing.
std::set<std::string> read_planted(const std::string& path) {
  std::set<std::string> planted;
  const io::TextTable t = io::read_text_table(path);
  const int rc = t.column("region"), pc = t.column("planted");
  if (rc < 0 || pc < 0)
    throw InvalidInputError(path + ": no column 'region' or 'planted' (expected region, planted)");
  const int sc = t.column("effect_mm") >= 0 ? t.column("effect_mm") : t.column("cohen_d");
  for (const auto& row : t.rows) {
    if (row[static_cast<size_t>(pc)] != "1") continue;
    if (sc >= 0) {
      char* end = nullptr;
      const double x = std::strtod(row[static_cast<size_t>(sc)].c_str(), &end);
      if (end != row[static_cast<size_t>(sc)].c_str() && x == 0) continue;
    }
    planted.insert(row[static_cast<size_t>(rc)]);
  }
  return planted;
}

CohortStore template_store(const SurfaceMaps& s) {
  CohortStore c;
  c.template_mesh = s.mesh;
  c.template_labels.ids = s.labels;
  for (size_t k = 0; k < s.label_ids.size() && k < s.label_names.size(); ++k)
    c.template_labels.table.entries.push_back(make_label_entry(s.label_ids[k], s.label_names[k]));
  c.template_name = s.template_name;
  return c;
}

int count_sig(const Eigen::VectorXd& p) {
  int n = 0;
  for (Eigen::Index i = 0; i < p.size(); ++i) n += std::isfinite(p(i)) && p(i) <= 0.05;
  return n;
}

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
  if (a.stores.empty() || a.stores.size() > 2)
    throw InvalidInputError("cohort stats: give one store, or two (left and right hemisphere)");
  if (!o.hemis.empty() && o.hemis.size() != a.stores.size())
    throw InvalidInputError("cohort stats: --hemi names one hemisphere per store");
  std::vector<std::string>
      prefixes;  // of each surface's files: "" for one store without --hemi, else "lh." / "rh."
  for (size_t k = 0; k < a.stores.size(); ++k)
    prefixes.push_back(!o.hemis.empty() ? o.hemis[k] + "."
                                        : (a.stores.size() == 2 ? (k ? "rh." : "lh.") : ""));
  if (prefixes.size() == 2 && prefixes[0] == prefixes[1])
    throw InvalidInputError("cohort stats: the two stores need two --hemi names");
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
  const std::set<std::string> planted = a.truth.empty() ? std::set<std::string>() : read_planted(a.truth);
  const CohortGlm r = stats::cohort_glm(a.stores, o);
  for (const auto& d : r.dropped) std::cerr << "gcmap: warning: subject " << d << " (left out)\n";
  const bool F = r.f_test;
  const std::string stat_name = F ? "F" : "t";
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int sig_p = 0, sig_q = 0, sig_fwe = 0, sig_tfce = 0, V = 0;
  double max_abs = 0;
  for (const SurfaceMaps& s : r.surfaces) {
    sig_p += count_sig(s.p), sig_q += count_sig(s.q_fdr), sig_fwe += count_sig(s.p_fwe);
    if (s.p_tfce.size()) sig_tfce += count_sig(s.p_tfce);
    V += s.mesh.num_vertices();
    for (Eigen::Index v = 0; v < s.stat.size(); ++v)
      if (std::isfinite(s.stat(v))) max_abs = std::max(max_abs, std::abs(s.stat(v)));
  }
  // Per region: mean d and family-wise significant vertices.
  json regions = json::array();
  int sig = 0, sig_in = 0, in = 0, found = 0, found_in = 0, planted_not_found = 0;
  for (const SurfaceMaps& s : r.surfaces) {
    const Eigen::VectorXd& psig = s.p_tfce.size() ? s.p_tfce : s.p_fwe;
    std::map<int, std::vector<int>> by;
    for (Eigen::Index v = 0; v < s.labels.size(); ++v)
      if (s.labels(v) >= 0) by[s.labels(v)].push_back(static_cast<int>(v));
    for (auto& [id, vs] : by) {
      const std::string name = s.region_name(vs.front());
      double sd = 0;
      int n = 0, st = 0, stf = 0, ss = 0;
      for (int v : vs) {
        ss += std::isfinite(psig(v)) && psig(v) <= 0.05;
        if (!std::isfinite(s.stat(v))) continue;
        if (std::isfinite(s.d(v))) sd += s.d(v), ++n;
        st += s.p_fwe(v) <= 0.05;
        if (s.p_tfce.size()) stf += s.p_tfce(v) <= 0.05;
      }
      json row = {{"region", name},
                  {"vertices", vs.size()},
                  {"mean_d", n ? sd / n : std::nan("")},
                  {"significant_max_t", st},
                  {"significant_tfce", stf}};
      if (!s.hemi.empty()) row["hemi"] = s.hemi;
      regions.push_back(row);
      const bool p = planted.count(name) > 0;
      sig += ss, sig_in += p ? ss : 0, in += p ? static_cast<int>(vs.size()) : 0;
      if (2 * ss > static_cast<int>(vs.size())) ++found, found_in += p;
    }
  }
  json surfaces = json::array(), clusters = json::array();
  for (const SurfaceMaps& s : r.surfaces)
    surfaces.push_back({{"store", s.store},
                        {"hemi", s.hemi},
                        {"vertices", s.mesh.num_vertices()},
                        {"area_mm2", s.area.sum()}});
  std::string ccsv = "cluster,hemi,sign,vertices,area_mm2,peak_vertex,peak_" + stat_name +
                     ",peak_p,peak_region,regions,p_cluster\n";
  for (const auto& c : r.clusters) {
    clusters.push_back({{"cluster", c.number},
                        {"hemi", c.hemi},
                        {"sign", c.sign},
                        {"vertices", c.vertices},
                        {"area_mm2", c.area},
                        {"peak_vertex", c.peak_vertex},
                        {"peak_" + stat_name, c.peak_stat},
                        {"peak_p", c.peak_p},
                        {"peak_region", c.peak_region},
                        {"regions", c.regions},
                        {"p_cluster", c.p_fwe}});
    ccsv += std::to_string(c.number) + "," + c.hemi + "," + std::to_string(c.sign) + "," +
            std::to_string(c.vertices) + "," + util::format_double(c.area) + "," +
            std::to_string(c.peak_vertex) + "," + util::format_double(c.peak_stat) + "," +
            util::format_double(c.peak_p) + ",\"" + c.peak_region + "\",\"" + c.regions + "\"," +
            util::format_double(c.p_fwe) + "\n";
  }
  json contrast = json::array();
  for (Eigen::Index i = 0; i < r.contrast.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < r.contrast.cols(); ++j) row.push_back(r.contrast(i, j));
    contrast.push_back(row);
  }
  json doc = {
      {"store", a.stores.front()},
      {"attribute", a.attribute},
      {"subjects", r.ids.size()},
      {"patients", r.patients},
      {"covariates", o.covariates},
      {"permutations", a.permutations},
      {"dof", r.df2},
      {"vertices", V},
      {"significant", {{"uncorrected", sig_p}, {"fdr", sig_q}, {"max_t", sig_fwe}, {"tfce", sig_tfce}}},
      {"max_abs_t", max_abs},
      {"regions", regions},
      {"seconds", {{"total", secs}}},
      {"model",
       {{"formula", r.formula},
        {"columns", r.design.columns},
        {"contrast", contrast},
        {"test", stat_name},
        {"df", {r.df1, r.df2}}}},
      {"smoothing", {{"fwhm_mm", a.fwhm}, {"steps", r.smoothing_steps}, {"one_ring_rounds", a.smooth}}},
      {"cluster_forming", {{"p", r.cluster_p}, {"threshold_" + stat_name, r.cluster_threshold}}},
      {"clusters", clusters},
      {"surfaces", surfaces},
      {"dropped_subjects", r.dropped}};
  if (!a.truth.empty()) {
    auto ratio = [](int x, int y) { return y ? static_cast<double>(x) / y : std::nan(""); };
    doc["recovery"] = {{"truth", a.truth},
                       {"map", a.no_tfce ? "max_t" : "tfce"},
                       {"planted_regions", planted.size()},
                       {"regions_found", found},
                       {"region_precision", ratio(found_in, found)},
                       {"region_recall", ratio(found_in, static_cast<int>(planted.size()))},
                       {"vertex_precision", ratio(sig_in, sig)},
                       {"vertex_recall", ratio(sig_in, in)}};
  }
  if (!a.out.empty()) {
    // stats.csv: the older columns first (t and p_max_t hold F and its FWE p for an F-contrast, named so).
    std::string csv = "vertex,d," + stat_name + ",p,q_fdr,p_max_" + stat_name +
                      ",tfce,p_tfce,effect,cluster" + (r.surfaces.size() > 1 ? ",hemi\n" : "\n");
    for (const SurfaceMaps& s : r.surfaces)
      for (Eigen::Index v = 0; v < s.stat.size(); ++v) {
        csv += std::to_string(v) + "," + util::format_double(s.d(v)) + "," + util::format_double(s.stat(v)) +
               "," + util::format_double(s.p(v)) + "," + util::format_double(s.q_fdr(v)) + "," +
               util::format_double(s.p_fwe(v)) + "," +
               (s.tfce.size() ? util::format_double(s.tfce(v)) + "," + util::format_double(s.p_tfce(v))
                              : std::string(",")) +
               "," + (s.effect.size() ? util::format_double(s.effect(v)) : std::string()) + "," +
               std::to_string(s.cluster(v)) + (r.surfaces.size() > 1 ? "," + s.hemi + "\n" : "\n");
      }
    json legend = json::array();
    for (size_t k = 0; k < r.surfaces.size(); ++k) {
      const SurfaceMaps& s = r.surfaces[k];
      const std::string base = dir + "/" + prefixes[k];
      // Overlays: every map as GIfTI (Workbench, nibabel) and as FreeSurfer .mgh (Freeview, mri_glmfit's
      // sig.mgh).
      Eigen::VectorXd sigmap(s.p.size());  // −log10 p, signed by t (mri_glmfit's sig)
      for (Eigen::Index v = 0; v < s.p.size(); ++v)
        sigmap(v) = std::isfinite(s.p(v))
                        ? (F || s.stat(v) >= 0 ? 1 : -1) * -std::log10(std::max(s.p(v), 1e-300))
                        : std::nan("");
      std::vector<std::pair<std::string, Eigen::VectorXd>> maps = {{"d", s.d},
                                                                   {stat_name, s.stat},
                                                                   {"sig", sigmap},
                                                                   {"p", s.p},
                                                                   {"q_fdr", s.q_fdr},
                                                                   {"p_max_" + stat_name, s.p_fwe},
                                                                   {"cluster", s.cluster.cast<double>()}};
      if (s.effect.size()) maps.emplace_back("effect", s.effect);
      if (s.tfce.size()) maps.emplace_back("tfce", s.tfce), maps.emplace_back("p_tfce", s.p_tfce);
      for (const auto& [name, values] : maps) {
        io::write_gifti_values(base + name + ".func.gii", values);
        io::write_file_atomic(base + name + ".mgh", io::serialize_freesurfer_mgh(values));
      }
      RenderOptions ro;
      const std::string on = s.hemi.empty() ? "" : " (" + s.hemi + ")";
      ro.title = "Cohen's d (" + a.attribute + ", patients - controls)" + on;
      learn::render_vertex_map(base + "map_d.png", s.mesh, s.d, 0, "d", ro);
      ro.title = (F ? "F (" : "group t (") + a.attribute + "), " + r.formula + on;
      learn::render_vertex_map(base + "map_" + stat_name + ".png", s.mesh, s.stat, 0, stat_name, ro);
      if (s.p_tfce.size()) {
        Eigen::VectorXd sp(s.p_tfce.size());
        for (Eigen::Index v = 0; v < sp.size(); ++v)
          sp(v) = std::isfinite(s.p_tfce(v)) ? (F || s.stat(v) >= 0 ? 1 : -1) * -std::log10(s.p_tfce(v))
                                             : std::nan("");
        ro.title = "TFCE family-wise -log10 p, signed (" + std::to_string(a.permutations) +
                   " permutations; 1.3 = p 0.05)" + on;
        learn::render_vertex_map(base + "map_tfce.png", s.mesh, sp,
                                 std::max(1.5, -std::log10(1.0 / (1 + a.permutations))), "-log10 p", ro);
      }
      // The family-wise significant vertices on the template and its planar map, with the planted regions
      // when the truth plants any: found (red), missed (pink), outside them (blue).
      const Eigen::VectorXd& psig = s.p_tfce.size() ? s.p_tfce : s.p_fwe;
      Labels cls;
      cls.ids.resize(s.mesh.num_vertices());
      if (planted.empty())
        cls.table.entries = {{0, "not significant", 225, 225, 225},
                             {1, "significant, t > 0", 200, 30, 30},
                             {2, "significant, t < 0", 40, 80, 200}};
      else
        cls.table.entries = {{0, "not significant", 225, 225, 225},
                             {1, "significant, planted", 200, 30, 30},
                             {2, "significant, not planted", 40, 80, 200},
                             {3, "planted, not found", 245, 175, 175}};
      std::set<int> used;
      for (int v = 0; v < s.mesh.num_vertices(); ++v) {
        const bool sv = std::isfinite(psig(v)) && psig(v) <= 0.05;
        if (planted.empty())
          cls.ids[v] = sv ? (F || s.stat(v) > 0 ? 1 : 2) : 0;
        else {
          const bool p = planted.count(s.region_name(v)) > 0;
          cls.ids[v] = sv ? (p ? 1 : 2) : (p ? 3 : 0);
        }
        used.insert(cls.ids[v]);
        planted_not_found += cls.ids[v] == 3;
      }
      for (const auto& e : cls.table.entries)
        if (used.count(e.id)) legend.push_back(e.name);
      draw_on_template(base + "map_significant.png", template_store(s), cls,
                       planted.empty() ? "planar map; red: t > 0, blue: t < 0; lines: atlas graph"
                                       : "planar map; red: planted, blue: not planted, pink: missed",
                       std::string(s.p_tfce.size() ? "TFCE" : "max-" + stat_name) +
                           "-significant vertices (p <= 0.05, " + std::to_string(a.permutations) +
                           " permutations) on " + s.template_name + on);
    }
    doc["significance_picture"] = {{"classes", legend}, {"planted_not_found_vertices", planted_not_found}};
    io::write_file_atomic(dir + "/stats.csv", csv);
    io::write_file_atomic(dir + "/clusters.csv", ccsv);
    write_json(dir + "/stats.json", doc);
    set.commit();
  }
  if (a.json_out)
    std::cout << doc.dump(2) << "\n";
  else {
    std::printf(
        "%zu subjects, %d vertices, %s (%s-test, df %d/%d): significant vertices at 0.05: uncorrected %d, "
        "FDR %d, max-%s %d, TFCE %d "
        "(%d permutations, %.1f s); %zu clusters at p < %g\n",
        r.ids.size(), V, r.formula.c_str(), stat_name.c_str(), r.df1, r.df2, sig_p, sig_q, stat_name.c_str(),
        sig_fwe, sig_tfce, a.permutations, secs, r.clusters.size(), r.cluster_p);
    for (size_t i = 0; i < r.clusters.size() && i < 10; ++i) {
      const auto& c = r.clusters[i];
      std::printf("  cluster %d%s%s: %.1f mm2, %d vertices, peak %s %.2f at vertex %d (%s), cluster p %.4f\n",
                  c.number, c.hemi.empty() ? "" : " ", c.hemi.c_str(), c.area, c.vertices, stat_name.c_str(),
                  c.peak_stat, c.peak_vertex, c.peak_region.c_str(), c.p_fwe);
    }
  }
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
