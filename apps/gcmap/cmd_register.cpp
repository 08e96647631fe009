// gcmap register
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <array>
#include <set>
#include <unistd.h>

#include "common.hpp"
#include "gcmap/io/output_set.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/bytes.hpp"
#include "gcmap/eval/curvature.hpp"
#include "gcmap/io/correspondence.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/prepare/face_labels.hpp"
#include "gcmap/register/compare_graphs.hpp"
#include "gcmap/register/match_labels.hpp"
#include "gcmap/register/refine_graphs.hpp"
#include "gcmap/register/register_surfaces.hpp"
#include "gcmap/register/sphere_correspondence.hpp"
#include "gcmap/render/render_map.hpp"
#include "gcmap/render/render_surface.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

struct RegisterExtras {
  std::string score_src, score_tgt;    // held-out parcellations
  std::string sphere_src, sphere_tgt;  // ?h.sphere.reg of both: FreeSurfer's correspondence as a baseline
  std::string sphere_label = "sphere.reg";  // its row in the comparison (a generated one: what it is, e.g. truth + noise)
  std::string truth;                   // truth.csv of a generated subject registered onto its base
  bool baselines = false;              // also register with the other methods and compare
  int relax_range = 2;                 // rings over which relaxation ramps up (1..3); 0: no relaxation
  std::string label_map;               // CSV source name -> target name
  std::string match = "name";          // name (exact, then normalised) | exact | key
  int max_attempts = RefineOptions{}.max_attempts;
  double refine_time = RefineOptions{}.time_limit;
  bool local_only = false;             // no merge fallback
};

// Matches the target's label names to the source's (issue 16) and renames the target table accordingly. The labels
// of the cut (medial wall) are left out of the report.
LabelMatch match_target_labels(const Labels& src, Labels& tgt, const RegisterExtras& x, const std::vector<std::string>& cut) {
  LabelMatchOptions mo;
  if (!x.label_map.empty()) mo.map = read_label_map(x.label_map);
  mo.mode = x.match == "key" ? LabelMatchMode::Key : LabelMatchMode::Name;
  mo.normalize = x.match != "exact";
  mo.ignore = cut.empty() ? PrepareOptions::default_cut_names() : cut;
  LabelMatch m = match_labels(src, tgt, mo);
  apply_label_match(m, tgt.table);
  // A table whose matched labels all have one colour (fs_LR's Glasser GIfTI: all black) takes the source's colours,
  // so the pictures can be read.
  std::set<std::array<int, 3>> colours;
  for (const LabelPair& p : m.pairs)
    if (const LabelEntry* e = tgt.table.find(p.target_id)) colours.insert({e->r, e->g, e->b});
  if (colours.size() == 1 && m.pairs.size() > 1)
    for (const LabelPair& p : m.pairs)
      for (LabelEntry& e : tgt.table.entries)
        if (e.id == p.target_id)
          if (const LabelEntry* se = src.table.find(p.source_id)) e.r = se->r, e.g = se->g, e.b = se->b, e.a = se->a;
  return m;
}

json label_match_json(const LabelMatch& m) {
  json renamed = json::array();
  for (const LabelPair& p : m.pairs)
    if (p.source_name != p.target_name) renamed.push_back({{"source", p.source_name}, {"target", p.target_name}, {"rule", p.how}});
  return {{"matched", m.pairs.size()}, {"renamed", renamed}, {"only_source", m.only_source}, {"only_target", m.only_target},
          {"ambiguous", m.ambiguous}};
}

