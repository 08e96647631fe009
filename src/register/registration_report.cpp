#include "gcmap/register/registration_report.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gcmap/errors.hpp"
#include "gcmap/eval/curvature.hpp"
#include "gcmap/eval/reference_distance.hpp"
#include "gcmap/eval/score_registration.hpp"
#include "gcmap/graph/constraint_graph.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/mesh/sphere_correspondence.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/util/list_text.hpp"

namespace gcmap {
namespace {

using nlohmann::json;

// One row of the comparison table: the overall scores of a scored stage.
json comparison_row(const std::string& name, const json& j) {
  json e = {{"method", name}, {"dice", j["dice"]["overall"]}};
  if (j.contains("held_out_dice")) e["held_out_dice"] = j["held_out_dice"]["overall"];
  if (j.contains("truth_error"))
    e["truth_error_mean"] = j["truth_error"]["mean"], e["truth_error_max"] = j["truth_error"]["max"];
  if (j.contains("truth_error_virtual")) e["truth_error_virtual_mean"] = j["truth_error_virtual"]["mean"];
  if (j.contains("flipped_faces")) e["flipped_faces"] = j["flipped_faces"];
  return e;
}

json h_checks_to_json(const Registration& r) {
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
  return {{"h_spread", {{"regions", spread}}},
          {"h_repair",
           {{"repaired_vertices", r.h_repaired_vertices},
            {"repaired_faces", r.h_repaired_faces},
            {"regions", repairs}}}};
}

template <typename... Args>
std::string formatted(const char* format, Args... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, format, args...);
  return buf;
}

}  // namespace

void validate_scoring(const RegistrationScoring& s, int source_vertices, int target_vertices) {
  if (s.held_source.has_value() != s.held_target.has_value())
    throw InvalidInputError("a held-out parcellation needs both surfaces' labels");
  if (s.held_source &&
      (s.held_source->ids.size() != source_vertices || s.held_target->ids.size() != target_vertices))
    throw InvalidInputError("the held-out parcellation has " + std::to_string(s.held_source->ids.size()) +
                            " / " + std::to_string(s.held_target->ids.size()) + " labels for " +
                            std::to_string(source_vertices) + " / " + std::to_string(target_vertices) +
                            " vertices");
  if (s.truth.rows() != 0 && s.truth.rows() != source_vertices)
    throw InvalidInputError("the truth has " + std::to_string(s.truth.rows()) + " rows for " +
                            std::to_string(source_vertices) + " source vertices");
  const auto spheres = [&](const std::optional<Mesh>& a, const std::optional<Mesh>& b, const char* what) {
    if (a.has_value() != b.has_value())
      throw InvalidInputError(std::string(what) + ": give the spheres of both surfaces");
    if (a && (a->num_vertices() != source_vertices || b->num_vertices() != target_vertices))
      throw InvalidInputError(std::string(what) + ": the spheres have " + std::to_string(a->num_vertices()) +
                              " / " + std::to_string(b->num_vertices()) + " vertices, the surfaces " +
                              std::to_string(source_vertices) + " / " + std::to_string(target_vertices));
  };
  spheres(s.sphere_source, s.sphere_target, s.sphere_names.c_str());
  spheres(s.reference_source, s.reference_target, s.reference_names.c_str());
}

