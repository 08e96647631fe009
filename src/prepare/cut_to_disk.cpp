#include "gcmap/prepare/cut_to_disk.hpp"

#include <array>
#include <map>
#include <string>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap {

namespace {

// Closes the small holes of `s` (boundary loops of at most kMaxHoleEdges edges holding at most 1% of the
// vertices: scan or export damage, such as one missing triangle) by fan triangulations labelled like most of
// the faces around them. Returns the finding, or an empty kind when nothing was closed. `topo` is rebuilt
// when something was.
constexpr size_t kMaxHoleEdges = 16;

Finding close_small_holes(LabeledSurface& s, std::shared_ptr<const Topology>& topo) {
  const Topology& t = *topo;
  const int nv = s.mesh.num_vertices();
  std::vector<std::array<int, 3>> added;
  std::vector<int> added_label, added_origin;
  size_t largest = 0;
  int holes = 0, example = -1;
  for (const auto& loop : t.boundary_loops()) {
    if (loop.size() > kMaxHoleEdges || 100 * loop.size() > static_cast<size_t>(nv) || loop.size() < 3)
      continue;
    // Orientation: the loop runs along the boundary half-edges of existing faces when a face holds v0 -> v1.
    // The faces along the loop vote for the label of the filling.
    const int v0 = loop[0], v1 = loop[1];
    std::map<std::pair<int, int>, int> edge_index;
    for (size_t i = 0; i < loop.size(); ++i) {
      const int a = loop[i], b = loop[(i + 1) % loop.size()];
      edge_index[{std::min(a, b), std::max(a, b)}] = static_cast<int>(i);
    }
    bool along = false;
    int side_face = -1;
    std::map<int, int> votes;
    for (int f = 0; f < s.mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int x = s.mesh.F(f, k), y = s.mesh.F(f, (k + 1) % 3);
        if (!edge_index.count({std::min(x, y), std::max(x, y)})) continue;
        ++votes[s.face_labels[f]];
        if (side_face < 0) side_face = f;
        if (x == v0 && y == v1) along = true;
      }
    int label = s.face_labels[side_face < 0 ? 0 : side_face], best = -1;
    for (auto [l, c] : votes)
      if (c > best) best = c, label = l;
    for (size_t i = 1; i + 1 < loop.size(); ++i) {
      added.push_back(along ? std::array<int, 3>{loop[0], loop[i + 1], loop[i]}
                            : std::array<int, 3>{loop[0], loop[i], loop[i + 1]});
      added_label.push_back(label);
      added_origin.push_back(side_face < 0 ? 0 : s.face_origin[side_face]);
    }
    ++holes;
    largest = std::max(largest, loop.size());
    if (example < 0) example = s.input_vertex(v0);
  }
  if (added.empty()) return {};
  LabeledSurface filled = s;
  const int nf = s.mesh.num_faces(), na = static_cast<int>(added.size());
  filled.mesh.F.conservativeResize(nf + na, 3);
  filled.face_labels.conservativeResize(nf + na);
  for (int i = 0; i < na; ++i) {
    filled.mesh.F.row(nf + i) << added[i][0], added[i][1], added[i][2];
    filled.face_labels[nf + i] = added_label[i];
    filled.face_origin.push_back(added_origin[i]);
  }
  std::shared_ptr<const Topology> ft;
  try {
    ft = std::make_shared<const Topology>(filled.mesh);
  } catch (const Error&) {
    return {};  // a fan that would make an edge non-manifold: leave the hole as a boundary
  }
  s = std::move(filled);
  topo = std::move(ft);
  return {"holes_closed", holes, true,
          "closed " + std::to_string(holes) + " small hole(s) in the surface (boundary loops of up to " +
              std::to_string(largest) + " edges, e.g. at input vertex " + std::to_string(example) +
              "; scan or export damage) with " + std::to_string(na) + " faces"};
}

}  // namespace

