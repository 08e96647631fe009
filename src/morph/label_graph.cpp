// Feature graphs from label images: boundary cracks between pixels of different labels traced into chains
// between junctions, matched between the two images by the labels around each junction.
#include "gcmap/morph/label_graph.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "gcmap/errors.hpp"

namespace gcmap::morph {
namespace {

// One image's graph: junction and corner nodes (keyed), chains between them (crack polylines).
struct Chain {
  int from = -1, to = -1, left = -1, right = -1;  // node indices; labels (−1: outside)
  std::vector<Eigen::Vector2d> points;
};
struct ImageGraph {
  std::vector<std::vector<int>> node_keys;
  std::vector<Eigen::Vector2d> node_at;
  std::vector<Chain> chains;
};

ImageGraph trace_graph(const LabelImage& im, const std::string& name) {
  const int W = im.width, H = im.height;
  auto lab = [&](int x, int y) { return x >= 0 && y >= 0 && x < W && y < H ? im.at(x, y) : -1; };
  // Direction d: 0 right, 1 down, 2 left, 3 up (screen coordinates, y down).
  const int dx[4] = {1, 0, -1, 0}, dy[4] = {0, 1, 0, -1};
  auto has = [&](int i, int j, int d) {
    switch (d) {
      case 0:
        return i < W && lab(i, j - 1) != lab(i, j);
      case 1:
        return j < H && lab(i - 1, j) != lab(i, j);
      case 2:
        return i > 0 && lab(i - 1, j - 1) != lab(i - 1, j);
      default:
        return j > 0 && lab(i - 1, j - 1) != lab(i, j - 1);
    }
  };
  // Pixels on the left and the right of a step from (i, j) in direction d (on screen).
  auto sides = [&](int i, int j, int d) -> std::pair<int, int> {
    switch (d) {
      case 0:
        return {lab(i, j - 1), lab(i, j)};
      case 1:
        return {lab(i, j), lab(i - 1, j)};
      case 2:
        return {lab(i - 1, j), lab(i - 1, j - 1)};
      default:
        return {lab(i - 1, j - 1), lab(i, j - 1)};
    }
  };
  auto vid = [&](int i, int j) { return j * (W + 1) + i; };
  std::vector<char> hvis(static_cast<size_t>(W) * (H + 1), 0), vvis(static_cast<size_t>(W + 1) * H, 0);
  auto visited = [&](int i, int j, int d) -> char& {
    switch (d) {
      case 0:
        return hvis[static_cast<size_t>(j) * W + i];
      case 2:
        return hvis[static_cast<size_t>(j) * W + i - 1];
      case 1:
        return vvis[static_cast<size_t>(j) * (W + 1) + i];
      default:
        return vvis[static_cast<size_t>(j - 1) * (W + 1) + i];
    }
  };
  auto pixel = [&](int i, int j) {
    return Eigen::Vector2d(std::clamp(i - 0.5, 0.0, W - 1.0), std::clamp(j - 0.5, 0.0, H - 1.0));
  };
  ImageGraph g;
  std::vector<int> node_of(static_cast<size_t>(W + 1) * (H + 1), -1);
  std::map<std::vector<int>, std::pair<int, int>> seen;
  const int corner_i[4] = {0, W, W, 0}, corner_j[4] = {0, 0, H, H};
  for (int j = 0; j <= H; ++j)
    for (int i = 0; i <= W; ++i) {
      int degree = 0;
      for (int d = 0; d < 4; ++d) degree += has(i, j, d);
      int corner = -1;
      for (int k = 0; k < 4; ++k)
        if (i == corner_i[k] && j == corner_j[k]) corner = k;
      if (degree < 3 && corner < 0) continue;
      std::vector<int> key;
      if (corner >= 0) {
        key = {1, corner};
      } else {
        std::vector<int> cyc = {lab(i - 1, j - 1), lab(i, j - 1), lab(i, j), lab(i - 1, j)}, c;
        for (size_t k = 0; k < 4; ++k)
          if (cyc[k] != cyc[(k + 3) % 4]) c.push_back(cyc[k]);
        std::vector<int> best = c;
        for (size_t r = 1; r < c.size(); ++r) {
          std::rotate(c.begin(), c.begin() + 1, c.end());
          best = std::min(best, c);
        }
        key = {2};
        key.insert(key.end(), best.begin(), best.end());
      }
      if (auto [it, fresh] = seen.try_emplace(key, i, j); !fresh) {
        std::string labels;
        for (size_t k = 1; k < key.size(); ++k)
          labels += (k > 1 ? ", " : "") + (key[k] < 0 ? std::string("outside") : im.names[key[k]]);
        throw InvalidInputError(
            name + ": labels " + labels + " meet twice in the same order (at pixel corners (" +
            std::to_string(it->second.first) + ", " + std::to_string(it->second.second) + ") and (" +
            std::to_string(i) + ", " + std::to_string(j) + ")): the junctions cannot be told apart");
      }
      node_of[vid(i, j)] = static_cast<int>(g.node_keys.size());
      g.node_keys.push_back(key);
      g.node_at.push_back(pixel(i, j));
    }
  // Trace from every node along every unvisited crack.
  for (int j = 0; j <= H; ++j)
    for (int i = 0; i <= W; ++i) {
      const int n0 = node_of[vid(i, j)];
      if (n0 < 0) continue;
      for (int d0 = 0; d0 < 4; ++d0) {
        if (!has(i, j, d0) || visited(i, j, d0)) continue;
        Chain c;
        c.from = n0;
        std::tie(c.left, c.right) = sides(i, j, d0);
        int ci = i, cj = j, d = d0;
        c.points.push_back(pixel(ci, cj));
        for (;;) {
          visited(ci, cj, d) = 1;
          ci += dx[d], cj += dy[d];
          c.points.push_back(pixel(ci, cj));
          if (node_of[vid(ci, cj)] >= 0) break;
          int next = -1;
          for (int e = 0; e < 4; ++e)
            if (e != (d + 2) % 4 && has(ci, cj, e)) next = e;
          d = next;
        }
        c.to = node_of[vid(ci, cj)];
        g.chains.push_back(std::move(c));
      }
    }
  // A crack never reached lies on a loop without a node: a label enclosed by one other (clean_label_image
  // splits those).
  for (int j = 0; j <= H; ++j)
    for (int i = 0; i < W; ++i)
      if (has(i, j, 0) && !hvis[static_cast<size_t>(j) * W + i])
        throw InvalidInputError(name + ": a label boundary near pixel (" + std::to_string(i) + ", " +
                                std::to_string(j) + ") is a closed loop without a junction");
  return g;
}

// Douglas–Peucker of points[a..b] (ends kept), appending the kept interior points in order.
void simplify(const std::vector<Eigen::Vector2d>& p, size_t a, size_t b, double tol,
              std::vector<Eigen::Vector2d>& out) {
  if (b <= a + 1) return;
  const Eigen::Vector2d u = p[b] - p[a];
  const double len = u.norm();
  double worst = -1;
  size_t at = a;
  for (size_t k = a + 1; k < b; ++k) {
    const Eigen::Vector2d v = p[k] - p[a];
    const double d = len > 0 ? std::abs(u.x() * v.y() - u.y() * v.x()) / len : v.norm();
    if (d > worst) worst = d, at = k;
  }
  if (worst <= tol) return;
  simplify(p, a, at, tol, out);
  out.push_back(p[at]);
  simplify(p, at, b, tol, out);
}

// Faces with two edges on region boundaries ("ears" of a boundary chain: a, b, c consecutive on it) lose all
// their area when the map straightens the chain; each such face is flipped with its neighbour across the
// third edge when the two new faces keep a positive area in the image, so that every face touches the
// region's interior. `regions`: per face its mesh region (triangulate_image's). Returns the flips made.
int flip_boundary_ears(Mesh& mesh, const Eigen::VectorXi& regions) {
  auto area = [&](int a, int b, int c) {
    const Eigen::RowVector3d u = mesh.V.row(b) - mesh.V.row(a), v = mesh.V.row(c) - mesh.V.row(a);
    return u.x() * v.y() - u.y() * v.x();
  };
  int flips = 0;
  for (int pass = 0; pass < 8; ++pass) {
    std::map<std::pair<int, int>, int> face_of;  // directed edge -> face
    for (int f = 0; f < mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) face_of[{mesh.F(f, k), mesh.F(f, (k + 1) % 3)}] = f;
    auto across = [&](int, int u, int v) {  // face on the other side of edge u->v, −1 at the border
      const auto it = face_of.find({v, u});
      return it == face_of.end() ? -1 : it->second;
    };
    std::vector<char> touched(mesh.num_faces(), 0);
    int made = 0;
    for (int f = 0; f < mesh.num_faces(); ++f) {
      if (touched[f]) continue;
      int graph_edges = 0, free_k = -1;
      for (int k = 0; k < 3; ++k) {
        const int g = across(f, mesh.F(f, k), mesh.F(f, (k + 1) % 3));
        if (g < 0 || regions[g] != regions[f])
          ++graph_edges;
        else
          free_k = k;
      }
      if (graph_edges != 2 || free_k < 0) continue;
      // f = (c, a, b) with the free edge c->a; its neighbour (a, c, d).
      const int c = mesh.F(f, free_k), a = mesh.F(f, (free_k + 1) % 3), b = mesh.F(f, (free_k + 2) % 3);
      const int g = across(f, c, a);
      if (touched[g]) continue;
      int d = -1;
      for (int k = 0; k < 3; ++k)
        if (mesh.F(g, k) != a && mesh.F(g, k) != c) d = mesh.F(g, k);
      if (area(b, c, d) <= 0 || area(b, d, a) <= 0) continue;
      mesh.F.row(f) << b, c, d;
      mesh.F.row(g) << b, d, a;
      touched[f] = touched[g] = 1;
      ++made;
    }
    flips += made;
    if (!made) break;
  }
  return flips;
}

struct Matched {
  FeatureGraph graph;  // nodes first (canonical ids), then polyline points
  int nodes = 0;
  std::vector<std::vector<int>> region_nodes;  // per label: node ids on its boundary
};

// The canonical node ids of one image's graph given the sorted key lists of both, and its feature graph.
Matched build(const LabelImage& im, const ImageGraph& g, const std::map<std::vector<int>, int>& node_id,
              const std::map<std::array<int, 4>, int>& chain_rank,
              const std::vector<std::array<int, 4>>& chain_key, const std::vector<bool>& reversed,
              int edge_points, double tol, int labels) {
  Matched m;
  const int basic = static_cast<int>(node_id.size());
  m.nodes = basic + static_cast<int>(chain_rank.size()) * edge_points;
  std::vector<Eigen::Vector2d> pts(m.nodes);
  for (size_t n = 0; n < g.node_keys.size(); ++n) pts[node_id.at(g.node_keys[n])] = g.node_at[n];
  std::vector<std::array<int, 2>> edges;
  m.region_nodes.assign(labels, {});
  std::vector<std::set<int>> around(labels);
  for (size_t ci = 0; ci < g.chains.size(); ++ci) {
    const Chain& c = g.chains[ci];
    std::vector<Eigen::Vector2d> p;
    for (const auto& q : c.points)
      if (p.empty() || (q - p.back()).norm() > 1e-9) p.push_back(q);
    if (reversed[ci]) std::reverse(p.begin(), p.end());
    const int rank = chain_rank.at(chain_key[ci]);
    const int a = node_id.at(g.node_keys[reversed[ci] ? c.to : c.from]);
    const int b = node_id.at(g.node_keys[reversed[ci] ? c.from : c.to]);
    // Edge points at equal arc-length fractions, inserted into the polyline.
    std::vector<double> s(p.size(), 0.0);
    for (size_t k = 1; k < p.size(); ++k) s[k] = s[k - 1] + (p[k] - p[k - 1]).norm();
    std::vector<Eigen::Vector2d> q;
    std::vector<int> q_node;  // node id of q[k] or −1
    q.push_back(p[0]), q_node.push_back(a);
    size_t k = 1;
    for (int e = 1; e <= edge_points; ++e) {
      const double target = s.back() * e / (edge_points + 1);
      while (k < p.size() && s[k] < target) q.push_back(p[k]), q_node.push_back(-1), ++k;
      const double f = s[k] > s[k - 1] ? (target - s[k - 1]) / (s[k] - s[k - 1]) : 0.0;
      const Eigen::Vector2d at = p[k - 1] + f * (p[k] - p[k - 1]);
      const int id = basic + rank * edge_points + (e - 1);
      pts[id] = at;
      if ((at - q.back()).norm() < 1e-9 && q_node.back() < 0)
        q.back() = at, q_node.back() = id;
      else
        q.push_back(at), q_node.push_back(id);
      if (k < p.size() && (p[k] - at).norm() < 1e-9) ++k;
    }
    while (k < p.size()) q.push_back(p[k]), q_node.push_back(-1), ++k;
    q_node.back() = b;
    // Simplified between consecutive nodes; every kept point becomes a graph point.
    int prev = a;
    size_t start = 0;
    for (size_t t = 1; t < q.size(); ++t) {
      if (q_node[t] < 0) continue;
      std::vector<Eigen::Vector2d> kept;
      simplify(q, start, t, tol, kept);
      for (const auto& x : kept) {
        const int id = static_cast<int>(pts.size());
        pts.push_back(x);
        edges.push_back({prev, id});
        prev = id;
      }
      edges.push_back({prev, q_node[t]});
      prev = q_node[t], start = t;
    }
    for (int side : {c.left, c.right})
      if (side >= 0) {
        around[side].insert(a), around[side].insert(b);
        for (int e = 0; e < edge_points; ++e) around[side].insert(basic + rank * edge_points + e);
      }
  }
  for (int l = 0; l < labels; ++l) m.region_nodes[l].assign(around[l].begin(), around[l].end());
  m.graph.width = im.width, m.graph.height = im.height;
  m.graph.points.resize(static_cast<int>(pts.size()), 2);
  for (size_t i = 0; i < pts.size(); ++i) m.graph.points.row(static_cast<int>(i)) = pts[i].transpose();
  m.graph.landmarks = m.nodes;
  m.graph.edges = edges;
  for (int c = 0; c < 4; ++c) m.graph.corners[c] = node_id.at({1, c});
  return m;
}

std::string describe(const std::vector<int>& key, const LabelImage& im) {
  if (key[0] == 1) return "corner " + std::to_string(key[1]);
  std::string s = "the junction of ";
  for (size_t k = 1; k < key.size(); ++k)
    s += (k > 1 ? ", " : "") + (key[k] < 0 ? std::string("outside") : im.names[key[k]]);
  return s;
}

}  // namespace

LabelGraphPair label_graph_pair(LabelImage a, LabelImage b, const std::string& name_a,
                                const std::string& name_b, const ImageMeshOptions& mesh,
                                const LabelGraphOptions& o) {
  if (a.width != b.width || a.height != b.height)
    throw InvalidInputError(name_a + " is " + std::to_string(a.width) + "×" + std::to_string(a.height) +
                            ", " + name_b + " is " + std::to_string(b.width) + "×" +
                            std::to_string(b.height) + ": label images of a pair must have the same size");
  auto diff = [](const LabelImage& x, const LabelImage& y) {
    std::string s;
    for (const std::string& n : x.names)
      if (std::find(y.names.begin(), y.names.end(), n) == y.names.end()) s += (s.empty() ? "" : " ") + n;
    return s;
  };
  auto same_sets = [&](const char* when) {
    if (a.names == b.names) return;
    const std::string only_a = diff(a, b), only_b = diff(b, a);
    throw InvalidInputError(name_a + " and " + name_b + " have different label sets" + when + ": " +
                            (only_a.empty() ? "" : "only in " + name_a + ": " + only_a) +
                            (only_a.empty() || only_b.empty() ? "" : "; ") +
                            (only_b.empty() ? "" : "only in " + name_b + ": " + only_b));
  };
  same_sets("");
  if (o.edge_points < 0 || o.edge_points > 100)
    throw InvalidInputError("edge points must be between 0 and 100");
  if (o.island_sectors < 3 || o.island_sectors > 64)
    throw InvalidInputError("island sectors must be between 3 and 64");
  LabelGraphPair r;
  r.cleanup_a = clean_label_image(a, name_a, o.island_sectors);
  r.cleanup_b = clean_label_image(b, name_b, o.island_sectors);
  same_sets(" after cleaning (a label enclosed by another in one image only)");
  const ImageGraph ga = trace_graph(a, name_a), gb = trace_graph(b, name_b);
  // Nodes matched by key.
  std::set<std::vector<int>> ka(ga.node_keys.begin(), ga.node_keys.end()),
      kb(gb.node_keys.begin(), gb.node_keys.end());
  for (const auto& k : ka)
    if (!kb.count(k))
      throw InvalidInputError("the label graphs differ: " + describe(k, a) + " is in " + name_a +
                              " but not in " + name_b);
  for (const auto& k : kb)
    if (!ka.count(k))
      throw InvalidInputError("the label graphs differ: " + describe(k, b) + " is in " + name_b +
                              " but not in " + name_a);
  std::map<std::vector<int>, int> node_id;
  for (const auto& k : ka) node_id.emplace(k, static_cast<int>(node_id.size()));
  // Chains keyed by (from, to, left, right) in the orientation that makes the key smaller.
  auto chain_keys = [&](const ImageGraph& g, const std::string& name, std::vector<std::array<int, 4>>& keys,
                        std::vector<bool>& rev) {
    std::set<std::array<int, 4>> seen;
    for (const Chain& c : g.chains) {
      const std::array<int, 4> f = {node_id.at(g.node_keys[c.from]), node_id.at(g.node_keys[c.to]), c.left,
                                    c.right};
      const std::array<int, 4> b2 = {f[1], f[0], c.right, c.left};
      rev.push_back(b2 < f);
      keys.push_back(std::min(f, b2));
      if (!seen.insert(keys.back()).second)
        throw InvalidInputError(
            name + ": two boundaries between the same junctions with the same labels on each side");
    }
    return seen;
  };
  std::vector<std::array<int, 4>> cka, ckb;
  std::vector<bool> ra, rb;
  const auto sa = chain_keys(ga, name_a, cka, ra), sb = chain_keys(gb, name_b, ckb, rb);
  if (sa != sb)
    throw InvalidInputError("the label graphs of " + name_a + " and " + name_b +
                            " differ: " + std::to_string(sa.size()) + " and " + std::to_string(sb.size()) +
                            " boundary edges, not joining the same junctions");
  std::map<std::array<int, 4>, int> rank;
  for (const auto& k : sa) rank.emplace(k, static_cast<int>(rank.size()));
  const int L = static_cast<int>(a.names.size());
  // Triangulate; a tolerance that makes two simplified boundaries cross is halved (0: the pixel staircase
  // itself).
  for (double tol = o.tolerance;; tol = tol > 0.1 ? tol / 2 : 0) {
    const Matched ma = build(a, ga, node_id, rank, cka, ra, o.edge_points, tol, L);
    const Matched mb = build(b, gb, node_id, rank, ckb, rb, o.edge_points, tol, L);
    ImageMesh ta, tb;
    try {
      ta = triangulate_image(ma.graph, mesh);
      tb = triangulate_image(mb.graph, mesh);
    } catch (const InvalidInputError&) {
      if (tol == 0) throw;
      continue;
    }
    flip_boundary_ears(ta.mesh, ta.face_regions);
    flip_boundary_ears(tb.mesh, tb.face_regions);
    // Faces labelled by the label under their centroid, by majority per mesh region.
    auto relabel = [&](ImageMesh& t, const Matched& m, const LabelImage& im, const std::string& name) {
      std::vector<std::map<int, int>> votes(t.regions);
      for (int f = 0; f < t.mesh.num_faces(); ++f) {
        Eigen::RowVector3d c =
            (t.mesh.V.row(t.mesh.F(f, 0)) + t.mesh.V.row(t.mesh.F(f, 1)) + t.mesh.V.row(t.mesh.F(f, 2))) / 3;
        const int x = std::clamp(static_cast<int>(std::lround(c.x())), 0, im.width - 1);
        const int y = std::clamp(static_cast<int>(std::lround(c.y())), 0, im.height - 1);
        ++votes[t.face_regions[f]][im.at(x, y)];
      }
      std::vector<int> label_of(t.regions);
      std::vector<int> used(L, 0);
      for (int g = 0; g < t.regions; ++g) {
        int best = -1, n = -1;
        for (const auto& [l, k] : votes[g])
          if (k > n) best = l, n = k;
        label_of[g] = best, ++used[best];
      }
      for (int l = 0; l < L; ++l)
        if (used[l] != 1)
          throw InvalidInputError(name + ": label " + im.names[l] + " gives " + std::to_string(used[l]) +
                                  " mesh regions");
      for (int f = 0; f < t.mesh.num_faces(); ++f) t.face_regions[f] = label_of[t.face_regions[f]];
      t.regions = L;
      t.region_keys = m.region_nodes;
      std::vector<int> pv(t.point_vertex.begin(), t.point_vertex.begin() + m.nodes);
      t.point_vertex = pv;
      t.vertex_point.assign(t.mesh.num_vertices(), -1);
      t.pinned.assign(t.mesh.num_vertices(), 0);
      for (int p = 0; p < m.nodes; ++p) t.vertex_point[pv[p]] = p, t.pinned[pv[p]] = 1;
    };
    relabel(ta, ma, a, name_a);
    relabel(tb, mb, b, name_b);
    r.a = std::move(ta), r.b = std::move(tb);
    auto nodes_only = [](const Matched& m) {
      FeatureGraph g;
      g.width = m.graph.width, g.height = m.graph.height;
      g.points = m.graph.points.topRows(m.nodes);
      g.landmarks = m.nodes;
      g.corners = m.graph.corners;
      return g;
    };
    r.nodes_a = nodes_only(ma), r.nodes_b = nodes_only(mb);
    r.nodes = ma.nodes;
    r.junctions = static_cast<int>(node_id.size()) - 4;
    r.edges = static_cast<int>(rank.size());
    r.tolerance = tol;
    break;
  }
  for (int l = 0; l < L; ++l)
    r.table.entries.push_back({l, a.names[l], a.colours[l][0], a.colours[l][1], a.colours[l][2], 255});
  return r;
}

}  // namespace gcmap::morph