json registration_report(const PairRegistration& p, const PairOptions& options,
                         const std::vector<std::string>& cut, const Labels& source_labels,
                         const Labels& target_labels, const Mesh& target_input,
                         const RegistrationScoring& scoring) {
  const Registration& r = p.registration;
  const LabeledSurface& s = r.source.surface;
  validate_scoring(scoring, static_cast<int>(source_labels.ids.size()), target_input.num_vertices());
  std::optional<Labels> held_target = scoring.held_target;
  if (scoring.held_source) {
    LabelMatchOptions mo;  // held-out names matched by name and normalised name (no map, no keys)
    mo.ignore = cut.empty() ? PrepareOptions::default_cut_names() : cut;
    apply_label_match(match_labels(*scoring.held_source, *held_target, mo), held_target->table);
  }

  // Every correspondence is scored the same way, on the same source faces (eval/score_registration.hpp).
  ScoreReference ref;
  ref.source = &s;
  ref.source_labels = &source_labels;
  ref.target_labels = &target_labels;
  if (scoring.held_source) ref.held_source = &*scoring.held_source, ref.held_target = &*held_target;
  if (scoring.truth.rows()) ref.truth = &scoring.truth;
  ref.virtual_vertices = &p.virtual_source;
  if (!cut.empty()) ref.ignore_names = cut;
  const LabelTable* held_table = scoring.held_source ? &scoring.held_source->table : nullptr;
  const auto score_stage = [&](const LabeledSurface& target, const Correspondence& c,
                               const Eigen::MatrixX3d& deformed, int flipped) {
    CorrespondenceScore sc = score_correspondence(ref, nearest_target_input_vertices(target, c), deformed);
    sc.flipped_faces = flipped;
    json j = score_to_json(sc, source_labels.table, held_table);
    if (j.contains("held_out_dice") && scoring.held_names.size() == 2)
      j["held_out_dice"]["labels"] = scoring.held_names;
    return j;
  };
  // A correspondence given by two spheres (a sphere.reg or a reference), sampled at the source vertices.
  const auto sample_spheres = [&](const Mesh& a, const Mesh& b, std::vector<int>& tv,
                                  Eigen::MatrixX3d& where) {
    sample_input_correspondence(s, sphere_correspondence(a, b), target_input, tv, where);
  };

  json rep = {{"source", options.source_name},
              {"target", options.target_name},
              {"method", registration_method_name(options.method)},
              {"seconds", {{"total", r.seconds}}},
              {"degenerate_faces", r.h_checks.degenerate},
              {"located_by_nearest", r.located_by_nearest},
              {"released", released_to_json(r.target.graph.merges, r.target.surface.table)}};
  rep.update(h_checks_to_json(r));
  // Dice on the labels as refined (the constraint graph), then the original-label scores.
  rep["dice_refined_labels"] =
      dice_to_json(dice_per_region(s.mesh, s.face_labels, pulled_back_face_labels(r)), s.table);
  rep.update(score_stage(r.target.surface, r.correspondence, r.deformed, r.h_checks.flipped));
  if (p.refinement) rep["refinement"] = refine_report_to_json(*p.refinement, options.refine);

  json comparison = json::array();
  const std::string name = registration_method_name(options.method);
  if (scoring.baselines) {
    // The other registration methods on the same refined pair (METHOD §7 baselines), without relaxation.
    for (RegistrationMethod m : {RegistrationMethod::Disk, RegistrationMethod::Uniform,
                                 RegistrationMethod::Intrinsic, RegistrationMethod::Area}) {
      if (m == options.method) continue;
      RegistrationOptions bo = p.options;
      bo.method = m;
      bo.virtual_vertices.clear();
      bo.target_virtual_vertices.clear();
      bo.keep_unrelaxed = false;
      const Registration br = register_surfaces(p.source.surface, p.target.surface, bo);
      comparison.push_back(comparison_row(
          registration_method_name(m),
          score_stage(br.target.surface, br.correspondence, br.deformed, br.h_checks.flipped)));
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
    comparison.push_back(comparison_row(name + " (no relaxation)", rep["without_relaxation"]));
  }
  const std::string relaxed = name + (r.unrelaxed ? " + relaxation" : "");
  if (p.unaligned) {
    rep["without_alignment"] = score_stage(r.target.surface, p.unaligned->correspondence,
                                           p.unaligned->deformed, p.unaligned->h_checks.flipped);
    const FeatureAlignment& al = *p.alignment;
    json features = json::array();
    for (FeatureKind k : options.align) features.push_back(feature_kind_name(k));
    for (const std::string& f : scoring.feature_names) features.push_back(f);
    rep["alignment"] = {{"features", features},
                        {"moved_vertices", al.moved_vertices},
                        {"steps", al.steps},
                        {"cut_steps", al.cut_steps},
                        {"flipped", al.flipped},
                        {"mismatch_before", al.mismatch_before},
                        {"mismatch_after", al.mismatch_after},
                        {"mean_displacement", al.mean_displacement},
                        {"max_displacement", al.max_displacement},
                        {"smoothing", options.align_options.smoothing},
                        {"seconds", {{"total", al.seconds}}}};
    comparison.push_back(comparison_row(relaxed, rep["without_alignment"]));
    comparison.push_back(comparison_row(relaxed + " + alignment", rep));
  } else {
    comparison.push_back(comparison_row(relaxed, rep));
  }
  if (scoring.reference_source) {
    std::vector<int> tv;
    Eigen::MatrixX3d where;
    sample_spheres(*scoring.reference_source, *scoring.reference_target, tv, where);
    rep["reference_distance"] = reference_distance_to_json(reference_distance(s, r.deformed, where));
    if (p.unaligned)
      rep["reference_distance_without_alignment"] =
          reference_distance_to_json(reference_distance(s, p.unaligned->deformed, where));
    rep["reference"] = score_to_json(score_correspondence(ref, tv, where), source_labels.table, held_table);
    comparison.push_back(comparison_row("reference", rep["reference"]));
  }
  if (scoring.sphere_source) {
    std::vector<int> tv;
    Eigen::MatrixX3d where;
    sample_spheres(*scoring.sphere_source, *scoring.sphere_target, tv, where);
    rep["sphere_reg_baseline"] =
        score_to_json(score_correspondence(ref, tv, where), source_labels.table, held_table);
    comparison.push_back(comparison_row(scoring.sphere_label, rep["sphere_reg_baseline"]));
  }
  rep["comparison"] = comparison;
  // §6.5.3: squared difference of Gaussian curvature between each source vertex and its image on the target.
  const Eigen::VectorXd gs = gaussian_curvature(s.mesh, Topology(s.mesh));
  const Eigen::VectorXd gt = gaussian_curvature(r.target.surface.mesh, Topology(r.target.surface.mesh));
  rep["curvature_accuracy"] = curvature_accuracy(gs, r.correspondence.transfer_values(gt).col(0));
  return rep;
}

json registration_report(const InputPairRegistration& p, const InputPairOptions& options,
                         const Labels& source_labels, const Mesh& target_input,
                         const RegistrationScoring& scoring) {
  json rep = registration_report(p, options.pair, options.prepare.cut, source_labels, p.target_labels,
                                 target_input, scoring);
  rep["label_matching"] = label_match_to_json(p.label_match);
  rep["label_parts"] = label_parts_to_json(p.split_parts, p.kept_parts);
  return rep;
}

std::string label_matching_summary(const InputPairRegistration& p) {
  std::ostringstream os;
  const LabelMatch& match = p.label_match;
  if (match.renamed() > 0 || !match.only_source.empty() || !match.only_target.empty())
    os << label_match_table(match);
  for (const LabelPartSplit& sp : p.split_parts)
    os << "constrained part by part (in " << sp.parts
       << " parts on both surfaces, matched by their neighbours): " << sp.name << "\n";
  for (const LabelPartChoice& c : p.kept_parts)
    os << c.name << " in " << c.parts << " parts on the " << c.side
       << " only: kept the part like the other surface's region (similarity " << c.similarity
       << "; the largest part: " << c.largest_similarity << ")\n";
  return os.str();
}

std::string registration_fold_error(const PairRegistration& p, RegistrationMethod method,
                                    const std::string& source_name) {
  const Registration& r = p.registration;
  if (r.h_checks.flipped == 0 || method == RegistrationMethod::Disk) return {};
  int unrepaired = 0;
  for (const RegionSpreadReport& rr : r.h_repairs) unrepaired += !rr.valid;
  return "the registration folds " + std::to_string(r.h_checks.flipped) + " source faces (" +
         std::to_string(r.h_checks.degenerate) + " more degenerate) of " + source_name + ", in " +
         describe_faults(h_faults(r), r.source.surface.table) + "; " +
         (unrepaired > 0
              ? std::to_string(unrepaired) +
                    " of those regions could not be re-solved from their boundary (it is not convex in h)"
              : std::string(
                    "their folded faces have every corner on a region boundary, where nothing moves")) +
         ". Try --method uniform or area, or merge those regions (a coarser parcellation level)";
}

std::string registration_summary(const json& rep) {
  std::ostringstream os;
  os << rep["method"].get<std::string>() << " registration of " << rep["source"].get<std::string>()
     << " onto " << rep["target"].get<std::string>() << " in " << rep["seconds"]["total"].get<double>()
     << " s; flipped faces of h: " << rep["flipped_faces"] << "\n";
  if (rep.contains("refinement")) {
    const json& rf = rep["refinement"];
    os << "  refinement: " << rf["contracted_source"] << " + " << rf["contracted_target"]
       << " contractions, relabelled area " << rf["relabeled_area_source"].get<double>() * 100 << "% / "
       << rf["relabeled_area_target"].get<double>() * 100 << "%, " << rf["attempts"]
       << " attempts of at most " << rf["max_attempts"] << "\n";
    if (!rf["merged_regions"].empty()) {
      // What the fallback gave up: regions mapped as one constraint region (scored apart, see the Dice per
      // region).
      os << "  relaxed (merged into one constraint region on both surfaces):\n";
      for (const json& m : rf["merged_regions"])
        os << "    " << m["name"].get<std::string>() << "  ("
           << util::list_some(m["conflicts"].get<std::vector<std::string>>(), 3) << ")\n";
    }
  }
  os << formatted("  %-36s %8s %9s %11s %10s\n", "method", "Dice", "held-out", "truth mean", "truth max");
  for (const json& e : rep["comparison"]) {
    auto num = [&](const char* k, int width, int digits) {
      char buf[32];
      if (e.contains(k))
        std::snprintf(buf, sizeof buf, "%*.*f", width, digits, e[k].get<double>());
      else
        std::snprintf(buf, sizeof buf, "%*s", width, "-");
      return std::string(buf);
    };
    os << formatted("  %-36s %s %s %s %s\n", e["method"].get<std::string>().c_str(),
                    num("dice", 8, 4).c_str(), num("held_out_dice", 9, 4).c_str(),
                    num("truth_error_mean", 11, 3).c_str(), num("truth_error_max", 10, 3).c_str());
  }
  if (rep.contains("alignment")) {
    const json& al = rep["alignment"];
    os << formatted(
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
    os << formatted(
        "  distance to the reference%s: mean %.2f, median %.2f, 90%% %.2f, max %.2f (target units, %d "
        "vertices)\n",
        what, d["mean"].get<double>(), d["median"].get<double>(), d["p90"].get<double>(),
        d["max"].get<double>(), d["vertices"].get<int>());
  };
  distance_line("reference_distance", "");
  distance_line("reference_distance_without_alignment", " without alignment");
  return os.str();
}

}  // namespace gcmap
