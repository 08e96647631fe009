#include "gcmap/register/register_pair.hpp"

#include <array>
#include <future>
#include <nlohmann/json.hpp>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/register/compare_graphs.hpp"
#include "gcmap/util/list_text.hpp"

namespace gcmap {
namespace {

// A target table whose matched labels all have one colour (fs_LR's Glasser GIfTI: all black) takes the
// source's colours, so that pictures of the target can be read.
void borrow_colours_if_uniform(const LabelMatch& m, const LabelTable& source, LabelTable& target) {
  std::set<std::array<int, 3>> colours;
  for (const LabelPair& p : m.pairs)
    if (const LabelEntry* e = target.find(p.target_id)) colours.insert({e->r, e->g, e->b});
  if (colours.size() != 1 || m.pairs.size() < 2) return;
  for (const LabelPair& p : m.pairs)
    for (LabelEntry& e : target.entries)
      if (e.id == p.target_id)
        if (const LabelEntry* se = source.find(p.source_id))
          e.r = se->r, e.g = se->g, e.b = se->b, e.a = se->a;
}

}  // namespace

void align_registration(const PairOptions& po, Registration& r, std::optional<RegistrationStage>& unaligned,
                        std::optional<FeatureAlignment>& alignment) {
  const LabeledSurface& s = r.source.surface;
  const LabeledSurface& t = r.target.surface;
  const Topology ts(s.mesh), tt(t.mesh);
  const bool user = po.source_features.cols() > 0 || po.target_features.cols() > 0;
  if (user && (po.source_features.cols() != po.target_features.cols()))
    throw InvalidInputError("alignment features: " + std::to_string(po.source_features.cols()) +
                            " maps for " + po.source_name + " but " +
                            std::to_string(po.target_features.cols()) + " for " + po.target_name);
  const int k = static_cast<int>(po.align.size() + po.source_features.cols());
  Eigen::MatrixXd fs(s.mesh.num_vertices(), k), ft(t.mesh.num_vertices(), k);
  if (!po.align.empty()) {
    fs.leftCols(po.align.size()) = surface_features(s.mesh, ts, po.align);
    ft.leftCols(po.align.size()) = surface_features(t.mesh, tt, po.align);
  }
  if (user) {
    auto carry = [](const LabeledSurface& surf, const Eigen::MatrixXd& x, const std::string& name) {
      if (x.rows() != surf.input_vertices())
        throw InvalidInputError("alignment features of " + name + ": " + std::to_string(x.rows()) +
                                " rows for " + std::to_string(surf.input_vertices()) + " vertices");
      return surf.prolong(x);
    };
    fs.rightCols(po.source_features.cols()) = carry(s, po.source_features, po.source_name);
    ft.rightCols(po.target_features.cols()) = carry(t, po.target_features, po.target_name);
  }
  std::vector<char> fixed(s.mesh.num_vertices(), 0);
  const std::vector<char>& on_graph = r.source.graph.graph.chains.on_graph;
  for (int v = 0; v < s.mesh.num_vertices(); ++v)
    fixed[v] = (v < static_cast<int>(on_graph.size()) && on_graph[v]) || ts.is_boundary_vertex(v) ||
               ts.ring_size(v) == 0;
  FeatureAlignment a =
      align_features(s.mesh, ts, fixed, r.h, fs, t.mesh, tt, r.target.map.uv, ft, po.align_options);
  RegistrationStage before;
  before.h = r.h, before.h_checks = r.h_checks, before.correspondence = r.correspondence,
  before.deformed = r.deformed;
  before.located_by_nearest = r.located_by_nearest;
  unaligned = std::move(before);
  // φ2⁻¹ again: the aligned positions located in the target's planar map (as register_surfaces composes).
  const PointLocator loc(t.mesh.F, r.target.map.uv);
  const int nv = s.mesh.num_vertices();
  r.h = a.h;
  r.h_checks = check_map(s.mesh, r.h, &r.source.graph);
  r.located_by_nearest = 0;
  for (int v = 0; v < nv; ++v) {
    const PointLocation pl = loc.locate(r.h.row(v).transpose());
    if (pl.face < 0 || pl.outside > 1e-6)
      throw SolverError("alignment: source vertex " + std::to_string(v) + " of " + po.source_name +
                        " left the target domain (a bug: aligned maps keep the boundary)");
    if (!pl.exact) ++r.located_by_nearest;
    r.correspondence.set(v, pl.face, t.mesh.F, pl.bary);
    r.deformed.row(v) = pl.bary[0] * t.mesh.V.row(t.mesh.F(pl.face, 0)) +
                        pl.bary[1] * t.mesh.V.row(t.mesh.F(pl.face, 1)) +
                        pl.bary[2] * t.mesh.V.row(t.mesh.F(pl.face, 2));
  }
  r.seconds += a.seconds;
  alignment = std::move(a);
}

void PairOptions::validate() const {
  if (relax_range < 0 || relax_range > 3)
    throw InvalidInputError("relax_range must be 0 (no relaxation) to 3 rings, not " +
                            std::to_string(relax_range));
}

PairRegistration register_pair(PreparedSurface source, PreparedSurface target, const PairOptions& options) {
  options.validate();
  PairRegistration out;
  out.source = std::move(source);
  out.target = std::move(target);
  LabeledSurface& a = out.source.surface;
  LabeledSurface& b = out.target.surface;
  const GraphComparison c =
      options.source_graph
          ? compare_graphs(*options.source_graph, a.table,
                           extract_atlas_graph(b.mesh, Topology(b.mesh), b.face_labels), b.table)
          : compare_surfaces(a, b);
  if ((!c.consistent() || c.two_edged_a + c.two_edged_b > 0) && options.method != RegistrationMethod::Disk) {
    RefineReport rr = refine_pair(a, b, options.refine);
    if (!rr.consistent)
      throw TopologyError("the atlas graphs of " + options.source_name + " (A) and " + options.target_name +
                          " (B) cannot be made consistent (" + std::to_string(rr.attempts) +
                          " contraction attempts of at most " + std::to_string(options.refine.max_attempts) +
                          ", " + std::to_string(rr.contracted_a + rr.contracted_b) + " contractions, " +
                          std::to_string(rr.merge_rounds) + " merge rounds" +
                          (rr.limit.empty() ? std::string() : ", stopped by the " + rr.limit + " bound") +
                          "): " + util::list_some(rr.unmatched, 6) + " (see 'gcmap compare')");
    out.virtual_source = virtual_vertices(a.mesh, rr.virtual_faces_a);
    out.virtual_target = virtual_vertices(b.mesh, rr.virtual_faces_b);
    out.refinement = std::move(rr);
  }
  RegistrationOptions& o = out.options;
  o.method = options.method;
  o.map = options.map;
  if (options.relax_range > 0)
    o.virtual_vertices = out.virtual_source, o.target_virtual_vertices = out.virtual_target;
  o.relax_range = std::max(1, options.relax_range);  // RegistrationOptions' range is 1..3; 0 here means off
  o.keep_unrelaxed = options.keep_unrelaxed;
  out.registration = register_surfaces(a, b, o);
  if (options.method != RegistrationMethod::Disk &&
      (!options.align.empty() || options.source_features.cols() > 0))
    align_registration(options, out.registration, out.unaligned, out.alignment);
  return out;
}

InputPairRegistration register_inputs(const Mesh& source, const Labels& source_labels, const Mesh& target,
                                      Labels target_labels, const InputPairOptions& options) {
  LabelMatchOptions mo = options.labels;
  if (mo.ignore.empty())
    mo.ignore = options.prepare.cut.empty() ? PrepareOptions::default_cut_names() : options.prepare.cut;
  LabelMatch match = match_labels(source_labels, target_labels, mo);
  if (match.pairs.empty())
    throw InvalidInputError(
        options.source_labels_name + " and " + options.target_labels_name + ": no region matches (by " +
        (mo.mode == LabelMatchMode::Key ? std::string("label key") : std::string("name or normalised name")) +
        (mo.map.empty() ? "" : " or the label map") + "); " + options.no_match_hint);
  apply_label_match(match, target_labels.table);
  borrow_colours_if_uniform(match, source_labels.table, target_labels.table);
  LabelParts parts;
  if (options.split_parts) {
    LabelPartOptions lo = options.parts;
    if (lo.ignore.empty()) lo.ignore = mo.ignore;
    parts = split_shared_label_parts(source, source_labels, target, target_labels, lo);
  }
  const Labels& constraint_source = options.split_parts ? parts.source : source_labels;
  const Labels& constraint_target = options.split_parts ? parts.target : target_labels;
  // Both prepared at once (two cores).
  auto pending = std::async(std::launch::async, [&] {
    return prepare_labeled_surface(target, constraint_target, options.prepare);
  });
  PreparedSurface a = prepare_labeled_surface(source, constraint_source, options.prepare);
  PreparedSurface b = pending.get();
  InputPairRegistration out;
  static_cast<PairRegistration&>(out) = register_pair(std::move(a), std::move(b), options.pair);
  out.split_parts = std::move(parts.split);
  out.kept_parts = std::move(parts.kept);
  out.label_match = std::move(match);
  out.target_labels = std::move(target_labels);
  return out;
}

nlohmann::json refine_report_to_json(const RefineReport& rr, const RefineOptions& ro) {
  nlohmann::json merged = nlohmann::json::array();
  for (const MergedRegion& m : rr.merged)
    merged.push_back({{"name", m.name}, {"members", m.members}, {"conflicts", m.why}});
  return {{"rounds", rr.rounds},
          {"contracted_source", rr.contracted_a},
          {"contracted_target", rr.contracted_b},
          {"relabeled_area_source", rr.relabeled_area_a},
          {"relabeled_area_target", rr.relabeled_area_b},
          {"split_two_edged_regions", rr.split_regions},
          {"two_edged_left", rr.two_edged_left},
          {"attempts", rr.attempts},
          {"max_attempts", ro.max_attempts},
          {"limit", rr.limit},
          {"time_limit", ro.time_limit},
          {"seconds", {{"total", rr.seconds}}},
          {"merge_rounds", rr.merge_rounds},
          {"merged_regions", merged},
          {"consistent", rr.consistent},
          {"actions", rr.actions},
          {"unmatched", rr.unmatched}};
}

nlohmann::json label_parts_to_json(const std::vector<LabelPartSplit>& split,
                                   const std::vector<LabelPartChoice>& kept) {
  nlohmann::json a = nlohmann::json::array(), k = nlohmann::json::array();
  for (const LabelPartSplit& s : split)
    a.push_back({{"label", s.name}, {"parts", s.parts}, {"similarity", s.similarity}});
  for (const LabelPartChoice& c : kept)
    k.push_back({{"label", c.name},
                 {"side", c.side},
                 {"parts", c.parts},
                 {"similarity", c.similarity},
                 {"largest_similarity", c.largest_similarity}});
  return {{"split", a}, {"kept", k}};
}

nlohmann::json label_match_to_json(const LabelMatch& m) {
  nlohmann::json renamed = nlohmann::json::array();
  for (const LabelPair& p : m.pairs)
    if (p.source_name != p.target_name)
      renamed.push_back({{"source", p.source_name}, {"target", p.target_name}, {"rule", p.how}});
  return {{"matched", m.pairs.size()},
          {"renamed", renamed},
          {"only_source", m.only_source},
          {"only_target", m.only_target},
          {"ambiguous", m.ambiguous}};
}

}  // namespace gcmap
