// gcmap info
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
#include "gcmap/mesh/topology.hpp"
#include "gcmap/mesh/validate.hpp"
#include "gcmap/prepare/face_labels.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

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
  ValidationReport vr;
  naming_file(file, [&] { vr = validate_and_repair(repaired); });
  j["validation"] = findings_to_json(vr.findings);
  const Topology t(repaired);
  j["topology"] = {
      {"components", t.num_components()},
      {"euler_characteristic", t.euler_characteristic()},
      {"boundary_loops", t.boundary_loops().size()},
      {"genus", t.boundary_loops().empty() ? (2 - t.euler_characteristic()) / 2 : -1},
      {"is_disk", t.is_disk()},
      {"note", vr.findings.empty() ? "manifold, oriented, one component" : "after the repairs listed"}};
  const Eigen::VectorXd a = face_areas(m);
  double edge_sum = 0;
  long edges = 0;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k, ++edges)
      edge_sum += (m.V.row(m.F(f, k)) - m.V.row(m.F(f, (k + 1) % 3))).norm();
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
    j["labels"] = {{"file", labels_path},
                   {"used", count.size()},
                   {"table_entries", l.table.entries.size()},
                   {"regions", lab}};
  }
  if (as_json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << file << ": " << j["format"].get<std::string>() << ", " << m.num_vertices() << " vertices, "
            << m.num_faces() << " faces\n";
  std::cout << "  topology: " << t.num_components() << " component(s), Euler characteristic "
            << t.euler_characteristic() << ", " << t.boundary_loops().size() << " boundary loop(s)"
            << (t.is_disk() ? " (a disk)" : "") << "\n";
  for (const auto& f : vr.findings)
    std::cout << "  " << (f.repaired ? "repairable: " : "note: ") << f.message << "\n";
  std::cout << "  area " << a.sum() << ", mean edge length " << edge_sum / std::max(1L, edges) << "\n";
  if (j.contains("labels")) {
    std::cout << "  labels: " << j["labels"]["used"] << " used of " << j["labels"]["table_entries"]
              << " in the table (" << labels_path << ")\n";
    for (const auto& r : j["labels"]["regions"])
      std::cout << "    " << r["id"] << "\t" << r["vertices"] << "\t" << r["name"].get<std::string>() << "\n";
  }
  return 0;
}

}  // namespace

Command add_info_command(CLI::App& app) {
  struct Opts {
    std::string file, labels;
    bool as_json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("info", "Topology, quality and label summary of a surface");
  c->add_option("FILE", o->file, "surface file")->required();
  c->add_option("--labels", o->labels, "per-vertex labels (.annot, .label.gii, .csv)");
  c->add_flag("--json", o->as_json, "print JSON");
  c->footer("Example: gcmap info lh.white --labels lh.aparc.annot");
  return {c, [o] { return cmd_info(o->file, o->labels, o->as_json); }};
}

}  // namespace gcmap::cli