int cmd_register(const std::string& src, const std::string& ls, const std::string& tgt, const std::string& lt,
                 const std::vector<std::string>& cut, const std::string& method, const RegisterExtras& x,
                 const std::string& out, bool as_json) {
  const std::string& score_src = x.score_src;
  const std::string& score_tgt = x.score_tgt;
  // Every output is staged and appears at the end, together; a run that fails leaves nothing (io::OutputSet).
  io::OutputSet outputs;
  const std::string dir = outputs.folder(out);
  guard_outputs({src, ls, tgt, lt, score_src, score_tgt, x.sphere_src, x.sphere_tgt, x.truth},
                {out + "/correspondence.gcmcorr", out + "/correspondence.csv", out + "/deformed.ply", out + "/transferred.annot", out + "/report.json",
                 out + "/registration.png", out + "/carried.png"});
  // Both are read, the target's label names matched to the source's, then both prepared at once (two cores).
  Loaded a, b;
  a.input = io::read_surface(src);
  a.labels = io::read_labels(ls, a.input.mesh.num_vertices());
  b.input = io::read_surface(tgt);
  b.labels = io::read_labels(lt, b.input.mesh.num_vertices());
  const LabelMatch match = match_target_labels(a.labels, b.labels, x, cut);
  if (match.pairs.empty())
    throw InvalidInputError(ls + " and " + lt + ": no region matches (by " +
                            (x.match == "key" ? std::string("label key") : std::string("name or normalised name")) +
                            (x.label_map.empty() ? "" : " or the label map") + "); give --label-map or --match-labels key");
  if (!as_json && (match.renamed() > 0 || !match.only_source.empty() || !match.only_target.empty()))
    std::cout << label_match_table(match);
  {
    PrepareOptions po;
    po.cut = cut;
    auto pending = std::async(std::launch::async, [&] { return prepare_labeled_surface(b.input.mesh, b.labels, po); });
    a.prepared = prepare_labeled_surface(a.input.mesh, a.labels, po);
    b.prepared = pending.get();
  }
  json refine_json;
  std::vector<char> virtual_vertices;  // source vertices touched by refinement: where relaxation applies
  std::vector<char> target_virtual_vertices;  // the same on the target (its map relaxes alike)
  {
    // Refine the pair when their graphs differ (flips, boundary contacts) or have two-edged regions (Case 2).
    const GraphComparison c = compare_surfaces(a.prepared.surface, b.prepared.surface);
    if ((!c.consistent() || c.two_edged_a + c.two_edged_b > 0) && method != "disk") {
      RefineOptions ro;
      ro.max_attempts = x.max_attempts;
      ro.time_limit = x.refine_time;
      ro.merge_fallback = !x.local_only;
      const bool tty = isatty(2);
      if (tty)  // a progress line on a terminal only
        ro.progress = [](const RefineProgress& p) {
          std::fprintf(stderr, "\rrefine: %s round %d, attempt %d of at most %d, %d unmatched edges, %d merged regions, %.1f s   ",
                       p.phase, p.round + 1, p.attempts, p.max_attempts, p.unmatched_edges, p.merged_groups, p.seconds);
        };
      const RefineReport rr = refine_pair(a.prepared.surface, b.prepared.surface, ro);
      if (tty) std::fprintf(stderr, "\n");
      virtual_vertices = gcmap::virtual_vertices(a.prepared.surface.mesh, rr.virtual_faces_a);
      target_virtual_vertices = gcmap::virtual_vertices(b.prepared.surface.mesh, rr.virtual_faces_b);
      json merged = json::array();
      for (const MergedRegion& m : rr.merged) merged.push_back({{"name", m.name}, {"members", m.members}, {"conflicts", m.why}});
      refine_json = {{"rounds", rr.rounds}, {"contracted_source", rr.contracted_a}, {"contracted_target", rr.contracted_b},
                     {"relabeled_area_source", rr.relabeled_area_a}, {"relabeled_area_target", rr.relabeled_area_b},
                     {"split_two_edged_regions", rr.split_regions}, {"two_edged_left", rr.two_edged_left},
                     {"attempts", rr.attempts}, {"max_attempts", ro.max_attempts}, {"limit", rr.limit},
                     {"time_limit", ro.time_limit}, {"seconds", rr.seconds}, {"merge_rounds", rr.merge_rounds},
                     {"merged_regions", merged},
                     {"consistent", rr.consistent}, {"actions", rr.actions}, {"unmatched", rr.unmatched}};
    }
  }
  RegistrationOptions o;
  o.method = parse_registration_method(method);
  if (!refine_json.is_null() && !refine_json["consistent"].get<bool>())
    throw TopologyError(
        "the atlas graphs of " + src + " (A) and " + tgt + " (B) cannot be made consistent (" +
        std::to_string(refine_json["attempts"].get<int>()) + " contraction attempts of at most " +
        std::to_string(refine_json["max_attempts"].get<int>()) + ", " +
        std::to_string(refine_json["contracted_source"].get<int>() + refine_json["contracted_target"].get<int>()) +
        " contractions, " + std::to_string(refine_json["merge_rounds"].get<int>()) + " merge rounds" +
        (refine_json["limit"].get<std::string>().empty() ? std::string()
                                                         : ", stopped by the " + refine_json["limit"].get<std::string>() + " bound") +
        "): " + list_some(refine_json["unmatched"], 6) + " (see 'gcmap compare')");
  // Relaxation of the virtual curves (§4.4.4) where refinement relabelled; the result without it comes along.
  RegistrationOptions relaxed = o;
  if (x.relax_range > 0) relaxed.virtual_vertices = virtual_vertices, relaxed.target_virtual_vertices = target_virtual_vertices;
  relaxed.relax_range = std::max(1, x.relax_range);
  relaxed.keep_unrelaxed = true;
  const Registration r = register_surfaces(a.prepared.surface, b.prepared.surface, relaxed);
  const std::optional<RegistrationStage>& unrelaxed = r.unrelaxed;
  const LabeledSurface& s = r.source.surface;
  // The correspondence between the input surfaces (binary, validated on reading) with its CSV export, and the
  // target's original labels carried through it (exactly what 'gcmap transfer correspondence.gcmcorr LT' gives).
  const SurfaceCorrespondence corr = input_correspondence(r, a.input.mesh.num_vertices(), b.input.mesh);
  io::write_correspondence(dir + "/correspondence.gcmcorr", corr);
  io::write_correspondence(dir + "/correspondence.csv", corr);
  io::write_surface(dir + "/deformed.ply", Mesh{r.deformed, s.mesh.F});
  io::write_labels(dir + "/transferred.annot", Labels{transfer_labels(corr, b.labels.ids, kUnlabeled), b.labels.table});
  // Every correspondence below is scored the same way, on the same source faces: Dice on the original constraint
  // labels, held-out Dice, and the distance to the truth. A correspondence is given as "target input vertex per
  // source vertex" (for Dice) and "3D point per source vertex" (for the truth).
  std::optional<Labels> held_src, held_tgt;
  if (!score_src.empty() && !score_tgt.empty()) {
    held_src = io::read_labels(score_src, a.input.mesh.num_vertices());
    held_tgt = io::read_labels(score_tgt, b.input.mesh.num_vertices());
    RegisterExtras names_only;  // held-out names matched by name and normalised name (no map, no keys)
    match_target_labels(*held_src, *held_tgt, names_only, cut);
  }
  Eigen::MatrixX3d truth;  // per source input vertex: the true corresponding point on the target
  if (!x.truth.empty()) {
    const io::CsvTable t = io::parse_csv(io::read_file_bytes(x.truth), x.truth);
    if (t.columns.size() != 6 || static_cast<int>(t.columns[0].size()) != a.input.mesh.num_vertices())
      throw IoError(x.truth + ": expected 6 columns and one row per source vertex");
    truth.resize(a.input.mesh.num_vertices(), 3);
    for (int i = 0; i < truth.rows(); ++i) truth.row(i) << t.columns[3][i], t.columns[4][i], t.columns[5][i];
  }
  auto dice_of = [&](const std::vector<int>& target_vertex, const Labels& target_labels, const Labels& source_labels) {
    Eigen::VectorXi src_ids(s.mesh.num_vertices()), moved(s.mesh.num_vertices());
    for (int v = 0; v < s.mesh.num_vertices(); ++v) {
      src_ids[v] = source_labels.ids[s.input_vertex(v)];
      const LabelEntry* e = source_labels.table.find(target_labels.table.name_of(target_labels.ids[target_vertex[v]]));
      moved[v] = e ? e->id : kUnlabeled;
    }
    const DiceResult d = dice_per_region(s.mesh, face_labels_from_vertices(s.mesh, src_ids), face_labels_from_vertices(s.mesh, moved));
    return dice_json(d, source_labels.table);
  };
  auto score = [&](const std::vector<int>& target_vertex, const std::function<Eigen::RowVector3d(int v, int i)>& where) {
    json j = {{"dice", dice_of(target_vertex, b.labels, a.labels)}};
    if (held_src) {
      j["held_out_dice"] = dice_of(target_vertex, *held_tgt, *held_src);
      j["held_out_dice"]["labels"] = {score_src, score_tgt};
    }
    if (truth.rows()) {
      // Mean and maximum distance from the truth of the source's original vertices: all, and those on the virtual
      // curves (where refinement relabelled and relaxation acts).
      for (const bool near : {false, true}) {
        if (near && virtual_vertices.empty()) continue;
        double sum = 0, worst = 0;
        int n = 0;
        for (int v = 0; v < s.mesh.num_vertices(); ++v) {
          const int i = s.original_vertex(v);
          if (i < 0 || (near && (v >= static_cast<int>(virtual_vertices.size()) || !virtual_vertices[v]))) continue;
          const double d = (where(v, i) - truth.row(i)).norm();
          sum += d, worst = std::max(worst, d), ++n;
        }
        j[near ? "truth_error_virtual" : "truth_error"] = {{"mean", sum / std::max(n, 1)}, {"max", worst}, {"vertices", n}};
      }
    }
    return j;
  };
  // A registration's correspondence (onto its own prepared target `tg`) scored as above.
  auto score_registration = [&](const LabeledSurface& tg, const Correspondence& c, const Eigen::MatrixX3d& deformed,
                                int flipped) {
    std::vector<int> tv(s.mesh.num_vertices());
    for (int v = 0; v < s.mesh.num_vertices(); ++v) {
      int k;
      c.bary.row(v).maxCoeff(&k);
      tv[v] = tg.input_vertex(tg.mesh.F(c.face[v], k));
    }
    json j = score(tv, [&](int v, int) { return Eigen::RowVector3d(deformed.row(v)); });
    j["h_flipped_faces"] = flipped;
    return j;
  };
  json rep = {{"source", src}, {"target", tgt}, {"method", registration_method_name(o.method)}, {"seconds", r.seconds},
              {"h_flipped_faces", r.h_checks.flipped}, {"h_degenerate_faces", r.h_checks.degenerate},
              {"located_by_nearest", r.located_by_nearest}, {"released_regions", r.target.graph.merges.size()}};
  // Dice on the labels as refined (the constraint graph), then the original-label scores.
  rep["dice_refined_labels"] = dice_json(dice_per_region(s.mesh, s.face_labels, pulled_back_face_labels(r)), s.table);
  rep.update(score_registration(r.target.surface, r.correspondence, r.deformed, r.h_checks.flipped));
  if (!refine_json.is_null()) rep["refinement"] = refine_json;
  rep["label_matching"] = label_match_json(match);
  json comparison = json::array();
  auto row = [&](const std::string& name, const json& j) {
    json e = {{"method", name}, {"dice", j["dice"]["overall"]}};
    if (j.contains("held_out_dice")) e["held_out_dice"] = j["held_out_dice"]["overall"];
    if (j.contains("truth_error")) e["truth_error_mean"] = j["truth_error"]["mean"], e["truth_error_max"] = j["truth_error"]["max"];
    if (j.contains("truth_error_virtual")) e["truth_error_virtual_mean"] = j["truth_error_virtual"]["mean"];
    if (j.contains("h_flipped_faces")) e["flipped_faces"] = j["h_flipped_faces"];
    comparison.push_back(e);
  };
  if (x.baselines) {
    // The other registration methods on the same refined pair (METHOD §7 baselines).
    for (RegistrationMethod m : {RegistrationMethod::Disk, RegistrationMethod::Uniform, RegistrationMethod::Intrinsic,
                                 RegistrationMethod::Area}) {
      if (m == o.method) continue;
      RegistrationOptions bo = o;
      bo.method = m;
      bo.virtual_vertices.clear();
      bo.target_virtual_vertices.clear();
      const Registration br = register_surfaces(a.prepared.surface, b.prepared.surface, bo);
      row(registration_method_name(m), score_registration(br.target.surface, br.correspondence, br.deformed, br.h_checks.flipped));
    }
  }
  if (unrelaxed) {
    rep["without_relaxation"] =
        score_registration(r.target.surface, unrelaxed->correspondence, unrelaxed->deformed, unrelaxed->h_checks.flipped);
    rep["relaxation"] = {{"relaxed_vertices", r.relaxed_vertices}, {"solves", r.relax_iterations},
                         {"folds_held_back", r.relax_rejected},
                         {"range_rings", relaxed.relax_range}, {"extent_rings", relaxed.relax_extent}};
    row(std::string(registration_method_name(o.method)) + " (no relaxation)", rep["without_relaxation"]);
  }
  row(std::string(registration_method_name(o.method)) + (unrelaxed ? " + relaxation" : ""), rep);
  if (!x.sphere_src.empty() && !x.sphere_tgt.empty()) {
    const Mesh ss = io::read_surface(x.sphere_src).mesh, st = io::read_surface(x.sphere_tgt).mesh;
    if (ss.num_vertices() != a.input.mesh.num_vertices() || st.num_vertices() != b.input.mesh.num_vertices())
      throw InvalidInputError(x.sphere_src + " / " + x.sphere_tgt + ": the spheres must have the vertices of the surfaces");
    const Correspondence sc = sphere_correspondence(ss, st);
    std::vector<int> tv(s.mesh.num_vertices());
    for (int v = 0; v < s.mesh.num_vertices(); ++v) {
      const int i = s.input_vertex(v);
      int k;
      sc.bary.row(i).maxCoeff(&k);
      tv[v] = b.input.mesh.F(sc.face[i], k);
    }
    rep["sphere_reg_baseline"] = score(tv, [&](int, int i) {
      Eigen::RowVector3d p = Eigen::RowVector3d::Zero();
      for (int k = 0; k < 3; ++k) p += sc.bary(i, k) * b.input.mesh.V.row(b.input.mesh.F(sc.face[i], k));
      return p;
    });
    row(x.sphere_label, rep["sphere_reg_baseline"]);
  }
  rep["comparison"] = comparison;
  {
    // §6.5.3: squared difference of Gaussian curvature between each source vertex and its image on the target.
    const Eigen::VectorXd gs = gaussian_curvature(s.mesh, Topology(s.mesh));
    const Eigen::VectorXd gt = gaussian_curvature(r.target.surface.mesh, Topology(r.target.surface.mesh));
    rep["curvature_accuracy"] = curvature_accuracy(gs, transfer_values(r, gt).col(0));
  }
  write_json(dir + "/report.json", rep);
  // Picture: the source carried into the target domain next to the target's own map.
  {
    MapPanel ps{&s.mesh, &r.h, &s.face_labels, &s.table, nullptr, "source in the target domain (h)"};
    MapPanel pt{&r.target.surface.mesh, &r.target.map.uv, &r.target.surface.face_labels, &r.target.surface.table,
                &r.target.graph.graph, "target map"};
    FigureOptions fo;
    fo.title = fs::path(src).filename().string() + " -> " + fs::path(tgt).filename().string() + " (" +
               registration_method_name(o.method) + ")";
    // What the merge fallback relaxed: merged constraint regions in their colours, every other region pale.
    LabelTable relaxed_table = r.target.surface.table;
    std::vector<MapPanel> panels{ps, pt};
    if (!refine_json.is_null() && !refine_json["merged_regions"].empty()) {
      std::set<std::string> merged_names;
      for (const json& m : refine_json["merged_regions"]) merged_names.insert(m["name"].get<std::string>());
      for (LabelEntry& e : relaxed_table.entries)
        if (!merged_names.count(e.name))
          e.r = static_cast<std::uint8_t>(215 + e.r / 10), e.g = static_cast<std::uint8_t>(215 + e.g / 10),
          e.b = static_cast<std::uint8_t>(215 + e.b / 10);
      panels.push_back({&r.target.surface.mesh, &r.target.map.uv, &r.target.surface.face_labels, &relaxed_table,
                        &r.target.graph.graph, "relaxed: merged constraint regions in colour"});
    }
    render_map_figure(dir + "/registration.png", panels, fo);
  }
  {
    // Fig. 4.9: the source's atlas, with a checkerboard laid over it in the target domain (h), drawn on the source,
    // carried onto the target (the deformed source), and the target's own atlas.
    const Labels sl{vertex_labels_from_faces(s.mesh, s.face_labels), s.table};
    Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> checker = label_colors(sl);
    for (int v = 0; v < checker.rows(); ++v) {
      const int cell = static_cast<int>(std::floor((r.h(v, 0) + 1) * 8)) + static_cast<int>(std::floor((r.h(v, 1) + 1) * 8));
      if (cell % 2) checker.row(v) = (checker.row(v).cast<double>() * 0.55).cast<unsigned char>();
    }
    const Mesh deformed{r.deformed, s.mesh.F};
    const Labels tl{vertex_labels_from_faces(r.target.surface.mesh, r.target.surface.face_labels), r.target.surface.table};
    const Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> target_colors = label_colors(tl);
    RenderOptions ro;
    ro.width = 1500;
    ro.height = 480;
    ro.views.resize(1);
    ro.title = fs::path(src).filename().string() + " carried onto " + fs::path(tgt).filename().string();
    render_surfaces_png(dir + "/carried.png", {{&s.mesh, &checker, "source"}, {&deformed, &checker, "source on the target"},
                                               {&r.target.surface.mesh, &target_colors, "target"}}, ro);
  }
  outputs.commit();
  if (as_json) std::cout << rep.dump(2) << "\n";
  else {
    std::cout << registration_method_name(o.method) << " registration of " << src << " onto " << tgt << " in " << r.seconds
              << " s; flipped faces of h: " << r.h_checks.flipped << "\n";
    if (rep.contains("refinement"))
      std::cout << "  refinement: " << rep["refinement"]["contracted_source"] << " + " << rep["refinement"]["contracted_target"]
                << " contractions, relabelled area " << rep["refinement"]["relabeled_area_source"].get<double>() * 100
                << "% / " << rep["refinement"]["relabeled_area_target"].get<double>() * 100 << "%, "
                << rep["refinement"]["attempts"] << " attempts of at most " << rep["refinement"]["max_attempts"] << "\n";
    if (rep.contains("refinement") && !rep["refinement"]["merged_regions"].empty()) {
      // What the fallback gave up: regions mapped as one constraint region (scored apart, see the Dice per region).
      std::cout << "  relaxed (merged into one constraint region on both surfaces):\n";
      for (const json& m : rep["refinement"]["merged_regions"])
        std::cout << "    " << m["name"].get<std::string>() << "  (" << list_some(m["conflicts"], 3) << ")\n";
    }
    std::printf("  %-36s %8s %9s %11s %10s\n", "method", "Dice", "held-out", "truth mean", "truth max");
    for (const json& e : comparison) {
      auto num = [&](const char* k, int width, int digits) {
        char buf[32];
        if (e.contains(k)) std::snprintf(buf, sizeof buf, "%*.*f", width, digits, e[k].get<double>());
        else std::snprintf(buf, sizeof buf, "%*s", width, "-");
        return std::string(buf);
      };
      std::printf("  %-36s %s %s %s %s\n", e["method"].get<std::string>().c_str(), num("dice", 8, 4).c_str(),
                  num("held_out_dice", 9, 4).c_str(), num("truth_error_mean", 11, 3).c_str(),
                  num("truth_error_max", 10, 3).c_str());
    }
    std::cout << "wrote " << out << "/{correspondence.gcmcorr,correspondence.csv,deformed.ply,transferred.annot,report.json,registration.png,carried.png}\n";
  }
  if (r.h_checks.flipped > 0 && o.method != RegistrationMethod::Disk) {
    std::cerr << "gcmap: error: the registration folds " << r.h_checks.flipped << " source faces\n";
    return 1;
  }
  return 0;
}

}  // namespace

