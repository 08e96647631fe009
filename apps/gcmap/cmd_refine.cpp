// gcmap refine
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
#include "gcmap/io/output_set.hpp"
#include "gcmap/prepare/face_labels.hpp"
#include "gcmap/register/compare_graphs.hpp"
#include "gcmap/register/refine_graphs.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

int cmd_refine(const std::vector<std::string>& items, const std::vector<std::string>& cut,
               const std::string& out, bool as_json, bool local_only) {
  if (items.size() < 4 || items.size() % 2)
    throw InvalidInputError(
        "refine: give surfaces and their labels in pairs, at least two surfaces (SURF LABELS SURF LABELS "
        "...)");
  const size_t n = items.size() / 2;
  io::OutputSet staged;  // the outputs appear together at the end
  const std::string dir = staged.folder(out);
  std::vector<std::string> outputs{out + "/report.json"};
  for (size_t i = 0; i < n; ++i) {
    outputs.push_back(out + "/refined-" + std::to_string(i) + ".ply");
    outputs.push_back(out + "/refined-" + std::to_string(i) + ".face_labels.csv");
  }
  guard_outputs(items, outputs);
  std::vector<LabeledSurface> set;
  for (size_t i = 0; i < n; ++i)
    set.push_back(load_and_prepare(items[2 * i], items[2 * i + 1], cut).prepared.surface);
  RefineOptions ro;
  ro.merge_fallback = !local_only;
  const SetRefineReport rep = refine_set(set, ro);
  json merged = json::array();
  for (const MergedRegion& m : rep.merged)
    merged.push_back({{"name", m.name}, {"members", m.members}, {"conflicts", m.why}});
  json j = {{"consistent", rep.consistent},
            {"passes", rep.passes},
            {"split_two_edged_regions", rep.split_regions},
            {"two_edged_left", rep.two_edged_left},
            {"merge_rounds", rep.merge_rounds},
            {"merged_regions", merged},
            {"actions", rep.actions},
            {"surfaces", json::array()}};
  for (size_t i = 0; i < n; ++i) {
    const LabeledSurface& s = set[i];
    const Topology t(s.mesh);
    const AtlasGraph g = extract_atlas_graph(s.mesh, t, s.face_labels);
    j["surfaces"].push_back({{"surface", items[2 * i]},
                             {"labels", items[2 * i + 1]},
                             {"contracted", rep.contracted[i]},
                             {"relabeled_area", rep.relabeled_area[i]},
                             {"graph", stats_to_json(connectivity_stats(g))},
                             {"output", outputs[1 + 2 * i]},
                             {"face_labels", outputs[2 + 2 * i]}});
    // The refined labels are per face (strips half a triangle wide): exact in the CSV; the PLY's per-vertex
    // labels are for viewing.
    io::SurfaceFile f{s.mesh, {}, {}, vertex_labels_from_faces(s.mesh, s.face_labels)};
    io::write_surface(dir + "/refined-" + std::to_string(i) + ".ply", f);
    io::write_values(dir + "/refined-" + std::to_string(i) + ".face_labels.csv", s.face_labels.cast<double>(),
                     "face_label");
  }
  write_json(dir + "/report.json", j);
  staged.commit();
  if (as_json)
    std::cout << j.dump(2) << "\n";
  else {
    std::cout << (rep.consistent ? "one common graph" : "NOT consistent") << " for " << n
              << " surfaces after " << rep.passes << " pass(es)\n";
    for (size_t i = 0; i < n; ++i)
      std::cout << "  " << items[2 * i] << ": " << rep.contracted[i] << " contractions, relabelled area "
                << rep.relabeled_area[i] * 100 << "%, " << j["surfaces"][i]["graph"]["nodes"] << " nodes\n";
    if (!rep.merged.empty()) {
      std::cout << "  relaxed (merged into one constraint region on every surface):\n";
      for (const json& m : merged)
        std::cout << "    " << m["name"].get<std::string>() << "  (" << list_some(m["conflicts"], 3) << ")\n";
    }
    std::cout << "wrote " << out << "/{report.json,refined-*.ply,refined-*.face_labels.csv}\n";
  }
  return rep.consistent ? 0 : 1;
}

}  // namespace

Command add_refine_command(CLI::App& app) {
  struct Opts {
    std::vector<std::string> items, cut;
    std::string out;
    bool as_json = false, local_only = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("refine", "Refine two or more labelled surfaces to one common atlas graph");
  c->add_option("ITEMS", o->items, "SURF LABELS SURF LABELS [...]: each surface followed by its labels")
      ->required();
  c->add_option("--cut", o->cut, "medial-wall labels (as for prepare)")->delimiter(',');
  c->add_option("-o,--output", o->out, "output folder")->required();
  c->add_flag("--json", o->as_json, "print the report as JSON");
  c->add_flag("--local-only", o->local_only, "local contractions only: no merging of conflicting regions");
  c->footer(
      "Example: gcmap refine base/lh.white base/lh.aparc.annot sub1/lh.white sub1/lh.aparc.annot -o common");
  return {c, [o] { return cmd_refine(o->items, o->cut, o->out, o->as_json, o->local_only); }};
}

}  // namespace gcmap::cli
