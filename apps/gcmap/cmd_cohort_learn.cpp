// gcmap cohort classify / plant / plant-store: learning from the cohort store or a subject table (issue 10).
// This file only parses the options, calls the library (learn::run_classification, plant_table,
// learn::plant_store) and writes what it returns; it adds subcommands under a given `cohort` node, so that
// the cohort stage's own file can own that node.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include "common.hpp"
#include "gcmap/cohort/learn/classification_report.hpp"
#include "gcmap/cohort/learn/plant_store.hpp"
#include "gcmap/cohort/learn/plots.hpp"
#include "gcmap/cohort/learn/run_classification.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/output_set.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/synth/plant_table.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {

std::vector<Command> add_cohort_learn_commands(CLI::App* parent);

namespace {

using namespace gcmap::learn;

struct ClassifyArgs {
  std::string store, table, covariates, group_column = "Dx", features = "type2-signed",
                                        attributes = "thickness", out;
  std::string classifiers = "svm-linear,svm-rbf,rf", select = "none", protocol = "both", predictions, groups;
  std::vector<int> folds = {10};
  int smooth = 0, repeats = 1, permutations = -1, max_features = 20, curve = 0, threads = 2, knn_k = 5;
  bool grid = false, json_out = false;
  std::uint64_t seed = 1;
};

// The command line's text options as the library's typed ones.
ClassificationOptions classification_options(const ClassifyArgs& a) {
  ClassificationOptions o;
  o.store = a.store;
  o.table = a.table;
  o.covariates = a.covariates;
  o.group_column = a.group_column;
  o.groups = GroupNames::parse(a.groups);
  o.features = a.features;
  o.attributes = split(a.attributes);
  o.smooth = a.smooth;
  o.folds = a.folds;
  o.methods.clear();
  for (const auto& m : split(a.classifiers)) o.methods.push_back(parse_method(m));
  o.selectors.clear();
  for (const auto& s : split(a.select)) o.selectors.push_back(parse_selector(s));
  o.repeats = a.repeats;
  o.max_features = a.max_features;
  o.protocol = a.protocol;
  o.knn_k = a.knn_k;
  o.grid = a.grid;
  o.permutations = a.permutations;
  o.curve = a.curve;
  o.threads = a.threads;
  o.seed = a.seed;
  return o;
}

int run_classify(const ClassifyArgs& a) {
  // Every option is checked before any data is read or any output staged.
  const ClassificationOptions opts = classification_options(a);
  opts.validate();

  // Outputs: staged and moved into place together at the end (nothing is left after an error or a kill); none
  // may be an input.
  const std::string out = a.out;
  std::vector<std::string> outputs;
  if (!out.empty()) {
    for (const char* f : {"classify.csv", "classify.json", "roc.png", "roc.svg", "accuracy_vs_features.png"})
      outputs.push_back(out + "/" + f);
    for (Selector sel : opts.selectors)
      for (int k : opts.folds) outputs.push_back(out + "/" + selection_picture_name(sel, k));
  }
  if (!a.predictions.empty()) outputs.push_back(a.predictions);
  guard_outputs({a.store, a.table, a.covariates}, outputs);
  io::OutputSet set;
  std::map<std::string, std::string> staged;
  for (const auto& o : outputs) staged[o] = set.file(o);

  ClassificationResult res = run_classification(opts, [&](const ClassificationRow& r) {
    if (a.json_out) return;
    std::cout << classification_row_line(r);
    std::cout.flush();
  });
  if (!out.empty()) {
    // The template pictures of the nested selections (learn::draw_on_template, shared with cohort
    // stats); a template that cannot be mapped leaves no picture and no key.
    std::vector<std::string> warnings;
    draw_selection_pictures(
        res, out, [&](const std::string& name) { return staged.at(out + "/" + name); }, warnings);
    for (const std::string& w : warnings) std::cerr << "gcmap: warning: " << w << "\n";
    io::write_file_atomic(staged.at(out + "/classify.csv"), classification_csv(res));
    write_json(staged.at(out + "/classify.json"), classification_to_json(res));
    write_classification_charts(res, staged.at(out + "/roc.png"), staged.at(out + "/roc.svg"),
                                staged.at(out + "/accuracy_vs_features.png"));
  }
  if (!a.predictions.empty()) io::write_file_atomic(staged.at(a.predictions), predictions_csv(res));
  set.commit();
  if (a.json_out)
    std::cout << classification_to_json(res).dump(2) << "\n";
  else
    std::cout << classification_summary(res, opts);
  return 0;
}

struct PlantArgs {
  std::string out;
  PlantTableOptions options;
};

int run_plant(const PlantArgs& a) {
  a.options.validate();
  io::OutputSet set;
  const std::string out_s = set.file(a.out), truth_s = set.file(a.out + ".truth.csv");
  const PlantedTable t = plant_table(a.options);
  io::write_file_atomic(out_s, t.csv);
  io::write_file_atomic(truth_s, t.truth);
  set.commit();
  std::printf("%s: %d subjects, %d features, %d planted at d = %g\n", a.out.c_str(), a.options.subjects,
              a.options.features, a.options.planted, a.options.effect);
  return 0;
}

struct PlantStoreArgs {
  std::string out;
  PlantStoreOptions options;
};

int run_plant_store(const PlantStoreArgs& a) {
  const PlantStoreOptions& o = a.options;
  o.validate();
  // Neither output may replace an input (the store written over --surface, say).
  const std::vector<std::string> inputs = {o.surface, o.labels, o.effects};
  guard_outputs(inputs, {a.out, a.out + ".truth.csv"});
  io::OutputSet set;
  const std::string out_s = set.file(a.out), truth_s = set.file(a.out + ".truth.csv");
  const PlantedStore p = plant_store(o);
  write_cohort_store(out_s, p.cohort);
  io::write_file_atomic(truth_s, p.truth);
  set.commit();
  std::printf("%s: %d subjects on %d vertices, ENIGMA d x %g (planted |d| >= 0.2 marked in %s.truth.csv)\n",
              a.out.c_str(), o.subjects, p.cohort.vertices(), o.scale, a.out.c_str());
  return 0;
}

}  // namespace

