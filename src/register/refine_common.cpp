#include "refine_common.hpp"

#include <algorithm>

namespace gcmap::refine_detail {

std::string nm(const LabelTable& t, int l) {
  return l == kOutsideRegion ? std::string("<outside>") : t.name_of(l);
}

Pair pair_of(const AtlasGraph& g, const LabelTable& t, int e) {
  std::string a = nm(t, g.edges[e].left), b = nm(t, g.edges[e].right);
  if (b < a) std::swap(a, b);
  return {a, b};
}

PairCounts pair_counts(const AtlasGraph& g, const LabelTable& t) {
  PairCounts c;
  for (int e = 0; e < static_cast<int>(g.edges.size()); ++e) ++c[pair_of(g, t, e)];
  return c;
}

int count_of(const PairCounts& c, const Pair& p) {
  auto it = c.find(p);
  return it == c.end() ? 0 : it->second;
}

// Labels of the face sectors around v in counter-clockwise order; the boundary gap counts as kOutsideRegion.
std::vector<int> sectors(const Topology& t, const Eigen::VectorXi& fl, int v) {
  std::vector<int> s;
  auto [hb, he] = t.ring_halfedges(v);
  for (const int* h = hb; h != he; ++h) {
    const int l = *h < 0 ? kOutsideRegion : fl[Topology::face_of(*h)];
    if (s.empty() || s.back() != l) s.push_back(l);
  }
  while (s.size() > 1 && s.front() == s.back()) s.pop_back();
  return s;
}

// At a node where the sectors of l and r are neighbours: the sector beyond l and the one beyond r (away from
// each other). {kUnlabeled, kUnlabeled} when the node has fewer than three sectors or l or r occurs twice.
std::pair<int, int> beyond(const std::vector<int>& s, int l, int r) {
  const int n = static_cast<int>(s.size());
  if (n < 3 || std::count(s.begin(), s.end(), l) != 1 || std::count(s.begin(), s.end(), r) != 1)
    return {kUnlabeled, kUnlabeled};
  for (int i = 0; i < n; ++i) {
    if (s[i] == l && s[(i + 1) % n] == r) return {s[(i + n - 1) % n], s[(i + 2) % n]};
    if (s[i] == r && s[(i + 1) % n] == l) return {s[(i + 2) % n], s[(i + n - 1) % n]};
  }
  return {kUnlabeled, kUnlabeled};
}

}  // namespace gcmap::refine_detail