std::vector<Finding> cut_to_disk(LabeledSurface& s, const std::set<int>& cut_labels,
                                 std::shared_ptr<const Topology>& topo) {
  std::vector<Finding> findings;
  if (!topo) topo = std::make_shared<const Topology>(s.mesh);
  if (!topo->boundary_loops().empty()) {
    Finding closed = close_small_holes(s, topo);
    if (!closed.kind.empty()) findings.push_back(std::move(closed));
  }
  const Topology& t = *topo;
  const auto disk_error = [](const Topology& tp, const std::string& what) {
    return TopologyError(what + ": " + std::to_string(tp.num_components()) +
                         " component(s), Euler characteristic " + std::to_string(tp.euler_characteristic()) +
                         ", " + std::to_string(tp.boundary_loops().size()) +
                         " boundary loop(s); a disk needs 1, 1 and 1");
  };
  const bool already_disk = !t.boundary_loops().empty();
  if (already_disk && !t.is_disk())
    throw disk_error(t,
                     "the surface has a boundary but is not a disk (a scan whose inner loops are holes is "
                     "made a disk by prepare_scan, which fills them: docs/morph.md)");
  const size_t hole_edges = already_disk ? t.boundary_loops()[0].size() : 0;
  const int hole_vertex = already_disk ? s.input_vertex(t.boundary_loops()[0][0]) : -1;
  if (!already_disk && t.euler_characteristic() != 2)
    throw disk_error(t, "the closed surface is not a sphere (genus 0)");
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
  const double total_area = area.sum();
  if (already_disk) {
    // A disk still carrying a medial wall (more than 1% of the area) is cut as well when the wall reaches its
    // boundary (a large hole inside the wall); a hole elsewhere is an error: the medial wall is never
    // relabelled into cortex silently.
    double largest = 0;
    for (double a : patch_area) largest = std::max(largest, a);
    if (largest <= 0.01 * total_area) {
      findings.push_back({"cut", 0, false, "surface is already a disk; nothing cut"});
      return findings;
    }
  }
  if (patch_area.empty())
    throw TopologyError(
        "the surface is closed and no face carries a medial-wall label to cut away; name it with "
        "--cut (a label name or id)");
  int wall = 0;
  for (int p = 1; p < static_cast<int>(patch_area.size()); ++p)
    if (patch_area[p] > patch_area[wall]) wall = p;
  std::vector<int> keep;
  keep.reserve(nf);
  long removed = 0;
  for (int f = 0; f < nf; ++f) {
    if (patch[f] == wall)
      ++removed;
    else
      keep.push_back(f);
  }
  Mesh cut;
  cut.V = s.mesh.V;
  cut.F.resize(static_cast<int>(keep.size()), 3);
  for (size_t i = 0; i < keep.size(); ++i) cut.F.row(i) = s.mesh.F.row(keep[i]);
  findings.push_back({"cut", removed, true,
                      "removed the medial wall: " + std::to_string(removed) + " faces (" +
                          std::to_string(100.0 * patch_area[wall] / total_area) + "% of the area); " +
                          std::to_string(patch_area.size() - 1) +
                          " smaller cut-label patches left as islands"});
  // The uncut surface's connectivity is no longer needed (`t` is not used below): released before the cut's
  // own is built, so the two are never held at once.
  topo.reset();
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
  if (!topo->is_disk()) {
    if (already_disk)
      throw disk_error(*topo,
                       "the surface has a hole (a boundary loop of " + std::to_string(hole_edges) +
                           " edges, e.g. at input vertex " + std::to_string(hole_vertex) +
                           ") that does not reach the medial wall, so cutting the wall does not give a disk; "
                           "close the hole, or cut the wall first");
    throw disk_error(*topo, "cutting the medial wall did not give a disk");
  }
  const double kept_area = face_areas(s.mesh).sum();
  findings.push_back({"cut_area", static_cast<long>(nf - s.mesh.num_faces()), true,
                      "in total " + std::to_string(nf - s.mesh.num_faces()) + " faces (" +
                          std::to_string(100.0 * (1.0 - kept_area / total_area)) +
                          "% of the area) removed by the cut"});
  return findings;
}

}  // namespace gcmap
