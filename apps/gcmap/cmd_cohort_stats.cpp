// gcmap cohort stats: vertex-wise group maps of a cohort store (issue 10). This file only adds the subcommand under a
// given `cohort` node, so that the cohort stage's own file can own that node.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "cohort_pictures.hpp"
#include "common.hpp"
#include "gcmap/cohort/learn/features.hpp"
#include "gcmap/cohort/learn/group_stats.hpp"
#include "gcmap/cohort/learn/learn_store_reader.hpp"
#include "gcmap/cohort/learn/plots.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/bytes.hpp"
#include "gcmap/io/text_table.hpp"
#include "gcmap/render/render_map.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {

std::vector<Command> add_cohort_stats_commands(CLI::App* parent);

namespace {

using namespace gcmap::learn;

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

void make_dir(const std::string& out) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw IoError(out + ": cannot create folder: " + ec.message());
}

struct StatsArgs {
  std::string store, attribute = "thickness", covariates, out, truth;
  int permutations = 1000, smooth = 0, threads = 2;
  bool no_tfce = false, json_out = false;
  std::uint64_t seed = 1;
};

int run_stats(const StatsArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!a.out.empty()) {
    guard_outputs({a.store}, {a.out + "/stats.csv", a.out + "/stats.json"});
    make_dir(a.out);
  }
  const CohortView c = read_cohort_store_for_learning(a.store);
  const Usable u = usable_subjects(c);
  const int at = c.attribute(a.attribute);
  Eigen::MatrixXd Y(static_cast<Eigen::Index>(u.rows.size()), c.vertices());
  for (size_t i = 0; i < u.rows.size(); ++i) Y.row(static_cast<Eigen::Index>(i)) = c.data[static_cast<size_t>(at)].row(u.rows[i]).cast<double>();
  const auto edges = mesh_edges(c.template_faces, c.vertices());
  if (a.smooth > 0) Y = smooth_on_mesh(Y.transpose(), edges, a.smooth).transpose();
  std::vector<std::string> cov_names = split(a.covariates);
  Eigen::MatrixXd C(Y.rows(), static_cast<Eigen::Index>(cov_names.size()));
  for (size_t k = 0; k < cov_names.size(); ++k) {
    const auto it = std::find(c.covariate_names.begin(), c.covariate_names.end(), cov_names[k]);
    if (it == c.covariate_names.end()) throw InvalidInputError(a.store + ": no covariate '" + cov_names[k] + "'");
    const auto col = static_cast<Eigen::Index>(it - c.covariate_names.begin());
    for (size_t i = 0; i < u.rows.size(); ++i) {
      C(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = c.covariates(u.rows[i], col);
      if (!std::isfinite(C(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k))))
        throw InvalidInputError(a.store + ": covariate " + cov_names[k] + " is missing for subject " + c.ids[static_cast<size_t>(u.rows[i])]);
    }
  }
  GroupMapOptions o;
  o.permutations = a.permutations;
  o.seed = a.seed;
  o.tfce = !a.no_tfce;
  o.threads = a.threads;
  const GroupMaps m = group_maps(Y, u.y, C, edges, o);
  auto count = [](const Eigen::VectorXd& p) {
    int n = 0;
    for (Eigen::Index i = 0; i < p.size(); ++i) n += std::isfinite(p(i)) && p(i) <= 0.05;
    return n;
  };
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Per region: mean d and significant vertices.
  json regions = json::array();
  std::map<int, std::vector<int>> by;
  for (Eigen::Index v = 0; v < c.template_labels.size(); ++v)
    if (c.template_labels(v) >= 0) by[c.template_labels(v)].push_back(static_cast<int>(v));
  for (auto& [id, vs] : by) {
    std::string name = "label" + std::to_string(id);
    for (size_t k = 0; k < c.label_ids.size() && k < c.label_names.size(); ++k)
      if (c.label_ids[k] == id) name = c.label_names[k];
    double sd = 0;
    int n = 0, sig_t = 0, sig_tfce = 0;
    for (int v : vs)
      if (std::isfinite(m.d(v))) {
        sd += m.d(v), ++n;
        sig_t += m.p_max_t(v) <= 0.05;
        if (m.p_tfce.size()) sig_tfce += m.p_tfce(v) <= 0.05;
      }
    regions.push_back({{"region", name}, {"vertices", vs.size()}, {"mean_d", n ? sd / n : std::nan("")}, {"significant_max_t", sig_t},
                       {"significant_tfce", sig_tfce}});
  }
  json doc = {{"store", a.store}, {"attribute", a.attribute}, {"subjects", Y.rows()}, {"patients", u.y.sum()}, {"covariates", cov_names},
              {"permutations", a.permutations}, {"dof", m.dof}, {"vertices", Y.cols()},
              {"significant", {{"uncorrected", count(m.p)}, {"fdr", count(m.q_fdr)}, {"max_t", count(m.p_max_t)}, {"tfce", m.p_tfce.size() ? count(m.p_tfce) : 0}}},
              {"max_abs_t", m.t.cwiseAbs().maxCoeff()}, {"regions", regions}, {"seconds", secs}};
  // Planted regions (a synthetic study's truth/effects.csv: region, ..., planted 0/1): precision and recall of the
  // TFCE-significant vertices and of the regions found (most of their vertices significant).
  const Eigen::VectorXd& psig = m.p_tfce.size() ? m.p_tfce : m.p_max_t;
  std::set<std::string> planted;
  if (!a.truth.empty()) {
    const io::TextTable t = io::read_text_table(a.truth);
    const auto col = [&](const char* n) {
      const auto it = std::find(t.header.begin(), t.header.end(), n);
      if (it == t.header.end()) throw InvalidInputError(a.truth + ": no column '" + n + "' (expected region, planted)");
      return static_cast<size_t>(it - t.header.begin());
    };
    const size_t rc = col("region"), pc = col("planted");
    for (const auto& row : t.rows)
      if (row.size() > std::max(rc, pc) && row[pc] == "1") planted.insert(row[rc]);
    int sig = 0, sig_in = 0, in = 0, found = 0, found_in = 0;
    std::map<int, std::string> name_of;
    for (size_t k = 0; k < c.label_ids.size() && k < c.label_names.size(); ++k) name_of[c.label_ids[k]] = c.label_names[k];
    for (auto& [id, vs] : by) {
      const bool p = planted.count(name_of[id]) > 0;
      int s_ = 0;
      for (int v : vs) s_ += std::isfinite(psig(v)) && psig(v) <= 0.05;
      sig += s_, sig_in += p ? s_ : 0, in += p ? static_cast<int>(vs.size()) : 0;
      if (2 * s_ > static_cast<int>(vs.size())) ++found, found_in += p;
    }
    auto ratio = [](int x, int y) { return y ? static_cast<double>(x) / y : std::nan(""); };
    doc["recovery"] = {{"truth", a.truth}, {"map", m.p_tfce.size() ? "tfce" : "max_t"}, {"planted_regions", planted.size()},
                       {"regions_found", found}, {"region_precision", ratio(found_in, found)},
                       {"region_recall", ratio(found_in, static_cast<int>(planted.size()))},
                       {"vertex_precision", ratio(sig_in, sig)}, {"vertex_recall", ratio(sig_in, in)}};
  }
  if (!a.out.empty()) {
    std::string csv = "vertex,d,t,p,q_fdr,p_max_t,tfce,p_tfce\n";
    for (Eigen::Index v = 0; v < Y.cols(); ++v) {
      csv += std::to_string(v) + "," + io::format_double(m.d(v)) + "," + io::format_double(m.t(v)) + "," + io::format_double(m.p(v)) + "," +
             io::format_double(m.q_fdr(v)) + "," + io::format_double(m.p_max_t(v)) + "," +
             (m.tfce.size() ? io::format_double(m.tfce(v)) + "," + io::format_double(m.p_tfce(v)) : std::string(",")) + "\n";
    }
    io::write_file_atomic(a.out + "/stats.csv", csv);
    write_json(a.out + "/stats.json", doc);
    Mesh mesh;
    mesh.V = c.template_vertices;
    mesh.F = c.template_faces;
    RenderOptions ro;
    ro.title = "Cohen's d (" + a.attribute + ", patients - controls)";
    render_vertex_map(a.out + "/map_d.png", mesh, m.d, 0, "d", ro);
    ro.title = "group t (" + a.attribute + ")" + (cov_names.empty() ? "" : ", covariates " + a.covariates);
    render_vertex_map(a.out + "/map_t.png", mesh, m.t, 0, "t", ro);
    if (m.p_tfce.size()) {
      Eigen::VectorXd s(Y.cols());
      for (Eigen::Index v = 0; v < Y.cols(); ++v)
        s(v) = std::isfinite(m.p_tfce(v)) ? (m.t(v) >= 0 ? 1 : -1) * -std::log10(m.p_tfce(v)) : std::nan("");
      ro.title = "TFCE family-wise -log10 p, signed (" + std::to_string(a.permutations) + " permutations; 1.3 = p 0.05)";
      render_vertex_map(a.out + "/map_tfce.png", mesh, s, std::max(1.5, -std::log10(1.0 / (1 + a.permutations))), "-log10 p", ro);
    }
  }
  // The family-wise significant vertices on the template and on its planar (intrinsic) map, with the planted regions
  // when the truth is given: found (red), missed (pink), outside them (blue).
  if (!a.out.empty()) {
    Mesh mesh{c.template_vertices, c.template_faces};
    Labels tl;
    tl.ids = c.template_labels;
    for (size_t k = 0; k < c.label_ids.size() && k < c.label_names.size(); ++k) tl.table.entries.push_back({c.label_ids[k], c.label_names[k]});
    std::map<int, bool> is_planted;
    for (const auto& e : tl.table.entries) is_planted[e.id] = planted.count(e.name) > 0;
    Labels cls;
    cls.ids.resize(mesh.num_vertices());
    if (planted.empty())
      cls.table.entries = {{0, "not significant", 225, 225, 225}, {1, "significant, t > 0", 200, 30, 30}, {2, "significant, t < 0", 40, 80, 200}};
    else
      cls.table.entries = {{0, "not significant", 225, 225, 225}, {1, "significant, planted", 200, 30, 30},
                           {2, "significant, not planted", 40, 80, 200}, {3, "planted, not found", 245, 175, 175}};
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      const bool s_ = std::isfinite(psig(v)) && psig(v) <= 0.05;
      if (planted.empty()) cls.ids[v] = s_ ? (m.t(v) > 0 ? 1 : 2) : 0;
      else {
        const bool p = c.template_labels(v) >= 0 && is_planted[c.template_labels(v)];
        cls.ids[v] = s_ ? (p ? 1 : 2) : (p ? 3 : 0);
      }
    }
    draw_on_template(a.out + "/map_significant.png", c, cls,
                     planted.empty() ? "planar map; red: t > 0, blue: t < 0; lines: atlas graph"
                                     : "planar map; red: planted, blue: not planted, pink: missed",
                     std::string(m.p_tfce.size() ? "TFCE" : "max-T") + "-significant vertices (p <= 0.05, " +
                         std::to_string(a.permutations) + " permutations) on " + c.template_name);
  }
  if (a.json_out) std::cout << doc.dump(2) << "\n";
  else
    std::printf("%ld subjects, %ld vertices: significant vertices at 0.05: uncorrected %d, FDR %d, max-T %d, TFCE %d (%d permutations, %.1f s)\n",
                static_cast<long>(Y.rows()), static_cast<long>(Y.cols()), count(m.p), count(m.q_fdr), count(m.p_max_t),
                m.p_tfce.size() ? count(m.p_tfce) : 0, a.permutations, secs);
  return 0;
}

}  // namespace

