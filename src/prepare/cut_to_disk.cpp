#include "gcmap/prepare/cut_to_disk.hpp"

#include <string>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap {

std::vector<Finding> cut_to_disk(LabeledSurface& s, const std::set<int>& cut_labels,
                                 std::shared_ptr<const Topology>& topo) {
  std::vector<Finding> findings;
  if (!topo) topo = std::make_shared<const Topology>(s.mesh);
  const Topology& t = *topo;
  const auto disk_error = [](const Topology& tp, const std::string& what) {
    return TopologyError(what + ": " + std::to_string(tp.num_components()) + " component(s), Euler characteristic " +
                         std::to_string(tp.euler_characteristic()) + ", " + std::to_string(tp.boundary_loops().size()) +
                         " boundary loop(s); a disk needs 1, 1 and 1");
  };
  if (!t.boundary_loops().empty()) {
    if (!t.is_disk()) throw disk_error(t, "the surface has a boundary but is not a disk");
    findings.push_back({"cut", 0, false, "surface is already a disk; nothing cut"});
    return findings;
  }
  if (t.euler_characteristic() != 2) throw disk_error(t, "the closed surface is not a sphere (genus 0)");
  const int nf = s.mesh.num_faces();
  std::vector<char> is_cut(nf);
  for (int f = 0; f < nf; ++f) is_cut[f] = cut_labels.count(s.face_labels[f]) > 0;
  // Edge-connected patches of cut faces; the largest (by area) is the medial wall.
  const Eigen::VectorXd area = face_areas(s.mesh);
  std::vector<int> patch(nf, -1), queue;
  std::vector<double> patch_area;
  for (int f0 = 0; f0 < nf; ++f0) {
    if (!is_cut[f0] || patch[f0] >= 0) continue;
    const int id = static_cast<int>(patch_area.size());
    patch_area.push_back(0);
    queue.assign(1, f0);
    patch[f0] = id;
    for (size_t q = 0; q < queue.size(); ++q) {
      const int f = queue[q];
      patch_area[id] += area[f];
      for (int k = 0; k < 3; ++k) {
        const int tw = t.twin(3 * f + k);
        if (tw < 0) continue;
        const int g = Topology::face_of(tw);
        if (is_cut[g] && patch[g] < 0) {
          patch[g] = id;
          queue.push_back(g);
        }
      }
    }
  }
  if (patch_area.empty())
    throw TopologyError("the surface is closed and no face carries a medial-wall label to cut away; name it with "
                        "--cut (a label name or id)");
  int wall = 0;
  for (int p = 1; p < static_cast<int>(patch_area.size()); ++p)
    if (patch_area[p] > patch_area[wall]) wall = p;
  const double total_area = area.sum();
  std::vector<int> keep;
  keep.reserve(nf);
  long removed = 0;
  for (int f = 0; f < nf; ++f) {
    if (patch[f] == wall) ++removed;
    else keep.push_back(f);
  }
  Mesh cut;
  cut.V = s.mesh.V;
  cut.F.resize(static_cast<int>(keep.size()), 3);
  for (size_t i = 0; i < keep.size(); ++i) cut.F.row(i) = s.mesh.F.row(keep[i]);
  findings.push_back({"cut", removed, true,
                      "removed the medial wall: " + std::to_string(removed) + " faces (" +
                          std::to_string(100.0 * patch_area[wall] / total_area) + "% of the area); " +
                          std::to_string(patch_area.size() - 1) + " smaller cut-label patches left as islands"});
  // Components enclosed by the wall, unreferenced vertices and pinched boundary vertices.
  ValidationReport vr = validate_and_repair(cut);
  std::vector<int> face_map(vr.face_map.size());
  for (size_t i = 0; i < face_map.size(); ++i) face_map[i] = keep[vr.face_map[i]];
  for (auto& f : vr.findings) {
    if (f.kind == "unreferenced_vertices" || f.kind == "zero_area_faces") continue;
    if (f.kind == "components") f.message = "after the cut: " + f.message;
    if (f.kind == "nonmanifold_vertices") f.message = "after the cut: " + f.message + " (pinched boundary)";
    findings.push_back(f);
  }
  s.mesh = std::move(cut);
  s.remap(vr.vertex_map, face_map);
  topo = vr.topology;
  if (!topo->is_disk()) throw disk_error(*topo, "cutting the medial wall did not give a disk");
  const double kept_area = face_areas(s.mesh).sum();
  findings.push_back({"cut_area", static_cast<long>(nf - s.mesh.num_faces()), true,
                      "in total " + std::to_string(nf - s.mesh.num_faces()) + " faces (" +
                          std::to_string(100.0 * (1.0 - kept_area / total_area)) + "% of the area) removed by the cut"});
  return findings;
}

}  // namespace gcmap
