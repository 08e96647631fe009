#include "gcmap/register/refine_graphs.hpp"

#include <algorithm>
#include <chrono>
#include <iterator>
#include <optional>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/graph/atlas_graph.hpp"
#include "gcmap/graph/split_chords.hpp"
#include "gcmap/mesh/topology.hpp"
#include "refine_common.hpp"
#include "refine_contraction.hpp"
#include "refine_merge.hpp"
#include "refine_two_edged.hpp"

// The drivers of the refinement: refine_pair (Case 1 rounds, the merge fallback, then Case 2) and refine_set.
// The steps themselves are in refine_contraction.cpp, refine_two_edged.cpp and refine_merge.cpp.

namespace gcmap {
namespace {

using namespace refine_detail;

// One pair under refinement: both surfaces with their topologies and graphs kept current, the report being
// filled, the edges that could not be contracted and the bounds of the work.
class PairRefinement {
 public:
  PairRefinement(LabeledSurface& a, LabeledSurface& b, const RefineOptions& options)
      : t0_(std::chrono::steady_clock::now()),
        a_(a),
        b_(b),
        options_(options),
        ta_(std::in_place, a.mesh),
        tb_(std::in_place, b.mesh),
        ga_(extract_atlas_graph(a.mesh, *ta_, a.face_labels)),
        gb_(extract_atlas_graph(b.mesh, *tb_, b.face_labels)),
        faces_a0_(a.mesh.num_faces()),
        faces_b0_(b.mesh.num_faces()) {
    rep_.virtual_faces_a.assign(a.mesh.num_faces(), 0);
    rep_.virtual_faces_b.assign(b.mesh.num_faces(), 0);
  }

  RefineReport run();

 private:
  // One surface of the pair as the contraction steps see it.
  struct Side {
    LabeledSurface& s;
    std::vector<char>& virtual_faces;
    std::optional<Topology>& t;
    AtlasGraph& g;
    const char* name;  // "A" or "B"
    int& contracted;   // the report's count of this surface's contracted edges
  };
  Side side_a() { return {a_, rep_.virtual_faces_a, ta_, ga_, "A", rep_.contracted_a}; }
  Side side_b() { return {b_, rep_.virtual_faces_b, tb_, gb_, "B", rep_.contracted_b}; }

  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  GraphComparison compare() const { return compare_graphs(ga_, a_.table, gb_, b_.table); }
  void report_progress(const char* phase, int round, const GraphComparison& cmp) const;
  // Merges the regions of the conflicts of `cmp` (only the one giving up fewest regions when smallest_only;
  // only regions on one surface only when only_missing). False when there was nothing to merge.
  bool merge_conflicts(const GraphComparison& cmp, bool smallest_only, bool only_missing = false);
  // Rounds of local contractions (Case 1) until consistent, out of candidates, or a bound (then stop_ is
  // set).
  void contract_rounds();
  // Contracts candidate edges of one side: all plannable ones with disjoint neighbourhoods at once, else one
  // at a time, the first that succeeds. Returns how many edges were contracted (0 when none could be).
  int contract_candidates(Side side, const std::vector<int>& candidates, const PairCounts& own);
  // One verified contraction attempt of `cs` on `side` (counted against max_attempts; at the bound stop_ is
  // set).
  bool attempt(Side& side, const PairCounts& own, const std::vector<Contraction>& cs);
  // Records that edge `e` of `side` cannot be contracted.
  void refuse(Side& side, int e);

