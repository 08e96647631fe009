// gcmap graph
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
#include "gcmap/graph/atlas_graph.hpp"
#include "gcmap/graph/constraint_graph.hpp"
#include "gcmap/mesh/topology.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

int cmd_graph(const std::string& surf, const std::string& labels_path, const std::vector<std::string>& cut,
              const std::string& out, bool as_json) {
  guard_outputs({surf, labels_path}, {out});
  const Loaded l = load_and_prepare(surf, labels_path, cut);
  const LabeledSurface& s = l.prepared.surface;
  const Topology t(s.mesh);
  const AtlasGraph g = extract_atlas_graph(s.mesh, t, s.face_labels);
  json j = graph_to_json(g, s.mesh, s.table);
  ConstraintGraph cg;
  std::string constraint_error;
  try {
    cg = build_constraint_graph(s.mesh, t, s.face_labels, s.table);
    j["constraint_graph"] = {{"statistics", stats_to_json(connectivity_stats(cg.graph))},
                             {"released", released_to_json(cg.merges, s.table)}};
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

}  // namespace

Command add_graph_command(CLI::App& app) {
  struct Opts {
    std::string file, labels, out;
    std::vector<std::string> cut;
    bool as_json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("graph", "Atlas graph of a labelled surface and its 3-connectivity test");
  c->add_option("SURF", o->file, "surface")->required();
  c->add_option("--labels", o->labels, "per-vertex labels")->required();
  c->add_option("--cut", o->cut, "medial-wall labels (as for prepare)")->delimiter(',');
  c->add_option("-o,--output", o->out, "graph JSON (nodes, edges, regions, statistics)");
  c->add_flag("--json", o->as_json, "print the JSON");
  c->footer("Example: gcmap graph lh.white --labels lh.aparc.annot -o lh.graph.json");
  return {c, [o] { return cmd_graph(o->file, o->labels, o->cut, o->out, o->as_json); }};
}

}  // namespace gcmap::cli
