#include "gcmap/register/label_parts.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace gcmap {
namespace {

int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

struct Part {
  std::vector<int> vertices;
  std::map<std::string, double> around;  ///< neighbouring label name -> edges to it
};

// Large vertex-connected pieces of every used label (one or more), by label name (largest first), each with
// its neighbourhood.
std::map<std::string, std::vector<Part>> label_parts(const Mesh& m, const Labels& l,
                                                     const LabelPartOptions& o) {
  const int n = m.num_vertices();
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  const auto& ids = l.ids;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int u = m.F(f, k), v = m.F(f, (k + 1) % 3);
      if (ids[u] == ids[v]) parent[find_root(parent, u)] = find_root(parent, v);
    }
  // Piece sizes first (one pass, no per-piece containers), then the vertices of the large pieces only.
  std::vector<int> root(n), size(n, 0);
  std::map<int, int> label_count;
  for (int v = 0; v < n; ++v) {
    root[v] = find_root(parent, v);
    if (ids[v] == kUnlabeled) continue;
    ++size[root[v]];
    ++label_count[ids[v]];
  }
  std::map<int, std::vector<int>> roots_of_label;
  for (int r = 0; r < n; ++r) {
    if (root[r] != r || ids[r] == kUnlabeled) continue;
    const double need = std::max<double>(o.min_vertices, o.min_share * label_count[ids[r]]);
    if (size[r] >= need) roots_of_label[ids[r]].push_back(r);
  }
  std::map<std::string, std::vector<Part>> out;
  std::vector<Part*> part_of_root(n, nullptr);
  for (auto& [id, roots] : roots_of_label) {
    const std::string name = l.table.name_of(id);
    if (std::find(o.ignore.begin(), o.ignore.end(), name) != o.ignore.end()) continue;
    std::sort(roots.begin(), roots.end(),
              [&](int a, int b) { return size[a] > size[b] || (size[a] == size[b] && a < b); });
    out[name].resize(roots.size());
  }
  for (auto& [id, roots] : roots_of_label) {
    auto it = out.find(l.table.name_of(id));
    if (it == out.end()) continue;
    for (size_t k = 0; k < roots.size(); ++k) part_of_root[roots[k]] = &it->second[k];
  }
  for (int v = 0; v < n; ++v)
    if (Part* p = part_of_root[root[v]]; p && ids[v] != kUnlabeled) p->vertices.push_back(v);
  // Neighbourhoods: edges from a part's vertex to a vertex of another label, counted by id, named at the end.
  std::map<Part*, std::map<int, double>> around;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int u = m.F(f, k), v = m.F(f, (k + 1) % 3);
      if (ids[u] == ids[v]) continue;
      for (auto [x, y] : {std::pair{u, v}, std::pair{v, u}})
        if (Part* p = part_of_root[root[x]]; p && ids[x] != kUnlabeled) around[p][ids[y]] += 1;
    }
  for (auto& [p, by_id] : around)
    for (auto [id, count] : by_id) p->around[l.table.name_of(id)] += count;
  return out;
}

double cosine(const std::map<std::string, double>& a, const std::map<std::string, double>& b) {
  double ab = 0, aa = 0, bb = 0;
  for (const auto& [k, x] : a) {
    aa += x * x;
    auto it = b.find(k);
    if (it != b.end()) ab += x * it->second;
  }
  for (const auto& [k, y] : b) bb += y * y;
  return aa > 0 && bb > 0 ? ab / std::sqrt(aa * bb) : 0.0;
}

int next_free_id(const LabelTable& t) {
  int id = 0;
  for (const auto& e : t.entries) id = std::max(id, e.id + 1);
  return id;
}

void relabel_part(Labels& l, const Part& p, const std::string& name, int id, const LabelEntry& like) {
  LabelEntry e = like;
  e.id = id;
  e.name = name;
  e.r = static_cast<std::uint8_t>(like.r * 0.7), e.g = static_cast<std::uint8_t>(like.g * 0.7),
  e.b = static_cast<std::uint8_t>(like.b * 0.7);
  l.table.entries.push_back(e);
  for (int v : p.vertices) l.ids[v] = id;
}

