// gcmap cohort classify / plant: learning from the cohort store or a subject table (issue 10). This file only
// adds subcommands under a given `cohort` node, so that the cohort stage's own file can own that node.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <random>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "cohort_pictures.hpp"
#include "common.hpp"
#include "gcmap/cohort/learn/classify.hpp"
#include "gcmap/cohort/learn/features.hpp"
#include "gcmap/cohort/learn/group_stats.hpp"
#include "gcmap/cohort/learn/learn_store_reader.hpp"
#include "gcmap/cohort/learn/plots.hpp"
#include "gcmap/cohort/learn/select.hpp"
#include "gcmap/cohort/learn/validate.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/bytes.hpp"
#include "gcmap/io/text_table.hpp"
#include "gcmap/map/map_surface.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/render/render_map.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {

std::vector<Command> add_cohort_learn_commands(CLI::App* parent);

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

json metrics_json(const Metrics& m) {
  return {{"n", m.n}, {"accuracy", m.accuracy}, {"balanced_accuracy", m.balanced_accuracy}, {"sensitivity", m.sensitivity},
          {"specificity", m.specificity}, {"auc", m.auc}, {"auc_ci95", {m.auc_lo, m.auc_hi}}};
}

std::string f4(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", v);
  return b;
}

struct ClassifyArgs {
  std::string store, table, covariates, group_column = "Dx", features = "type2", attributes = "all", out;
  std::string classifiers = "knn,svm-rbf,rf", folds = "10", select = "none", protocol = "both", predictions;
  int smooth = 0, repeats = 1, permutations = 0, max_features = 20, curve = 0, threads = 2, knn_k = 5;
  bool grid = false, json_out = false;
  std::uint64_t seed = 1;
};

// The regions (type 2 and regional means: "region:attribute") or vertices (type 1: "attribute@vertex") a nested
// selection chose, by the share of outer folds that chose any of their features: class 2 in at least half the
// folds, class 1 in fewer, 0 never.
Labels selection_classes(const CohortView& c, const FeatureSet& fs, const Eigen::VectorXi& selected_count, int folds) {
  std::map<std::string, int> by_region;
  std::map<int, int> by_vertex;
  for (Eigen::Index j = 0; j < selected_count.size(); ++j) {
    if (selected_count(j) <= 0) continue;
    const std::string& n = fs.names[static_cast<size_t>(j)];
    if (const auto at = n.rfind('@'); at != std::string::npos) {
      int& x = by_vertex[std::stoi(n.substr(at + 1))];
      x = std::max(x, static_cast<int>(selected_count(j)));
    } else if (const auto colon = n.rfind(':'); colon != std::string::npos) {
      int& x = by_region[n.substr(0, colon)];
      x = std::max(x, static_cast<int>(selected_count(j)));
    }
  }
  Labels cls;
  cls.table.entries = {{0, "not selected", 225, 225, 225}, {1, "selected in fewer than half of the folds", 240, 160, 60},
                       {2, "selected in at least half of the folds", 200, 30, 30}};
  cls.ids = Eigen::VectorXi::Zero(c.vertices());
  auto cls_of = [&](int count) { return count <= 0 ? 0 : (2 * count >= folds ? 2 : 1); };
  std::map<int, int> region_class;
  for (size_t k = 0; k < c.label_ids.size() && k < c.label_names.size(); ++k)
    if (auto it = by_region.find(c.label_names[k]); it != by_region.end()) region_class[c.label_ids[k]] = cls_of(it->second);
  for (int v = 0; v < c.vertices(); ++v)
    if (auto it = region_class.find(c.template_labels(v)); it != region_class.end()) cls.ids(v) = it->second;
  for (const auto& [v, count] : by_vertex)
    if (v >= 0 && v < c.vertices()) cls.ids(v) = std::max(cls.ids(v), cls_of(count));
  return cls;
}

