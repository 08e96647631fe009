#include "gcmap/prepare/prepare.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>

#include "gcmap/errors.hpp"
#include "gcmap/graph/split_chords.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/prepare/cut_to_disk.hpp"
#include "gcmap/prepare/face_labels.hpp"

namespace gcmap {
namespace {
std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}
}  // namespace

std::vector<std::string> PrepareOptions::default_cut_names() {
  return {
      "unknown", "corpuscallosum", "medial_wall", "medialwall", "background+freesurfer_defined_medial_wall",
      "???"};
}

std::set<int> resolve_cut_labels(const LabelTable& table, const PrepareOptions& options) {
  std::set<int> out;
  if (options.cut_unlabeled) out.insert(kUnlabeled);
  const auto names = options.cut.empty() ? PrepareOptions::default_cut_names() : options.cut;
  for (const auto& n : names) {
    int id = 0;
    auto r = std::from_chars(n.data(), n.data() + n.size(), id);
    if (r.ec == std::errc() && r.ptr == n.data() + n.size()) {
      out.insert(id);
      continue;
    }
    bool found = false;
    for (const auto& e : table.entries)
      if (lower(e.name) == lower(n)) out.insert(e.id), found = true;
    if (!found && !options.cut.empty())
      throw InvalidInputError("cut label '" + n + "' is not in the label table");
  }
  return out;
}

PreparedSurface prepare_labeled_surface(const Mesh& input, const Labels& labels,
                                        const PrepareOptions& options) {
  if (labels.ids.size() != input.num_vertices())
    throw InvalidInputError("the labels have " + std::to_string(labels.ids.size()) +
                            " entries but the surface has " + std::to_string(input.num_vertices()) +
                            " vertices");
  PreparedSurface out;
  LabeledSurface& s = out.surface;
  PrepareReport& rep = out.report;
  s.mesh = input;
  s.table = labels.table;
  rep.validation = validate_and_repair(s.mesh);
  Eigen::VectorXi vl(s.mesh.num_vertices());
  s.prolongation.resize(s.mesh.num_vertices(), input.num_vertices());
  s.prolongation.reserve(Eigen::VectorXi::Ones(s.mesh.num_vertices()));
  for (int v = 0; v < s.mesh.num_vertices(); ++v) {
    const int in = rep.validation.vertex_map[v];
    vl[v] = labels.ids[in];
    s.prolongation.insert(v, in) = 1.0;
  }
  s.prolongation.makeCompressed();
  s.face_labels = face_labels_from_vertices(s.mesh, vl);
  s.face_origin = rep.validation.face_map;
  rep.cut_labels = resolve_cut_labels(s.table, options);
  // Moved out of the report, so cut_to_disk can release it before it builds the cut's own: at 1M vertices
  // each Topology is about 150 MB, and two alive at once were half of the preparation's peak (issue 27).
  std::shared_ptr<const Topology> topo_ptr = std::move(rep.validation.topology);
  for (auto& f : cut_to_disk(s, rep.cut_labels, topo_ptr)) rep.findings.push_back(std::move(f));
  const Topology& topo = *topo_ptr;
  for (auto& f : clean_regions(s, topo, rep.cut_labels, options.clean)) rep.findings.push_back(std::move(f));
  if (options.split_chords) {
    Eigen::VectorXi graph_labels = s.face_labels;
    rep.chords_split = split_graph_chords(s, graph_labels, &topo);
    rep.findings.push_back(
        {"chords", rep.chords_split, rep.chords_split > 0,
         std::to_string(rep.chords_split) + " edges joining two vertices of one graph chain split"});
  }
  // The cut surface's connectivity still describes the mesh unless chords were split (new vertices and
  // faces): then it is rebuilt, the stale one released first (never two alive at once).
  if (options.keep_topology) {
    if (rep.chords_split > 0) {
      topo_ptr.reset();
      topo_ptr = std::make_shared<const Topology>(s.mesh);
    }
    out.topology = std::move(topo_ptr);
  }
  std::set<int> used(s.face_labels.data(), s.face_labels.data() + s.face_labels.size());
  rep.regions = static_cast<int>(used.size());
  // Clean-up that merged every region into one leaves no graph to map: an error, not a one-region disk.
  if (rep.regions < 2) {
    std::set<int> input_regions;
    for (int i = 0; i < labels.ids.size(); ++i)
      if (!rep.cut_labels.count(labels.ids[i])) input_regions.insert(labels.ids[i]);
    if (input_regions.size() >= 2)
      throw InvalidInputError("the clean-up merged all " + std::to_string(input_regions.size()) +
                              " regions into one (min_region_faces " +
                              std::to_string(options.clean.min_region_faces) +
                              ", --min-region-faces): lower it");
  }
  return out;
}

nlohmann::json findings_to_json(const std::vector<Finding>& fs) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& f : fs) {
    a.push_back({{"kind", f.kind}, {"count", f.count}, {"repaired", f.repaired}, {"message", f.message}});
    if (!f.values.empty()) {
      nlohmann::json v = nlohmann::json::object();
      for (const auto& [k, x] : f.values) v[k] = x;
      a.back()["values"] = v;
    }
  }
  return a;
}

nlohmann::json PrepareReport::to_json(const LabelTable& table) const {
  nlohmann::json j;
  j["input"] = {{"vertices", validation.input_vertices}, {"faces", validation.input_faces}};
  j["validation"] = findings_to_json(validation.findings);
  j["preparation"] = findings_to_json(findings);
  nlohmann::json cut = nlohmann::json::array();
  for (int id : cut_labels) cut.push_back({{"id", id}, {"name", table.name_of(id)}});
  j["cut_labels"] = cut;
  j["chords_split"] = chords_split;
  j["regions"] = regions;
  return j;
}

}  // namespace gcmap
