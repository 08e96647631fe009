// gcmap prepare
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
#include "gcmap/mesh/validate.hpp"
#include "gcmap/prepare/face_labels.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

int cmd_prepare(const std::string& surf, const std::string& labels_path, std::vector<std::string> cut,
                const std::string& out, std::string labels_out, std::string report_out, int min_region_faces,
                bool no_split, bool as_json) {
  if (labels_out.empty())
    labels_out = io::strip_surface_extension(out) +
                 (io::base_name_lower(labels_path).ends_with(".gii") ? ".label.gii" : ".annot");
  if (report_out.empty()) report_out = io::strip_surface_extension(out) + ".json";
  const std::string map_out = io::strip_surface_extension(out) + ".vertex_map.csv";
  guard_outputs({surf, labels_path}, {out, labels_out, report_out, map_out});
  // The four outputs are staged and appear together at the end (io::OutputSet).
  io::OutputSet set;
  const std::string out_s = set.file(out), labels_s = set.file(labels_out), report_s = set.file(report_out),
                    map_s = set.file(map_out);
  const auto t0 = std::chrono::steady_clock::now();
  const io::SurfaceFile s = io::read_surface(surf);
  const Labels labels = io::read_labels(labels_path, s.mesh.num_vertices());
  PrepareOptions opt;
  opt.cut = std::move(cut);
  opt.clean.min_region_faces = min_region_faces;
  opt.split_chords = !no_split;
  PreparedSurface p;
  naming_file(surf, [&] { p = prepare_labeled_surface(s.mesh, labels, opt); });
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const LabeledSurface& ls = p.surface;
  Labels vl{vertex_labels_from_faces(ls.mesh, ls.face_labels), ls.table};
  io::SurfaceFile of;
  of.mesh = ls.mesh;
  io::write_surface(out_s, of);
  io::write_labels(labels_s, vl);
  // The exact provenance (prolongation), one row per non-zero weight: prepared vertex v sits at the weighted
  // sum of its input vertices.
  io::CsvTable map{{"prepared_vertex", "input_vertex", "weight"}, {{}, {}, {}}};
  for (int v = 0; v < ls.mesh.num_vertices(); ++v)
    for (Prolongation::InnerIterator it(ls.prolongation, v); it; ++it) {
      map.columns[0].push_back(v);
      map.columns[1].push_back(static_cast<double>(it.col()));
      map.columns[2].push_back(it.value());
    }
  io::write_file_atomic(map_s, io::serialize_csv(map));
  json j = p.report.to_json(ls.table);
  const Topology t(ls.mesh);
  j["output"] = {{"surface", out},
                 {"labels", labels_out},
                 {"vertex_map", map_out},
                 {"vertices", ls.mesh.num_vertices()},
                 {"faces", ls.mesh.num_faces()},
                 {"euler_characteristic", t.euler_characteristic()},
                 {"boundary_loops", t.boundary_loops().size()}};
  j["seconds"] = {{"total", secs}};
  write_json(report_s, j);
  set.commit();
  if (as_json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "prepared " << surf << " in " << secs << " s: disk with " << ls.mesh.num_vertices()
            << " vertices, " << ls.mesh.num_faces() << " faces, " << p.report.regions << " regions\n";
  for (const auto& f : p.report.validation.findings) std::cout << "  input: " << f.message << "\n";
  for (const auto& f : p.report.findings) std::cout << "  " << f.message << "\n";
  std::cout << "wrote " << out << ", " << labels_out << ", " << map_out << ", " << report_out << "\n";
  return 0;
}

}  // namespace

Command add_prepare_command(CLI::App& app) {
  struct Opts {
    std::string file, labels, out, labels_out, report_out;
    std::vector<std::string> cut;
    int min_region_faces = 1;
    bool no_split = false, as_json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("prepare", "Cut a labelled surface to a disk and clean its regions");
  c->add_option("SURF", o->file, "surface")->required();
  c->add_option("--labels", o->labels, "per-vertex labels")->required();
  c->add_option("--cut", o->cut,
                "medial-wall labels to cut away, by name or id (default: unknown, "
                "corpuscallosum, Medial_wall, medialwall, ???, ...)")
      ->delimiter(',');
  c->add_option("-o,--output", o->out, "prepared disk surface (format by extension)")->required();
  c->add_option("--labels-out", o->labels_out, "labels of the prepared disk (default: OUT.annot)");
  c->add_option("--report", o->report_out, "JSON report (default: OUT.json)");
  c->add_option("--min-region-faces", o->min_region_faces, "merge regions with fewer faces")
      ->check(CLI::PositiveNumber);
  c->add_flag("--no-split-chords", o->no_split, "do not split edges joining two vertices of one graph chain");
  c->add_flag("--json", o->as_json, "print the report as JSON");
  c->footer("Example: gcmap prepare lh.white --labels lh.aparc.annot -o lh.disk.obj");
  return {c, [o] {
            return cmd_prepare(o->file, o->labels, o->cut, o->out, o->labels_out, o->report_out,
                               o->min_region_faces, o->no_split, o->as_json);
          }};
}

}  // namespace gcmap::cli