int run_classify(const ClassifyArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  if (a.store.empty() == a.table.empty()) throw InvalidInputError("cohort classify: give a STORE or --table CSV (one of them)");
  FeatureSet fs_;
  Eigen::VectorXi y;
  std::string source;
  std::optional<CohortView> view;  // a store's template, for the pictures of the selected regions
  if (!a.table.empty()) {
    const SubjectTable t = read_subject_table(a.table, a.covariates, a.group_column);
    fs_ = t.features;
    y = t.y;
    source = a.table;
  } else {
    view = read_cohort_store_for_learning(a.store);
    const CohortView& c = *view;
    const Usable u = usable_subjects(c);
    const auto attrs = split(a.attributes);
    if (a.features == "type1") fs_ = type1_features(c, u.rows, attrs, a.smooth);
    else if (a.features == "type2") fs_ = type2_features(c, u.rows, attrs);
    else if (a.features == "means") fs_ = regional_means(c, u.rows, attrs);
    else throw InvalidInputError("cohort classify: --features is type1, type2 or means, not '" + a.features + "'");
    y = u.y;
    source = a.store;
  }
  if (!a.out.empty()) {
    guard_outputs({a.store, a.table, a.covariates}, {a.out + "/classify.csv", a.out + "/classify.json"});
    make_dir(a.out);
  }
  std::vector<int> folds;
  for (const auto& f : split(a.folds)) folds.push_back(std::stoi(f));
  std::vector<Method> methods;
  for (const auto& m : split(a.classifiers)) methods.push_back(parse_method(m));
  std::vector<Selector> selectors;
  for (const auto& s : split(a.select)) selectors.push_back(parse_selector(s));
  if (a.protocol != "nested" && a.protocol != "all-subjects" && a.protocol != "both")
    throw InvalidInputError("cohort classify: --protocol is nested, all-subjects or both");
  json rows = json::array();
  std::string csv = "features,classifier,selection,protocol,folds,repeats,n,accuracy,balanced_accuracy,sensitivity,specificity,auc,auc_lo,auc_hi,mean_selected,chosen,p_balanced_accuracy,p_auc\n";
  std::vector<Series> roc_series, curve_series;
  std::string pred_csv = "classifier,selection,protocol,folds,id,fold,group,predicted,score\n";
  const std::string feature_kind = a.table.empty() ? a.features : "table";
  for (Selector sel : selectors)
    for (const std::string& prot : std::vector<std::string>{"nested", "all-subjects"}) {
      if (a.protocol != "both" && a.protocol != prot) continue;
      if (sel == Selector::None && prot == "all-subjects") continue;  // nothing to leak without selection
      for (Method m : methods)
        for (int k : folds) {
          ClassifierSpec spec;
          spec.method = m;
          spec.k = a.knn_k;
          CvOptions o;
          o.folds = k;
          o.repeats = a.repeats;
          o.seed = a.seed;
          o.selection.method = sel;
          o.selection.max_features = a.max_features;
          o.nested_selection = prot == "nested";
          o.threads = a.threads;
          o.curve_max = a.curve;
          if (a.grid) o.grid = default_grid(m);
          const CvResult r = cross_validate(fs_.X, y, spec, o);
          if (!a.predictions.empty()) {
            const std::vector<int> fold = stratified_folds(y, k, a.seed);  // repeat 0's assignment
            for (Eigen::Index i = 0; i < y.size(); ++i)
              pred_csv += std::string(method_name(m)) + "," + selector_name(sel) + "," + prot + "," + std::to_string(k) + "," +
                          fs_.ids[static_cast<size_t>(i)] + "," + std::to_string(fold[static_cast<size_t>(i)]) + "," + std::to_string(y(i)) + "," +
                          std::to_string(r.predicted(i, 0)) + "," + io::format_double(r.scores(i, 0)) + "\n";
          }
          double mean_sel = 0;
          for (const auto& f : r.folds) mean_sel += static_cast<double>(f.features.size()) / static_cast<double>(r.folds.size());
          std::map<std::string, int> chosen;
          for (const auto& f : r.folds) ++chosen[describe(f.chosen)];
          std::string chosen_top;
          int best = 0;
          for (auto& [d, cnt] : chosen)
            if (cnt > best) best = cnt, chosen_top = d;
          json row = {{"features", feature_kind}, {"classifier", method_name(m)}, {"selection", selector_name(sel)}, {"protocol", prot},
                      {"folds", k}, {"repeats", a.repeats}, {"pooled", metrics_json(r.pooled)}, {"mean_selected", mean_sel},
                      {"chosen", chosen_top}, {"mean_over_repeats", metrics_json(r.mean)}, {"sd_over_repeats", metrics_json(r.sd)}};
          if (a.curve > 0) row["curve_balanced_accuracy"] = r.curve;
          double pb = std::nan(""), pa = std::nan("");
          if (a.permutations > 0) {
            CvOptions po = o;
            po.repeats = 1;
            po.curve_max = 0;
            const PermutationResult p = permutation_test(fs_.X, y, spec, po, a.permutations, a.seed + 17);
            pb = p.p_balanced_accuracy;
            pa = p.p_auc;
            row["permutation"] = {{"rounds", p.rounds}, {"p_balanced_accuracy", pb}, {"p_auc", pa},
                                  {"observed_balanced_accuracy", p.balanced_accuracy}, {"observed_auc", p.auc}};
          }
          if (sel != Selector::None && prot == "nested") {
            json top = json::array();
            std::vector<std::pair<int, int>> cnt;
            for (Eigen::Index j = 0; j < r.selected_count.size(); ++j)
              if (r.selected_count(j) > 0) cnt.emplace_back(-r.selected_count(j), static_cast<int>(j));
            std::sort(cnt.begin(), cnt.end());
            for (size_t i = 0; i < cnt.size() && i < 30; ++i) top.push_back({{"feature", fs_.names[static_cast<size_t>(cnt[i].second)]}, {"folds_selected", -cnt[i].first}});
            row["selected_most_often"] = top;
            // The first classifier's nested selection drawn on the template, once per selection method and fold count.
            const std::string pic = a.out + "/selected_" + selector_name(sel) + "_" + std::to_string(k) + "fold.png";
            if (view && !a.out.empty() && m == methods.front()) {
              draw_on_template(pic, *view, selection_classes(*view, fs_, r.selected_count, k),
                               "planar map; red: chosen in at least half of the folds, orange: fewer",
                               std::string("regions chosen by nested ") + selector_name(sel) + " selection (" +
                                   std::to_string(k) + " outer folds, " + method_name(m) + ") on " + view->template_name);
              if (std::filesystem::exists(pic)) row["selected_picture"] = pic;
            }
          }
          rows.push_back(row);
          const Metrics& pm = r.pooled;
          csv += feature_kind + "," + method_name(m) + "," + selector_name(sel) + "," + prot + "," + std::to_string(k) + "," +
                 std::to_string(a.repeats) + "," + std::to_string(pm.n) + "," + f4(pm.accuracy) + "," + f4(pm.balanced_accuracy) + "," +
                 f4(pm.sensitivity) + "," + f4(pm.specificity) + "," + f4(pm.auc) + "," + f4(pm.auc_lo) + "," + f4(pm.auc_hi) + "," +
                 f4(mean_sel) + ",\"" + chosen_top + "\"," + (std::isnan(pb) ? "" : f4(pb)) + "," + (std::isnan(pa) ? "" : f4(pa)) + "\n";
          if (k == folds.back()) {
            char label[160];
            std::snprintf(label, sizeof label, "%s %s/%s AUC %.3f [%.2f, %.2f]", method_name(m), selector_name(sel),
                          prot == "nested" ? "nested" : "all", pm.auc, pm.auc_lo, pm.auc_hi);
            roc_series.push_back({label, r.roc.fpr, r.roc.tpr});
            if (a.curve > 0) {
              Series s{std::string(method_name(m)) + " " + selector_name(sel) + " " + prot, {}, r.curve};
              for (int i = 1; i <= static_cast<int>(r.curve.size()); ++i) s.x.push_back(i);
              curve_series.push_back(s);
            }
          }
          if (!a.json_out)
            std::printf("%-7s %-10s %-8s %-12s %2d-fold: acc %.3f  bacc %.3f  sens %.3f  spec %.3f  AUC %.3f [%.3f, %.3f]  features %.1f%s\n",
                        feature_kind.c_str(), method_name(m), selector_name(sel), prot.c_str(), k, pm.accuracy, pm.balanced_accuracy,
                        pm.sensitivity, pm.specificity, pm.auc, pm.auc_lo, pm.auc_hi, mean_sel,
                        std::isnan(pb) ? "" : ("  p(bacc) " + f4(pb) + "  p(AUC) " + f4(pa)).c_str());
        }
    }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json doc = {{"source", source}, {"subjects", fs_.X.rows()}, {"features", fs_.X.cols()}, {"patients", y.sum()},
              {"results", rows}, {"seconds", secs}};
  if (!a.out.empty()) {
    io::write_file_atomic(a.out + "/classify.csv", csv);
    write_json(a.out + "/classify.json", doc);
    ChartOptions co;
    co.title = "ROC (" + std::to_string(folds.back()) + "-fold, out-of-fold scores)";
    co.xlabel = "false positive rate";
    co.ylabel = "true positive rate";
    co.diagonal = true;
    plot_lines(a.out + "/roc.png", roc_series, co);
    plot_lines(a.out + "/roc.svg", roc_series, co);
    if (!curve_series.empty()) {
      ChartOptions cc;
      cc.title = "balanced accuracy vs number of selected features";
      cc.xlabel = "number of features";
      cc.ylabel = "balanced accuracy";
      cc.x0 = 1;
      cc.x1 = std::max(2, a.curve);
      plot_lines(a.out + "/accuracy_vs_features.png", curve_series, cc);
    }
  }
  if (!a.predictions.empty()) io::write_file_atomic(a.predictions, pred_csv);
  if (a.json_out) std::cout << doc.dump(2) << "\n";
  else std::printf("%ld subjects (%d patients), %ld features, %.1f s\n", static_cast<long>(fs_.X.rows()), y.sum(), static_cast<long>(fs_.X.cols()), secs);
  return 0;
}

