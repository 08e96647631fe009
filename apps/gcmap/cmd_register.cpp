// gcmap register
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "common.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/correspondence.hpp"
#include "gcmap/io/output_set.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/register/register_pair.hpp"
#include "gcmap/register/registration_report.hpp"
#include "gcmap/render/register_page.hpp"
#include "gcmap/render/render_registration.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

struct RegisterExtras {
  std::string score_src, score_tgt;    // held-out parcellations
  std::string sphere_src, sphere_tgt;  // ?h.sphere.reg of both: FreeSurfer's correspondence as a baseline
  std::string sphere_label =
      "sphere.reg";            // its row in the comparison (a generated one: what it is, e.g. truth + noise)
  std::string truth;           // truth.csv of a generated subject registered onto its base
  bool baselines = false;      // also register with the other methods and compare
  int relax_range = 2;         // rings over which relaxation ramps up (1..3); 0: no relaxation
  std::string label_map;       // CSV source name -> target name
  std::string match = "name";  // name (exact, then normalised) | exact | key
  int max_attempts = RefineOptions{}.max_attempts;
  double refine_time = RefineOptions{}.time_limit;
  bool local_only = false;     // no merge fallback
  bool whole_labels = false;   // no part-by-part constraints for labels split on both surfaces
  bool html = false;           // also write report.html (render/register_page.hpp)
  std::string align = "none";  // in-region alignment features: sulc,curv | none
  std::vector<std::string> features_src, features_tgt;  // the user's own maps to align on (curv/shape files)
  double align_smoothing = AlignOptions{}.smoothing;    // the alignment's regularisation weight
  std::string reference_src, reference_tgt;  // spheres of a reference registration: distance of ours to it
};