// The part of `parts` (one surface) most like `whole` (the other surface's one part), or -1 when none
// resembles it.
int part_most_like(const std::vector<Part>& parts, const Part& whole, double min_similarity, double* best_sim,
                   double* largest_sim) {
  int best = 0;
  std::vector<double> sim;
  for (const Part& p : parts) sim.push_back(cosine(p.around, whole.around));
  for (size_t i = 1; i < parts.size(); ++i)
    if (sim[i] > sim[best]) best = static_cast<int>(i);
  *best_sim = sim[best], *largest_sim = sim[0];
  return sim[best] >= min_similarity ? best : -1;
}

// Gives every large part but `keep` to the neighbouring label it has most edges with (never an ignored one
// while a region borders it), as preparation gives away the pieces it does not keep.
void give_away_parts(Labels& l, const std::vector<Part>& parts, int keep, const LabelPartOptions& o) {
  for (int i = 0; i < static_cast<int>(parts.size()); ++i) {
    if (i == keep) continue;
    const LabelEntry* to = nullptr;
    double most = -1;
    for (const auto& [name, count] : parts[i].around) {
      const bool ignored = std::find(o.ignore.begin(), o.ignore.end(), name) != o.ignore.end();
      const double score = ignored ? count * 1e-9 : count;
      const LabelEntry* e = l.table.find(name);
      if (e && score > most) most = score, to = e;
    }
    if (!to) continue;
    for (int v : parts[i].vertices) l.ids[v] = to->id;
  }
}

}  // namespace

LabelParts split_shared_label_parts(const Mesh& source, const Labels& source_labels, const Mesh& target,
                                    const Labels& target_labels, const LabelPartOptions& o) {
  LabelParts out{source_labels, target_labels, {}};
  const auto pa = label_parts(source, source_labels, o);
  const auto pb = label_parts(target, target_labels, o);
  for (const auto& [name, a] : pa) {
    auto it = pb.find(name);
    if (it == pb.end() || static_cast<int>(std::max(a.size(), it->second.size())) > o.max_parts) continue;
    const auto& b = it->second;
    if (a.size() != b.size()) {
      // In parts on one surface only: keep there the part most like the other surface's region.
      if (a.size() > 1 && b.size() > 1) continue;
      const bool source_split = a.size() > 1;
      LabelPartChoice c{name, source_split ? "source" : "target",
                        static_cast<int>(std::max(a.size(), b.size()))};
      const auto& parts = source_split ? a : b;
      const Part& whole = source_split ? b[0] : a[0];
      Labels& labels = source_split ? out.source : out.target;
      // Always decided here (also when it is the largest): preparation's own choice goes by face area, and
      // two pieces can be alike in size (fsaverage5's DVT: 19 + 19 vertices).
      const int keep = part_most_like(parts, whole, o.min_similarity, &c.similarity, &c.largest_similarity);
      if (keep < 0) continue;
      give_away_parts(labels, parts, keep, o);
      out.kept.push_back(c);
      continue;
    }
    if (a.size() < 2) continue;
    const LabelEntry* ea = source_labels.table.find(name);
    const LabelEntry* eb = target_labels.table.find(name);
    if (!ea || !eb) continue;
    // Every assignment of b's parts to a's; the one with the largest summed similarity.
    std::vector<int> perm(b.size()), best;
    std::iota(perm.begin(), perm.end(), 0);
    double best_sum = -1, best_min = 0;
    do {
      double sum = 0, mn = 1;
      for (size_t i = 0; i < a.size(); ++i) {
        const double s = cosine(a[i].around, b[perm[i]].around);
        sum += s, mn = std::min(mn, s);
      }
      if (sum > best_sum) best_sum = sum, best_min = mn, best = perm;
    } while (std::next_permutation(perm.begin(), perm.end()));
    if (best_min < o.min_similarity) continue;
    // a's largest part keeps the label on both surfaces; the others become "NAME (part k)".
    int id_a = next_free_id(out.source.table), id_b = next_free_id(out.target.table);
    for (size_t i = 1; i < a.size(); ++i) {
      const std::string part = name + " (part " + std::to_string(i + 1) + ")";
      relabel_part(out.source, a[i], part, id_a++, *ea);
      relabel_part(out.target, b[best[i]], part, id_b++, *eb);
    }
    out.split.push_back({name, static_cast<int>(a.size()), best_min});
  }
  return out;
}

}  // namespace gcmap