  std::chrono::steady_clock::time_point t0_;
  LabeledSurface& a_;
  LabeledSurface& b_;
  const RefineOptions& options_;
  RefineReport rep_;
  std::set<std::string> failed_;  // edges (by side and key) that could not be contracted
  std::optional<Topology> ta_, tb_;
  AtlasGraph ga_, gb_;
  const int faces_a0_, faces_b0_;
  Merger merger_;
  bool stop_ = false;  // a bound was reached
};

void PairRefinement::report_progress(const char* phase, int round, const GraphComparison& cmp) const {
  if (!options_.progress) return;
  RefineProgress p;
  p.phase = phase, p.round = round, p.attempts = rep_.attempts, p.max_attempts = options_.max_attempts;
  p.unmatched_edges =
      static_cast<int>(cmp.edge_match_a.size() + cmp.edge_match_b.size()) - 2 * cmp.matched_edges();
  p.merged_groups = static_cast<int>(merger_.members.size());
  p.seconds = elapsed();
  options_.progress(p);
}

bool PairRefinement::merge_conflicts(const GraphComparison& cmp, bool smallest_only, bool only_missing) {
  std::vector<std::set<std::string>> groups;
  std::vector<std::vector<std::string>> reasons;
  conflict_groups(cmp, ga_, a_.table, gb_, b_.table, groups, reasons, !smallest_only, only_missing);
  if (groups.empty()) return false;
  if (smallest_only) {
    const size_t best = merger_.fewest_originals(groups);
    groups = {groups[best]};
    reasons = {reasons[best]};
  }
  merger_.apply(groups, reasons, {&a_, &b_}, {&ta_, &tb_}, {&ga_, &gb_},
                {&rep_.virtual_faces_a, &rep_.virtual_faces_b});
  for (size_t i = 0; i < groups.size(); ++i) {
    std::string names;
    for (const std::string& n : groups[i]) names += (names.empty() ? "" : ", ") + n;
    rep_.actions.push_back("A, B: merged into one constraint region: " + names);
  }
  ++rep_.merge_rounds;
  return true;
}

bool PairRefinement::attempt(Side& side, const PairCounts& own, const std::vector<Contraction>& cs) {
  if (rep_.attempts >= options_.max_attempts) {
    rep_.limit = "attempts";
    stop_ = true;
    return false;
  }
  ++rep_.attempts;
  std::optional<Topology> nt;
  AtlasGraph ng;
  if (!apply_contractions(side.s, side.virtual_faces, *side.t, own, cs, options_.max_node_regions, nt, ng))
    return false;
  for (const Contraction& c : cs) rep_.actions.push_back(std::string(side.name) + ": " + c.what);
  side.contracted += static_cast<int>(cs.size());
  side.t = std::move(nt);
  side.g = std::move(ng);
  return true;
}

void PairRefinement::refuse(Side& side, int e) {
  failed_.insert(std::string(side.name) + side.g.edge_key(e));
  const Pair p = pair_of(side.g, side.s.table, e);
  rep_.actions.push_back(std::string(side.name) + ": cannot contract " + p.first + "|" + p.second);
}

int PairRefinement::contract_candidates(Side side, const std::vector<int>& candidates,
                                        const PairCounts& own) {
  std::vector<Contraction> batch, rest;
  std::vector<char> taken(side.s.mesh.num_vertices(), 0);
  for (int e : candidates) {
    Contraction c;
    if (failed_.count(std::string(side.name) + side.g.edge_key(e))) continue;
    if (!plan_contraction(side.s, *side.t, side.g, e, c)) {
      refuse(side, e);
      continue;
    }
    std::vector<int> near;
    for (int x : c.v) {
      near.push_back(x);
      auto [rb, re] = side.t->ring(x);
      near.insert(near.end(), rb, re);
    }
    bool free = true;
    for (int x : near) free &= !taken[x];
    if (!free) {
      rest.push_back(std::move(c));
      continue;
    }
    for (int x : near) taken[x] = 1;
    batch.push_back(std::move(c));
  }
  if (batch.size() > 1 && attempt(side, own, batch)) return static_cast<int>(batch.size());
  batch.insert(batch.end(), std::make_move_iterator(rest.begin()), std::make_move_iterator(rest.end()));
  for (const Contraction& c : batch) {
    if (attempt(side, own, {c})) return 1;
    if (stop_) return 0;
    refuse(side, c.edge);
  }
  return 0;
}

void PairRefinement::contract_rounds() {
  for (int round = 0; round < options_.max_rounds && !stop_; ++round, ++rep_.rounds) {
    const GraphComparison cmp = compare();
    report_progress("contract", rep_.rounds, cmp);
    if (cmp.consistent()) {
      rep_.consistent = true;
      break;
    }
    if (elapsed() > options_.time_limit) {
      rep_.limit = "time";
      stop_ = true;
      break;
    }
    if (a_.mesh.num_faces() > options_.max_mesh_growth * faces_a0_ ||
        b_.mesh.num_faces() > options_.max_mesh_growth * faces_b0_) {
      rep_.limit = "growth";
      stop_ = true;
      break;
    }
    const PairCounts ca = pair_counts(ga_, a_.table), cb = pair_counts(gb_, b_.table);
    // Contractions in each surface per round: a contraction only removes adjacencies, so the other surface's
    // candidates stay valid.
    int done = contract_candidates(side_a(), candidates(ga_, a_.table, cmp.edge_match_a, ca, cb), ca);
    done += contract_candidates(side_b(), candidates(gb_, b_.table, cmp.edge_match_b, cb, ca), cb);
    if (done == 0) {
      // The pairs agree: merge nodes towards the ones only the other graph has (graphs unchanged since cmp).
      done += contract_candidates(
          side_a(), merging_candidates(ga_, a_.table, cmp.edge_match_a, gb_, b_.table, cmp.node_match_b), ca);
      if (done == 0)
        done += contract_candidates(
            side_b(), merging_candidates(gb_, b_.table, cmp.edge_match_b, ga_, a_.table, cmp.node_match_a),
            cb);
    }
    if (done == 0) break;  // nothing more this procedure can do
  }
}

RefineReport PairRefinement::run() {
  {
    // Local refinement never creates or removes a region: regions on one surface only need the fallback.
    GraphComparison now = compare();
    // (A region whose partner is also on one side only needs a second round.)
    for (int k = 0; k < 8 && options_.merge_fallback && (!now.only_a.empty() || !now.only_b.empty()); ++k) {
      if (!merge_conflicts(now, false, true)) break;
      now = compare();
    }
    if (!now.only_a.empty() || !now.only_b.empty()) {
      for (const std::string& n : now.only_a) rep_.unmatched.push_back("region only in A: " + n);
      for (const std::string& n : now.only_b) rep_.unmatched.push_back("region only in B: " + n);
      rep_.seconds = elapsed();
      return std::move(rep_);
    }
  }
  contract_rounds();
  if (!rep_.consistent && options_.merge_fallback && rep_.limit != "time") {
    // Fallback: merge the regions of the smallest remaining conflict on both surfaces, then let the local
    // contractions (while their bounds allow) resolve what the merge made local; repeat.
    for (int round = 0; round < options_.max_merge_rounds; ++round) {
      const GraphComparison cmp = compare();
      report_progress("merge", round, cmp);
      if (cmp.consistent()) {
        rep_.consistent = true;
        break;
      }
      if (elapsed() > options_.time_limit) {
        rep_.limit = "time";
        break;
      }
      if (!merge_conflicts(cmp, options_.merge_one_at_a_time)) break;
      if (!stop_) contract_rounds();
      if (rep_.consistent) break;
    }
    if (!rep_.consistent && compare().consistent()) rep_.consistent = true;
  }
  for (const auto& [name, members] : merger_.members)
    rep_.merged.push_back({name, members, merger_.why[name]});
  if (!rep_.consistent) {
    const GraphComparison cmp = compare();
    for (int e = 0; e < static_cast<int>(ga_.edges.size()); ++e)
      if (cmp.edge_match_a[e] < 0)
        rep_.unmatched.push_back("A: " + pair_of(ga_, a_.table, e).first + "|" +
                                 pair_of(ga_, a_.table, e).second);
    for (int e = 0; e < static_cast<int>(gb_.edges.size()); ++e)
      if (cmp.edge_match_b[e] < 0)
        rep_.unmatched.push_back("B: " + pair_of(gb_, b_.table, e).first + "|" +
                                 pair_of(gb_, b_.table, e).second);
  }
  if (rep_.consistent && options_.split_two_edged) {
    std::vector<SurfaceState> st{{&a_, &rep_.virtual_faces_a, std::move(ta_), std::move(ga_)},
                                 {&b_, &rep_.virtual_faces_b, std::move(tb_), std::move(gb_)}};
    rep_.split_regions =
        split_two_edged(st, options_.max_node_regions, "A, B: ", rep_.actions, rep_.two_edged_left);
    ta_ = std::move(st[0].t), tb_ = std::move(st[1].t);
  }
  // Contractions change chains: keep the no-chord guarantee.
  for (auto [s, t] : {std::pair{&a_, &ta_}, std::pair{&b_, &tb_}}) {
    Eigen::VectorXi labels = s->face_labels;
    split_graph_chords(*s, labels, &**t);
  }
  rep_.virtual_faces_a.resize(a_.mesh.num_faces(), 0);
  rep_.virtual_faces_b.resize(b_.mesh.num_faces(), 0);
  const Eigen::VectorXd area_a = face_areas(a_.mesh), area_b = face_areas(b_.mesh);
  double sa = 0, sb = 0;
  for (int f = 0; f < area_a.size(); ++f) sa += rep_.virtual_faces_a[f] ? area_a[f] : 0;
  for (int f = 0; f < area_b.size(); ++f) sb += rep_.virtual_faces_b[f] ? area_b[f] : 0;
  rep_.relabeled_area_a = sa / area_a.sum();
  rep_.relabeled_area_b = sb / area_b.sum();
  rep_.seconds = elapsed();
  return std::move(rep_);
}

// Faces flagged in `add` are flagged in `into` too (which grows to its size).
void add_virtual_faces(std::vector<char>& into, const std::vector<char>& add) {
  into.resize(std::max(into.size(), add.size()), 0);
  for (size_t f = 0; f < add.size(); ++f) into[f] |= add[f];
}

// refine_set's local passes: each surface refined against the first with `pairwise` (no fallback, no Case 2),
// until a pass changes nothing (at most max_passes); true when every surface then matches the reference.
bool local_passes(std::vector<LabeledSurface>& surfaces, const RefineOptions& pairwise, int max_passes,
                  SetRefineReport& rep) {
  const size_t n = surfaces.size();
  bool all = false;
  for (int pass = 1; pass <= max_passes; ++pass) {
    ++rep.passes;
    bool changed = false;
    all = true;
    for (size_t i = 1; i < n; ++i) {
      const RefineReport rr = refine_pair(surfaces[0], surfaces[i], pairwise);
      all &= rr.consistent;
      changed |= rr.contracted_a + rr.contracted_b > 0;
      rep.contracted[0] += rr.contracted_a;
      rep.contracted[i] += rr.contracted_b;
      add_virtual_faces(rep.virtual_faces[0], rr.virtual_faces_a);
      add_virtual_faces(rep.virtual_faces[i], rr.virtual_faces_b);
      for (const std::string& a : rr.actions)
        rep.actions.push_back("surface " + std::to_string(a[0] == 'A' ? 0 : i) + a.substr(1));
    }
    if (!changed) return all;
  }
  return false;
}

}  // namespace

RefineReport refine_pair(LabeledSurface& a, LabeledSurface& b, const RefineOptions& options) {
  return PairRefinement(a, b, options).run();
}

SetRefineReport refine_set(std::vector<LabeledSurface>& surfaces, const RefineOptions& options,
                           int max_passes) {
  if (surfaces.empty()) throw InvalidInputError("refine_set: no surfaces");
  const size_t n = surfaces.size();
  SetRefineReport rep;
  rep.contracted.assign(n, 0);
  rep.relabeled_area.assign(n, 0.0);
  rep.virtual_faces.resize(n);
  for (size_t i = 0; i < n; ++i) rep.virtual_faces[i].assign(surfaces[i].mesh.num_faces(), 0);
  // Case 1 pair by pair against the reference; Case 2 once, over the whole set, so every surface splits
  // alike.
  RefineOptions pairwise = options;
  pairwise.split_two_edged = false;
  pairwise.merge_fallback =
      false;  // merged labels of one pair would be regions unknown to the other surfaces
  rep.consistent = local_passes(surfaces, pairwise, max_passes, rep);
  // The merge fallback over the whole set (issue 16): a conflict between the reference and the first surface
  // that still differs is merged into one constraint region on every surface, so the set keeps one label set;
  // then the local passes again. Merged regions keep their original labels for scoring
  // (SetRefineReport::merged).
  Merger merger;
  for (int round = 0; !rep.consistent && options.merge_fallback && round < options.max_merge_rounds;
       ++round) {
    std::vector<std::optional<Topology>> tops(n);
    std::vector<AtlasGraph> graphs(n);
    for (size_t i = 0; i < n; ++i) {
      tops[i].emplace(surfaces[i].mesh);
      graphs[i] = extract_atlas_graph(surfaces[i].mesh, *tops[i], surfaces[i].face_labels);
      rep.virtual_faces[i].resize(surfaces[i].mesh.num_faces(), 0);
    }
    size_t k = 0;
    GraphComparison cmp;
    for (size_t i = 1; i < n && k == 0; ++i) {
      cmp = compare_graphs(graphs[0], surfaces[0].table, graphs[i], surfaces[i].table);
      if (!cmp.consistent()) k = i;
    }
    if (k == 0) {
      rep.consistent = true;
      break;
    }
    std::vector<std::set<std::string>> groups;
    std::vector<std::vector<std::string>> reasons;
    conflict_groups(cmp, graphs[0], surfaces[0].table, graphs[k], surfaces[k].table, groups, reasons, false,
                    false);
    if (groups.empty()) break;
    const size_t best = merger.fewest_originals(groups);  // the conflict giving up fewest original regions
    for (std::string& r : reasons[best]) r = "surfaces 0/" + std::to_string(k) + " " + r;
    std::vector<LabeledSurface*> ps;
    std::vector<std::optional<Topology>*> pt;
    std::vector<AtlasGraph*> pg;
    std::vector<std::vector<char>*> pv;
    for (size_t i = 0; i < n; ++i)
      ps.push_back(&surfaces[i]), pt.push_back(&tops[i]), pg.push_back(&graphs[i]),
          pv.push_back(&rep.virtual_faces[i]);
    merger.apply({groups[best]}, {reasons[best]}, ps, pt, pg, pv);
    std::string names;
    for (const std::string& x : groups[best]) names += (names.empty() ? "" : ", ") + x;
    rep.actions.push_back("all surfaces: merged into one constraint region: " + names);
    ++rep.merge_rounds;
    rep.consistent = local_passes(surfaces, pairwise, max_passes, rep);
  }
  for (const auto& [name, members] : merger.members) rep.merged.push_back({name, members, merger.why[name]});
  for (size_t i = 0; i < n; ++i) rep.virtual_faces[i].resize(surfaces[i].mesh.num_faces(), 0);
  if (rep.consistent && options.split_two_edged) {
    std::vector<SurfaceState> st;
    for (size_t i = 0; i < n; ++i) {
      SurfaceState x{&surfaces[i], &rep.virtual_faces[i], std::nullopt, {}};
      x.t.emplace(surfaces[i].mesh);
      x.g = extract_atlas_graph(surfaces[i].mesh, *x.t, surfaces[i].face_labels);
      st.push_back(std::move(x));
    }
    rep.split_regions =
        split_two_edged(st, options.max_node_regions, "all surfaces: ", rep.actions, rep.two_edged_left);
    for (size_t i = 0; i < n; ++i) {
      Eigen::VectorXi labels = surfaces[i].face_labels;
      split_graph_chords(surfaces[i], labels, &*st[i].t);
      rep.virtual_faces[i].resize(surfaces[i].mesh.num_faces(), 0);
    }
  }
  for (size_t i = 0; i < n; ++i) {
    const Eigen::VectorXd area = face_areas(surfaces[i].mesh);
    double sum = 0;
    for (int f = 0; f < area.size(); ++f) sum += rep.virtual_faces[i][f] ? area[f] : 0;
    rep.relabeled_area[i] = sum / area.sum();
  }
  return rep;
}

std::vector<char> virtual_vertices(const Mesh& mesh, const std::vector<char>& virtual_faces) {
  std::vector<char> out(mesh.num_vertices(), 0);
  for (int f = 0; f < mesh.num_faces() && f < static_cast<int>(virtual_faces.size()); ++f)
    if (virtual_faces[f])
      for (int k = 0; k < 3; ++k) out[mesh.F(f, k)] = 1;
  return out;
}

}  // namespace gcmap