int cmd_register(const std::string& src, const std::string& ls, const std::string& tgt, const std::string& lt,
                 const std::vector<std::string>& cut, const std::string& method, const RegisterExtras& x,
                 const std::string& out, bool as_json) {
  // Every output is staged and appears at the end, together; a run that fails leaves nothing (io::OutputSet).
  io::OutputSet outputs;
  const std::string dir = outputs.folder(out);
  std::vector<std::string> inputs = {src,
                                     ls,
                                     tgt,
                                     lt,
                                     x.score_src,
                                     x.score_tgt,
                                     x.sphere_src,
                                     x.sphere_tgt,
                                     x.truth,
                                     x.reference_src,
                                     x.reference_tgt};
  inputs.insert(inputs.end(), x.features_src.begin(), x.features_src.end());
  inputs.insert(inputs.end(), x.features_tgt.begin(), x.features_tgt.end());
  guard_outputs(inputs, {out + "/correspondence.gcmcorr", out + "/correspondence.csv", out + "/deformed.ply",
                         out + "/transferred.annot", out + "/report.json", out + "/registration.png",
                         out + "/carried.png"});
  // Every input is read and checked before the (long) registration.
  const io::SurfaceFile a = io::read_surface(src), b = io::read_surface(tgt);
  const int na = a.mesh.num_vertices(), nb = b.mesh.num_vertices();
  const Labels la = io::read_labels(ls, na);
  RegistrationScoring sc;
  if (!x.score_src.empty() && !x.score_tgt.empty()) {
    sc.held_source = io::read_labels(x.score_src, na), sc.held_target = io::read_labels(x.score_tgt, nb);
    sc.held_names = {x.score_src, x.score_tgt};
  }
  if (!x.truth.empty()) sc.truth = io::read_truth(x.truth, na).points;
  const auto spheres = [](const std::string& s, const std::string& t, const char* options) {
    if (s.empty() != t.empty()) throw InvalidInputError(std::string(options) + " go together");
    return s.empty()
               ? std::pair<std::optional<Mesh>, std::optional<Mesh>>{}
               : std::pair{std::optional(io::read_surface(s).mesh), std::optional(io::read_surface(t).mesh)};
  };
  std::tie(sc.sphere_source, sc.sphere_target) =
      spheres(x.sphere_src, x.sphere_tgt, "--sphere-src and --sphere-tgt");
  std::tie(sc.reference_source, sc.reference_target) =
      spheres(x.reference_src, x.reference_tgt, "--reference-src and --reference-tgt");
  sc.sphere_label = x.sphere_label, sc.baselines = x.baselines, sc.feature_names = x.features_src;
  sc.sphere_names = x.sphere_src + " / " + x.sphere_tgt,
  sc.reference_names = x.reference_src + " / " + x.reference_tgt;
  validate_scoring(sc, na, nb);
  if (x.features_src.size() != x.features_tgt.size())
    throw InvalidInputError("--features-src gives " + std::to_string(x.features_src.size()) +
                            " maps and --features-tgt " + std::to_string(x.features_tgt.size()) +
                            ": give them in pairs");

  InputPairOptions po;
  po.pair.align = parse_feature_kinds(x.align);
  po.pair.align_options.smoothing = x.align_smoothing;
  po.pair.source_features.resize(na, x.features_src.size());
  po.pair.target_features.resize(nb, x.features_tgt.size());
  for (size_t i = 0; i < x.features_src.size(); ++i) {
    po.pair.source_features.col(i) = io::read_values(x.features_src[i], na);
    po.pair.target_features.col(i) = io::read_values(x.features_tgt[i], nb);
  }
  po.prepare.cut = cut;
  if (!x.label_map.empty()) po.labels.map = read_label_map(x.label_map);
  po.labels.mode = x.match == "key" ? LabelMatchMode::Key : LabelMatchMode::Name;
  po.labels.normalize = x.match != "exact";
  po.pair.method = parse_registration_method(method);
  po.pair.refine.max_attempts = x.max_attempts;
  po.pair.refine.time_limit = x.refine_time;
  po.pair.refine.merge_fallback = !x.local_only;
  po.split_parts = !x.whole_labels;
  const bool tty = isatty(2);
  if (tty)  // a progress line on a terminal only
    po.pair.refine.progress = [](const RefineProgress& p) {
      std::fprintf(
          stderr,
          "\rrefine: %s round %d, attempt %d of at most %d, %d unmatched edges, %d merged regions, %.1f s   ",
          p.phase, p.round + 1, p.attempts, p.max_attempts, p.unmatched_edges, p.merged_groups, p.seconds);
    };
  po.pair.relax_range = x.relax_range;
  po.pair.keep_unrelaxed = true;
  po.pair.source_name = src, po.pair.target_name = tgt;
  po.source_labels_name = ls, po.target_labels_name = lt;
  po.no_match_hint = "give --label-map or --match-labels key";
  const InputPairRegistration p = register_inputs(a.mesh, la, b.mesh, io::read_labels(lt, nb), po);
  if (tty && p.refinement) std::fprintf(stderr, "\n");
  if (!as_json) std::cout << label_matching_summary(p);
  const Registration& r = p.registration;

  // The correspondence between the input surfaces (binary, validated on reading) with its CSV export, and the
  // target's original labels carried through it (exactly what 'gcmap transfer correspondence.gcmcorr LT'
  // gives).
  const Correspondence corr = input_correspondence(r, na, b.mesh);
  io::write_correspondence(dir + "/correspondence.gcmcorr", corr);
  io::write_correspondence(dir + "/correspondence.csv", corr);
  io::write_surface(dir + "/deformed.ply", Mesh{r.deformed, r.source.surface.mesh.F});
  io::write_labels(dir + "/transferred.annot",
                   Labels{corr.transfer_labels(p.target_labels.ids, kUnlabeled), p.target_labels.table});
  const json rep = registration_report(p, po, la, b.mesh, sc);
  write_json(dir + "/report.json", rep);
  const std::string name_s = fs::path(src).filename().string(), name_t = fs::path(tgt).filename().string();
  std::vector<std::string> merged;
  if (p.refinement)
    for (const MergedRegion& m : p.refinement->merged) merged.push_back(m.name);
  io::write_file_atomic(dir + "/registration.png",
                        registration_figure_png(r, merged, name_s + " -> " + name_t + " (" + method + ")"));
  io::write_file_atomic(dir + "/carried.png", carried_figure_png(r, name_s + " carried onto " + name_t));
  if (x.html)
    write_register_page(dir + "/report.html", name_s + " → " + name_t, r, a.mesh, la, b.mesh, p.target_labels,
                        rep);
  outputs.commit();
  if (as_json)
    std::cout << rep.dump(2) << "\n";
  else
    std::cout << registration_summary(rep) << "wrote " << out
              << "/{correspondence.gcmcorr,correspondence.csv,deformed.ply,transferred.annot,report.json,"
                 "registration.png,carried.png}\n";
  const std::string refusal = registration_fold_error(p, po.pair.method, src);
  if (refusal.empty()) return 0;
  std::cerr << "gcmap: error: " << refusal << "\n";
  return 1;
}

}  // namespace

