#include "gcmap/cohort/stats/cohort_glm_report.hpp"

#include <cmath>
#include <cstdio>
#include <map>

#include "gcmap/cohort/learn/plots.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/formats.hpp"
#include "gcmap/io/gifti.hpp"
#include "gcmap/io/text_table.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/util/number_format.hpp"

namespace gcmap::stats {
namespace {

using nlohmann::json;

int count_sig(const Eigen::VectorXd& p) {
  int n = 0;
  for (Eigen::Index i = 0; i < p.size(); ++i) n += std::isfinite(p(i)) && p(i) <= 0.05;
  return n;
}

// The template's atlas as Labels (for the pictures).
Labels atlas_of(const SurfaceMaps& s) {
  Labels l;
  l.ids = s.labels;
  for (size_t k = 0; k < s.label_ids.size() && k < s.label_names.size(); ++k)
    l.table.entries.push_back(make_label_entry(s.label_ids[k], s.label_names[k]));
  return l;
}

}  // namespace

// The planted regions of a synthetic study's truth (region, planted 0/1, and when present the planted size:
// effect_mm or cohen_d): a region counts only when its planted size is not 0, so that a null cohort
// (--effect-scale 0) flags nothing.
std::set<std::string> read_planted_regions(const std::string& path) {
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

std::vector<std::string> cohort_glm_file_prefixes(const std::vector<std::string>& stores,
                                                  const std::vector<std::string>& hemis) {
  if (stores.empty() || stores.size() > 2)
    throw InvalidInputError("cohort stats: give one store, or two (left and right hemisphere)");
  if (!hemis.empty() && hemis.size() != stores.size())
    throw InvalidInputError("cohort stats: --hemi names one hemisphere per store");
  std::vector<std::string> prefixes;
  for (size_t k = 0; k < stores.size(); ++k)
    prefixes.push_back(!hemis.empty() ? hemis[k] + "." : (stores.size() == 2 ? (k ? "rh." : "lh.") : ""));
  if (prefixes.size() == 2 && prefixes[0] == prefixes[1])
    throw InvalidInputError("cohort stats: the two stores need two --hemi names");
  return prefixes;
}

json cohort_glm_report(const CohortGlm& r, const CohortGlmOptions& o, const std::string& store_name,
                       const std::set<std::string>& planted, const std::string& truth_name, double seconds) {
  const std::string stat_name = r.f_test ? "F" : "t";
  int sig_p = 0, sig_q = 0, sig_fwe = 0, sig_tfce = 0, V = 0;
  double max_abs = 0;
  for (const SurfaceMaps& s : r.surfaces) {
    sig_p += count_sig(s.p), sig_q += count_sig(s.q_fdr), sig_fwe += count_sig(s.p_fwe);
    if (s.p_tfce.size()) sig_tfce += count_sig(s.p_tfce);
    V += s.mesh.num_vertices();
    max_abs = std::max(max_abs, learn::max_abs_finite(s.stat));
  }
  // Per region: mean d and family-wise significant vertices.
  json regions = json::array();
  int sig = 0, sig_in = 0, in = 0, found = 0, found_in = 0;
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
  json surfaces = json::array();
  for (const SurfaceMaps& s : r.surfaces)
    surfaces.push_back({{"store", s.store},
                        {"hemi", s.hemi},
                        {"vertices", s.mesh.num_vertices()},
                        {"area_mm2", s.area.sum()}});
  json clusters = json::array();
  for (const auto& c : r.clusters)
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
  json contrast = json::array();
  for (Eigen::Index i = 0; i < r.contrast.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < r.contrast.cols(); ++j) row.push_back(r.contrast(i, j));
    contrast.push_back(row);
  }
  json doc = {
      {"store", store_name},
      {"attribute", o.attribute},
      {"subjects", r.ids.size()},
      {"patients", r.patients},
      {"covariates", o.covariates},
      {"permutations", o.glm.permutations},
      {"dof", r.df2},
      {"vertices", V},
      {"significant", {{"uncorrected", sig_p}, {"fdr", sig_q}, {"max_t", sig_fwe}, {"tfce", sig_tfce}}},
      {"max_abs_t", max_abs},
      {"regions", regions},
      {"seconds", {{"total", seconds}}},
      {"model",
       {{"formula", r.formula},
        {"columns", r.design.columns},
        {"contrast", contrast},
        {"test", stat_name},
        {"df", {r.df1, r.df2}}}},
      {"smoothing",
       {{"fwhm_mm", o.fwhm}, {"steps", r.smoothing_steps}, {"one_ring_rounds", o.smooth_rounds}}},
      {"cluster_forming", {{"p", r.cluster_p}, {"threshold_" + stat_name, r.cluster_threshold}}},
      {"clusters", clusters},
      {"surfaces", surfaces},
      {"dropped_subjects", r.dropped}};
  if (!truth_name.empty()) {
    auto ratio = [](int x, int y) { return y ? static_cast<double>(x) / y : std::nan(""); };
    doc["recovery"] = {{"truth", truth_name},
                       {"map", !o.glm.tfce ? "max_t" : "tfce"},
                       {"planted_regions", planted.size()},
                       {"regions_found", found},
                       {"region_precision", ratio(found_in, found)},
                       {"region_recall", ratio(found_in, static_cast<int>(planted.size()))},
                       {"vertex_precision", ratio(sig_in, sig)},
                       {"vertex_recall", ratio(sig_in, in)}};
  }
  return doc;
}

std::string cohort_glm_stats_csv(const CohortGlm& r) {
  const std::string stat_name = r.f_test ? "F" : "t";
  // stats.csv: the older columns first (t and p_max_t hold F and its FWE p for an F-contrast, named so).
  std::string csv = "vertex,d," + stat_name + ",p,q_fdr,p_max_" + stat_name + ",tfce,p_tfce,effect,cluster" +
                    (r.surfaces.size() > 1 ? ",hemi\n" : "\n");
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
  return csv;
}

std::string cohort_glm_clusters_csv(const CohortGlm& r) {
  const std::string stat_name = r.f_test ? "F" : "t";
  std::string ccsv = "cluster,hemi,sign,vertices,area_mm2,peak_vertex,peak_" + stat_name +
                     ",peak_p,peak_region,regions,p_cluster\n";
  for (const auto& c : r.clusters)
    ccsv += std::to_string(c.number) + "," + c.hemi + "," + std::to_string(c.sign) + "," +
            std::to_string(c.vertices) + "," + util::format_double(c.area) + "," +
            std::to_string(c.peak_vertex) + "," + util::format_double(c.peak_stat) + "," +
            util::format_double(c.peak_p) + ",\"" + c.peak_region + "\",\"" + c.regions + "\"," +
            util::format_double(c.p_fwe) + "\n";
  return ccsv;
}

json write_cohort_glm_maps(const std::string& dir, const std::vector<std::string>& prefixes,
                           const CohortGlm& r, const CohortGlmOptions& o,
                           const std::set<std::string>& planted, std::vector<std::string>& warnings) {
  const bool F = r.f_test;
  const std::string stat_name = F ? "F" : "t";
  int planted_not_found = 0;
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
    ro.title = "Cohen's d (" + o.attribute + ", patients - controls)" + on;
    learn::render_vertex_map(base + "map_d.png", s.mesh, s.d, 0, "d", ro);
    ro.title = (F ? "F (" : "group t (") + o.attribute + "), " + r.formula + on;
    learn::render_vertex_map(base + "map_" + stat_name + ".png", s.mesh, s.stat, 0, stat_name, ro);
    if (s.p_tfce.size()) {
      Eigen::VectorXd sp(s.p_tfce.size());
      for (Eigen::Index v = 0; v < sp.size(); ++v)
        sp(v) = std::isfinite(s.p_tfce(v)) ? (F || s.stat(v) >= 0 ? 1 : -1) * -std::log10(s.p_tfce(v))
                                           : std::nan("");
      ro.title = "TFCE family-wise -log10 p, signed (" + std::to_string(o.glm.permutations) +
                 " permutations; 1.3 = p 0.05)" + on;
      learn::render_vertex_map(base + "map_tfce.png", s.mesh, sp,
                               std::max(1.5, -std::log10(1.0 / (1 + o.glm.permutations))), "-log10 p", ro);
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
    const std::string warning = learn::draw_on_template(
        base + "map_significant.png", s.mesh, atlas_of(s), cls,
        planted.empty() ? "planar map; red: t > 0, blue: t < 0; lines: atlas graph"
                        : "planar map; red: planted, blue: not planted, pink: missed",
        std::string(s.p_tfce.size() ? "TFCE" : "max-" + stat_name) + "-significant vertices (p <= 0.05, " +
            std::to_string(o.glm.permutations) + " permutations) on " + s.template_name + on);
    if (!warning.empty()) warnings.push_back(warning);
  }
  return {{"classes", legend}, {"planted_not_found_vertices", planted_not_found}};
}

std::string cohort_glm_summary(const CohortGlm& r, const json& report) {
  const std::string stat_name = r.f_test ? "F" : "t";
  const json& sig = report["significant"];
  char line[512];
  std::snprintf(
      line, sizeof line,
      "%zu subjects, %d vertices, %s (%s-test, df %d/%d): significant vertices at 0.05: uncorrected %d, "
      "FDR %d, max-%s %d, TFCE %d "
      "(%d permutations, %.1f s); %zu clusters at p < %g\n",
      r.ids.size(), report["vertices"].get<int>(), r.formula.c_str(), stat_name.c_str(), r.df1, r.df2,
      sig["uncorrected"].get<int>(), sig["fdr"].get<int>(), stat_name.c_str(), sig["max_t"].get<int>(),
      sig["tfce"].get<int>(), report["permutations"].get<int>(), report["seconds"]["total"].get<double>(),
      r.clusters.size(), r.cluster_p);
  std::string out = line;
  for (size_t i = 0; i < r.clusters.size() && i < 10; ++i) {
    const auto& c = r.clusters[i];
    std::snprintf(line, sizeof line,
                  "  cluster %d%s%s: %.1f mm2, %d vertices, peak %s %.2f at vertex %d (%s), cluster p %.4f\n",
                  c.number, c.hemi.empty() ? "" : " ", c.hemi.c_str(), c.area, c.vertices, stat_name.c_str(),
                  c.peak_stat, c.peak_vertex, c.peak_region.c_str(), c.p_fwe);
    out += line;
  }
  return out;
}

}  // namespace gcmap::stats
