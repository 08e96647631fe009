// Feature-graph designs for surfaces: the automatic and iBUG-68 designs, graph files read from JSON, node
// names.
#include <algorithm>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "gcmap/errors.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/morph/feature_graph.hpp"
#include "gcmap/morph/surface_graph.hpp"

namespace gcmap::morph {

const char* common_domain_name(CommonDomain c) {
  switch (c) {
    case CommonDomain::Off:
      return "off";
    case CommonDomain::Elastic:
      return "elastic";
    case CommonDomain::Plastic:
      return "plastic";
    case CommonDomain::PlasticMean:
      return "plastic_mean";
  }
  return "?";
}

std::string node_name(const SurfaceGraphDesign& d, int id) {
  if (id >= d.landmarks) return "boundary node " + std::to_string(id - d.landmarks);
  std::string n = "landmark " + std::to_string(id);
  if (id < static_cast<int>(d.landmark_labels.size()) && !d.landmark_labels[id].empty())
    n += " (" + d.landmark_labels[id] + ")";
  return n;
}

SurfaceGraphDesign automatic_design(int landmarks, int boundary_nodes) {
  SurfaceGraphDesign d;
  d.landmarks = landmarks;
  for (int i = 0; i < landmarks; ++i) d.nodes.push_back(i);
  d.boundary_nodes = boundary_nodes;
  return d;
}

SurfaceGraphDesign ibug68_design() {
  SurfaceGraphDesign d = automatic_design(68, 12);
  d.name = "ibug68";
  d.reference = 27;  // top of the nose bridge: "up"
  d.edges = ibug68_curves();
  const std::vector<std::array<int, 2>> links = {
      {21, 22}, {21, 27}, {22, 27}, {39, 27}, {42, 27},  // brows and inner eye corners to the bridge
      {17, 36}, {21, 39}, {22, 42}, {26, 45},            // brows to eye corners
      {0, 36},  {16, 45},                                // jaw ends to the outer eye corners
      {30, 33}, {31, 48}, {35, 54},                      // nose tip and base to the mouth corners
      {48, 60}, {54, 64}, {51, 62}, {57, 66},            // outer to inner lip
      {57, 8},  {48, 4},  {54, 12}};                     // chin and the mouth corners to the jaw
  d.edges.insert(d.edges.end(), links.begin(), links.end());
  // Spokes to the 12 boundary nodes are left to the Delaunay completion: which landmark a boundary node is
  // best joined to depends on how far the scan reaches beyond the face.
  d.groups.resize(68);
  for (int i = 0; i < 68; ++i)
    d.groups[i] = i < 17   ? "jaw"
                  : i < 22 ? "right_brow"
                  : i < 27 ? "left_brow"
                  : i < 36 ? "nose"
                  : i < 42 ? "right_eye"
                  : i < 48 ? "left_eye"
                           : "mouth";
  return d;
}

SurfaceGraphDesign read_graph_design(const std::string& path, int landmarks) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(io::read_file_bytes(path));
  } catch (const nlohmann::json::exception& e) {
    throw IoError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  if (!j.is_object()) throw IoError(path + ": a graph file is a JSON object");
  SurfaceGraphDesign d = automatic_design(landmarks, j.value("boundary_nodes", 8));
  d.name = path;
  d.complete = j.value("complete", false);
  if (j.contains("common_domain")) {
    const auto& c = j["common_domain"];
    bool known = false;
    for (CommonDomain m :
         {CommonDomain::Off, CommonDomain::Elastic, CommonDomain::Plastic, CommonDomain::PlasticMean})
      if (c == common_domain_name(m)) d.common_domain = m, known = true;
    if (!known)
      throw IoError(path + ": common_domain " + c.dump() +
                    " is not \"off\", \"elastic\", \"plastic\" or \"plastic_mean\"");
  }
  if (j.contains("boundary_placement")) {
    const auto& b = j["boundary_placement"];
    if (b == "rays")
      d.boundary_placement = BoundaryPlacement::Rays;
    else if (b == "arc_length")
      d.boundary_placement = BoundaryPlacement::ArcLength;
    else
      throw IoError(path + ": boundary_placement " + b.dump() + " is neither \"rays\" nor \"arc_length\"");
  }
  if (d.boundary_nodes < 3 || d.boundary_nodes > 1000)
    throw IoError(path + ": boundary_nodes must be 3..1000");
  const auto landmark = [&](const nlohmann::json& x, const std::string& where) {
    if (!x.is_number_integer() || x.get<long long>() < 0 || x.get<long long>() >= landmarks)
      throw IoError(path + ": " + where + ": " + x.dump() + " is no landmark index (0.." +
                    std::to_string(landmarks - 1) + ")");
    return x.get<int>();
  };
  if (j.contains("nodes")) {
    d.nodes.clear();
    if (!j["nodes"].is_array()) throw IoError(path + ": \"nodes\" must be an array");
    for (size_t i = 0; i < j["nodes"].size(); ++i)
      d.nodes.push_back(landmark(j["nodes"][i], "nodes[" + std::to_string(i) + "]"));
    std::sort(d.nodes.begin(), d.nodes.end());
    d.nodes.erase(std::unique(d.nodes.begin(), d.nodes.end()), d.nodes.end());
  }
  d.reference =
      j.contains("reference") ? landmark(j["reference"], "reference") : (d.nodes.empty() ? 0 : d.nodes[0]);
  if (!std::binary_search(d.nodes.begin(), d.nodes.end(), d.reference))
    throw IoError(path + ": the reference landmark " + std::to_string(d.reference) + " is not a node");
  if (!j.contains("edges") || !j["edges"].is_array()) throw IoError(path + ": no \"edges\" array");
  for (size_t i = 0; i < j["edges"].size(); ++i) {
    const auto& e = j["edges"][i];
    const std::string where = "edges[" + std::to_string(i) + "]";
    if (!e.is_array() || e.size() != 2) throw IoError(path + ": " + where + " is not a pair");
    std::array<int, 2> ab{};
    for (int k = 0; k < 2; ++k) {
      if (e[k].is_string()) {
        const std::string sname = e[k].get<std::string>();
        int b = -1;
        if (sname.size() > 1 && sname[0] == 'b') b = std::atoi(sname.c_str() + 1);
        if (b < 0 || b >= d.boundary_nodes || sname != "b" + std::to_string(b))
          throw IoError(path + ": " + where + ": '" + sname + "' is no boundary node (b0..b" +
                        std::to_string(d.boundary_nodes - 1) + ")");
        ab[k] = landmarks + b;
      } else {
        ab[k] = landmark(e[k], where);
        if (!std::binary_search(d.nodes.begin(), d.nodes.end(), ab[k]))
          throw IoError(path + ": " + where + ": landmark " + std::to_string(ab[k]) + " is not in \"nodes\"");
      }
    }
    if (ab[0] == ab[1]) throw IoError(path + ": " + where + " joins a node to itself");
    if (ab[0] >= landmarks && ab[1] >= landmarks)
      throw IoError(path + ": " + where + " joins two boundary nodes (the boundary arcs are in every graph)");
    d.edges.push_back(ab);
  }
  if (j.contains("groups") && j["groups"].is_object()) {
    d.groups.assign(landmarks, "");
    for (auto it = j["groups"].begin(); it != j["groups"].end(); ++it)
      for (const auto& x : it.value()) d.groups[landmark(x, "groups." + it.key())] = it.key();
  }
  return d;
}

}  // namespace gcmap::morph
