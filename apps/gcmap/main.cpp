// gcmap command line: a thin layer over the library. Errors become one line on stderr and exit code 1;
// usage errors exit with 2.
#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/io/bytes.hpp"
#include "gcmap/io/gifti.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/mesh/validate.hpp"
#include "gcmap/prepare/face_labels.hpp"
#include "gcmap/prepare/prepare.hpp"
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

json findings_json(const std::vector<Finding>& fs) {
  json a = json::array();
  for (const auto& f : fs) a.push_back({{"kind", f.kind}, {"count", f.count}, {"repaired", f.repaired}, {"message", f.message}});
  return a;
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
  j["validation"] = findings_json(vr.findings);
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

// ---- synth ------------------------------------------------------------------------------------------------------
int cmd_synth(const std::string& out, SynthOptions base, int subjects, SubjectOptions so, int cohort, double effect,
              const std::string& render) {
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw IoError(out + ": cannot create folder: " + ec.message());
  const SynthSurface b = synth_hemisphere(base);
  const std::string base_dir = out + "/base";
  auto written = write_synth_subject(base_dir, b, nullptr);
  json manifest;
  manifest["base"] = {{"dir", base_dir}, {"vertices", b.mesh.num_vertices()}, {"faces", b.mesh.num_faces()},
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
    write_synth_subject(dir, s.surface, &s);
    json e = {{"name", name}, {"dir", dir}, {"vertices", s.surface.mesh.num_vertices()},
              {"flips_requested", s.flips_requested}, {"flips_measured", s.flips_measured}};
    if (cohort > 0) {
      const int group = i < n / 2 ? 0 : 1;
      const Eigen::VectorXd th = synth_thickness(base, s, group, co, o.seed);
      io::write_values(dir + "/surf/lh.thickness", th);
      e["group"] = group;
      cohort_csv += std::string(name) + "," + std::to_string(group) + "," + dir + "/surf/lh.white," + dir +
                    "/label/lh.aparc.annot," + dir + "/surf/lh.thickness," + std::to_string(s.flips_measured) + "\n";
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
  synth->footer("Example: gcmap synth -o synth --vertices 150000 --subjects 2 --flips 3");

  auto* rend = app.add_subcommand("render", "3D preview picture of a labelled surface (PNG)");
  rend->add_option("SURF", file, "surface")->required();
  rend->add_option("--labels", labels, "per-vertex labels (atlas colours)");
  rend->add_option("-o,--output", out, "PNG file")->required();
  rend->add_option("--title", title, "title");
  rend->add_option("--hemi", hemi, "lh, rh (lateral/medial views) or none (one view from above)")
      ->check(CLI::IsMember({"lh", "rh", "none"}));
  rend->footer("Example: gcmap render lh.pial --labels lh.aparc.annot -o lh.png");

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
    if (*synth) return cmd_synth(out, so, subjects, subj, cohort, effect, render);
    if (*rend) return cmd_render(file, labels, out, title, hemi);
    if (*dump) return cmd_dump(file, out);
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
