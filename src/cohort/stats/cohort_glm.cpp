#include "gcmap/cohort/stats/cohort_glm.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "gcmap/cohort/attributes.hpp"
#include "gcmap/cohort/learn/features.hpp"
#include "gcmap/cohort/learn/group_stats.hpp"
#include "gcmap/cohort/stats/smooth_fwhm.hpp"
#include "gcmap/errors.hpp"

namespace gcmap::stats {

std::string SurfaceMaps::region_name(int v) const {
  if (v < 0 || v >= labels.size()) return "";
  for (size_t k = 0; k < label_ids.size() && k < label_names.size(); ++k)
    if (label_ids[k] == labels(v)) return label_names[k];
  return labels(v) >= 0 ? "label" + std::to_string(labels(v)) : "";
}

namespace {

bool uses_group(const std::string& formula) {
  std::string f = "+" + formula + "+";
  f.erase(std::remove_if(f.begin(), f.end(), [](char c) { return c == ' ' || c == '\t'; }), f.end());
  return f.find("+group+") != std::string::npos;
}

}  // namespace

CohortGlm cohort_glm(const std::vector<std::string>& stores, const CohortGlmOptions& o) {
  if (stores.empty() || stores.size() > 2)
    throw InvalidInputError("cohort stats: give one store, or two (left and right hemisphere)");
  if (!o.hemis.empty() && o.hemis.size() != stores.size())
    throw InvalidInputError("cohort stats: " + std::to_string(o.hemis.size()) + " hemisphere names for " +
                            std::to_string(stores.size()) + " stores");
  if (o.smooth_rounds < 0 || o.smooth_rounds > 1000)
    throw InvalidInputError(
        "cohort stats: --smooth (rounds of one-ring averaging) must lie in 0..1000, not " +
        std::to_string(o.smooth_rounds));
  if (o.smooth_rounds > 0 && o.fwhm != 0)
    throw InvalidInputError("cohort stats: give --fwhm or --smooth, not both");
  if (!std::isfinite(o.fwhm) || o.fwhm < 0)
    throw InvalidInputError("cohort stats: --fwhm must be a finite width >= 0 mm");
  if (o.glm.permutations < 0 || o.glm.permutations > 1000000)
    throw InvalidInputError("cohort stats: --permutations must lie in 0..1000000");
  if (o.glm.threads < 1 || o.glm.threads > 256)
    throw InvalidInputError("cohort stats: --threads must lie in 1..256");
  if (!o.design_csv.empty() && (!o.formula.empty() || !o.covariates.empty()))
    throw InvalidInputError("cohort stats: give a formula or a design CSV, not both");
  if (!o.formula.empty() && !o.covariates.empty())
    throw InvalidInputError("cohort stats: give --formula or --covariates, not both");
  if (!o.design_csv.empty() && o.contrast.empty())
    throw InvalidInputError("cohort stats: a design CSV needs a --contrast");
  CohortGlm r;
  r.formula = o.formula;
  if (r.formula.empty() && o.design_csv.empty()) {
    r.formula = "group";
    for (const auto& c : o.covariates) r.formula += " + " + c;
  }
  const bool group_term = o.design_csv.empty() && uses_group(r.formula);
  // Read and check every store before any work.
  std::vector<CohortStore> cohorts;
  std::vector<int> attr;
  for (size_t k = 0; k < stores.size(); ++k) {
    cohorts.push_back(read_cohort_store(stores[k]));
    const CohortStore& c = cohorts.back();
    for (Eigen::Index v = 0; v < c.template_mesh.V.rows(); ++v)
      if (!c.template_mesh.V.row(v).allFinite())
        throw InvalidInputError(stores[k] + ": template vertex " + std::to_string(v) +
                                " has a coordinate that is not finite");
    if (c.vertices() == 0 || c.template_mesh.num_faces() == 0)
      throw InvalidInputError(stores[k] + ": the template has no triangles");
    try {
      attr.push_back(c.attribute(o.attribute));
    } catch (const InvalidInputError& e) {
      throw InvalidInputError(stores[k] + ": " + e.what());
    }
  }
  // Subjects: status 1 in every store (and control/patient with a group term), in the first store's order.
  const CohortStore& c0 = cohorts.front();
  std::vector<std::vector<int>> rows(cohorts.size());
  std::vector<std::string> ids, groups;
  std::vector<std::vector<int>> covered(
      cohorts.size());  // per store: vertices finite in more than half of the subjects
  for (size_t k = 0; k < cohorts.size(); ++k) {
    const Eigen::MatrixXf& D = cohorts[k].data[static_cast<size_t>(attr[k])];
    for (Eigen::Index v = 0; v < D.cols(); ++v)
      if (2 * D.col(v).array().isFinite().count() > D.rows()) covered[k].push_back(static_cast<int>(v));
  }
  for (int s = 0; s < c0.subjects(); ++s) {
    const std::string& id = c0.subject_ids[static_cast<size_t>(s)];
    if (c0.status.size() && c0.status(s) != 1) {
      r.dropped.push_back(id + ": not registered (status " + std::to_string(c0.status(s)) + ") in " +
                          stores[0]);
      continue;
    }
    // The spellings classify reads (HC, CN, Patient, AD, 0/1, ...), case-insensitively; kept as
    // control/patient.
    const int cls = learn::group_class(c0.groups[static_cast<size_t>(s)]);
    const std::string g = cls == 0 ? "control" : cls == 1 ? "patient" : c0.groups[static_cast<size_t>(s)];
    if (group_term && cls != 0 && cls != 1) {
      r.dropped.push_back(id + ": group '" + g + "' is neither a control nor a patient spelling");
      continue;
    }
    std::vector<int> at = {s};
    for (size_t k = 1; k < cohorts.size(); ++k) {
      const auto& sk = cohorts[k].subject_ids;
      const auto it = std::find(sk.begin(), sk.end(), id);
      const int row = it == sk.end() ? -1 : static_cast<int>(it - sk.begin());
      if (row < 0 || (cohorts[k].status.size() && cohorts[k].status(row) != 1)) {
        r.dropped.push_back(id + ": " + (row < 0 ? "not in " : "not registered in ") + stores[k]);
        at.clear();
        break;
      }
      at.push_back(row);
    }
    if (at.empty()) continue;
    // A subject whose map is missing at most of the vertices the others cover is left out (reported).
    std::string bad;
    for (size_t k = 0; k < cohorts.size() && bad.empty(); ++k) {
      const Eigen::MatrixXf& D = cohorts[k].data[static_cast<size_t>(attr[k])];
      int missing = 0;
      for (int v : covered[k]) missing += !std::isfinite(D(at[k], v));
      if (!covered[k].empty() && 2 * missing > static_cast<int>(covered[k].size()))
        bad = id + ": " + o.attribute + " is not finite at " + std::to_string(missing) + " of the " +
              std::to_string(covered[k].size()) + " vertices the other subjects cover in " + stores[k];
    }
    if (!bad.empty()) {
      r.dropped.push_back(bad);
      continue;
    }
    for (size_t k = 0; k < cohorts.size(); ++k) rows[k].push_back(at[k]);
    ids.push_back(id);
    groups.push_back(g);
  }
  r.ids = ids;
  // The design takes the covariates from the first store: the others must agree for every subject in the
  // model.
  for (size_t k = 1; k < cohorts.size(); ++k)
    for (const auto& [name, values] : cohorts[k].covariates) {
      const auto it = c0.covariates.find(name);
      if (it == c0.covariates.end()) continue;
      for (size_t i = 0; i < ids.size(); ++i) {
        const double a = it->second[static_cast<size_t>(rows[0][i])],
                     b = values[static_cast<size_t>(rows[k][i])];
        if (a != b && !(std::isnan(a) && std::isnan(b)))
          throw InvalidInputError(stores[k] + ": covariate " + name + " of subject " + ids[i] + " is " +
                                  std::to_string(b) + ", in " + stores[0] + " " + std::to_string(a));
      }
    }
  const auto S = static_cast<Eigen::Index>(ids.size());
  if (S < 3)
    throw InvalidInputError(stores[0] + ": " + std::to_string(S) +
                            " usable subjects (at least 3 are needed)");
  // Design and contrast.
  if (!o.design_csv.empty()) {
    r.formula = o.design_csv;
    r.design = read_design_csv(o.design_csv, ids);
  } else {
    std::vector<std::string> names;
    Eigen::MatrixXd cov(S, static_cast<Eigen::Index>(c0.covariates.size()));
    for (const auto& [name, values] : c0.covariates) {
      for (Eigen::Index i = 0; i < S; ++i)
        cov(i, static_cast<Eigen::Index>(names.size())) =
            values[static_cast<size_t>(rows[0][static_cast<size_t>(i)])];
      names.push_back(name);
    }
    r.design = design_from_formula(r.formula, groups, names, cov, ids, stores[0]);
  }
  r.contrast = parse_contrast(o.contrast.empty() ? "group" : o.contrast, r.design);
  r.f_test = r.contrast.rows() > 1;
  Eigen::VectorXi group(S);
  int n1 = 0, n0 = 0;
  for (Eigen::Index i = 0; i < S; ++i) {
    const std::string& g = groups[static_cast<size_t>(i)];
    group(i) = g == "patient";
    n1 += g == "patient", n0 += g == "control";
  }
  if (group_term) r.patients = n1;
  if (group_term && (n1 < 2 || n0 < 2))
    throw InvalidInputError(stores[0] + ": " + std::to_string(n0) + " controls and " + std::to_string(n1) +
                            " patients usable (at least 2 of each)");
  // Each surface's data, smoothed; joined into one vertex space.
  Eigen::Index total = 0;
  for (const auto& c : cohorts) total += c.vertices();
  Eigen::MatrixXd Y(S, total);
  Eigen::VectorXd area(total);
  std::vector<std::pair<int, int>> edges;
  Eigen::Index off = 0;
  for (size_t k = 0; k < cohorts.size(); ++k) {
    const CohortStore& c = cohorts[k];
    SurfaceMaps sm;
    sm.store = stores[k];
    sm.hemi = !o.hemis.empty() ? o.hemis[k] : (cohorts.size() == 2 ? (k == 0 ? "lh" : "rh") : "");
    sm.template_name = c.template_name;
    sm.mesh = c.template_mesh;
    sm.labels = c.template_labels.ids;
    for (const LabelEntry& e : c.template_labels.table.entries)
      sm.label_ids.push_back(e.id), sm.label_names.push_back(e.name);
    sm.area = vertex_areas(sm.mesh);
    const auto e = learn::mesh_edges(c.template_mesh.F, c.vertices());
    Eigen::MatrixXd Yk(S, c.vertices());
    for (Eigen::Index i = 0; i < S; ++i)
      Yk.row(i) = c.data[static_cast<size_t>(attr[k])].row(rows[k][static_cast<size_t>(i)]).cast<double>();
    if (o.fwhm > 0) {
      SmoothOptions so;
      so.fwhm = o.fwhm;
      SmoothResult sr;
      try {
        sr = smooth_fwhm(sm.mesh, Yk.transpose(), so);
      } catch (const InvalidInputError& err) {
        throw InvalidInputError(stores[k] + ": " + err.what());
      }
      Yk = sr.values.transpose();
      r.smoothing_steps = std::max(r.smoothing_steps, sr.steps);
    } else if (o.smooth_rounds > 0) {
      Yk = learn::smooth_on_mesh(Yk.transpose(), e, o.smooth_rounds).transpose();
    }
    Y.middleCols(off, c.vertices()) = Yk;
    area.segment(off, c.vertices()) = sm.area;
    for (auto [a, b] : e) edges.emplace_back(a + static_cast<int>(off), b + static_cast<int>(off));
    off += c.vertices();
    r.surfaces.push_back(std::move(sm));
  }
  const GlmMaps m = glm_maps(Y, r.design.X, r.contrast, edges, area, o.glm);
  r.df1 = m.fit.df1;
  r.df2 = m.fit.df2;
  r.permutations = m.permutations;
  r.cluster_p = o.glm.cluster_p;
  r.cluster_threshold = m.cluster_threshold;
  Eigen::VectorXd d = Eigen::VectorXd::Constant(total, std::nan(""));
  if (n1 >= 2 && n0 >= 2 && n0 + n1 == S) d = learn::cohen_d(Y, group);
  off = 0;
  for (SurfaceMaps& sm : r.surfaces) {
    const Eigen::Index n = sm.mesh.num_vertices();
    sm.d = d.segment(off, n);
    if (m.fit.effect.size()) sm.effect = m.fit.effect.segment(off, n);
    sm.stat = m.fit.stat.segment(off, n);
    sm.p = m.fit.p.segment(off, n);
    sm.q_fdr = m.q_fdr.segment(off, n);
    sm.p_fwe = m.p_fwe.segment(off, n);
    if (m.tfce.size()) sm.tfce = m.tfce.segment(off, n), sm.p_tfce = m.p_tfce.segment(off, n);
    sm.cluster = Eigen::VectorXi::Zero(n);
    off += n;
  }
  for (size_t ci = 0; ci < m.clusters.size(); ++ci) {
    const Cluster& cl = m.clusters[ci];
    ClusterRow row;
    row.number = static_cast<int>(ci) + 1;
    row.sign = cl.sign;
    row.vertices = static_cast<int>(cl.vertices.size());
    row.area = cl.area;
    row.p_fwe = cl.p_fwe;
    size_t s = 0;
    Eigen::Index base = 0;
    while (s + 1 < r.surfaces.size() && cl.peak >= base + r.surfaces[s].mesh.num_vertices())
      base += r.surfaces[s++].mesh.num_vertices();
    SurfaceMaps& sm = r.surfaces[s];
    row.hemi = sm.hemi;
    row.peak_vertex = static_cast<int>(cl.peak - base);
    row.peak_stat = cl.peak_stat;
    row.peak_p = m.fit.p(cl.peak);
    row.peak_region = sm.region_name(row.peak_vertex);
    std::map<std::string, double> by_region;
    for (int v : cl.vertices) {
      const int lv = static_cast<int>(v - base);
      sm.cluster(lv) = row.number;
      const std::string name = sm.region_name(lv);
      by_region[name.empty() ? "unlabelled" : name] += sm.area(lv);
    }
    std::vector<std::pair<double, std::string>> sorted;
    for (const auto& [name, a] : by_region) sorted.emplace_back(-a, name);
    std::sort(sorted.begin(), sorted.end());
    for (const auto& [a, name] : sorted) {
      char pct[32];
      std::snprintf(pct, sizeof pct, " %.0f%%", 100.0 * -a / std::max(cl.area, 1e-300));
      row.regions += (row.regions.empty() ? "" : "; ") + name + pct;
    }
    r.clusters.push_back(row);
  }
  return r;
}

}  // namespace gcmap::stats