struct PlantArgs {
  std::string out;
  int subjects = 100, features = 595, planted = 20;
  double effect = 0.8;
  std::uint64_t seed = 1;
};

// A subject table with planted effects (features 0..planted−1 shifted by `effect` standard deviations in patients,
// correlated in blocks of 5 as regional features are) and its truth.
int run_plant(const PlantArgs& a) {
  if (a.subjects < 4 || a.features < 1 || a.planted < 0 || a.planted > a.features)
    throw InvalidInputError("cohort plant: needs >= 4 subjects, >= 1 feature and 0 <= planted <= features");
  std::mt19937_64 rng(a.seed);
  std::normal_distribution<double> N(0, 1);
  std::string csv = "id,Dx";
  for (int j = 0; j < a.features; ++j) csv.append(",f").append(std::to_string(j));
  csv += "\n";
  for (int i = 0; i < a.subjects; ++i) {
    const int g = i % 2;
    char id[32];
    std::snprintf(id, sizeof id, "sub-%03d", i + 1);
    csv += std::string(id) + "," + std::to_string(g);
    double block = 0;
    for (int j = 0; j < a.features; ++j) {
      if (j % 5 == 0) block = N(rng);
      const double x = 0.6 * block + 0.8 * N(rng) + (j < a.planted && g ? a.effect : 0.0);
      csv += "," + io::format_double(x);
    }
    csv += "\n";
  }
  io::write_file_atomic(a.out, csv);
  std::string truth = "feature,planted,cohen_d\n";
  for (int j = 0; j < a.features; ++j)
    truth.append("f").append(std::to_string(j)).append(j < a.planted ? ",1," + io::format_double(a.effect) : ",0,0").append("\n");
  io::write_file_atomic(a.out + ".truth.csv", truth);
  std::printf("%s: %d subjects, %d features, %d planted at d = %g\n", a.out.c_str(), a.subjects, a.features, a.planted, a.effect);
  return 0;
}

