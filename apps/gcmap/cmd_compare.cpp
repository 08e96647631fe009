// gcmap compare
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
#include "gcmap/register/compare_graphs.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

int cmd_compare(const std::string& sa, const std::string& la, const std::string& sb, const std::string& lb,
                const std::vector<std::string>& cut, const std::string& out, bool as_json) {
  guard_outputs({sa, la, sb, lb}, {out});
  const Loaded a = load_and_prepare(sa, la, cut), b = load_and_prepare(sb, lb, cut);
  const LabeledSurface &pa = a.prepared.surface, &pb = b.prepared.surface;
  const Topology ta(pa.mesh), tb(pb.mesh);
  const AtlasGraph ga = extract_atlas_graph(pa.mesh, ta, pa.face_labels),
                   gb = extract_atlas_graph(pb.mesh, tb, pb.face_labels);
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
  std::cout << (c.consistent() ? "consistent" : "not consistent") << ": " << c.shared_labels.size()
            << " shared regions";
  if (!c.only_a.empty() || !c.only_b.empty())
    std::cout << " (" << c.only_a.size() << " only in A, " << c.only_b.size() << " only in B)";
  std::cout << "\n  nodes: A " << ga.nodes.size() << ", B " << gb.nodes.size() << ", matched "
            << c.matched_nodes() << " (" << pct(c.matched_nodes(), ga.nodes.size()) << "% of A)\n  edges: A "
            << ga.edges.size() << ", B " << gb.edges.size() << ", matched " << c.matched_edges() << " ("
            << pct(c.matched_edges(), ga.edges.size()) << "% of A)\n  two-edged regions: A " << c.two_edged_a
            << ", B " << c.two_edged_b << "\n";
  for (const auto& e : j["edges"]["unmatched_a"])
    std::cout << "  unmatched in A: " << e["regions"][0].get<std::string>() << " | "
              << e["regions"][1].get<std::string>() << " (" << e["length"].get<double>() << ")\n";
  for (const auto& e : j["edges"]["unmatched_b"])
    std::cout << "  unmatched in B: " << e["regions"][0].get<std::string>() << " | "
              << e["regions"][1].get<std::string>() << " (" << e["length"].get<double>() << ")\n";
  if (!out.empty()) std::cout << "wrote " << out << "\n";
  return 0;
}

}  // namespace

Command add_compare_command(CLI::App& app) {
  struct Opts {
    std::string a, b, la, lb, out;
    std::vector<std::string> cut;
    bool as_json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c =
      app.add_subcommand("compare", "Graph consistency of two labelled surfaces (node and edge matching)");
  c->add_option("A", o->a, "first surface")->required();
  c->add_option("B", o->b, "second surface")->required();
  c->add_option("--labels-a", o->la, "labels of A")->required();
  c->add_option("--labels-b", o->lb, "labels of B")->required();
  c->add_option("--cut", o->cut, "medial-wall labels (as for prepare)")->delimiter(',');
  c->add_option("-o,--output", o->out, "JSON report");
  c->add_flag("--json", o->as_json, "print the JSON");
  c->footer(
      "Example: gcmap compare lh.white fsLR-32k.L.surf.gii --labels-a lh.aparc.annot --labels-b "
      "aparc.label.gii");
  return {c, [o] { return cmd_compare(o->a, o->la, o->b, o->lb, o->cut, o->out, o->as_json); }};
}

}  // namespace gcmap::cli
