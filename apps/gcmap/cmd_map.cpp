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
#include "gcmap/render/map_page.hpp"
#include "gcmap/render/render_map.hpp"
#include "gcmap/render/render_surface.hpp"
#include "gcmap/util/peak_memory.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

int cmd_map(const std::string& surf, const std::string& labels_path, const std::vector<std::string>& cut,
            const std::string& method_name, const std::string& spread_name, const std::string& out,
            const std::string& figure, bool compare_disk, bool as_json, bool html) {
  const std::string stem = io::strip_surface_extension(out);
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
  Loaded l = load_and_prepare(surf, labels_path, cut, /*keep_topology=*/true);
  stage_done("read_and_prepare");
  // Only the comparison figure reads the input and the prepared surface again: without it the input is
  // released and the prepared surface and its connectivity are moved into the map, not copied or rebuilt.
  if (figure.empty()) l.input = {}, l.labels = {};
  SurfaceMap sm =
      figure.empty()
          ? map_labeled_surface(std::move(l.prepared.surface), method, mo, {}, std::move(l.prepared.topology))
          : map_labeled_surface(l.prepared.surface, method, mo, {}, l.prepared.topology);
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
  const bool constrained = is_constrained_method(method);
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
  const std::string name = fs::path(surf).filename().string();
  if (!figure.empty())  // Fig. 3.1 / 4.1: 3D surface, disk map, uniform map, intrinsic map
    render_map_comparison_figure(at[figure], l.prepared, sm, method, l.input.mesh, l.labels, name);
  if (html) write_map_page(at[stem + ".html"], sm, method, vl, rep, name);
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
    std::cout << map_summary(sm, method, mo.spread, with_base ? &base : nullptr, surf);
    std::cout << "wrote " << out << ", " << stem << ".{json,graph.json,png,svg,input_uv.csv,annot}"
              << (figure.empty() ? "" : ", " + figure) << (html ? ", " + stem + ".html" : "") << "\n";
  }
  const std::string failure = map_failure(sm, method, mo.spread, surf);
  if (failure.empty()) return 0;
  std::cerr << "gcmap: error: " << failure << "\n";
  return 1;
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