std::vector<Command> add_cohort_learn_commands(CLI::App* parent) {
  std::vector<Command> cmds;
  {
    auto a = std::make_shared<ClassifyArgs>();
    CLI::App* c = parent->add_subcommand(
        "classify", "tell patients from controls: features, classifiers, nested cross-validation");
    c->add_option("store", a->store, "cohort store (cohort.h5)");
    c->add_option("--table", a->table, "instead of a store: a CSV with one row per subject (id first)");
    c->add_option("--covariates", a->covariates,
                  "CSV joined on the id holding the group column (and covariates)");
    c->add_option("--group-column", a->group_column, "column of the group (0/1, control/patient, HC/AD, ...)")
        ->default_val("Dx");
    c->add_option(
        "--groups", a->groups,
        "group values naming the classes beyond the common spellings, e.g. control=HC,patient=EP,drop=MCI");
    c->add_option("--features", a->features,
                  "store features: type2-signed, type2 (squared, eq. 5.1), type1 or means")
        ->default_val("type2-signed");
    c->add_option("--attributes", a->attributes, "attributes, comma-separated, or all")
        ->default_val("thickness");
    c->add_option("--smooth", a->smooth, "type 1: rounds of one-ring smoothing on the template (0 .. 1000)")
        ->default_val(0);
    c->add_option("--classifiers", a->classifiers, "knn, svm-linear, svm-rbf, svm-poly, rf (comma-separated)")
        ->default_val("svm-linear,svm-rbf,rf");
    c->add_option("--folds", a->folds, "fold counts, comma-separated (e.g. 5,7,9,10; 2 .. 1000)")
        ->delimiter(',')
        ->default_str("10");
    c->add_option("--repeats", a->repeats, "fold assignments repeated over seeds (1 .. 1000)")
        ->default_val(1);
    c->add_option("--select", a->select, "none, forward, cfs, vsurf (comma-separated)")->default_val("none");
    c->add_option("--max-features", a->max_features, "selection cap (forward: steps)")->default_val(20);
    c->add_option("--protocol", a->protocol, "nested, all-subjects (the dissertation's, leaky) or both")
        ->default_val("both");
    c->add_option("--knn-k", a->knn_k, "KNN neighbours without --grid (>= 1)")->default_val(5);
    c->add_flag("--grid", a->grid, "grid search of the hyper-parameters inside each training fold");
    c->add_option("--permutations", a->permutations,
                  "label-permutation rounds for a p-value (0: none; 0 .. 100000; default: 100 when at most "
                  "100 subjects, else 0)");
    c->add_option("--curve", a->curve, "accuracy for the first 1..N selected features")->default_val(0);
    c->add_option("--threads", a->threads, "threads over folds (results do not depend on it)")
        ->default_val(2);
    c->add_option("--seed", a->seed, "seed of the folds and forests")->default_val(1);
    c->add_option("-o,--out", a->out, "folder for classify.csv/json, roc.png/svg, accuracy_vs_features.png");
    c->add_flag("--json", a->json_out, "print the JSON on stdout");
    c->add_option("--predictions", a->predictions,
                  "CSV of every out-of-fold prediction of the first repeat, with its fold");
    c->footer(
        "Example: gcmap cohort classify --table metr2_CortThick.csv --covariates cov.csv --folds 5 "
        "--permutations 1000 -o res");
    cmds.push_back({c, [a] { return run_classify(*a); }});
  }
  {
    auto a = std::make_shared<PlantArgs>();
    CLI::App* c = parent->add_subcommand(
        "plant", "a subject table with planted effects and its truth (for measurements)");
    c->add_option("out", a->out, "CSV written (and OUT.truth.csv)")->required();
    c->add_option("--subjects", a->options.subjects, "subjects, half patients")->default_val(100);
    c->add_option("--features", a->options.features, "features")->default_val(595);
    c->add_option("--planted", a->options.planted, "features with an effect (the first ones)")
        ->default_val(20);
    c->add_option("--effect", a->options.effect, "Cohen's d of the planted features")->default_val(0.8);
    c->add_option("--seed", a->options.seed, "seed")->default_val(1);
    cmds.push_back({c, [a] { return run_plant(*a); }});
  }
  {
    auto a = std::make_shared<PlantStoreArgs>();
    CLI::App* c = parent->add_subcommand(
        "plant-store", "a cohort store on a real template with ENIGMA effect sizes planted per region");
    c->add_option("out", a->out, "cohort.h5 written (and OUT.truth.csv)")->required();
    c->add_option("--surface", a->options.surface,
                  "template surface (e.g. enigma_toolbox/surfaces/fsa5_lh.gii)")
        ->required();
    c->add_option("--labels", a->options.labels,
                  "per-vertex Desikan-Killiany index 0..35, one a line (aparc_fsa5.csv)")
        ->required();
    c->add_option("--effects", a->options.effects,
                  "ENIGMA case-control table (Structure, d_icv): L_ rows are used")
        ->required();
    c->add_option("--subjects", a->options.subjects, "subjects, half patients")->default_val(100);
    c->add_option("--scale", a->options.scale, "multiplies every d (1, 0.5, 0.25)")->default_val(1.0);
    c->add_option("--noise", a->options.noise_sd, "vertex noise sd (mm)")->default_val(0.25);
    c->add_option("--seed", a->options.seed, "seed")->default_val(1);
    cmds.push_back({c, [a] { return run_plant_store(*a); }});
  }
  return cmds;
}

}  // namespace gcmap::cli
