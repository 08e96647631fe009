#include "gcmap/synth/synth_differences.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <queue>
#include <random>
#include <set>

#include "gcmap/errors.hpp"

namespace gcmap {
namespace {

// Vertex neighbours (from the faces).
std::vector<std::vector<int>> vertex_neighbours(const Mesh& m) {
  std::vector<std::set<int>> s(m.num_vertices());
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      s[m.F(f, k)].insert(m.F(f, (k + 1) % 3)), s[m.F(f, (k + 1) % 3)].insert(m.F(f, k));
  std::vector<std::vector<int>> out(s.size());
  for (size_t v = 0; v < s.size(); ++v) out[v].assign(s[v].begin(), s[v].end());
  return out;
}

}  // namespace

std::vector<PlantedDifference> plant_differences(const Mesh& mesh, const Eigen::MatrixX3d& sphere,
                                                 Labels& labels, const DifferenceOptions& o) {
  if (labels.ids.size() != mesh.num_vertices() || sphere.rows() != mesh.num_vertices())
    throw InvalidInputError("plant_differences: labels and sphere need one row per vertex");
  std::mt19937_64 rng(o.seed * 0x9E3779B97F4A7C15ull + 101);
  Eigen::VectorXi& id = labels.ids;
  const auto nb = vertex_neighbours(mesh);
  double mean_edge = 0;
  int edges = 0;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    for (int w : nb[v]) mean_edge += (mesh.V.row(v) - mesh.V.row(w)).norm(), ++edges;
  mean_edge /= std::max(edges, 1);
  std::vector<PlantedDifference> out;
  std::set<int> used{0, kUnlabeled};
  // Region adjacency: mesh edges per label pair, and the label triples meeting in a face.
  auto adjacency = [&] {
    std::map<std::pair<int, int>, int> count;
    for (int v = 0; v < mesh.num_vertices(); ++v)
      for (int w : nb[v])
        if (v < w && id[v] != id[w]) ++count[{std::min(id[v], id[w]), std::max(id[v], id[w])}];
    return count;
  };
  auto name = [&](int l) { return labels.table.name_of(l); };
  auto free_region = [&](int l) { return !used.count(l); };
  // Neighbours of a label (to keep differences apart: a used region's neighbours are not used either).
  auto reserve = [&](const std::vector<int>& regs, const std::map<std::pair<int, int>, int>& adj) {
    for (int r : regs) used.insert(r);
    for (const auto& [p, n] : adj)
      for (int r : regs)
        if (p.first == r)
          used.insert(p.second);
        else if (p.second == r)
          used.insert(p.first);
  };

  // Long contacts: B|C boundary (long), A at one of its end nodes, A not adjacent to C's far side... A takes
  // B's band.
  for (int planted = 0; planted < o.long_contacts;) {
    const auto adj = adjacency();
    std::set<std::array<int, 3>> triples;
    for (int f = 0; f < mesh.num_faces(); ++f) {
      std::array<int, 3> t{id[mesh.F(f, 0)], id[mesh.F(f, 1)], id[mesh.F(f, 2)]};
      std::sort(t.begin(), t.end());
      if (t[0] != t[1] && t[1] != t[2]) triples.insert(t);
    }
    std::vector<std::array<int, 3>> cands;  // A, B, C
    for (const auto& t : triples)
      for (int i = 0; i < 3; ++i) {
        const int a = t[i], b = t[(i + 1) % 3], c = t[(i + 2) % 3];
        for (auto [x, y] : {std::pair{b, c}, std::pair{c, b}}) {
          const auto it = adj.find({std::min(x, y), std::max(x, y)});
          if (it != adj.end() && it->second >= o.min_boundary_edges && free_region(a) && free_region(x) &&
              free_region(y))
            cands.push_back({a, x, y});
        }
      }
    if (cands.empty()) break;
    std::shuffle(cands.begin(), cands.end(), rng);
    bool done = false;
    for (const auto& [A, B, C] : cands) {
      // B's vertices within band_width (along mesh edges, inside B) of C become A's.
      std::vector<double> dist(mesh.num_vertices(), 1e300);
      using Item = std::pair<double, int>;
      std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
      for (int v = 0; v < mesh.num_vertices(); ++v)
        if (id[v] == C)
          for (int w : nb[v])
            if (id[w] == B) {
              const double d = (mesh.V.row(v) - mesh.V.row(w)).norm();
              if (d < dist[w]) dist[w] = d, q.push({d, w});
            }
      const double width = o.band_width * mean_edge;
      std::vector<int> band;
      while (!q.empty()) {
        auto [d, v] = q.top();
        q.pop();
        if (d > dist[v] || d > width) continue;
        band.push_back(v);
        for (int w : nb[v])
          if (id[w] == B) {
            const double dw = d + (mesh.V.row(v) - mesh.V.row(w)).norm();
            if (dw < dist[w]) dist[w] = dw, q.push({dw, w});
          }
      }
      int b_left = 0;
      for (int v = 0; v < mesh.num_vertices(); ++v) b_left += id[v] == B;
      if (band.empty() || static_cast<int>(band.size()) * 2 > b_left) continue;  // B must keep most of itself
      bool touches_a = false;
      for (int v : band)
        for (int w : nb[v]) touches_a |= id[w] == A;
      if (!touches_a) continue;
      for (int v : band) id[v] = A;
      out.push_back({"long_contact", {name(A), name(B), name(C)}});
      reserve({A, B, C}, adj);
      done = true;
      break;
    }
    if (!done) break;
    ++planted;
  }

  // Splits: a plane through the region's spherical centroid, in a random direction.
  std::vector<int> regions;
  for (const LabelEntry& e : labels.table.entries) regions.push_back(e.id);
  std::shuffle(regions.begin(), regions.end(), rng);
  int next_id = 0;
  for (const LabelEntry& e : labels.table.entries) next_id = std::max(next_id, e.id + 1);
  std::normal_distribution<double> g(0, 1);
  for (int planted = 0; planted < o.splits;) {
    const auto adj = adjacency();
    bool done = false;
    for (int X : regions) {
      if (!free_region(X)) continue;
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      int n = 0;
      for (int v = 0; v < mesh.num_vertices(); ++v)
        if (id[v] == X) c += sphere.row(v).transpose(), ++n;
      if (n < 12) continue;
      c.normalize();
      Eigen::Vector3d d(g(rng), g(rng), g(rng));
      d = (d - d.dot(c) * c).normalized();
      int moved = 0;
      for (int v = 0; v < mesh.num_vertices(); ++v)
        if (id[v] == X && sphere.row(v).dot(d) > 0) id[v] = next_id, ++moved;
      if (moved == 0 || moved == n) {
        for (int v = 0; v < mesh.num_vertices(); ++v)
          if (id[v] == next_id) id[v] = X;
        continue;
      }
      labels.table.entries.push_back(make_label_entry(next_id, name(X) + "_b"));
      used.insert(next_id);
      out.push_back({"split", {name(X), name(X) + "_b"}});
      reserve({X}, adj);
      ++next_id;
      done = true;
      break;
    }
    if (!done) break;
    ++planted;
  }

  // Missing regions: grown over by their neighbours (multi-source breadth-first from the region's boundary).
  for (int planted = 0; planted < o.missing;) {
    const auto adj = adjacency();
    bool done = false;
    for (int X : regions) {
      if (!free_region(X) || !labels.table.find(X)) continue;
      std::vector<int> frontier;
      int n = 0;
      for (int v = 0; v < mesh.num_vertices(); ++v)
        if (id[v] == X) {
          ++n;
          for (int w : nb[v])
            if (id[w] != X && id[w] != 0 && id[w] != kUnlabeled) {
              frontier.push_back(v);
              break;
            }
        }
      if (n == 0 || frontier.empty()) continue;
      // Each X vertex takes the label of the first non-X neighbour reached.
      std::queue<int> q;
      for (int v : frontier) {
        for (int w : nb[v])
          if (id[w] != X && id[w] != 0 && id[w] != kUnlabeled) {
            id[v] = id[w];
            break;
          }
      }
      for (int v : frontier) q.push(v);
      while (!q.empty()) {
        const int v = q.front();
        q.pop();
        for (int w : nb[v])
          if (id[w] == X) id[w] = id[v], q.push(w);
      }
      out.push_back({"missing", {name(X)}});
      reserve({X}, adj);
      done = true;
      break;
    }
    if (!done) break;
    ++planted;
  }
  return out;
}

}  // namespace gcmap