Command add_register_command(CLI::App& app) {
  struct Opts {
    std::string src, tgt, ls, lt, out, method = "intrinsic";
    std::vector<std::string> cut;
    RegisterExtras x;
    bool as_json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c =
      app.add_subcommand("register", "Register a source surface onto a target through their atlas graphs");
  c->add_option("SRC", o->src, "source surface")->required();
  c->add_option("TGT", o->tgt, "target surface")->required();
  c->add_option("--labels-src", o->ls, "constraint labels of the source")->required();
  c->add_option("--labels-tgt", o->lt, "constraint labels of the target")->required();
  c->add_option("--method", o->method, "intrinsic | uniform | disk | area")
      ->check(CLI::IsMember({"intrinsic", "uniform", "disk", "area"}));
  c->add_option("--score-src", o->x.score_src,
                "held-out parcellation of the source (scored, not a constraint)");
  c->add_option("--score-tgt", o->x.score_tgt, "held-out parcellation of the target");
  c->add_option("--sphere-src", o->x.sphere_src,
                "?h.sphere.reg of the source: FreeSurfer's correspondence as a baseline");
  c->add_option("--sphere-tgt", o->x.sphere_tgt, "?h.sphere.reg of the target");
  c->add_option("--sphere-label", o->x.sphere_label,
                "name of the sphere.reg row in the comparison (default sphere.reg; for a generated pair e.g. "
                "'truth + 0.03 rad noise', what gcmap synth --sphere-reg-error 0.03 wrote)");
  c->add_option("--align", o->x.align,
                "in-region alignment of folding features after the relaxation: sulc, curv, sulc,curv or none "
                "(computed on both surfaces; see docs/register.md)");
  c->add_option("--align-smoothing", o->x.align_smoothing,
                "regularisation weight of the alignment (membrane prior lambda, in squared edge lengths)")
      ->check(CLI::Range(0.0, 1e6));
  c->add_option(
       "--features-src", o->x.features_src,
       "the source's own maps to align on (curv/shape/CSV files, comma-separated), with --features-tgt")
      ->delimiter(',');
  c->add_option("--features-tgt", o->x.features_tgt, "the target's maps, in the order of --features-src")
      ->delimiter(',');
  c->add_option("--reference-src", o->x.reference_src,
                "sphere of the source in a reference registration (e.g. the HCP's deformed sphere): distance "
                "of ours to it");
  c->add_option("--reference-tgt", o->x.reference_tgt, "sphere of the target in that registration");
  c->add_option("--truth", o->x.truth,
                "truth.csv of a generated subject registered onto its base: distance errors");
  c->add_flag("--baselines", o->x.baselines,
              "also register with the other methods (disk, uniform, intrinsic, area) and compare");
  c->add_option("--relax-range", o->x.relax_range,
                "rings over which relaxation of virtual curves ramps up (1-3; 0: off)")
      ->check(CLI::Range(0, 3));
  c->add_option("--label-map", o->x.label_map,
                "CSV of source name,target name pairs (before any other matching)");
  c->add_option("--match-labels", o->x.match,
                "name (exact, then normalised: L_/lh./_ROI/case), exact, or key (label ids)")
      ->check(CLI::IsMember({"name", "exact", "key"}));
  c->add_option("--max-attempts", o->x.max_attempts, "cap on refinement contraction attempts")
      ->check(CLI::Range(0, 1000000));
  c->add_option("--refine-time", o->x.refine_time, "time bound of the refinement (seconds)")
      ->check(CLI::Range(0.0, 1e6));
  c->add_flag("--local-only", o->x.local_only, "local contractions only: no merging of conflicting regions");
  c->add_flag(
      "--whole-labels", o->x.whole_labels,
      "keep one constraint region per label even when both surfaces show it in the same number of parts");
  c->add_option("--cut", o->cut, "medial-wall labels (as for prepare)")->delimiter(',');
  c->add_option("-o,--output", o->out, "output folder")->required();
  c->add_flag("--json", o->as_json, "print the report as JSON");
  c->add_flag(
      "--html", o->x.html,
      "also write OUT/report.html: both surfaces (Niivue), labels carried back, the maps, the report");
  c->footer(
      "Example: gcmap register lh.white fsLR-32k.L.surf.gii --labels-src lh.aparc.annot "
      "--labels-tgt aparc.label.gii -o reg");
  return {c, [o] {
            return cmd_register(o->src, o->ls, o->tgt, o->lt, o->cut, o->method, o->x, o->out, o->as_json);
          }};
}

}  // namespace gcmap::cli
