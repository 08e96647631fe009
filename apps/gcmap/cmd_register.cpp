// gcmap register
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "common.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/eval/curvature.hpp"
#include "gcmap/eval/reference_distance.hpp"
#include "gcmap/eval/score_registration.hpp"
#include "gcmap/io/correspondence.hpp"
#include "gcmap/io/output_set.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/mesh/sphere_correspondence.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/register/register_pair.hpp"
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

// Per source input vertex the true corresponding point on the target (truth.csv of a generated pair: 6
// columns).
Eigen::MatrixX3d read_truth(const std::string& path, int source_vertices) {
  const io::CsvTable t = io::parse_csv(io::read_file_bytes(path), path);
  if (t.columns.size() != 6 || static_cast<int>(t.columns[0].size()) != source_vertices)
    throw IoError(path + ": expected 6 columns and one row per source vertex (" +
                  std::to_string(source_vertices) + ")");
  Eigen::MatrixX3d truth(source_vertices, 3);
  for (int i = 0; i < source_vertices; ++i) truth.row(i) << t.columns[3][i], t.columns[4][i], t.columns[5][i];
  return truth;
}

void print_summary(const json& rep, const json& comparison, const std::string& out) {
  std::cout << rep["method"].get<std::string>() << " registration of " << rep["source"].get<std::string>()
            << " onto " << rep["target"].get<std::string>() << " in " << rep["seconds"]["total"].get<double>()
            << " s; flipped faces of h: " << rep["flipped_faces"] << "\n";
  if (rep.contains("refinement")) {
    const json& rf = rep["refinement"];
    std::cout << "  refinement: " << rf["contracted_source"] << " + " << rf["contracted_target"]
              << " contractions, relabelled area " << rf["relabeled_area_source"].get<double>() * 100
              << "% / " << rf["relabeled_area_target"].get<double>() * 100 << "%, " << rf["attempts"]
              << " attempts of at most " << rf["max_attempts"] << "\n";
    if (!rf["merged_regions"].empty()) {
      // What the fallback gave up: regions mapped as one constraint region (scored apart, see the Dice per
      // region).
      std::cout << "  relaxed (merged into one constraint region on both surfaces):\n";
      for (const json& m : rf["merged_regions"])
        std::cout << "    " << m["name"].get<std::string>() << "  (" << list_some(m["conflicts"], 3) << ")\n";
    }
  }
  std::printf("  %-36s %8s %9s %11s %10s\n", "method", "Dice", "held-out", "truth mean", "truth max");
  for (const json& e : comparison) {
    auto num = [&](const char* k, int width, int digits) {
      char buf[32];
      if (e.contains(k))
        std::snprintf(buf, sizeof buf, "%*.*f", width, digits, e[k].get<double>());
      else
        std::snprintf(buf, sizeof buf, "%*s", width, "-");
      return std::string(buf);
    };
    std::printf("  %-36s %s %s %s %s\n", e["method"].get<std::string>().c_str(), num("dice", 8, 4).c_str(),
                num("held_out_dice", 9, 4).c_str(), num("truth_error_mean", 11, 3).c_str(),
                num("truth_error_max", 10, 3).c_str());
  }
  if (rep.contains("alignment")) {
    const json& al = rep["alignment"];
    std::printf(
        "  alignment: %d vertices moved (mean %.4g, max %.4g of the planar domain), feature mismatch %.3f -> "
        "%.3f, "
        "%d steps (%d cut by the fold-free bound), %d flips, %.2f s\n",
        al["moved_vertices"].get<int>(), al["mean_displacement"].get<double>(),
        al["max_displacement"].get<double>(), al["mismatch_before"].get<double>(),
        al["mismatch_after"].get<double>(), al["steps"].get<int>(), al["cut_steps"].get<int>(),
        al["flipped"].get<int>(), al["seconds"]["total"].get<double>());
  }
  auto distance_line = [&](const char* key, const char* what) {
    if (!rep.contains(key)) return;
    const json& d = rep[key];
    std::printf(
        "  distance to the reference%s: mean %.2f, median %.2f, 90%% %.2f, max %.2f (target units, %d "
        "vertices)\n",
        what, d["mean"].get<double>(), d["median"].get<double>(), d["p90"].get<double>(),
        d["max"].get<double>(), d["vertices"].get<int>());
  };
  distance_line("reference_distance", "");
  distance_line("reference_distance_without_alignment", " without alignment");
  std::cout << "wrote " << out
            << "/{correspondence.gcmcorr,correspondence.csv,deformed.ply,transferred.annot,report.json,"
               "registration.png,carried.png}\n";
}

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
  std::optional<Labels> held_src, held_tgt;
  if (!x.score_src.empty() && !x.score_tgt.empty()) {
    held_src = io::read_labels(x.score_src, na);
    held_tgt = io::read_labels(x.score_tgt, nb);
    LabelMatchOptions mo;  // held-out names matched by name and normalised name (no map, no keys)
    mo.ignore = cut.empty() ? PrepareOptions::default_cut_names() : cut;
    apply_label_match(match_labels(*held_src, *held_tgt, mo), held_tgt->table);
  }
  Eigen::MatrixX3d truth;
  if (!x.truth.empty()) truth = read_truth(x.truth, na);
  std::optional<Mesh> sphere_src, sphere_tgt;
  if (!x.sphere_src.empty() && !x.sphere_tgt.empty()) {
    sphere_src = io::read_surface(x.sphere_src).mesh, sphere_tgt = io::read_surface(x.sphere_tgt).mesh;
    if (sphere_src->num_vertices() != na || sphere_tgt->num_vertices() != nb)
      throw InvalidInputError(x.sphere_src + " / " + x.sphere_tgt +
                              ": the spheres must have the vertices of the surfaces");
  }
  std::optional<Mesh> reference_src, reference_tgt;
  if (!x.reference_src.empty() || !x.reference_tgt.empty()) {
    if (x.reference_src.empty() || x.reference_tgt.empty())
      throw InvalidInputError("--reference-src and --reference-tgt go together");
    reference_src = io::read_surface(x.reference_src).mesh,
    reference_tgt = io::read_surface(x.reference_tgt).mesh;
    if (reference_src->num_vertices() != na || reference_tgt->num_vertices() != nb)
      throw InvalidInputError(x.reference_src + " / " + x.reference_tgt +
                              ": the spheres must have the vertices of the surfaces");
  }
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
  const LabelMatch& match = p.label_match;
  if (!as_json && (match.renamed() > 0 || !match.only_source.empty() || !match.only_target.empty()))
    std::cout << label_match_table(match);
  if (!as_json)
    for (const LabelPartSplit& sp : p.split_parts)
      std::cout << "constrained part by part (in " << sp.parts
                << " parts on both surfaces, matched by their neighbours): " << sp.name << "\n";
  if (!as_json)
    for (const LabelPartChoice& c : p.kept_parts)
      std::cout << c.name << " in " << c.parts << " parts on the " << c.side
                << " only: kept the part like the other surface's region (similarity " << c.similarity
                << "; the largest part: " << c.largest_similarity << ")\n";
  const Registration& r = p.registration;
  const LabeledSurface& s = r.source.surface;

  // The correspondence between the input surfaces (binary, validated on reading) with its CSV export, and the
  // target's original labels carried through it (exactly what 'gcmap transfer correspondence.gcmcorr LT'
  // gives).
  const Correspondence corr = input_correspondence(r, na, b.mesh);
  io::write_correspondence(dir + "/correspondence.gcmcorr", corr);
  io::write_correspondence(dir + "/correspondence.csv", corr);
  io::write_surface(dir + "/deformed.ply", Mesh{r.deformed, s.mesh.F});
  io::write_labels(dir + "/transferred.annot",
                   Labels{corr.transfer_labels(p.target_labels.ids, kUnlabeled), p.target_labels.table});

  // Every correspondence is scored the same way, on the same source faces (eval/score_registration.hpp).
  ScoreReference ref;
  ref.source = &s;
  ref.source_labels = &la;
  ref.target_labels = &p.target_labels;
  if (held_src) ref.held_source = &*held_src, ref.held_target = &*held_tgt;
  if (truth.rows()) ref.truth = &truth;
  ref.virtual_vertices = &p.virtual_source;
  if (!cut.empty()) ref.ignore_names = cut;
  const LabelTable* held_table = held_src ? &held_src->table : nullptr;
  auto score_stage = [&](const LabeledSurface& tg, const Correspondence& c, const Eigen::MatrixX3d& deformed,
                         int flipped) {
    CorrespondenceScore sc = score_correspondence(ref, nearest_target_input_vertices(tg, c), deformed);
    sc.flipped_faces = flipped;
    json j = score_to_json(sc, la.table, held_table);
    if (j.contains("held_out_dice")) j["held_out_dice"]["labels"] = {x.score_src, x.score_tgt};
    return j;
  };
  json rep = {{"source", src},
              {"target", tgt},
              {"method", registration_method_name(po.pair.method)},
              {"seconds", {{"total", r.seconds}}},
              {"degenerate_faces", r.h_checks.degenerate},
              {"located_by_nearest", r.located_by_nearest},
              {"released", released_to_json(r.target.graph.merges, r.target.surface.table)}};
  // Dice on the labels as refined (the constraint graph), then the original-label scores.
  {
    json spread = json::array(), repairs = json::array();
    for (const RegionSpreadReport& rr : r.h_spread)
      spread.push_back({{"region", r.source.surface.table.name_of(rr.label)},
                        {"min_face_area_over_median_before", rr.min_area_over_median_before},
                        {"min_face_area_over_median_after", rr.min_area_over_median_after}});
    for (const RegionSpreadReport& rr : r.h_repairs)
      repairs.push_back({{"region", r.source.surface.table.name_of(rr.label)},
                         {"flipped_faces_before", rr.flipped_before},
                         {"flipped_faces_after", rr.flipped_after},
                         {"repaired", rr.valid},
                         {"vertices", rr.free_vertices}});
    rep["h_spread"] = {{"regions", spread}};
    rep["h_repair"] = {{"repaired_vertices", r.h_repaired_vertices},
                       {"repaired_faces", r.h_repaired_faces},
                       {"regions", repairs}};
  }
  rep["dice_refined_labels"] =
      dice_to_json(dice_per_region(s.mesh, s.face_labels, pulled_back_face_labels(r)), s.table);
  rep.update(score_stage(r.target.surface, r.correspondence, r.deformed, r.h_checks.flipped));
  if (p.refinement) rep["refinement"] = refine_report_to_json(*p.refinement, po.pair.refine);
  rep["label_matching"] = label_match_to_json(match);
  rep["label_parts"] = label_parts_to_json(p.split_parts, p.kept_parts);
  json comparison = json::array();
  auto row = [&](const std::string& name, const json& j) {
    json e = {{"method", name}, {"dice", j["dice"]["overall"]}};
    if (j.contains("held_out_dice")) e["held_out_dice"] = j["held_out_dice"]["overall"];
    if (j.contains("truth_error"))
      e["truth_error_mean"] = j["truth_error"]["mean"], e["truth_error_max"] = j["truth_error"]["max"];
    if (j.contains("truth_error_virtual")) e["truth_error_virtual_mean"] = j["truth_error_virtual"]["mean"];
    if (j.contains("flipped_faces")) e["flipped_faces"] = j["flipped_faces"];
    comparison.push_back(e);
  };
  const std::string name = registration_method_name(po.pair.method);
  if (x.baselines) {
    // The other registration methods on the same refined pair (METHOD §7 baselines), without relaxation.
    for (RegistrationMethod m : {RegistrationMethod::Disk, RegistrationMethod::Uniform,
                                 RegistrationMethod::Intrinsic, RegistrationMethod::Area}) {
      if (m == po.pair.method) continue;
      RegistrationOptions bo = p.options;
      bo.method = m;
      bo.virtual_vertices.clear();
      bo.target_virtual_vertices.clear();
      bo.keep_unrelaxed = false;
      const Registration br = register_surfaces(p.source.surface, p.target.surface, bo);
      row(registration_method_name(m),
          score_stage(br.target.surface, br.correspondence, br.deformed, br.h_checks.flipped));
    }
  }
  if (r.unrelaxed) {
    rep["without_relaxation"] = score_stage(r.target.surface, r.unrelaxed->correspondence,
                                            r.unrelaxed->deformed, r.unrelaxed->h_checks.flipped);
    rep["relaxation"] = {{"relaxed_vertices", r.relaxed_vertices},
                         {"solves", r.relax_iterations},
                         {"folds_held_back", r.relax_rejected},
                         {"range_rings", p.options.relax_range},
                         {"extent_rings", p.options.relax_extent}};
    row(name + " (no relaxation)", rep["without_relaxation"]);
  }
  if (p.unaligned) {
    rep["without_alignment"] = score_stage(r.target.surface, p.unaligned->correspondence,
                                           p.unaligned->deformed, p.unaligned->h_checks.flipped);
    const FeatureAlignment& al = *p.alignment;
    json feats = json::array();
    for (FeatureKind k : po.pair.align) feats.push_back(feature_kind_name(k));
    for (const std::string& f : x.features_src) feats.push_back(f);
    rep["alignment"] = {{"features", feats},
                        {"moved_vertices", al.moved_vertices},
                        {"steps", al.steps},
                        {"cut_steps", al.cut_steps},
                        {"flipped", al.flipped},
                        {"mismatch_before", al.mismatch_before},
                        {"mismatch_after", al.mismatch_after},
                        {"mean_displacement", al.mean_displacement},
                        {"max_displacement", al.max_displacement},
                        {"smoothing", po.pair.align_options.smoothing},
                        {"seconds", {{"total", al.seconds}}}};
    row(name + (r.unrelaxed ? " + relaxation" : ""), rep["without_alignment"]);
    row(name + (r.unrelaxed ? " + relaxation" : "") + " + alignment", rep);
  } else {
    row(name + (r.unrelaxed ? " + relaxation" : ""), rep);
  }
  if (reference_src) {
    std::vector<int> tv;
    Eigen::MatrixX3d where;
    sample_input_correspondence(s, sphere_correspondence(*reference_src, *reference_tgt), b.mesh, tv, where);
    rep["reference_distance"] = reference_distance_to_json(reference_distance(s, r.deformed, where));
    if (p.unaligned)
      rep["reference_distance_without_alignment"] =
          reference_distance_to_json(reference_distance(s, p.unaligned->deformed, where));
    rep["reference"] = score_to_json(score_correspondence(ref, tv, where), la.table, held_table);
    row("reference", rep["reference"]);
  }
  if (sphere_src) {
    std::vector<int> tv;
    Eigen::MatrixX3d where;
    sample_input_correspondence(s, sphere_correspondence(*sphere_src, *sphere_tgt), b.mesh, tv, where);
    rep["sphere_reg_baseline"] = score_to_json(score_correspondence(ref, tv, where), la.table, held_table);
    row(x.sphere_label, rep["sphere_reg_baseline"]);
  }
  rep["comparison"] = comparison;
  {
    // §6.5.3: squared difference of Gaussian curvature between each source vertex and its image on the
    // target.
    const Eigen::VectorXd gs = gaussian_curvature(s.mesh, Topology(s.mesh));
    const Eigen::VectorXd gt = gaussian_curvature(r.target.surface.mesh, Topology(r.target.surface.mesh));
    rep["curvature_accuracy"] = curvature_accuracy(gs, r.correspondence.transfer_values(gt).col(0));
  }
  write_json(dir + "/report.json", rep);
  const std::string title = fs::path(src).filename().string() + " -> " + fs::path(tgt).filename().string();
  std::vector<std::string> merged;
  if (p.refinement)
    for (const MergedRegion& m : p.refinement->merged) merged.push_back(m.name);
  io::write_file_atomic(dir + "/registration.png",
                        registration_figure_png(r, merged, title + " (" + name + ")"));
  io::write_file_atomic(dir + "/carried.png",
                        carried_figure_png(r, fs::path(src).filename().string() + " carried onto " +
                                                  fs::path(tgt).filename().string()));
  if (x.html)
    write_register_page(dir + "/report.html",
                        fs::path(src).filename().string() + " → " + fs::path(tgt).filename().string(), r,
                        a.mesh, la, b.mesh, p.target_labels, rep);
  outputs.commit();
  if (as_json)
    std::cout << rep.dump(2) << "\n";
  else
    print_summary(rep, comparison, out);
  if (r.h_checks.flipped > 0 && po.pair.method != RegistrationMethod::Disk) {
    int unrepaired = 0;
    for (const RegionSpreadReport& rr : r.h_repairs) unrepaired += !rr.valid;
    std::cerr
        << "gcmap: error: the registration folds " << r.h_checks.flipped << " source faces ("
        << r.h_checks.degenerate << " more degenerate) of " << src << ", in "
        << describe_faults(h_faults(r), r.source.surface.table) << "; "
        << (unrepaired > 0
                ? std::to_string(unrepaired) +
                      " of those regions could not be re-solved from their boundary (it is not convex in h)"
                : std::string(
                      "their folded faces have every corner on a region boundary, where nothing moves"))
        << ". Try --method uniform or area, or merge those regions (a coarser parcellation level)\n";
    return 1;
  }
  return 0;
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
