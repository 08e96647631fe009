// gcmap map
#include <algorithm>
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
#include <set>

#include "common.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/file_names.hpp"
#include "gcmap/io/output_set.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/map/map_report.hpp"
#include "gcmap/map/map_surface.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/prepare/face_labels.hpp"
#include "gcmap/render/html_page.hpp"
#include "gcmap/render/render_map.hpp"
#include "gcmap/render/render_surface.hpp"
#include "gcmap/util/peak_memory.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

int cmd_map(const std::string& surf, const std::string& labels_path, const std::vector<std::string>& cut,
            const std::string& method_name, const std::string& spread_name, const std::string& out,
            const std::string& figure, bool compare_disk, bool as_json, bool html) {
  const std::string stem = strip_ext(out);
  const std::vector<std::string> outs = {out,
                                         stem + ".json",
                                         stem + ".graph.json",
                                         stem + ".png",
                                         stem + ".svg",
                                         stem + ".input_uv.csv",
                                         stem + ".annot",
                                         figure,
                                         html ? stem + ".html" : ""};
  guard_outputs({surf, labels_path}, outs);
  const MapMethod method = parse_map_method(method_name);
  MapOptions mo;
  mo.spread = parse_map_spread(spread_name);
  if (!figure.empty() && !io::ends_with(io::base_name_lower(figure), ".png") &&
      !io::ends_with(io::base_name_lower(figure), ".svg") &&
      !io::ends_with(io::base_name_lower(figure), ".pdf"))
    throw IoError(figure + ": pictures are written as .png, .svg or .pdf");
  // Every output is staged and appears at the end, together (io::OutputSet).
  io::OutputSet set;
  std::map<std::string, std::string> at;
  for (const auto& p : outs)
    if (!p.empty()) at[p] = set.file(p);
  // Where the time and the memory go, stage by stage (issue 27): wall seconds and the peak resident size
  // after each.
  using clock = std::chrono::steady_clock;
  auto mark = clock::now();
  json stage_seconds = json::object(), stage_peak = json::object();
  const auto stage_done = [&](const char* name) {
    const auto now = clock::now();
    stage_seconds[name] = std::chrono::duration<double>(now - mark).count();
    stage_peak[name] = peak_resident_megabytes();
    mark = now;
  };
  const auto started = mark;
  const Loaded l = load_and_prepare(surf, labels_path, cut);
  stage_done("read_and_prepare");
  SurfaceMap sm = map_labeled_surface(l.prepared.surface, method, mo);
  stage_done("map");
  const LabeledSurface& s = sm.surface;
  measure_distortion(s.mesh, sm.map.uv, sm.map.checks);
  stage_done("distortion");
  // Baseline for the report (on request: one system over the whole mesh, far slower than the region solves):
  // the unconstrained mean-value disk map of the same mesh.
  const bool with_base = compare_disk || method == MapMethod::Disk;
  PlanarMap base;
  if (with_base) {
    base = method == MapMethod::Disk ? sm.map : disk_map(s.mesh, Topology(s.mesh), MapMethod::Disk);
    measure_distortion(s.mesh, base.uv, base.checks);
  }
  // Planar mesh (prepared vertex order; OBJ also gets the map as texture coordinates).
  io::SurfaceFile pf;
  pf.mesh.V = Eigen::MatrixX3d::Zero(s.mesh.num_vertices(), 3);
  pf.mesh.V.leftCols(2) = sm.map.uv;
  pf.mesh.F = s.mesh.F;
  pf.uv = sm.map.uv;
  io::write_surface(at[out], pf);
  const Labels vl{vertex_labels_from_faces(s.mesh, s.face_labels), s.table};
  io::write_labels(at[stem + ".annot"], vl);
  // Per input vertex: its planar position (NaN where the vertex was cut away).
  {
    const VertexField uv_in = s.to_space({IndexSpace::Prepared, sm.map.uv}, IndexSpace::Input);
    io::CsvTable uvcsv{{"u", "v"}, {{}, {}}};
    for (int i = 0; i < uv_in.values.rows(); ++i)
      uvcsv.columns[0].push_back(uv_in.values(i, 0)), uvcsv.columns[1].push_back(uv_in.values(i, 1));
    io::write_file_atomic(at[stem + ".input_uv.csv"], io::serialize_csv(uvcsv));
  }
  const bool constrained =
      method == MapMethod::Uniform || method == MapMethod::Intrinsic || method == MapMethod::Area;
  json g = graph_to_json(sm.graph.graph, s.mesh, s.table);
  for (auto& n : g["nodes"]) {
    const int v = n["vertex"];
    n["uv"] = {sm.map.uv(v, 0), sm.map.uv(v, 1)};
  }
  write_json(at[stem + ".graph.json"], g);
  stage_done("write");
  // The report of the map (the library's, as Python's map_surface has it), with the files and the
  // preparation.
  json rep = map_report(sm, method, mo.spread, with_base ? &base : nullptr);
  rep["input"] = surf;
  rep["labels"] = labels_path;
  rep["prepare"] = l.prepared.report.to_json(s.table);
  MapPanel panel{&s.mesh,
                 &sm.map.uv,
                 &s.face_labels,
                 &s.table,
                 constrained ? &sm.graph.graph : nullptr,
                 std::string(map_method_name(method)) + " map"};
  FigureOptions fo;
  fo.title = fs::path(surf).filename().string() + " — " + map_method_name(method) + " map";
  render_map_figure(at[stem + ".png"], {panel}, fo);
  render_map_figure(at[stem + ".svg"], {panel}, fo);
  if (!figure.empty()) {
    // Fig. 3.1 / 4.1: 3D surface, disk map, uniform map, intrinsic map.
    const SurfaceMap uni =
        method == MapMethod::Uniform ? sm : map_labeled_surface(l.prepared.surface, MapMethod::Uniform);
    const SurfaceMap intr =
        method == MapMethod::Intrinsic ? sm : map_labeled_surface(l.prepared.surface, MapMethod::Intrinsic);
    const Topology tu(uni.surface.mesh), ti(intr.surface.mesh);
    const PlanarMap disk = disk_map(uni.surface.mesh, tu, MapMethod::Disk);
    std::vector<MapPanel> panels = {
        {&uni.surface.mesh, &disk.uv, &uni.surface.face_labels, &s.table, nullptr,
         "disk map (unconstrained)"},
        {&uni.surface.mesh, &uni.map.uv, &uni.surface.face_labels, &s.table, &uni.graph.graph, "uniform map"},
        {&intr.surface.mesh, &intr.map.uv, &intr.surface.face_labels, &s.table, &intr.graph.graph,
         "intrinsic map"}};
    FigureOptions ff;
    ff.title = fs::path(surf).filename().string() + ": surface, disk, uniform and intrinsic maps";
    ff.surface3d = &l.input.mesh;
    ff.labels3d = &l.labels;
    render_map_figure(at[figure], panels, ff);
  }
  if (html) {
    // The 3D surface with its atlas and the per-vertex area distortion, the map with region names on hover,
    // the report.
    const Eigen::VectorXd fa = face_areas(s.mesh);
    Mesh flat{Eigen::MatrixX3d::Zero(s.mesh.num_vertices(), 3), s.mesh.F};
    flat.V.leftCols(2) = sm.map.uv;
    const Eigen::VectorXd pa = face_areas(flat);
    Eigen::VectorXd logratio = Eigen::VectorXd::Zero(s.mesh.num_vertices()), count = logratio;
    for (int f = 0; f < s.mesh.num_faces(); ++f) {
      const double r = std::log((pa[f] / pa.sum()) / (fa[f] / fa.sum()));
      for (int k = 0; k < 3; ++k) logratio[s.mesh.F(f, k)] += r, count[s.mesh.F(f, k)] += 1;
    }
    logratio = logratio.cwiseQuotient(count.cwiseMax(1.0));
    HtmlPage page;
    page.title = fs::path(surf).filename().string() + " — " + map_method_name(method) + " map";
    page.surfaces.push_back(
        {"surface", &s.mesh, {{"atlas", &vl}}, {{"log area ratio (planar / 3D)", logratio}}});
    page.maps.push_back(
        {std::string(map_method_name(method)) + " map", &sm.map.uv, &sm.graph.graph, &s.table});
    page.tables.push_back({"Map checks", rep["map"]});
    page.tables.push_back({"Graph", rep["graph"]});
    page.tables.push_back({"Preparation", rep["prepare"]});
    write_html_page(at[stem + ".html"], page);
  }
  stage_done("pictures");
  // total: the map stage end to end (map.seconds has its parts); the command's stages up to the report beside
  // it.
  rep["seconds"] = {{"total", sm.seconds_total}};
  for (auto it = stage_seconds.begin(); it != stage_seconds.end(); ++it)
    rep["seconds"][it.key()] = it.value();
  rep["seconds"]["command"] = std::chrono::duration<double>(clock::now() - started).count();
  rep["peak_memory_mb"] = stage_peak;
  write_json(at[stem + ".json"], rep);
  set.commit();
  if (as_json)
    std::cout << rep.dump(2) << "\n";
  else {
    const MapChecks& c = sm.map.checks;
    std::cout << map_method_name(method) << " map of " << surf << ": " << s.mesh.num_vertices()
              << " vertices, " << s.mesh.num_faces() << " faces, "
              << connectivity_stats(sm.graph.graph).regions << " regions, "
              << connectivity_stats(sm.graph.graph).nodes << " nodes\n"
              << "  flipped " << c.flipped << ", degenerate " << c.degenerate << " (below the area floor "
              << c.below_area_floor << "; smallest / median face " << c.min_face_area_ratio << ")";
    if (constrained)
      std::cout << ", crooked edges " << c.crooked_edges << " (max deviation " << c.max_edge_deviation
                << "), non-convex regions " << c.nonconvex_regions << ", node fallbacks "
                << sm.map.node_fallbacks;
    std::cout << "\n  angle distortion " << c.mean_angle_distortion << " rad, log-area distortion "
              << c.mean_log_area_distortion;
    if (with_base)
      std::cout << " (unconstrained disk map: " << base.checks.mean_angle_distortion << " rad, "
                << base.checks.mean_log_area_distortion << ")";
    if (constrained && mo.spread != MapSpread::Off) {
      std::cout << "\n  injective spread (" << map_spread_name(mo.spread) << "): " << sm.map.spread.size()
                << " of " << sm.map.spread_regions_checked << " regions in " << sm.map.seconds_spread << " s";
      // The worst regions before, with their figures after.
      std::vector<const RegionSpreadReport*> worst;
      for (const auto& r : sm.map.spread) worst.push_back(&r);
      std::sort(worst.begin(), worst.end(), [](const auto* a, const auto* b) {
        return a->min_area_over_median_before < b->min_area_over_median_before;
      });
      for (size_t i = 0; i < worst.size() && i < 5; ++i)
        std::cout << "\n    " << s.table.name_of(worst[i]->label) << ": smallest / median face "
                  << worst[i]->min_area_over_median_before << " -> " << worst[i]->min_area_over_median_after
                  << ", mean |log area ratio| " << worst[i]->mean_log_area_before << " -> "
                  << worst[i]->mean_log_area_after << (worst[i]->valid ? "" : " (could not be repaired)");
      if (worst.size() > 5) std::cout << "\n    ... " << worst.size() - 5 << " more in the report";
    }
    std::cout << "\n  mapped in " << sm.seconds_total << " s\n";
    std::cout << "wrote " << out << ", " << stem << ".{json,graph.json,png,svg,input_uv.csv,annot}"
              << (figure.empty() ? "" : ", " + figure) << (html ? ", " + stem + ".html" : "") << "\n";
  }
  if (!sm.map.checks.ok(constrained)) {
    // Say what failed and where: faces (flipped / degenerate, per region), then the graph checks.
    const MapChecks& c = sm.map.checks;
    std::string what;
    auto add = [&](const std::string& part) { what += (what.empty() ? "" : "; ") + part; };
    if (c.flipped + c.degenerate > 0) {
      std::string part = std::to_string(c.flipped) + " flipped and " + std::to_string(c.degenerate) +
                         " degenerate faces (" + std::to_string(c.below_area_floor) +
                         " of them of positive area below the area floor: crowded, not folded)";
      if (constrained) part += " in " + describe_faults(region_faults(s.mesh, sm.map.uv, sm.graph), s.table);
      add(part);
    }
    if (constrained && c.crooked_edges > 0) add(std::to_string(c.crooked_edges) + " crooked graph edges");
    if (constrained && c.nonconvex_regions > 0)
      add(std::to_string(c.nonconvex_regions) + " non-convex regions");
    std::string hint;
    if (!constrained)
      hint = "the unconstrained maps are baselines; --method intrinsic or area straightens the graph";
    else if (mo.spread == MapSpread::Off)
      hint = "--spread auto (the default) or always spreads crowded regions";
    else if (mo.spread == MapSpread::Auto)
      hint = "--spread always spreads every region";
    else
      hint =
          "those regions could not be spread; --method area, or merge them into a neighbour (a coarser "
          "parcellation)";
    std::cerr << "gcmap: error: the " << map_method_name(method) << " map of " << surf
              << " fails its checks: " << what << ". Try " << hint << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

Command add_map_command(CLI::App& app) {
  struct Opts {
    std::string file, labels, out, figure, method = "intrinsic", spread = "auto";
    std::vector<std::string> cut;
    bool compare_disk = false, as_json = false, html = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c =
      app.add_subcommand("map", "Map a labelled surface onto the unit disk with its graph straightened");
  c->add_option("SURF", o->file, "surface")->required();
  c->add_option("--labels", o->labels, "per-vertex labels")->required();
  c->add_option("--cut", o->cut, "medial-wall labels (as for prepare)")->delimiter(',');
  c->add_option("--method", o->method, "uniform | intrinsic | area | disk | harmonic")
      ->check(CLI::IsMember({"uniform", "intrinsic", "area", "disk", "harmonic"}));
  c->add_option(
       "--spread", o->spread,
       "injective spread of crowded regions after the map (uniform, intrinsic, area): auto (regions with a "
       "face below 1e-3 of the median face) | always | off")
      ->check(CLI::IsMember({"auto", "always", "off"}));
  c->add_option("-o,--output", o->out,
                "planar mesh (any surface format; OBJ also carries texture coordinates)")
      ->required();
  c->add_option("--figure", o->figure,
                "also write the side-by-side figure (3D, disk, uniform, intrinsic): .png/.svg/.pdf");
  c->add_flag("--compare-disk", o->compare_disk,
              "also compute the unconstrained disk map and report its distortion");
  c->add_flag("--json", o->as_json, "print the report as JSON");
  c->add_flag("--html", o->html,
              "also write OUT.html: 3D view (Niivue), the map with region names, the report");
  c->footer(
      "Example: gcmap map lh.white --labels lh.aparc.annot --method intrinsic -o lh.map.obj --figure "
      "lh.fig.png");
  return {c, [o] {
            return cmd_map(o->file, o->labels, o->cut, o->method, o->spread, o->out, o->figure,
                           o->compare_disk, o->as_json, o->html);
          }};
}

}  // namespace gcmap::cli
