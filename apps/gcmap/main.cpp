// gcmap command line: a thin layer over the library. Errors become one line on stderr and exit code 1;
// usage errors exit with 2.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <functional>
#include <future>
#include <optional>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/graph/atlas_graph.hpp"
#include "gcmap/graph/constraint_graph.hpp"
#include "gcmap/io/bytes.hpp"
#include "gcmap/io/gifti.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/map/map_surface.hpp"
#include "gcmap/mesh/validate.hpp"
#include "gcmap/prepare/face_labels.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/eval/curvature.hpp"
#include "gcmap/eval/dice.hpp"
#include "gcmap/register/compare_graphs.hpp"
#include "gcmap/register/refine_graphs.hpp"
#include "gcmap/register/register_surfaces.hpp"
#include "gcmap/register/sphere_correspondence.hpp"
#include "gcmap/render/render_map.hpp"
#include "gcmap/render/render_surface.hpp"
#include "gcmap/synth/synth_cortex.hpp"

namespace fs = std::filesystem;
using namespace gcmap;
using nlohmann::json;

namespace {

// Refuses to write over any of the inputs.
void guard_outputs(const std::vector<std::string>& inputs, const std::vector<std::string>& outputs) {
  for (const auto& out : outputs) {
    if (out.empty()) continue;
    std::error_code ec;
    for (const auto& in : inputs)
      if (!in.empty() && fs::exists(out, ec) && fs::equivalent(in, out, ec))
        throw InvalidInputError(out + ": output would overwrite the input " + in);
  }
}

void write_json(const std::string& path, const json& j) { io::write_file_atomic(path, j.dump(2) + "\n"); }

std::string strip_ext(const std::string& p) {
  std::string s = p;
  if (io::ends_with(s, ".gz")) s.resize(s.size() - 3);
  for (const char* e : {".surf.gii", ".gii", ".obj", ".ply", ".off", ".vtk"})
    if (io::ends_with(s, e)) return s.substr(0, s.size() - std::string(e).size());
  return s;
}


// ---- info -------------------------------------------------------------------------------------------------------
int cmd_info(const std::string& file, const std::string& labels_path, bool as_json) {
  json j;
  j["file"] = file;
  const io::Format fmt = io::detect_format(file);
  j["format"] = io::format_name(fmt);
  io::SurfaceFile s = io::read_surface(file);
  const Mesh& m = s.mesh;
  j["vertices"] = m.num_vertices();
  j["faces"] = m.num_faces();
  Mesh repaired = m;
  ValidationReport vr = validate_and_repair(repaired);
  j["validation"] = findings_to_json(vr.findings);
  const Topology t(repaired);
  j["topology"] = {{"components", t.num_components()},
                   {"euler_characteristic", t.euler_characteristic()},
                   {"boundary_loops", t.boundary_loops().size()},
                   {"genus", t.boundary_loops().empty() ? (2 - t.euler_characteristic()) / 2 : -1},
                   {"is_disk", t.is_disk()},
                   {"note", vr.findings.empty() ? "manifold, oriented, one component" : "after the repairs listed"}};
  const Eigen::VectorXd a = face_areas(m);
  double edge_sum = 0;
  long edges = 0;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k, ++edges) edge_sum += (m.V.row(m.F(f, k)) - m.V.row(m.F(f, (k + 1) % 3))).norm();
  const Eigen::RowVector3d lo = m.V.colwise().minCoeff(), hi = m.V.colwise().maxCoeff();
  j["geometry"] = {{"area", a.sum()},
                   {"mean_edge_length", edge_sum / std::max(1L, edges)},
                   {"bbox_min", {lo[0], lo[1], lo[2]}},
                   {"bbox_max", {hi[0], hi[1], hi[2]}}};
  if (s.uv.rows()) j["texture_coordinates"] = true;
  if (s.colors.rows()) j["vertex_colors"] = true;
  if (!labels_path.empty()) {
    const Labels l = io::read_labels(labels_path, m.num_vertices());
    std::map<int, long> count;
    for (int i = 0; i < l.ids.size(); ++i) ++count[l.ids[i]];
    json lab = json::array();
    for (auto [id, c] : count) lab.push_back({{"id", id}, {"name", l.table.name_of(id)}, {"vertices", c}});
    j["labels"] = {{"file", labels_path}, {"used", count.size()}, {"table_entries", l.table.entries.size()}, {"regions", lab}};
  }
  if (as_json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << file << ": " << j["format"].get<std::string>() << ", " << m.num_vertices() << " vertices, "
            << m.num_faces() << " faces\n";
  std::cout << "  topology: " << t.num_components() << " component(s), Euler characteristic " << t.euler_characteristic()
            << ", " << t.boundary_loops().size() << " boundary loop(s)" << (t.is_disk() ? " (a disk)" : "") << "\n";
  for (const auto& f : vr.findings) std::cout << "  " << (f.repaired ? "repairable: " : "note: ") << f.message << "\n";
  std::cout << "  area " << a.sum() << ", mean edge length " << edge_sum / std::max(1L, edges) << "\n";
  if (j.contains("labels")) {
    std::cout << "  labels: " << j["labels"]["used"] << " used of " << j["labels"]["table_entries"]
              << " in the table (" << labels_path << ")\n";
    for (const auto& r : j["labels"]["regions"])
      std::cout << "    " << r["id"] << "\t" << r["vertices"] << "\t" << r["name"].get<std::string>() << "\n";
  }
  return 0;
}

// ---- convert ----------------------------------------------------------------------------------------------------
enum class Kind { Surface, Labels, Values };

Kind kind_of(const std::string& path) {
  switch (io::detect_format(path)) {
    case io::Format::FreeSurferSurface: case io::Format::Obj: case io::Format::Ply: case io::Format::Off:
      return Kind::Surface;
    case io::Format::FreeSurferAnnot: return Kind::Labels;
    case io::Format::FreeSurferCurv: return Kind::Values;
    case io::Format::Gifti: {
      const io::GiftiContents g = io::read_gifti(path);
      if (g.mesh) return Kind::Surface;
      if (g.labels) return Kind::Labels;
      return Kind::Values;
    }
    case io::Format::Csv: return Kind::Values;
    default: throw IoError(path + ": cannot convert this kind of file");
  }
}

int cmd_convert(const std::string& in, const std::string& out, const std::string& labels_path, bool ascii) {
  guard_outputs({in, labels_path}, {out});
  const Kind k = kind_of(in);
  if (k == Kind::Surface) {
    io::SurfaceFile s = io::read_surface(in);
    io::SurfaceWriteOptions wo;
    wo.ply_binary = !ascii;
    if (!labels_path.empty()) {
      const Labels l = io::read_labels(labels_path, s.mesh.num_vertices());
      s.labels = l.ids;
      const auto c = label_colors(l);
      s.colors.resize(c.rows(), 4);
      s.colors.leftCols(3) = c;
      s.colors.col(3).setConstant(255);
    }
    io::write_surface(out, s, wo);
  } else if (k == Kind::Labels) {
    io::write_labels(out, io::read_labels(in));
  } else {
    io::write_values(out, io::read_values(in));
  }
  std::cout << "wrote " << out << "\n";
  return 0;
}

// ---- prepare ----------------------------------------------------------------------------------------------------
int cmd_prepare(const std::string& surf, const std::string& labels_path, std::vector<std::string> cut,
                const std::string& out, std::string labels_out, std::string report_out, int min_region_faces,
                bool no_split, bool as_json) {
  if (labels_out.empty())
    labels_out = strip_ext(out) + (io::base_name_lower(labels_path).ends_with(".gii") ? ".label.gii" : ".annot");
  if (report_out.empty()) report_out = strip_ext(out) + ".json";
  const std::string map_out = strip_ext(out) + ".vertex_map.csv";
  guard_outputs({surf, labels_path}, {out, labels_out, report_out, map_out});
  const auto t0 = std::chrono::steady_clock::now();
  const io::SurfaceFile s = io::read_surface(surf);
  const Labels labels = io::read_labels(labels_path, s.mesh.num_vertices());
  PrepareOptions opt;
  opt.cut = std::move(cut);
  opt.clean.min_region_faces = min_region_faces;
  opt.split_chords = !no_split;
  const PreparedSurface p = prepare_labeled_surface(s.mesh, labels, opt);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const LabeledSurface& ls = p.surface;
  Labels vl{vertex_labels_from_faces(ls.mesh, ls.face_labels), ls.table};
  io::SurfaceFile of;
  of.mesh = ls.mesh;
  io::write_surface(out, of);
  io::write_labels(labels_out, vl);
  io::CsvTable map{{"input_vertex_a", "input_vertex_b", "weight_a"}, {{}, {}, {}}};
  for (int v = 0; v < ls.mesh.num_vertices(); ++v) {
    map.columns[0].push_back(ls.origin(v, 0));
    map.columns[1].push_back(ls.origin(v, 1));
    map.columns[2].push_back(ls.origin_weight[v]);
  }
  io::write_file_atomic(map_out, io::serialize_csv(map));
  json j = p.report.to_json(ls.table);
  const Topology t(ls.mesh);
  j["output"] = {{"surface", out}, {"labels", labels_out}, {"vertex_map", map_out}, {"vertices", ls.mesh.num_vertices()},
                 {"faces", ls.mesh.num_faces()}, {"euler_characteristic", t.euler_characteristic()},
                 {"boundary_loops", t.boundary_loops().size()}};
  j["seconds"] = secs;
  write_json(report_out, j);
  if (as_json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "prepared " << surf << " in " << secs << " s: disk with " << ls.mesh.num_vertices() << " vertices, "
            << ls.mesh.num_faces() << " faces, " << p.report.regions << " regions\n";
  for (const auto& f : p.report.validation.findings) std::cout << "  input: " << f.message << "\n";
  for (const auto& f : p.report.findings) std::cout << "  " << f.message << "\n";
  std::cout << "wrote " << out << ", " << labels_out << ", " << map_out << ", " << report_out << "\n";
  return 0;
}

// ---- graph and map ----------------------------------------------------------------------------------------------
struct Loaded {
  io::SurfaceFile input;
  Labels labels;
  PreparedSurface prepared;
};

Loaded load_and_prepare(const std::string& surf, const std::string& labels_path, const std::vector<std::string>& cut) {
  Loaded l;
  l.input = io::read_surface(surf);
  l.labels = io::read_labels(labels_path, l.input.mesh.num_vertices());
  PrepareOptions opt;
  opt.cut = cut;
  l.prepared = prepare_labeled_surface(l.input.mesh, l.labels, opt);
  return l;
}


void print_stats(const std::string& what, const ConnectivityStats& s) {
  std::cout << what << ": " << s.regions << " regions, " << s.nodes << " nodes (" << s.boundary_nodes
            << " on the boundary), " << s.edges << " edges; "
            << (s.three_connected() ? "3-connected (good)" : "not 3-connected (bad)") << "\n";
  if (!s.three_connected())
    std::cout << "  bad regions: " << s.two_node_regions << " with 2 nodes, " << s.one_node_regions << " with 1 node, "
              << s.no_node_regions << " with none, " << s.regions_with_holes << " enclosing others\n";
}

int cmd_graph(const std::string& surf, const std::string& labels_path, const std::vector<std::string>& cut,
              const std::string& out, bool as_json) {
  guard_outputs({surf, labels_path}, {out});
  const Loaded l = load_and_prepare(surf, labels_path, cut);
  const LabeledSurface& s = l.prepared.surface;
  const Topology t(s.mesh);
  const AtlasGraph g = extract_atlas_graph(s.mesh, t, s.face_labels);
  json j = graph_to_json(g, s.mesh, s.table);
  json merges = json::array();
  ConstraintGraph cg;
  std::string constraint_error;
  try {
    cg = build_constraint_graph(s.mesh, t, s.face_labels, s.table);
    for (const auto& m : cg.merges)
      merges.push_back({{"region", s.table.name_of(m.label)}, {"mapped_inside", s.table.name_of(m.into)}, {"why", m.why}});
    j["constraint_graph"] = {{"statistics", stats_to_json(connectivity_stats(cg.graph))}, {"released", merges}};
  } catch (const TopologyError& e) {
    constraint_error = e.what();
    j["constraint_graph"] = {{"error", constraint_error}};
  }
  if (!out.empty()) write_json(out, j);
  if (as_json) {
    std::cout << j.dump(2) << "\n";
  } else {
    print_stats("atlas graph", connectivity_stats(g));
    for (const auto& r : g.regions)
      if (r.kind != RegionKind::Good)
        std::cout << "    " << s.table.name_of(r.label) << ": " << region_kind_name(r.kind) << "\n";
    if (constraint_error.empty()) {
      print_stats("constraint graph", connectivity_stats(cg.graph));
      for (const auto& m : cg.merges)
        std::cout << "  released: " << s.table.name_of(m.label) << " (" << m.why << ")\n";
    } else {
      std::cout << "constraint graph: " << constraint_error << "\n";
    }
    if (!out.empty()) std::cout << "wrote " << out << "\n";
  }
  if (!constraint_error.empty()) throw TopologyError(constraint_error);
  return 0;
}

json checks_json(const PlanarMap& m) {
  const MapChecks& c = m.checks;
  return {{"method", map_method_name(m.method)},
          {"flipped_faces", c.flipped},
          {"degenerate_faces", c.degenerate},
          {"max_edge_deviation", c.max_edge_deviation},
          {"crooked_edges", c.crooked_edges},
          {"nonconvex_regions", c.nonconvex_regions},
          {"mean_angle_distortion_rad", c.mean_angle_distortion},
          {"mean_log_area_distortion", c.mean_log_area_distortion},
          {"dirichlet_energy", c.dirichlet_energy},
          {"node_fallbacks", m.node_fallbacks},
          {"virtual_boundary_nodes", m.virtual_boundary_nodes},
          {"graph_unknowns", m.graph_unknowns},
          {"interior_unknowns", m.interior_unknowns},
          {"regions_solved", m.regions_solved},
          {"seconds", {{"graph", m.seconds_graph}, {"assembly", m.seconds_assembly}, {"solve", m.seconds_solve}}}};
}

MapMethod parse_method(const std::string& s) {
  if (s == "uniform") return MapMethod::Uniform;
  if (s == "intrinsic") return MapMethod::Intrinsic;
  if (s == "disk") return MapMethod::Disk;
  return MapMethod::Harmonic;
}

int cmd_map(const std::string& surf, const std::string& labels_path, const std::vector<std::string>& cut,
            const std::string& method_name, const std::string& out, const std::string& figure, bool compare_disk,
            bool as_json) {
  const std::string stem = strip_ext(out);
  const std::vector<std::string> outs = {out, stem + ".json", stem + ".graph.json", stem + ".png", stem + ".svg",
                                         stem + ".input_uv.csv", stem + ".annot", figure};
  guard_outputs({surf, labels_path}, outs);
  const MapMethod method = parse_method(method_name);
  const Loaded l = load_and_prepare(surf, labels_path, cut);
  SurfaceMap sm = map_labeled_surface(l.prepared.surface, method);
  const LabeledSurface& s = sm.surface;
  measure_distortion(s.mesh, sm.map.uv, sm.map.checks);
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
  io::write_surface(out, pf);
  const Labels vl{vertex_labels_from_faces(s.mesh, s.face_labels), s.table};
  io::write_labels(stem + ".annot", vl);
  // Per input vertex: its planar position (NaN where the vertex was cut away).
  {
    const int nin = l.input.mesh.num_vertices();
    io::CsvTable uvcsv{{"u", "v"}, {std::vector<double>(nin, std::nan("")), std::vector<double>(nin, std::nan(""))}};
    for (int v = 0; v < s.mesh.num_vertices(); ++v)
      if (s.origin_weight[v] == 1.0) {
        uvcsv.columns[0][s.origin(v, 0)] = sm.map.uv(v, 0);
        uvcsv.columns[1][s.origin(v, 0)] = sm.map.uv(v, 1);
      }
    io::write_file_atomic(stem + ".input_uv.csv", io::serialize_csv(uvcsv));
  }
  const bool constrained = method == MapMethod::Uniform || method == MapMethod::Intrinsic;
  json g = graph_to_json(sm.graph.graph, s.mesh, s.table);
  for (auto& n : g["nodes"]) {
    const int v = n["vertex"];
    n["uv"] = {sm.map.uv(v, 0), sm.map.uv(v, 1)};
  }
  write_json(stem + ".graph.json", g);
  json rep;
  rep["input"] = surf;
  rep["labels"] = labels_path;
  rep["prepare"] = l.prepared.report.to_json(s.table);
  rep["graph"] = {{"atlas", stats_to_json(sm.graph.original)}, {"constraint", stats_to_json(connectivity_stats(sm.graph.graph))}};
  json rel = json::array();
  for (const auto& m : sm.graph.merges)
    rel.push_back({{"region", s.table.name_of(m.label)}, {"mapped_inside", s.table.name_of(m.into)}, {"why", m.why}});
  rep["graph"]["released"] = rel;
  rep["extra_chords_split"] = sm.extra_chords_split;
  rep["map"] = checks_json(sm.map);
  if (with_base) rep["disk_map_baseline"] = checks_json(base);
  rep["seconds_map_total"] = sm.seconds_total;
  rep["ok"] = sm.map.checks.ok(constrained);
  write_json(stem + ".json", rep);
  MapPanel panel{&s.mesh, &sm.map.uv, &s.face_labels, &s.table, constrained ? &sm.graph.graph : nullptr,
                 std::string(map_method_name(method)) + " map"};
  FigureOptions fo;
  fo.title = fs::path(surf).filename().string() + " — " + map_method_name(method) + " map";
  render_map_figure(stem + ".png", {panel}, fo);
  render_map_figure(stem + ".svg", {panel}, fo);
  if (!figure.empty()) {
    // Fig. 3.1 / 4.1: 3D surface, disk map, uniform map, intrinsic map.
    const SurfaceMap uni = method == MapMethod::Uniform ? sm : map_labeled_surface(l.prepared.surface, MapMethod::Uniform);
    const SurfaceMap intr = method == MapMethod::Intrinsic ? sm : map_labeled_surface(l.prepared.surface, MapMethod::Intrinsic);
    const Topology tu(uni.surface.mesh), ti(intr.surface.mesh);
    const PlanarMap disk = disk_map(uni.surface.mesh, tu, MapMethod::Disk);
    std::vector<MapPanel> panels = {
        {&uni.surface.mesh, &disk.uv, &uni.surface.face_labels, &s.table, nullptr, "disk map (unconstrained)"},
        {&uni.surface.mesh, &uni.map.uv, &uni.surface.face_labels, &s.table, &uni.graph.graph, "uniform map"},
        {&intr.surface.mesh, &intr.map.uv, &intr.surface.face_labels, &s.table, &intr.graph.graph, "intrinsic map"}};
    FigureOptions ff;
    ff.title = fs::path(surf).filename().string() + ": surface, disk, uniform and intrinsic maps";
    ff.surface3d = &l.input.mesh;
    ff.labels3d = &l.labels;
    render_map_figure(figure, panels, ff);
  }
  if (as_json) std::cout << rep.dump(2) << "\n";
  else {
    const MapChecks& c = sm.map.checks;
    std::cout << map_method_name(method) << " map of " << surf << ": " << s.mesh.num_vertices() << " vertices, "
              << s.mesh.num_faces() << " faces, " << connectivity_stats(sm.graph.graph).regions << " regions, "
              << connectivity_stats(sm.graph.graph).nodes << " nodes\n"
              << "  flipped " << c.flipped << ", degenerate " << c.degenerate;
    if (constrained)
      std::cout << ", crooked edges " << c.crooked_edges << " (max deviation " << c.max_edge_deviation
                << "), non-convex regions " << c.nonconvex_regions << ", node fallbacks " << sm.map.node_fallbacks;
    std::cout << "\n  angle distortion " << c.mean_angle_distortion << " rad, log-area distortion "
              << c.mean_log_area_distortion;
    if (with_base)
      std::cout << " (unconstrained disk map: " << base.checks.mean_angle_distortion << " rad, "
                << base.checks.mean_log_area_distortion << ")";
    std::cout << "\n  mapped in " << sm.seconds_total << " s\n";
    std::cout << "wrote " << out << ", " << stem << ".{json,graph.json,png,svg,input_uv.csv,annot}"
              << (figure.empty() ? "" : ", " + figure) << "\n";
  }
  if (!sm.map.checks.ok(constrained)) {
    std::cerr << "gcmap: error: the " << map_method_name(method) << " map fails its checks (" << sm.map.checks.flipped
              << " flipped, " << sm.map.checks.degenerate << " degenerate faces, " << sm.map.checks.crooked_edges
              << " crooked edges, " << sm.map.checks.nonconvex_regions << " non-convex regions)\n";
    return 1;
  }
  return 0;
}

int cmd_compare(const std::string& sa, const std::string& la, const std::string& sb, const std::string& lb,
                const std::vector<std::string>& cut, const std::string& out, bool as_json) {
  guard_outputs({sa, la, sb, lb}, {out});
  const Loaded a = load_and_prepare(sa, la, cut), b = load_and_prepare(sb, lb, cut);
  const LabeledSurface &pa = a.prepared.surface, &pb = b.prepared.surface;
  const Topology ta(pa.mesh), tb(pb.mesh);
  const AtlasGraph ga = extract_atlas_graph(pa.mesh, ta, pa.face_labels), gb = extract_atlas_graph(pb.mesh, tb, pb.face_labels);
  const GraphComparison c = compare_graphs(ga, pa.table, gb, pb.table);
  json j = comparison_to_json(c, ga, gb, pa.table, pb.table);
  j["a"] = {{"surface", sa}, {"labels", la}};
  j["b"] = {{"surface", sb}, {"labels", lb}};
  if (!out.empty()) write_json(out, j);
  if (as_json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  auto pct = [](int m, size_t n) { return n ? 100.0 * m / n : 100.0; };
  std::cout << (c.consistent() ? "consistent" : "not consistent") << ": " << c.shared_labels.size() << " shared regions";
  if (!c.only_a.empty() || !c.only_b.empty())
    std::cout << " (" << c.only_a.size() << " only in A, " << c.only_b.size() << " only in B)";
  std::cout << "\n  nodes: A " << ga.nodes.size() << ", B " << gb.nodes.size() << ", matched " << c.matched_nodes() << " ("
            << pct(c.matched_nodes(), ga.nodes.size()) << "% of A)\n  edges: A " << ga.edges.size() << ", B "
            << gb.edges.size() << ", matched " << c.matched_edges() << " (" << pct(c.matched_edges(), ga.edges.size())
            << "% of A)\n  two-edged regions: A " << c.two_edged_a << ", B " << c.two_edged_b << "\n";
  for (const auto& e : j["edges"]["unmatched_a"])
    std::cout << "  unmatched in A: " << e["regions"][0].get<std::string>() << " | " << e["regions"][1].get<std::string>()
              << " (" << e["length"].get<double>() << ")\n";
  for (const auto& e : j["edges"]["unmatched_b"])
    std::cout << "  unmatched in B: " << e["regions"][0].get<std::string>() << " | " << e["regions"][1].get<std::string>()
              << " (" << e["length"].get<double>() << ")\n";
  if (!out.empty()) std::cout << "wrote " << out << "\n";
  return 0;
}

// gcmap refine: two or more labelled surfaces refined to one common graph (pairwise / Experiment II), each written
// as its prepared, refined mesh with per-vertex labels (PLY) plus one report.
int cmd_refine(const std::vector<std::string>& items, const std::vector<std::string>& cut, const std::string& out,
               bool as_json) {
  if (items.size() < 4 || items.size() % 2)
    throw InvalidInputError("refine: give surfaces and their labels in pairs, at least two surfaces (SURF LABELS SURF LABELS ...)");
  const size_t n = items.size() / 2;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw IoError(out + ": cannot create folder: " + ec.message());
  std::vector<std::string> outputs{out + "/report.json"};
  for (size_t i = 0; i < n; ++i) {
    outputs.push_back(out + "/refined-" + std::to_string(i) + ".ply");
    outputs.push_back(out + "/refined-" + std::to_string(i) + ".face_labels.csv");
  }
  guard_outputs(items, outputs);
  std::vector<LabeledSurface> set;
  for (size_t i = 0; i < n; ++i) set.push_back(load_and_prepare(items[2 * i], items[2 * i + 1], cut).prepared.surface);
  const SetRefineReport rep = refine_set(set);
  json j = {{"consistent", rep.consistent}, {"passes", rep.passes}, {"split_two_edged_regions", rep.split_regions},
            {"two_edged_left", rep.two_edged_left}, {"actions", rep.actions}, {"surfaces", json::array()}};
  for (size_t i = 0; i < n; ++i) {
    const LabeledSurface& s = set[i];
    const Topology t(s.mesh);
    const AtlasGraph g = extract_atlas_graph(s.mesh, t, s.face_labels);
    j["surfaces"].push_back({{"surface", items[2 * i]}, {"labels", items[2 * i + 1]}, {"contracted", rep.contracted[i]},
                             {"relabeled_area", rep.relabeled_area[i]}, {"graph", stats_to_json(connectivity_stats(g))},
                             {"output", outputs[1 + 2 * i]}, {"face_labels", outputs[2 + 2 * i]}});
    // The refined labels are per face (strips half a triangle wide): exact in the CSV; the PLY's per-vertex labels
    // are for viewing.
    io::SurfaceFile f{s.mesh, {}, {}, vertex_labels_from_faces(s.mesh, s.face_labels)};
    io::write_surface(outputs[1 + 2 * i], f);
    io::write_values(outputs[2 + 2 * i], s.face_labels.cast<double>(), "face_label");
  }
  write_json(out + "/report.json", j);
  if (as_json) std::cout << j.dump(2) << "\n";
  else {
    std::cout << (rep.consistent ? "one common graph" : "NOT consistent") << " for " << n << " surfaces after " << rep.passes
              << " pass(es)\n";
    for (size_t i = 0; i < n; ++i)
      std::cout << "  " << items[2 * i] << ": " << rep.contracted[i] << " contractions, relabelled area "
                << rep.relabeled_area[i] * 100 << "%, " << j["surfaces"][i]["graph"]["nodes"] << " nodes\n";
    std::cout << "wrote " << out << "/{report.json,refined-*.ply,refined-*.face_labels.csv}\n";
  }
  return rep.consistent ? 0 : 1;
}

json dice_json(const DiceResult& d, const LabelTable& t) {
  json per = json::object();
  for (const auto& [l, v] : d.per_region) per[t.name_of(l)] = v;
  return {{"overall", d.overall}, {"mean", d.mean}, {"per_region", per}};
}

// Writes the correspondence in input indexing: per source input vertex, the three corners of a target input face
// and barycentric weights. Prepared target faces lie inside their input face (face_origin), and so do the points in
// them, so the weights are exact there too (not snapped to the nearest original vertex).
void write_correspondence(const std::string& path, const Registration& r, int source_input_vertices,
                          const Mesh& target_input) {
  io::CsvTable t{{"target_v0", "target_v1", "target_v2", "w0", "w1", "w2"}, std::vector<std::vector<double>>(6)};
  for (auto& c : t.columns) c.assign(source_input_vertices, std::nan(""));
  const LabeledSurface &s = r.source.surface, &tg = r.target.surface;
  for (int v = 0; v < s.mesh.num_vertices(); ++v) {
    if (s.origin_weight[v] != 1.0) continue;
    const int in = s.origin(v, 0);
    const int f = r.correspondence.face[v], fo = tg.face_origin[f];
    const Eigen::Vector3d p = r.deformed.row(v).transpose();
    const Eigen::Vector3d A = target_input.V.row(target_input.F(fo, 0)), B = target_input.V.row(target_input.F(fo, 1)),
                          C = target_input.V.row(target_input.F(fo, 2));
    const Eigen::Vector3d e0 = B - A, e1 = C - A, d = p - A;
    const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1), det = d00 * d11 - d01 * d01;
    Eigen::Vector3d w(1, 0, 0);
    if (det > 0) {
      const double wb = (d11 * e0.dot(d) - d01 * e1.dot(d)) / det, wc = (d00 * e1.dot(d) - d01 * e0.dot(d)) / det;
      w = Eigen::Vector3d(1 - wb - wc, wb, wc).cwiseMax(0.0);
      w /= w.sum();
    }
    for (int k = 0; k < 3; ++k) {
      t.columns[k][in] = target_input.F(fo, k);
      t.columns[3 + k][in] = w[k];
    }
  }
  io::write_file_atomic(path, io::serialize_csv(t));
}

// Up to n entries of a JSON string array, joined, with the count of the rest.
std::string list_some(const json& a, size_t n) {
  std::string out;
  for (size_t i = 0; i < a.size() && i < n; ++i) out += (i ? ", " : "") + a[i].get<std::string>();
  if (a.size() > n) out += " and " + std::to_string(a.size() - n) + " more";
  return out;
}

struct RegisterExtras {
  std::string score_src, score_tgt;    // held-out parcellations
  std::string sphere_src, sphere_tgt;  // ?h.sphere.reg of both: FreeSurfer's correspondence as a baseline
  std::string truth;                   // truth.csv of a generated subject registered onto its base
  bool baselines = false;              // also register with the other methods and compare
  int relax_range = 2;                 // rings over which relaxation ramps up (1..3); 0: no relaxation
};

int cmd_register(const std::string& src, const std::string& ls, const std::string& tgt, const std::string& lt,
                 const std::vector<std::string>& cut, const std::string& method, const RegisterExtras& x,
                 const std::string& out, bool as_json) {
  const std::string& score_src = x.score_src;
  const std::string& score_tgt = x.score_tgt;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw IoError(out + ": cannot create folder: " + ec.message());
  guard_outputs({src, ls, tgt, lt, score_src, score_tgt, x.sphere_src, x.sphere_tgt, x.truth},
                {out + "/correspondence.csv", out + "/deformed.ply", out + "/transferred.annot", out + "/report.json",
                 out + "/registration.png", out + "/carried.png"});
  // The two surfaces are read and prepared at the same time (two cores).
  auto pending = std::async(std::launch::async, [&] { return load_and_prepare(tgt, lt, cut); });
  Loaded a = load_and_prepare(src, ls, cut), b = pending.get();
  json refine_json;
  std::vector<char> virtual_vertices;  // source vertices touched by refinement: where relaxation applies
  {
    // Refine the pair when their graphs differ (flips, boundary contacts) or have two-edged regions (Case 2).
    const GraphComparison c = compare_surfaces(a.prepared.surface, b.prepared.surface);
    if ((!c.consistent() || c.two_edged_a + c.two_edged_b > 0) && method != "disk") {
      const RefineReport rr = refine_pair(a.prepared.surface, b.prepared.surface);
      virtual_vertices = gcmap::virtual_vertices(a.prepared.surface.mesh, rr.virtual_faces_a);
      refine_json = {{"rounds", rr.rounds}, {"contracted_source", rr.contracted_a}, {"contracted_target", rr.contracted_b},
                     {"relabeled_area_source", rr.relabeled_area_a}, {"relabeled_area_target", rr.relabeled_area_b},
                     {"split_two_edged_regions", rr.split_regions}, {"two_edged_left", rr.two_edged_left},
                     {"consistent", rr.consistent}, {"actions", rr.actions}, {"unmatched", rr.unmatched}};
    }
  }
  RegistrationOptions o;
  o.method = method == "uniform" ? RegistrationMethod::Uniform : method == "disk" ? RegistrationMethod::Disk
                                                                                  : RegistrationMethod::Intrinsic;
  if (!refine_json.is_null() && !refine_json["consistent"].get<bool>())
    throw TopologyError("the atlas graphs of " + src + " (A) and " + tgt + " (B) cannot be made consistent (" +
                        std::to_string(refine_json["contracted_source"].get<int>() + refine_json["contracted_target"].get<int>()) +
                        " contractions tried): " + list_some(refine_json["unmatched"], 6) + " (see 'gcmap compare')");
  // Relaxation of the virtual curves (§4.4.4) where refinement relabelled; the result without it comes along.
  RegistrationOptions relaxed = o;
  if (x.relax_range > 0) relaxed.virtual_vertices = virtual_vertices;
  relaxed.relax_range = std::max(1, x.relax_range);
  relaxed.keep_unrelaxed = true;
  const Registration r = register_surfaces(a.prepared.surface, b.prepared.surface, relaxed);
  const std::optional<RegistrationStage>& unrelaxed = r.unrelaxed;
  const LabeledSurface& s = r.source.surface;
  write_correspondence(out + "/correspondence.csv", r, a.input.mesh.num_vertices(), b.input.mesh);
  io::write_surface(out + "/deformed.ply", Mesh{r.deformed, s.mesh.F});
  // Target labels on the source's input vertices (cut-away vertices unlabelled).
  {
    const Eigen::VectorXi tvl = vertex_labels_from_faces(r.target.surface.mesh, r.target.surface.face_labels);
    const Eigen::VectorXi vl = transfer_labels(r, tvl);
    Labels tl{Eigen::VectorXi::Constant(a.input.mesh.num_vertices(), kUnlabeled), r.target.surface.table};
    for (int v = 0; v < s.mesh.num_vertices(); ++v)
      if (s.origin_weight[v] == 1.0) tl.ids[s.origin(v, 0)] = vl[v];
    io::write_labels(out + "/transferred.annot", tl);
  }
  // Every correspondence below is scored the same way, on the same source faces: Dice on the original constraint
  // labels, held-out Dice, and the distance to the truth. A correspondence is given as "target input vertex per
  // source vertex" (for Dice) and "3D point per source vertex" (for the truth).
  std::optional<Labels> held_src, held_tgt;
  if (!score_src.empty() && !score_tgt.empty()) {
    held_src = io::read_labels(score_src, a.input.mesh.num_vertices());
    held_tgt = io::read_labels(score_tgt, b.input.mesh.num_vertices());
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
          if (s.origin_weight[v] != 1.0 || (near && (v >= static_cast<int>(virtual_vertices.size()) || !virtual_vertices[v])))
            continue;
          const int i = s.origin(v, 0);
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
    for (RegistrationMethod m : {RegistrationMethod::Disk, RegistrationMethod::Uniform, RegistrationMethod::Intrinsic}) {
      if (m == o.method) continue;
      RegistrationOptions bo = o;
      bo.method = m;
      bo.virtual_vertices.clear();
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
    row("sphere.reg", rep["sphere_reg_baseline"]);
  }
  rep["comparison"] = comparison;
  {
    // §6.5.3: squared difference of Gaussian curvature between each source vertex and its image on the target.
    const Eigen::VectorXd gs = gaussian_curvature(s.mesh, Topology(s.mesh));
    const Eigen::VectorXd gt = gaussian_curvature(r.target.surface.mesh, Topology(r.target.surface.mesh));
    rep["curvature_accuracy"] = curvature_accuracy(gs, transfer_values(r, gt).col(0));
  }
  write_json(out + "/report.json", rep);
  // Picture: the source carried into the target domain next to the target's own map.
  {
    MapPanel ps{&s.mesh, &r.h, &s.face_labels, &s.table, nullptr, "source in the target domain (h)"};
    MapPanel pt{&r.target.surface.mesh, &r.target.map.uv, &r.target.surface.face_labels, &r.target.surface.table,
                &r.target.graph.graph, "target map"};
    FigureOptions fo;
    fo.title = fs::path(src).filename().string() + " -> " + fs::path(tgt).filename().string() + " (" +
               registration_method_name(o.method) + ")";
    render_map_figure(out + "/registration.png", {ps, pt}, fo);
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
    render_surfaces_png(out + "/carried.png", {{&s.mesh, &checker, "source"}, {&deformed, &checker, "source on the target"},
                                               {&r.target.surface.mesh, &target_colors, "target"}}, ro);
  }
  if (as_json) std::cout << rep.dump(2) << "\n";
  else {
    std::cout << registration_method_name(o.method) << " registration of " << src << " onto " << tgt << " in " << r.seconds
              << " s; flipped faces of h: " << r.h_checks.flipped << "\n";
    if (rep.contains("refinement"))
      std::cout << "  refinement: " << rep["refinement"]["contracted_source"] << " + " << rep["refinement"]["contracted_target"]
                << " contractions, relabelled area " << rep["refinement"]["relabeled_area_source"].get<double>() * 100
                << "% / " << rep["refinement"]["relabeled_area_target"].get<double>() * 100 << "%\n";
    std::printf("  %-28s %8s %9s %11s %10s\n", "method", "Dice", "held-out", "truth mean", "truth max");
    for (const json& e : comparison) {
      auto num = [&](const char* k, int width, int digits) {
        char buf[32];
        if (e.contains(k)) std::snprintf(buf, sizeof buf, "%*.*f", width, digits, e[k].get<double>());
        else std::snprintf(buf, sizeof buf, "%*s", width, "-");
        return std::string(buf);
      };
      std::printf("  %-28s %s %s %s %s\n", e["method"].get<std::string>().c_str(), num("dice", 8, 4).c_str(),
                  num("held_out_dice", 9, 4).c_str(), num("truth_error_mean", 11, 3).c_str(),
                  num("truth_error_max", 10, 3).c_str());
    }
    std::cout << "wrote " << out << "/{correspondence.csv,deformed.ply,transferred.annot,report.json,registration.png,carried.png}\n";
  }
  if (r.h_checks.flipped > 0 && o.method != RegistrationMethod::Disk) {
    std::cerr << "gcmap: error: the registration folds " << r.h_checks.flipped << " source faces\n";
    return 1;
  }
  return 0;
}

int cmd_transfer(const std::string& corr, const std::string& data, const std::string& out, bool labels_mode) {
  guard_outputs({corr, data}, {out});
  const io::CsvTable c = io::parse_csv(io::read_file_bytes(corr), corr);
  if (c.columns.size() != 6) throw IoError(corr + ": expected 6 columns (target_v0..2, w0..2)");
  const size_t n = c.columns[0].size();
  auto kind = kind_of(data);
  if (labels_mode || kind == Kind::Labels) {
    const Labels l = io::read_labels(data);
    Labels o{Eigen::VectorXi::Constant(static_cast<int>(n), kUnlabeled), l.table};
    for (size_t v = 0; v < n; ++v) {
      if (std::isnan(c.columns[0][v])) continue;
      int k = 0;
      for (int j = 1; j < 3; ++j)
        if (c.columns[3 + j][v] > c.columns[3 + k][v]) k = j;
      const long t = static_cast<long>(c.columns[k][v]);
      if (t < 0 || t >= l.ids.size()) throw IoError(corr + ": row " + std::to_string(v + 1) + " names target vertex " +
                                                     std::to_string(t) + ", but " + data + " has " + std::to_string(l.ids.size()));
      o.ids[static_cast<int>(v)] = l.ids[t];
    }
    io::write_labels(out, o);
  } else {
    const Eigen::VectorXd x = io::read_values(data);
    Eigen::VectorXd o = Eigen::VectorXd::Constant(static_cast<int>(n), std::nan(""));
    for (size_t v = 0; v < n; ++v) {
      if (std::isnan(c.columns[0][v])) continue;
      double s = 0;
      for (int k = 0; k < 3; ++k) {
        const long t = static_cast<long>(c.columns[k][v]);
        if (t < 0 || t >= x.size()) throw IoError(corr + ": row " + std::to_string(v + 1) + " names target vertex " +
                                                   std::to_string(t) + ", but " + data + " has " + std::to_string(x.size()));
        s += c.columns[3 + k][v] * x[t];
      }
      o[static_cast<int>(v)] = s;
    }
    io::write_values(out, o);
  }
  std::cout << "wrote " << out << "\n";
  return 0;
}

// ---- synth ------------------------------------------------------------------------------------------------------
int cmd_synth(const std::string& out, SynthOptions base, int subjects, SubjectOptions so, int cohort, double effect,
              const std::string& render, const std::string& format_name) {
  const SynthFormat format = format_name == "gifti" ? SynthFormat::Gifti : format_name == "ply" ? SynthFormat::Ply
                                                                                                  : SynthFormat::FreeSurfer;
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw IoError(out + ": cannot create folder: " + ec.message());
  const SynthSurface b = synth_hemisphere(base);
  const std::string base_dir = out + "/base";
  const auto written = write_synth_subject(base_dir, b, nullptr, format);
  json manifest;
  manifest["base"] = {{"dir", base_dir}, {"surface", written[0]}, {"labels", written[1]}, {"vertices", b.mesh.num_vertices()}, {"faces", b.mesh.num_faces()},
                      {"regions", base.regions}, {"seed", base.seed}};
  const int n = cohort > 0 ? cohort : subjects;
  CohortOptions co;
  co.subjects = n;
  co.effect = effect;
  std::string cohort_csv = "subject,group,surface,labels,thickness,flips_measured\n";
  json subj = json::array();
  for (int i = 0; i < n; ++i) {
    SubjectOptions o = so;
    o.seed = so.seed + 1000 * static_cast<std::uint64_t>(i + 1);
    const SynthSubject s = synth_subject(base, o);
    char name[32];
    std::snprintf(name, sizeof name, "sub-%03d", i + 1);
    const std::string dir = out + "/" + name;
    const auto files = write_synth_subject(dir, s.surface, &s, format);
    json e = {{"name", name}, {"dir", dir}, {"vertices", s.surface.mesh.num_vertices()},
              {"flips_requested", s.flips_requested}, {"flips_measured", s.flips_measured}};
    if (cohort > 0) {
      const int group = i < n / 2 ? 0 : 1;
      const Eigen::VectorXd th = synth_thickness(base, s, group, co, o.seed);
      const std::string thickness = dir + (format == SynthFormat::Gifti ? "/surf/lh.thickness.shape.gii"
                                           : format == SynthFormat::Ply ? "/surf/lh.thickness.csv"
                                                                        : "/surf/lh.thickness");
      io::write_values(thickness, th, "thickness");
      e["group"] = group;
      cohort_csv += std::string(name) + "," + std::to_string(group) + "," + files[0] + "," + files[1] + "," + thickness + "," +
                    std::to_string(s.flips_measured) + "\n";
    }
    subj.push_back(e);
  }
  manifest["subjects"] = subj;
  if (cohort > 0) {
    io::write_file_atomic(out + "/cohort.csv", cohort_csv);
    json eff = json::array();
    for (int r : co.effect_regions) eff.push_back({{"id", r}, {"name", b.labels.table.name_of(r)}});
    manifest["cohort"] = {{"groups", {{"0", "control"}, {"1", "patient"}}}, {"effect_mm", effect}, {"effect_regions", eff}};
  }
  if (!render.empty()) {
    RenderOptions ro;
    ro.title = "gcmap synthetic hemisphere: " + std::to_string(b.mesh.num_vertices()) + " vertices, " +
               std::to_string(base.regions) + " regions";
    render_surface_png(render, b.mesh, label_colors(b.labels), ro);
  }
  manifest["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_json(out + "/synth.json", manifest);
  std::cout << "wrote base hemisphere (" << b.mesh.num_vertices() << " vertices) to " << base_dir;
  if (n) std::cout << " and " << n << " subjects";
  std::cout << " in " << out << " (" << manifest["seconds"].get<double>() << " s)\n";
  return 0;
}

// ---- render -----------------------------------------------------------------------------------------------------
int cmd_render(const std::string& surf, const std::string& labels_path, const std::string& out, const std::string& title,
               const std::string& hemi) {
  guard_outputs({surf, labels_path}, {out});
  const io::SurfaceFile s = io::read_surface(surf);
  Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> colors;
  if (!labels_path.empty()) {
    colors = label_colors(io::read_labels(labels_path, s.mesh.num_vertices()));
  } else if (s.colors.rows() == s.mesh.num_vertices()) {
    colors = s.colors.leftCols(3);
  } else {
    colors.setConstant(s.mesh.num_vertices(), 3, 200);
  }
  RenderOptions ro;
  ro.title = title.empty() ? fs::path(surf).filename().string() : title;
  if (hemi == "rh") ro.views = {Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(1, 0, 0)};
  else if (hemi == "none") ro.views = {Eigen::Vector3d(0, 0, -1)}, ro.view_titles = {"top"}, ro.up = Eigen::Vector3d::UnitY();
  render_surface_png(out, s.mesh, colors, ro);
  std::cout << "wrote " << out << "\n";
  return 0;
}

// ---- dump -------------------------------------------------------------------------------------------------------
int cmd_dump(const std::string& file, const std::string& out) {
  json j;
  const Kind k = kind_of(file);
  if (k == Kind::Surface) {
    const io::SurfaceFile s = io::read_surface(file);
    j["kind"] = "surface";
    json v = json::array(), f = json::array();
    for (int i = 0; i < s.mesh.num_vertices(); ++i) v.push_back({s.mesh.V(i, 0), s.mesh.V(i, 1), s.mesh.V(i, 2)});
    for (int i = 0; i < s.mesh.num_faces(); ++i) f.push_back({s.mesh.F(i, 0), s.mesh.F(i, 1), s.mesh.F(i, 2)});
    j["vertices"] = v;
    j["faces"] = f;
  } else if (k == Kind::Labels) {
    const Labels l = io::read_labels(file);
    j["kind"] = "labels";
    j["ids"] = std::vector<int>(l.ids.data(), l.ids.data() + l.ids.size());
    json t = json::array();
    for (const auto& e : l.table.entries) t.push_back({{"id", e.id}, {"name", e.name}, {"rgba", {e.r, e.g, e.b, e.a}}});
    j["table"] = t;
  } else {
    const Eigen::VectorXd v = io::read_values(file);
    j["kind"] = "values";
    j["values"] = std::vector<double>(v.data(), v.data() + v.size());
  }
  if (out.empty() || out == "-") std::cout << j.dump() << "\n";
  else write_json(out, j);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  gcmap::io::clean_temporaries_on_signals();  // hidden temporaries are removed on SIGINT/SIGTERM/SIGHUP/SIGXFSZ
  CLI::App app{"gcmap: graph-constrained surface mapping (read, prepare, synthesise, convert, render)"};
  app.require_subcommand(1);
  app.footer("Run 'gcmap COMMAND --help' for the options and an example of each command.");

  std::string file, labels, out, labels_out, report_out, title, hemi = "lh", render;
  std::vector<std::string> cut;
  bool as_json = false, ascii = false, no_split = false;
  int min_region_faces = 1;

  auto* info = app.add_subcommand("info", "Topology, quality and label summary of a surface");
  info->add_option("FILE", file, "surface file")->required();
  info->add_option("--labels", labels, "per-vertex labels (.annot, .label.gii, .csv)");
  info->add_flag("--json", as_json, "print JSON");
  info->footer("Example: gcmap info lh.white --labels lh.aparc.annot");

  std::string conv_in;
  auto* convert = app.add_subcommand("convert", "Convert a surface, label or per-vertex data file");
  convert->add_option("IN", conv_in, "input file")->required();
  convert->add_option("OUT", out, "output file; the format follows the extension")->required();
  convert->add_option("--labels", labels, "labels to embed in a PLY (property 'label' and colours) or VTK output");
  convert->add_flag("--ascii", ascii, "write ASCII PLY");
  convert->footer("Example: gcmap convert lh.white lh.white.ply --labels lh.aparc.annot");

  auto* prepare = app.add_subcommand("prepare", "Cut a labelled surface to a disk and clean its regions");
  prepare->add_option("SURF", file, "surface")->required();
  prepare->add_option("--labels", labels, "per-vertex labels")->required();
  prepare->add_option("--cut", cut, "medial-wall labels to cut away, by name or id (default: unknown, "
                                    "corpuscallosum, Medial_wall, medialwall, ???, ...)")->delimiter(',');
  prepare->add_option("-o,--output", out, "prepared disk surface (format by extension)")->required();
  prepare->add_option("--labels-out", labels_out, "labels of the prepared disk (default: OUT.annot)");
  prepare->add_option("--report", report_out, "JSON report (default: OUT.json)");
  prepare->add_option("--min-region-faces", min_region_faces, "merge regions with fewer faces")->check(CLI::PositiveNumber);
  prepare->add_flag("--no-split-chords", no_split, "do not split edges joining two vertices of one graph chain");
  prepare->add_flag("--json", as_json, "print the report as JSON");
  prepare->footer("Example: gcmap prepare lh.white --labels lh.aparc.annot -o lh.disk.obj");

  SynthOptions so;
  SubjectOptions subj;
  int subjects = 0, cohort = 0;
  double effect = 0.4;
  auto* synth = app.add_subcommand("synth", "Generate synthetic hemispheres, subjects with ground truth, and cohorts");
  synth->add_option("-o,--output", out, "output folder")->required();
  synth->add_option("--vertices", so.vertices, "vertices of the base (1k .. 1M+)")->check(CLI::Range(8, 20000000));
  synth->add_option("--regions", so.regions, "number of parcels")->check(CLI::Range(2, 2000));
  synth->add_option("--seed", so.seed, "random seed of the base");
  synth->add_option("--fold-depth", so.fold_depth, "folding depth relative to the radius");
  synth->add_option("--subjects", subjects, "number of subjects made from the base");
  synth->add_option("--subject-vertices", subj.vertices, "vertices of each subject (default: as the base)");
  synth->add_option("--warp", subj.warp, "amplitude of the smooth warp");
  synth->add_option("--flips", subj.flips, "requested atlas-graph flips per subject");
  synth->add_option("--seed-jitter", subj.seed_jitter, "random jitter of the parcel seeds (radians)");
  synth->add_option("--sphere-reg-error", subj.sphere_reg_error, "error of the written lh.sphere.reg (radians)");
  synth->add_option("--cohort", cohort, "write a cohort of N subjects in two groups with lh.thickness");
  synth->add_option("--effect", effect, "thickness effect (mm) in the patient group");
  synth->add_option("--render", render, "also write a PNG preview of the base");
  std::string synth_format = "freesurfer";
  synth->add_option("--format", synth_format, "freesurfer (lh.white + lh.aparc.annot), gifti (.surf.gii + .label.gii) or ply")
      ->check(CLI::IsMember({"freesurfer", "gifti", "ply"}));
  synth->footer("Example: gcmap synth -o synth --vertices 150000 --subjects 2 --flips 3");

  auto* rend = app.add_subcommand("render", "3D preview picture of a labelled surface (PNG)");
  rend->add_option("SURF", file, "surface")->required();
  rend->add_option("--labels", labels, "per-vertex labels (atlas colours)");
  rend->add_option("-o,--output", out, "PNG file")->required();
  rend->add_option("--title", title, "title");
  rend->add_option("--hemi", hemi, "lh, rh (lateral/medial views) or none (one view from above)")
      ->check(CLI::IsMember({"lh", "rh", "none"}));
  rend->footer("Example: gcmap render lh.pial --labels lh.aparc.annot -o lh.png");

  auto* graph = app.add_subcommand("graph", "Atlas graph of a labelled surface and its 3-connectivity test");
  graph->add_option("SURF", file, "surface")->required();
  graph->add_option("--labels", labels, "per-vertex labels")->required();
  graph->add_option("--cut", cut, "medial-wall labels (as for prepare)")->delimiter(',');
  graph->add_option("-o,--output", out, "graph JSON (nodes, edges, regions, statistics)");
  graph->add_flag("--json", as_json, "print the JSON");
  graph->footer("Example: gcmap graph lh.white --labels lh.aparc.annot -o lh.graph.json");

  std::string method = "intrinsic", figure;
  auto* mapc = app.add_subcommand("map", "Map a labelled surface onto the unit disk with its graph straightened");
  mapc->add_option("SURF", file, "surface")->required();
  mapc->add_option("--labels", labels, "per-vertex labels")->required();
  mapc->add_option("--cut", cut, "medial-wall labels (as for prepare)")->delimiter(',');
  mapc->add_option("--method", method, "uniform | intrinsic | disk | harmonic")
      ->check(CLI::IsMember({"uniform", "intrinsic", "disk", "harmonic"}));
  mapc->add_option("-o,--output", out, "planar mesh (any surface format; OBJ also carries texture coordinates)")->required();
  mapc->add_option("--figure", figure, "also write the side-by-side figure (3D, disk, uniform, intrinsic): .png/.svg/.pdf");
  bool compare_disk = false;
  mapc->add_flag("--compare-disk", compare_disk, "also compute the unconstrained disk map and report its distortion");
  mapc->add_flag("--json", as_json, "print the report as JSON");
  mapc->footer("Example: gcmap map lh.white --labels lh.aparc.annot --method intrinsic -o lh.map.obj --figure lh.fig.png");

  std::string surf_b, labels_b;
  auto* compare = app.add_subcommand("compare", "Graph consistency of two labelled surfaces (node and edge matching)");
  compare->add_option("A", file, "first surface")->required();
  compare->add_option("B", surf_b, "second surface")->required();
  compare->add_option("--labels-a", labels, "labels of A")->required();
  compare->add_option("--labels-b", labels_b, "labels of B")->required();
  compare->add_option("--cut", cut, "medial-wall labels (as for prepare)")->delimiter(',');
  compare->add_option("-o,--output", out, "JSON report");
  compare->add_flag("--json", as_json, "print the JSON");
  compare->footer("Example: gcmap compare lh.white fsLR-32k.L.surf.gii --labels-a lh.aparc.annot --labels-b aparc.label.gii");

  std::vector<std::string> refine_items;
  auto* refine = app.add_subcommand("refine", "Refine two or more labelled surfaces to one common atlas graph");
  refine->add_option("ITEMS", refine_items, "SURF LABELS SURF LABELS [...]: each surface followed by its labels")->required();
  refine->add_option("--cut", cut, "medial-wall labels (as for prepare)")->delimiter(',');
  refine->add_option("-o,--output", out, "output folder")->required();
  refine->add_flag("--json", as_json, "print the report as JSON");
  refine->footer("Example: gcmap refine base/lh.white base/lh.aparc.annot sub1/lh.white sub1/lh.aparc.annot -o common");

  std::string score_src, score_tgt, reg_method = "intrinsic";
  auto* reg = app.add_subcommand("register", "Register a source surface onto a target through their atlas graphs");
  reg->add_option("SRC", file, "source surface")->required();
  reg->add_option("TGT", surf_b, "target surface")->required();
  reg->add_option("--labels-src", labels, "constraint labels of the source")->required();
  reg->add_option("--labels-tgt", labels_b, "constraint labels of the target")->required();
  reg->add_option("--method", reg_method, "intrinsic | uniform | disk")->check(CLI::IsMember({"intrinsic", "uniform", "disk"}));
  reg->add_option("--score-src", score_src, "held-out parcellation of the source (scored, not a constraint)");
  reg->add_option("--score-tgt", score_tgt, "held-out parcellation of the target");
  RegisterExtras rx;
  reg->add_option("--sphere-src", rx.sphere_src, "?h.sphere.reg of the source: FreeSurfer's correspondence as a baseline");
  reg->add_option("--sphere-tgt", rx.sphere_tgt, "?h.sphere.reg of the target");
  reg->add_option("--truth", rx.truth, "truth.csv of a generated subject registered onto its base: distance errors");
  reg->add_flag("--baselines", rx.baselines, "also register with the other methods (disk, uniform, intrinsic) and compare");
  reg->add_option("--relax-range", rx.relax_range, "rings over which relaxation of virtual curves ramps up (1-3; 0: off)")
      ->check(CLI::Range(0, 3));
  reg->add_option("--cut", cut, "medial-wall labels (as for prepare)")->delimiter(',');
  reg->add_option("-o,--output", out, "output folder")->required();
  reg->add_flag("--json", as_json, "print the report as JSON");
  reg->footer("Example: gcmap register lh.white fsLR-32k.L.surf.gii --labels-src lh.aparc.annot "
              "--labels-tgt aparc.label.gii -o reg");

  std::string corr;
  bool as_labels = false;
  auto* transfer = app.add_subcommand("transfer", "Move per-vertex target data to the source through a correspondence");
  transfer->add_option("CORRESPONDENCE", corr, "correspondence.csv written by 'gcmap register'")->required();
  transfer->add_option("DATA", surf_b, "per-vertex data of the target (labels or values, any supported format)")->required();
  transfer->add_option("-o,--output", out, "output file (per source vertex)")->required();
  transfer->add_flag("--labels", as_labels, "treat DATA as labels (nearest vertex) even if stored as values");
  transfer->footer("Example: gcmap transfer reg/correspondence.csv fsLR.thickness.shape.gii -o lh.thickness.csv");

  auto* dump = app.add_subcommand("dump", "Print a file's arrays as JSON (for scripts and tests)");
  dump->add_option("FILE", file, "surface, label or per-vertex data file")->required();
  dump->add_option("-o,--output", out, "JSON file (default: standard output)");
  dump->footer("Example: gcmap dump lh.thickness -o thickness.json");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    if (*info) return cmd_info(file, labels, as_json);
    if (*convert) return cmd_convert(conv_in, out, labels, ascii);
    if (*prepare) return cmd_prepare(file, labels, cut, out, labels_out, report_out, min_region_faces, no_split, as_json);
    if (*synth) return cmd_synth(out, so, subjects, subj, cohort, effect, render, synth_format);
    if (*rend) return cmd_render(file, labels, out, title, hemi);
    if (*dump) return cmd_dump(file, out);
    if (*graph) return cmd_graph(file, labels, cut, out, as_json);
    if (*compare) return cmd_compare(file, labels, surf_b, labels_b, cut, out, as_json);
    if (*refine) return cmd_refine(refine_items, cut, out, as_json);
    if (*reg) {
      rx.score_src = score_src;
      rx.score_tgt = score_tgt;
      return cmd_register(file, labels, surf_b, labels_b, cut, reg_method, rx, out, as_json);
    }
    if (*transfer) return cmd_transfer(corr, surf_b, out, as_labels);
    if (*mapc) return cmd_map(file, labels, cut, method, out, figure, compare_disk, as_json);
  } catch (const gcmap::Error& e) {
    std::cerr << "gcmap: error: " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "gcmap: error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "gcmap: error: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
