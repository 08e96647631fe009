#include "gcmap/prepare/clean_regions.hpp"

#include <algorithm>
#include <map>
#include <numeric>
#include <string>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap {
namespace {

struct Piece {
  int label;
  double area;
  std::vector<int> faces;
};

// Edge-connected pieces of equal label.
std::vector<Piece> label_pieces(const Topology& t, const Eigen::VectorXi& fl, const Eigen::VectorXd& area) {
  const int nf = t.num_faces();
  std::vector<int> piece(nf, -1), queue;
  std::vector<Piece> out;
  for (int f0 = 0; f0 < nf; ++f0) {
    if (piece[f0] >= 0) continue;
    Piece p{fl[f0], 0.0, {}};
    const int id = static_cast<int>(out.size());
    piece[f0] = id;
    queue.assign(1, f0);
    for (size_t q = 0; q < queue.size(); ++q) {
      const int f = queue[q];
      p.area += area[f];
      p.faces.push_back(f);
      for (int k = 0; k < 3; ++k) {
        const int tw = t.twin(3 * f + k);
        if (tw < 0) continue;
        const int g = Topology::face_of(tw);
        if (piece[g] < 0 && fl[g] == fl[f]) {
          piece[g] = id;
          queue.push_back(g);
        }
      }
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace

std::vector<int> fragmented_labels(const Mesh& mesh, const Eigen::VectorXi& fl) {
  return fragmented_labels(mesh, Topology(mesh), fl);
}

std::vector<int> fragmented_labels(const Mesh& mesh, const Topology& t, const Eigen::VectorXi& fl) {
  std::map<int, int> count;
  for (const auto& p : label_pieces(t, fl, face_areas(mesh))) ++count[p.label];
  std::vector<int> out;
  for (auto [l, c] : count)
    if (c > 1) out.push_back(l);
  return out;
}

std::vector<Finding> clean_regions(LabeledSurface& s, const Topology& t, const std::set<int>& cut_labels,
                                   const CleanOptions& options) {
  const Eigen::VectorXd area = face_areas(s.mesh);
  const double total_area = area.sum();
  auto& fl = s.face_labels;
  std::vector<char> touched(s.mesh.num_faces(), 0);
  long islands = 0, island_faces = 0, cut_islands = 0, fan_fixes = 0, fan_faces = 0, merged_small = 0;
  auto edge_length = [&](int h) { return (s.mesh.V.row(t.head(h)) - s.mesh.V.row(t.tail(h))).norm(); };
  auto relabel = [&](const std::vector<int>& faces, int to) {
    for (int f : faces) {
      fl[f] = to;
      touched[f] = 1;
    }
  };
  bool clean = false;
  int iter = 0;
  for (; iter < options.max_iterations && !clean; ++iter) {
    clean = true;
    // 1. Every label one piece: relabel all but the largest piece (all pieces of cut labels).
    std::vector<Piece> pieces = label_pieces(t, fl, area);
    std::map<int, int> largest;
    std::map<int, long> label_faces;
    for (int i = 0; i < static_cast<int>(pieces.size()); ++i) {
      label_faces[pieces[i].label] += static_cast<long>(pieces[i].faces.size());
      auto it = largest.find(pieces[i].label);
      if (it == largest.end() || pieces[i].area > pieces[it->second].area) largest[pieces[i].label] = i;
    }
    std::vector<int> order;
    for (int i = 0; i < static_cast<int>(pieces.size()); ++i) {
      const int l = pieces[i].label;
      const bool small = label_faces[l] < options.min_region_faces;
      if (cut_labels.count(l) || largest[l] != i || small) order.push_back(i);
    }
    std::sort(order.begin(), order.end(), [&](int a, int b) { return pieces[a].area < pieces[b].area; });
    for (int i : order) {
      const Piece& p = pieces[i];
      const int own = fl[p.faces[0]];
      std::map<int, double> shared;
      for (int f : p.faces)
        for (int k = 0; k < 3; ++k) {
          const int tw = t.twin(3 * f + k);
          if (tw < 0) continue;
          const int l = fl[Topology::face_of(tw)];
          if (l != own) shared[l] += edge_length(3 * f + k);
        }
      int best = own;
      double best_len = -1;
      for (auto [l, len] : shared) {
        // Never grow a medial-wall label while a real region borders the piece.
        const double score = cut_labels.count(l) ? len * 1e-9 : len;
        if (score > best_len) best_len = score, best = l;
      }
      if (best == own) continue;  // the piece borders nothing but itself and the mesh boundary
      relabel(p.faces, best);
      clean = false;
      if (cut_labels.count(p.label))
        ++cut_islands;
      else if (largest[p.label] == i)
        ++merged_small;
      else
        ++islands;
      island_faces += static_cast<long>(p.faces.size());
    }
    if (!clean) continue;
    // 2. One fan per label around each vertex.
    std::vector<int> ring_faces, run_start, run_label;
    for (int v = 0; v < s.mesh.num_vertices(); ++v) {
      auto [hb, he] = t.ring_halfedges(v);
      ring_faces.clear();
      for (const int* p = hb; p != he; ++p)
        if (*p >= 0) ring_faces.push_back(Topology::face_of(*p));
      const int n = static_cast<int>(ring_faces.size());
      if (n < 2) continue;
      const bool cyclic = !t.is_boundary_vertex(v);
      // Runs of equal label; for a cyclic ring start at a label change.
      int shift = 0;
      if (cyclic) {
        while (shift < n && fl[ring_faces[shift]] == fl[ring_faces[(shift + n - 1) % n]]) ++shift;
        if (shift == n) continue;  // one label all around
      }
      run_start.clear();
      run_label.clear();
      for (int i = 0; i < n; ++i) {
        const int f = ring_faces[(i + shift) % n];
        if (i == 0 || fl[f] != run_label.back()) {
          run_start.push_back(i);
          run_label.push_back(fl[f]);
        }
      }
      const int runs = static_cast<int>(run_label.size());
      // Find a label with two runs; relabel its shorter run to the preceding run's label.
      int fix = -1;
      for (int a = 0; a < runs && fix < 0; ++a)
        for (int b = a + 1; b < runs && fix < 0; ++b)
          if (run_label[a] == run_label[b]) {
            const int len_a = (a + 1 < runs ? run_start[a + 1] : n) - run_start[a];
            const int len_b = (b + 1 < runs ? run_start[b + 1] : n) - run_start[b];
            fix = len_a <= len_b ? a : b;
          }
      if (fix < 0) continue;
      const int end = fix + 1 < runs ? run_start[fix + 1] : n;
      int to = fix > 0 ? run_label[fix - 1] : (cyclic ? run_label[runs - 1] : run_label[fix + 1]);
      if (cut_labels.count(to) && fix + 1 < runs && !cut_labels.count(run_label[fix + 1]))
        to = run_label[fix + 1];
      std::vector<int> faces;
      for (int i = run_start[fix]; i < end; ++i) faces.push_back(ring_faces[(i + shift) % n]);
      relabel(faces, to);
      ++fan_fixes;
      fan_faces += static_cast<long>(faces.size());
      clean = false;
    }
  }
  if (!clean) {
    std::string which;
    for (int l : fragmented_labels(s.mesh, fl)) which += (which.empty() ? "" : ", ") + s.table.name_of(l);
    throw TopologyError("region clean-up did not converge after " + std::to_string(options.max_iterations) +
                        " rounds" +
                        (which.empty() ? std::string() : "; labels still in several pieces: " + which));
  }
  std::vector<int> changed;
  for (int f = 0; f < static_cast<int>(touched.size()); ++f)
    if (touched[f]) changed.push_back(f);
  std::vector<Finding> out;
  auto pct = [&](double x) { return std::to_string(100.0 * x) + "%"; };
  if (islands)
    out.push_back({"islands", islands, true,
                   std::to_string(islands) + " detached label pieces relabelled to their main neighbour"});
  if (cut_islands)
    out.push_back({"cut_islands", cut_islands, true,
                   std::to_string(cut_islands) + " medial-wall islands relabelled to their main neighbour"});
  if (merged_small)
    out.push_back({"small_regions", merged_small, true,
                   std::to_string(merged_small) + " regions below the minimum size merged"});
  if (fan_fixes)
    out.push_back({"fans",
                   fan_fixes,
                   true,
                   std::to_string(fan_fixes) + " vertices where a label touched in several fans (" +
                       std::to_string(fan_faces) + " faces relabelled)",
                   {{"faces", double(fan_faces)}}});
  double changed_area = 0;
  for (int f : changed) changed_area += area[f];
  const double share = total_area > 0 ? changed_area / total_area : 0;
  out.push_back({"relabeled",
                 static_cast<long>(changed.size()),
                 !changed.empty(),
                 std::to_string(changed.size()) + " faces relabelled in " + std::to_string(iter) +
                     " rounds (" + pct(share) + " of the area)",
                 {{"area_fraction", share}, {"rounds", double(iter)}}});
  return out;
}

}  // namespace gcmap