struct PlantStoreArgs {
  std::string out, surface, labels, effects;
  int subjects = 100;
  double scale = 1.0, noise_sd = 0.25;
  std::uint64_t seed = 1;
};

// A cohort store on a real template (e.g. fsaverage5 with its per-vertex Desikan-Killiany indices) whose patients'
// thickness is shifted per region by the ENIGMA case-control Cohen's d (× scale) in units of the vertex noise,
// with an age effect; the medial wall (index 0) is NaN as in a cut template.
int run_plant_store(const PlantStoreArgs& a) {
  static const char* kDk[] = {"unknown", "bankssts", "caudalanteriorcingulate", "caudalmiddlefrontal", "corpuscallosum", "cuneus",
                              "entorhinal", "fusiform", "inferiorparietal", "inferiortemporal", "isthmuscingulate", "lateraloccipital",
                              "lateralorbitofrontal", "lingual", "medialorbitofrontal", "middletemporal", "parahippocampal", "paracentral",
                              "parsopercularis", "parsorbitalis", "parstriangularis", "pericalcarine", "postcentral", "posteriorcingulate",
                              "precentral", "precuneus", "rostralanteriorcingulate", "rostralmiddlefrontal", "superiorfrontal",
                              "superiorparietal", "superiortemporal", "supramarginal", "frontalpole", "temporalpole", "transversetemporal",
                              "insula"};
  if (a.subjects < 4) throw InvalidInputError("cohort plant-store: needs >= 4 subjects");
  const io::SurfaceFile sf = io::read_surface(a.surface);
  const int V = sf.mesh.num_vertices();
  CohortView c;
  c.template_vertices = sf.mesh.V;
  c.template_faces = sf.mesh.F;
  c.template_labels.resize(V);
  {
    std::istringstream in(io::read_file_bytes(a.labels));
    std::string line;
    for (int v = 0; v < V; ++v) {
      if (!std::getline(in, line)) throw IoError(a.labels + ": fewer than " + std::to_string(V) + " lines");
      const int l = std::stoi(line);
      if (l < 0 || l > 35) throw IoError(a.labels + ": line " + std::to_string(v + 1) + ": index " + line + " outside 0..35");
      c.template_labels(v) = l;
    }
  }
  for (int i = 0; i <= 35; ++i) c.label_ids.push_back(i), c.label_names.push_back(kDk[i]);
  std::map<std::string, double> d_of;
  {
    std::istringstream in(io::read_file_bytes(a.effects));
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::vector<std::string> cells = split(line);
      if (cells.size() < 3 || cells[1].rfind("L_", 0) != 0) continue;
      d_of[cells[1].substr(2)] = std::stod(cells[2]);
    }
  }
  Eigen::VectorXd dv = Eigen::VectorXd::Zero(V);
  for (int v = 0; v < V; ++v) {
    const auto it = d_of.find(kDk[c.template_labels(v)]);
    if (it != d_of.end()) dv(v) = it->second * a.scale;
  }
  const auto edges = mesh_edges(c.template_faces, V);
  std::mt19937_64 rng(a.seed);
  std::normal_distribution<double> N(0, 1);
  const int S = a.subjects;
  Eigen::MatrixXd noise(V, S);
  for (int v = 0; v < V; ++v)
    for (int s = 0; s < S; ++s) noise(v, s) = N(rng);
  noise = smooth_on_mesh(noise, edges, 3);
  noise /= std::sqrt(noise.array().square().mean());
  c.attributes = {"thickness", "region"};
  c.data.assign(2, Eigen::MatrixXf(S, V));
  c.covariate_names = {"age", "sex"};
  c.covariates.resize(S, 2);
  for (int s = 0; s < S; ++s) {
    char id[32];
    std::snprintf(id, sizeof id, "sub-%03d", s + 1);
    c.ids.push_back(id);
    const int g = s % 2;
    c.groups.push_back(g ? "patient" : "control");
    c.covariates(s, 0) = 50 + 10 * N(rng);
    c.covariates(s, 1) = s % 3 == 0;
    for (int v = 0; v < V; ++v) {
      const bool wall = c.template_labels(v) == 0;
      c.data[0](s, v) = wall ? std::nanf("")
                             : static_cast<float>(2.5 + a.noise_sd * (noise(v, s) + (g ? dv(v) : 0.0)) - 0.005 * (c.covariates(s, 0) - 50));
      c.data[1](s, v) = wall ? std::nanf("") : static_cast<float>(c.template_labels(v));
    }
  }
  c.status = Eigen::VectorXi::Ones(S);
  c.template_name = "fsaverage5";
  write_cohort_store_for_learning(a.out, c);
  std::string truth = "region,cohen_d,planted\n";
  for (int i = 1; i <= 35; ++i) {
    const auto it = d_of.find(kDk[i]);
    const double d = it == d_of.end() ? 0.0 : it->second * a.scale;
    truth.append(kDk[i]).append(",").append(io::format_double(d)).append(std::abs(d) >= 0.2 ? ",1\n" : ",0\n");
  }
  io::write_file_atomic(a.out + ".truth.csv", truth);
  std::printf("%s: %d subjects on %d vertices, ENIGMA d x %g (planted |d| >= 0.2 marked in %s.truth.csv)\n", a.out.c_str(), S, V,
              a.scale, a.out.c_str());
  return 0;
}

}  // namespace