Command add_register_command(CLI::App& app) {
  struct Opts { std::string src, tgt, ls, lt, out, method = "intrinsic"; std::vector<std::string> cut;
                RegisterExtras x; bool as_json = false; };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("register", "Register a source surface onto a target through their atlas graphs");
  c->add_option("SRC", o->src, "source surface")->required();
  c->add_option("TGT", o->tgt, "target surface")->required();
  c->add_option("--labels-src", o->ls, "constraint labels of the source")->required();
  c->add_option("--labels-tgt", o->lt, "constraint labels of the target")->required();
  c->add_option("--method", o->method, "intrinsic | uniform | disk | area")
      ->check(CLI::IsMember({"intrinsic", "uniform", "disk", "area"}));
  c->add_option("--score-src", o->x.score_src, "held-out parcellation of the source (scored, not a constraint)");
  c->add_option("--score-tgt", o->x.score_tgt, "held-out parcellation of the target");
  c->add_option("--sphere-src", o->x.sphere_src, "?h.sphere.reg of the source: FreeSurfer's correspondence as a baseline");
  c->add_option("--sphere-tgt", o->x.sphere_tgt, "?h.sphere.reg of the target");
  c->add_option("--sphere-label", o->x.sphere_label,
                "name of the sphere.reg row in the comparison (default sphere.reg; for a generated pair e.g. "
                "'truth + 0.03 rad noise', what gcmap synth --sphere-reg-error 0.03 wrote)");
  c->add_option("--truth", o->x.truth, "truth.csv of a generated subject registered onto its base: distance errors");
  c->add_flag("--baselines", o->x.baselines, "also register with the other methods (disk, uniform, intrinsic, area) and compare");
  c->add_option("--relax-range", o->x.relax_range, "rings over which relaxation of virtual curves ramps up (1-3; 0: off)")
      ->check(CLI::Range(0, 3));
  c->add_option("--label-map", o->x.label_map, "CSV of source name,target name pairs (before any other matching)");
  c->add_option("--match-labels", o->x.match, "name (exact, then normalised: L_/lh./_ROI/case), exact, or key (label ids)")
      ->check(CLI::IsMember({"name", "exact", "key"}));
  c->add_option("--max-attempts", o->x.max_attempts, "cap on refinement contraction attempts")->check(CLI::Range(0, 1000000));
  c->add_option("--refine-time", o->x.refine_time, "time bound of the refinement (seconds)")->check(CLI::Range(0.0, 1e6));
  c->add_flag("--local-only", o->x.local_only, "local contractions only: no merging of conflicting regions");
  c->add_option("--cut", o->cut, "medial-wall labels (as for prepare)")->delimiter(',');
  c->add_option("-o,--output", o->out, "output folder")->required();
  c->add_flag("--json", o->as_json, "print the report as JSON");
  c->footer("Example: gcmap register lh.white fsLR-32k.L.surf.gii --labels-src lh.aparc.annot "
            "--labels-tgt aparc.label.gii -o reg");
  return {c, [o] { return cmd_register(o->src, o->ls, o->tgt, o->lt, o->cut, o->method, o->x, o->out, o->as_json); }};
}

}  // namespace gcmap::cli