std::vector<Command> add_cohort_stats_commands(CLI::App* parent) {
  std::vector<Command> cmds;
  {
    auto a = std::make_shared<StatsArgs>();
    CLI::App* c = parent->add_subcommand("stats", "vertex-wise group maps: Cohen's d, GLM t, FDR, max-T and TFCE (Freedman-Lane)");
    c->add_option("store", a->store, "cohort store (cohort.h5)")->required();
    c->add_option("--attribute", a->attribute, "attribute mapped")->default_val("thickness");
    c->add_option("--covariates", a->covariates, "covariates of the store in the model, comma-separated");
    c->add_option("--permutations", a->permutations, "permutations for max-T and TFCE")->default_val(1000);
    c->add_option("--smooth", a->smooth, "rounds of one-ring smoothing first")->default_val(0);
    c->add_flag("--no-tfce", a->no_tfce, "max-T only");
    c->add_option("--threads", a->threads, "threads over permutations")->default_val(2);
    c->add_option("--seed", a->seed, "seed of the permutations")->default_val(1);
    c->add_option("--out", a->out, "folder for stats.csv/json and map_d.png, map_t.png, map_tfce.png, map_significant.png");
    c->add_option("--truth", a->truth, "planted regions (a synth study's truth/effects.csv): precision/recall in the JSON");
    c->add_flag("--json", a->json_out, "print the JSON on stdout");
    cmds.push_back({c, [a] { return run_stats(*a); }});
  }
  return cmds;
}

}  // namespace gcmap::cli
