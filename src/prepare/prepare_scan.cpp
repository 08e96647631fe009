#include "gcmap/prepare/prepare_scan.hpp"

#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/prepare/prepare.hpp"

namespace gcmap {
namespace {

double loop_length(const Mesh& m, const std::vector<int>& loop) {
  double len = 0;
  for (size_t i = 0; i < loop.size(); ++i)
    len += (m.V.row(loop[(i + 1) % loop.size()]) - m.V.row(loop[i])).norm();
  return len;
}

std::string topo_counts(const Topology& t) {
  return std::to_string(t.num_components()) + " component(s), Euler characteristic " +
         std::to_string(t.euler_characteristic()) + ", " + std::to_string(t.boundary_loops().size()) +
         " boundary loop(s)";
}

}  // namespace

PreparedScan prepare_scan(const Mesh& input, const ScanOptions& options) {
  PreparedScan out;
  LabeledSurface& s = out.surface;
  s.mesh = input;
  out.validation = validate_and_repair(s.mesh);
  // Handles (genus of the surface with its holes closed: χ + #loops = 2 − 2g): cut open by the hook, whose
  // two new loops per handle are filled below with the holes. Provenance: a duplicated vertex is its input
  // vertex.
  std::optional<Topology> cut_topology;
  std::vector<char> cut_vertex;
  {
    const Topology& t0 = *out.validation.topology;
    const int closed_chi = t0.euler_characteristic() + static_cast<int>(t0.boundary_loops().size());
    if (options.cut_handles && t0.num_components() == 1 && !t0.boundary_loops().empty() && closed_chi < 2) {
      HandleCut c = options.cut_handles(s.mesh);
      const int before = s.mesh.num_vertices();
      cut_vertex.assign(c.mesh.num_vertices(), 0);
      std::vector<int> vm(c.mesh.num_vertices());
      for (int v = 0; v < c.mesh.num_vertices(); ++v) {
        vm[v] = out.validation.vertex_map[c.vertex_of[v]];
        if (v >= before) cut_vertex[v] = cut_vertex[c.vertex_of[v]] = 1;
      }
      out.validation.vertex_map = std::move(vm);
      out.handles_cut = static_cast<int>(c.cycle_lengths.size());
      out.handle_cut_vertices = c.mesh.num_vertices() - before;
      out.handle_cycle_lengths = c.cycle_lengths;
      s.mesh = std::move(c.mesh);
      cut_topology.emplace(s.mesh);
    }
  }
  const int nv0 = s.mesh.num_vertices();
  // Provenance: every kept vertex is its input vertex (bow-tie copies included).
  std::vector<Eigen::Triplet<double>> rows;
  rows.reserve(nv0);
  for (int v = 0; v < nv0; ++v) rows.emplace_back(v, out.validation.vertex_map[v], 1.0);
  const Topology& t = cut_topology ? *cut_topology : *out.validation.topology;
  const auto& loops = t.boundary_loops();
  if (loops.empty())
    throw TopologyError("the scan is a closed surface (" + topo_counts(t) +
                        "): a disk needs an outer boundary to keep; cut it open first");
  int outer = 0;
  std::vector<double> lengths;
  for (const auto& l : loops) lengths.push_back(loop_length(s.mesh, l));
  for (int i = 1; i < static_cast<int>(loops.size()); ++i)
    if (lengths[i] > lengths[outer]) outer = i;
  out.outer_loop_edges = static_cast<int>(loops[outer].size());

  std::vector<std::array<int, 3>> faces;
  std::vector<Eigen::RowVector3d> verts;
  int largest = 0;
  double largest_len = 0;
  for (int li = 0; li < static_cast<int>(loops.size()); ++li) {
    if (li == outer) continue;
    const auto& loop = loops[li];
    const int n = static_cast<int>(loop.size());
    const int faces_before = static_cast<int>(faces.size());
    // Existing faces traverse the loop l_i -> l_{i+1} when `along`; the patch must traverse it the other way.
    bool along = false;
    auto [hb, he] = t.ring_halfedges(loop[0]);
    for (auto h = hb; h != he; ++h)
      if (*h >= 0 && t.head(*h) == loop[1] && t.twin(*h) < 0) along = true;
    Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
    for (int v : loop) c += s.mesh.V.row(v);
    c /= n;
    const int rings =
        std::clamp((n + options.edges_per_ring - 1) / options.edges_per_ring, 1, options.max_rings);
    std::vector<int> prev(loop.begin(), loop.end()), cur(n);
    const auto add_face = [&](int a, int b, int x) {
      if (along)
        faces.push_back({a, b, x});
      else
        faces.push_back({a, x, b});
    };
    for (int r = 1; r <= rings; ++r) {
      const double sr = static_cast<double>(r) / (rings + 1);
      for (int i = 0; i < n; ++i) {
        cur[i] = nv0 + static_cast<int>(verts.size());
        verts.push_back((1 - sr) * s.mesh.V.row(loop[i]) + sr * c);
        const int in_i = out.validation.vertex_map[loop[i]];
        rows.emplace_back(cur[i], in_i, 1 - sr);
        for (int v : loop) rows.emplace_back(cur[i], out.validation.vertex_map[v], sr / n);
      }
      for (int i = 0; i < n; ++i) {
        const int j = (i + 1) % n;
        add_face(prev[j], prev[i], cur[i]);
        add_face(prev[j], cur[i], cur[j]);
      }
      prev = cur;
    }
    const int centre = nv0 + static_cast<int>(verts.size());
    verts.push_back(c);
    for (int v : loop) rows.emplace_back(centre, out.validation.vertex_map[v], 1.0 / n);
    for (int i = 0; i < n; ++i) add_face(prev[(i + 1) % n], prev[i], centre);
    ++out.filled_loops;
    if (!cut_vertex.empty() &&
        std::all_of(loop.begin(), loop.end(), [&](int v) { return cut_vertex[v] != 0; }))
      out.handle_fill_faces += static_cast<int>(faces.size()) - faces_before;
    if (n > largest) largest = n, largest_len = lengths[li];
  }
  const int nv = nv0 + static_cast<int>(verts.size()), nf0 = s.mesh.num_faces();
  const int nf = nf0 + static_cast<int>(faces.size());
  s.mesh.V.conservativeResize(nv, 3);
  for (size_t i = 0; i < verts.size(); ++i) s.mesh.V.row(nv0 + static_cast<int>(i)) = verts[i];
  s.mesh.F.conservativeResize(nf, 3);
  for (size_t i = 0; i < faces.size(); ++i)
    s.mesh.F.row(nf0 + static_cast<int>(i)) << faces[i][0], faces[i][1], faces[i][2];
  s.prolongation.resize(nv, input.num_vertices());
  s.prolongation.setFromTriplets(rows.begin(),
                                 rows.end());  // duplicates (a loop vertex's own column) are summed
  s.prolongation.makeCompressed();
  s.face_origin = out.validation.face_map;
  s.face_origin.resize(nf, -1);
  s.face_labels = Eigen::VectorXi::Zero(nf);
  s.table.entries = {make_label_entry(0, "surface")};
  out.fill_vertex.assign(nv, 0);
  std::fill(out.fill_vertex.begin() + nv0, out.fill_vertex.end(), 1);
  out.fill_faces = nf - nf0;
  out.fill_vertices = nv - nv0;

  const Topology filled(s.mesh);
  if (!filled.is_disk())
    throw TopologyError("the scan is no disk after filling its " + std::to_string(out.filled_loops) +
                        " inner boundary loop(s): " + topo_counts(filled) +
                        "; a disk needs 1, 1 and 1 (a handle, genus > 0, cannot be repaired)");
  out.findings.push_back({"outer_boundary",
                          out.outer_loop_edges,
                          false,
                          "kept the longest boundary loop (" + std::to_string(out.outer_loop_edges) +
                              " edges, length " + std::to_string(lengths[outer]) + ") as the disk's boundary",
                          {{"edges", out.outer_loop_edges}, {"length", lengths[outer]}}});
  if (out.handles_cut > 0) {
    double longest = 0;
    for (double l : out.handle_cycle_lengths) longest = std::max(longest, l);
    out.findings.push_back(
        {"handles_cut",
         out.handles_cut,
         true,
         "cut " + std::to_string(out.handles_cut) +
             " handle(s) (topological noise) open along their shortest non-contractible cycles (the "
             "longest " +
             std::to_string(longest) + "), duplicating " + std::to_string(out.handle_cut_vertices) +
             " vertices, removing 0 faces, and filled the " + std::to_string(2 * out.handles_cut) +
             " new loops with " + std::to_string(out.handle_fill_faces) + " faces, marked as filled",
         {{"handles", out.handles_cut},
          {"longest_cycle", longest},
          {"vertices_duplicated", out.handle_cut_vertices},
          {"faces_removed", out.handle_faces_removed},
          {"faces_added", out.handle_fill_faces}}});
  }
  if (out.filled_loops > 0)
    out.findings.push_back(
        {"holes_filled",
         out.filled_loops,
         true,
         "filled " + std::to_string(out.filled_loops) + " inner boundary loop(s) (the largest " +
             std::to_string(largest) + " edges, length " + std::to_string(largest_len) + ") with " +
             std::to_string(out.fill_faces) + " faces and " + std::to_string(out.fill_vertices) +
             " vertices, marked as filled and left out of the outputs",
         {{"loops", out.filled_loops},
          {"largest_loop_edges", largest},
          {"faces", out.fill_faces},
          {"vertices", out.fill_vertices}}});
  return out;
}

nlohmann::json PreparedScan::to_json() const {
  nlohmann::json j;
  j["input"] = {{"vertices", validation.input_vertices}, {"faces", validation.input_faces}};
  j["validation"] = findings_to_json(validation.findings);
  j["preparation"] = findings_to_json(findings);
  j["disk"] = {{"vertices", surface.mesh.num_vertices()},
               {"faces", surface.mesh.num_faces()},
               {"outer_loop_edges", outer_loop_edges},
               {"filled_loops", filled_loops},
               {"fill_faces", fill_faces},
               {"fill_vertices", fill_vertices}};
  j["handles"] = {{"found", handles_cut},
                  {"cut", handles_cut},
                  {"cycle_lengths", handle_cycle_lengths},
                  {"vertices_duplicated", handle_cut_vertices},
                  {"faces_removed", handle_faces_removed},
                  {"faces_added", handle_fill_faces}};
  return j;
}

UnfilledMesh drop_filled(const LabeledSurface& s) {
  UnfilledMesh u;
  std::vector<int> new_index(s.mesh.num_vertices(), -1);
  for (int f = 0; f < s.mesh.num_faces(); ++f)
    if (f < static_cast<int>(s.face_origin.size()) && s.face_origin[f] >= 0) u.face_of.push_back(f);
  u.mesh.F.resize(static_cast<int>(u.face_of.size()), 3);
  for (size_t i = 0; i < u.face_of.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const int v = s.mesh.F(u.face_of[i], k);
      if (new_index[v] < 0) new_index[v] = static_cast<int>(u.vertex_of.size()), u.vertex_of.push_back(v);
      u.mesh.F(static_cast<int>(i), k) = new_index[v];
    }
  u.mesh.V.resize(static_cast<int>(u.vertex_of.size()), 3);
  for (size_t i = 0; i < u.vertex_of.size(); ++i)
    u.mesh.V.row(static_cast<int>(i)) = s.mesh.V.row(u.vertex_of[i]);
  return u;
}

}  // namespace gcmap