std::vector<Command> add_cohort_learn_commands(CLI::App* parent) {
  std::vector<Command> cmds;
  {
    auto a = std::make_shared<ClassifyArgs>();
    CLI::App* c = parent->add_subcommand("classify", "tell patients from controls: features, classifiers, nested cross-validation");
    c->add_option("store", a->store, "cohort store (cohort.h5)");
    c->add_option("--table", a->table, "instead of a store: a CSV with one row per subject (id first)");
    c->add_option("--covariates", a->covariates, "CSV joined on the id holding the group column (and covariates)");
    c->add_option("--group-column", a->group_column, "column of the group, 0 control / 1 patient")->default_val("Dx");
    c->add_option("--features", a->features, "store features: type1, type2 or means")->default_val("type2");
    c->add_option("--attributes", a->attributes, "attributes, comma-separated, or all")->default_val("all");
    c->add_option("--smooth", a->smooth, "type 1: rounds of one-ring smoothing on the template")->default_val(0);
    c->add_option("--classifiers", a->classifiers, "knn, svm-linear, svm-rbf, svm-poly, rf (comma-separated)")->default_val("knn,svm-rbf,rf");
    c->add_option("--folds", a->folds, "fold counts, comma-separated (e.g. 5,7,9,10)")->default_val("10");
    c->add_option("--repeats", a->repeats, "fold assignments repeated over seeds")->default_val(1);
    c->add_option("--select", a->select, "none, forward, cfs, vsurf (comma-separated)")->default_val("none");
    c->add_option("--max-features", a->max_features, "selection cap (forward: steps)")->default_val(20);
    c->add_option("--protocol", a->protocol, "nested, all-subjects (the dissertation's, leaky) or both")->default_val("both");
    c->add_option("--knn-k", a->knn_k, "KNN neighbours without --grid")->default_val(5);
    c->add_flag("--grid", a->grid, "grid search of the hyper-parameters inside each training fold");
    c->add_option("--permutations", a->permutations, "label-permutation rounds for a p-value (0: none)")->default_val(0);
    c->add_option("--curve", a->curve, "accuracy for the first 1..N selected features")->default_val(0);
    c->add_option("--threads", a->threads, "threads over folds")->default_val(2);
    c->add_option("--seed", a->seed, "seed of the folds")->default_val(1);
    c->add_option("--out", a->out, "folder for classify.csv/json, roc.png/svg, accuracy_vs_features.png");
    c->add_flag("--json", a->json_out, "print the JSON on stdout");
    c->add_option("--predictions", a->predictions, "CSV of every out-of-fold prediction of the first repeat, with its fold");
    c->footer("Example: gcmap cohort classify --table metr2_CortThick.csv --covariates cov.csv --folds 5 --permutations 1000 --out res");
    cmds.push_back({c, [a] { return run_classify(*a); }});
  }
  {
    auto a = std::make_shared<PlantArgs>();
    CLI::App* c = parent->add_subcommand("plant", "a subject table with planted effects and its truth (for measurements)");
    c->add_option("out", a->out, "CSV written (and OUT.truth.csv)")->required();
    c->add_option("--subjects", a->subjects, "subjects, half patients")->default_val(100);
    c->add_option("--features", a->features, "features")->default_val(595);
    c->add_option("--planted", a->planted, "features with an effect (the first ones)")->default_val(20);
    c->add_option("--effect", a->effect, "Cohen's d of the planted features")->default_val(0.8);
    c->add_option("--seed", a->seed, "seed")->default_val(1);
    cmds.push_back({c, [a] { return run_plant(*a); }});
  }
  {
    auto a = std::make_shared<PlantStoreArgs>();
    CLI::App* c = parent->add_subcommand("plant-store", "a cohort store on a real template with ENIGMA effect sizes planted per region");
    c->add_option("out", a->out, "cohort.h5 written (and OUT.truth.csv)")->required();
    c->add_option("--surface", a->surface, "template surface (e.g. enigma_toolbox/surfaces/fsa5_lh.gii)")->required();
    c->add_option("--labels", a->labels, "per-vertex Desikan-Killiany index 0..35, one a line (aparc_fsa5.csv)")->required();
    c->add_option("--effects", a->effects, "ENIGMA case-control table (Structure, d_icv): L_ rows are used")->required();
    c->add_option("--subjects", a->subjects, "subjects, half patients")->default_val(100);
    c->add_option("--scale", a->scale, "multiplies every d (1, 0.5, 0.25)")->default_val(1.0);
    c->add_option("--noise", a->noise_sd, "vertex noise sd (mm)")->default_val(0.25);
    c->add_option("--seed", a->seed, "seed")->default_val(1);
    cmds.push_back({c, [a] { return run_plant_store(*a); }});
  }
  return cmds;
}

}  // namespace gcmap::cli
