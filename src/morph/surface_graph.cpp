// Feature graphs on disk surfaces: straight segments of the disk map lifted back and inserted as vertex
// chains.
#include "gcmap/morph/surface_graph.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <Eigen/LU>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "common_domain.hpp"
#include "cut_segments.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/graph/split_chords.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/map/injective_spread.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/morph/feature_graph.hpp"
#include "gcmap/morph/three_connected.hpp"

namespace gcmap::morph {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<
    K, CGAL::Triangulation_data_structure_2<Vb, CGAL::Constrained_triangulation_face_base_2<K>>,
    CGAL::Exact_predicates_tag>;

using detail::orient;
using detail::Segment;
using detail::VertexAppender;

// Proper crossing of segments pq and rs (interiors meet), or one passing through an end of the other.
bool segments_meet(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r,
                   const Eigen::Vector2d& s) {
  const double scale = std::max({(q - p).norm(), (s - r).norm(), 1e-300});
  const double eps = 1e-12 * scale * scale;
  const double o1 = orient(p, q, r), o2 = orient(p, q, s), o3 = orient(r, s, p), o4 = orient(r, s, q);
  if (((o1 > eps && o2 < -eps) || (o1 < -eps && o2 > eps)) &&
      ((o3 > eps && o4 < -eps) || (o3 < -eps && o4 > eps)))
    return true;
  const auto on = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& x,
                      double o) {
    if (std::abs(o) > eps) return false;
    const double t = (x - a).dot(b - a) / (b - a).squaredNorm();
    return t > 1e-9 && t < 1 - 1e-9;
  };
  return on(p, q, r, o1) || on(p, q, s, o2) || on(r, s, p, o3) || on(r, s, q, o4);
}

// Pairs (i < j) of the straight edges (node ids; `pos` gives a node's position) for which `meet(i, j)` holds,
// with only the pairs whose boxes share a cell of a uniform grid tested (about √edges cells a side):
// near-linear for the short edges of a landmark graph instead of all pairs.
template <typename Pos, typename Meet>
std::vector<std::pair<int, int>> meeting_pairs(const std::vector<std::array<int, 2>>& edges, const Pos& pos,
                                               const Meet& meet) {
  std::vector<std::pair<int, int>> out;
  const int m = static_cast<int>(edges.size());
  if (m < 2) return out;
  Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  std::vector<Eigen::Vector4d> box(m);
  for (int i = 0; i < m; ++i) {
    const Eigen::Vector2d p = pos(edges[i][0]), q = pos(edges[i][1]);
    box[i] << p.cwiseMin(q), p.cwiseMax(q);
    lo = lo.cwiseMin(p.cwiseMin(q)), hi = hi.cwiseMax(p.cwiseMax(q));
  }
  const int g = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(m))), 1, 1024);
  const Eigen::Vector2d size = (hi - lo).cwiseMax(1e-300);
  const auto cell = [&](double x, double l, double s) {
    return std::clamp(static_cast<int>((x - l) / s * g), 0, g - 1);
  };
  std::vector<std::vector<int>> cells(static_cast<size_t>(g) * g);
  for (int i = 0; i < m; ++i)
    for (int y = cell(box[i][1], lo.y(), size.y()); y <= cell(box[i][3], lo.y(), size.y()); ++y)
      for (int x = cell(box[i][0], lo.x(), size.x()); x <= cell(box[i][2], lo.x(), size.x()); ++x)
        cells[static_cast<size_t>(y) * g + x].push_back(i);
  std::set<std::pair<int, int>> tested;
  for (const auto& c : cells)
    for (size_t a = 0; a < c.size(); ++a)
      for (size_t b = a + 1; b < c.size(); ++b) {
        const int i = std::min(c[a], c[b]), j = std::max(c[a], c[b]);
        if (box[i][0] > box[j][2] || box[j][0] > box[i][2] || box[i][1] > box[j][3] || box[j][1] > box[i][3])
          continue;
        if (!tested.insert({i, j}).second) continue;
        if (meet(i, j)) out.push_back({i, j});
      }
  std::sort(out.begin(), out.end());
  return out;
}

struct Embedding {
  std::vector<Eigen::Vector2d> uv;  // rotated disk map, per vertex
  std::vector<int> node_vertex;     // per node id
  std::vector<int> boundary_loop;   // the rim; after place_boundary_nodes, with the boundary nodes inserted
  int spread_vertices = 0;          // vertices the injective spread moved (the disk map crowded), else 0
  double common_domain_distance =
      -1;                          // after draw_in_common_domain: farthest landmark from the mean; else −1
  std::string common_domain_warp;  // EmbeddedGraph::common_domain_warp
};

// Disk map and its rotation (the reference landmark up); the landmark nodes' vertices. `what` names the
// surface.
Embedding disk_embedding(LabeledSurface& s, const std::vector<int>& landmark_vertex,
                         const SurfaceGraphDesign& d, const std::string& what) {
  Embedding e;
  const Topology t0(s.mesh);
  e.boundary_loop = t0.boundary_loops()[0];
  PlanarMap pm = disk_map(s.mesh, t0);
  // A harmonic disk map crowds protrusions and thin pieces (the two stumps a cut handle leaves, a long strip
  // of scan) exponentially; with the circle held it is spread by the injective energy (as `gcmap map` does
  // per region), and refused only if that fails.
  if (!pm.checks.bijective()) {
    std::vector<char> fixed(s.mesh.num_vertices(), 0);
    for (int v = 0; v < s.mesh.num_vertices(); ++v) fixed[v] = t0.is_boundary_vertex(v);
    const InjectiveSpreadResult res = injective_spread(s.mesh.V, s.mesh.F, pm.uv, fixed);
    const MapChecks after = check_map(s.mesh, res.uv, nullptr);
    if (after.bijective()) {
      pm.uv = res.uv, pm.checks = after;
      for (const GroupSpread& g : res.groups) e.spread_vertices += g.free_vertices;
    }
  }
  if (!pm.checks.bijective())
    throw TopologyError(
        what + ": its unconstrained disk map is not one-to-one: " + std::to_string(pm.checks.flipped) +
        " flipped and " + std::to_string(pm.checks.degenerate) + " degenerate faces (" +
        std::to_string(pm.checks.below_area_floor) +
        " of positive area below the floor of 1e-8 of the median: crowded, not folded, e.g. a long "
        "thin piece of the scan or slivers around a landmark)");
  const int L = d.landmarks;
  e.node_vertex.assign(L + d.boundary_nodes, -1);
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int i : d.nodes) {
    const int v = landmark_vertex[i];
    if (t0.is_boundary_vertex(v))
      throw InvalidInputError(
          what + ": " + node_name(d, i) +
          " lies on the surface's boundary; graph nodes on the boundary are placed by the graph");
    e.node_vertex[i] = v;
    c += pm.uv.row(v).transpose();
  }
  c /= static_cast<double>(d.nodes.size());
  const Eigen::Vector2d dir = pm.uv.row(landmark_vertex[d.reference]).transpose() - c;
  if (dir.norm() < 1e-12)
    throw InvalidInputError(what + ": the reference landmark is at the centre of the landmarks");
  const double rot = M_PI / 2 - std::atan2(dir.y(), dir.x());
  const Eigen::Matrix2d R =
      (Eigen::Matrix2d() << std::cos(rot), -std::sin(rot), std::sin(rot), std::cos(rot)).finished();
  e.uv.resize(s.mesh.num_vertices());
  for (int v = 0; v < s.mesh.num_vertices(); ++v) e.uv[v] = R * pm.uv.row(v).transpose();
  return e;
}

// Moves the landmark nodes of both disk maps one-to-one (circles held) to one layout of the landmarks (their
// mean 3D shape seen from the front, placed onto the mean of the two drawings). Two scans whose disk maps
// order some landmarks differently (eye corners on a face crop and on a head) admit no straight-line graph
// planar in both; drawn in this common domain, one drawing serves both.
void draw_in_common_domain(LabeledSurface& sa, Embedding& ea, LabeledSurface& sb, Embedding& eb,
                           const SurfaceGraphDesign& d, const std::string& name_a,
                           const std::string& name_b) {
  const int L = static_cast<int>(d.nodes.size());
  Eigen::MatrixX3d pa(L, 3), pb(L, 3);
  std::vector<Eigen::Vector2d> ua, ub;
  std::vector<int> va, vb;
  for (int k = 0; k < L; ++k) {
    const int i = d.nodes[k];
    va.push_back(ea.node_vertex[i]), vb.push_back(eb.node_vertex[i]);
    pa.row(k) = sa.mesh.V.row(va.back()), pb.row(k) = sb.mesh.V.row(vb.back());
    ua.push_back(ea.uv[va.back()]), ub.push_back(eb.uv[vb.back()]);
  }
  const Eigen::Vector3d normal = face_normals(sa.mesh).transpose() * face_areas(sa.mesh);
  const std::vector<Eigen::Vector2d> layout = detail::common_layout(pa, pb, normal, ua, ub);
  // The carried warp on a 40 point grid. Short of the layout by more than a thousandth (a landmark that must
  // turn about another, which a coarse piecewise-linear map cannot follow), the straight-line graph drawn
  // there may cross in one map and leave landmarks without edges: the plastic drawing (the last try) is then
  // solved on an 80 point grid, then on the whole disk map. The elastic one is not (measured on james.obj /
  // template.ply with 12 and 17 landmarks: 30–40 s per surface on the whole disk map, and it stopped as
  // short); it gives way to the plastic one.
  constexpr double kCloseEnough = 1e-3;
  const bool plastic = d.common_domain == CommonDomain::Plastic;
  for (auto [s, e, v, nm] : {std::tuple{&sa, &ea, &va, &name_a}, std::tuple{&sb, &eb, &vb, &name_b}}) {
    detail::DiskWarp w, best;
    std::vector<Eigen::Vector2d> best_uv;
    for (int grid : {40, 80}) {
      if (grid > 40 && !plastic) break;
      std::vector<Eigen::Vector2d> uv = e->uv;
      w = detail::warp_disk_map(s->mesh, e->boundary_loop, uv, *v, layout, plastic, grid);
      if (w.applied && (!best.applied || w.max_distance < best.max_distance)) {
        best = w, best_uv = std::move(uv);
        e->common_domain_warp = "grid " + std::to_string(grid);
      }
      if (best.applied && best.max_distance <= kCloseEnough) break;
    }
    if (plastic && (!best.applied || best.max_distance > kCloseEnough)) {
      std::vector<Eigen::Vector2d> uv = e->uv;
      const detail::DiskWarp whole =
          detail::warp_whole_disk_map(s->mesh, e->boundary_loop, uv, *v, layout, plastic);
      if (whole.applied && (!best.applied || whole.max_distance < best.max_distance)) {
        best = whole, best_uv = std::move(uv);
        e->common_domain_warp = "whole mesh";
      }
    }
    if (!best.applied)
      throw InvalidInputError(*nm + ": drawing the feature graph in a common domain would turn " +
                              std::to_string(w.flipped_faces) + " faces of its disk map over");
    e->uv = std::move(best_uv);
    e->common_domain_distance = best.max_distance;
  }
}

// Boundary nodes inserted into s where the rays from the landmarks' centre leave its disk map (or by arc
// length).
void place_boundary_nodes(LabeledSurface& s, Embedding& e, const SurfaceGraphDesign& d,
                          const std::string& what) {
  const int L = d.landmarks;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int i : d.nodes) c += e.uv[e.node_vertex[i]];
  c /= static_cast<double>(d.nodes.size());
  // Boundary nodes: where each ray from c leaves the boundary polygon.
  const std::vector<int> loop = e.boundary_loop;
  VertexAppender app(s, e.uv);
  struct Hit {
    int k, i;
    double lambda;
  };
  std::vector<Hit> hits;
  const auto ray_hit = [&](int k, double th) {
    const Eigen::Vector2d r(std::cos(th), std::sin(th));
    double best = INFINITY;
    Hit h{k, -1, 0};
    for (size_t i = 0; i < loop.size(); ++i) {
      const Eigen::Vector2d p = e.uv[loop[i]], q = e.uv[loop[(i + 1) % loop.size()]];
      // c + s r = p + λ (q − p)
      Eigen::Matrix2d A;
      A.col(0) = r;
      A.col(1) = p - q;
      if (std::abs(A.determinant()) < 1e-300) continue;
      const Eigen::Vector2d x = A.inverse() * (p - c);
      if (x[0] > 0 && x[1] >= 0 && x[1] <= 1 && x[0] < best)
        best = x[0], h.i = static_cast<int>(i), h.lambda = x[1];
    }
    if (h.i < 0) throw TopologyError(what + ": boundary node " + std::to_string(k) + " found no boundary");
    return h;
  };
  if (d.boundary_placement == BoundaryPlacement::Rays) {
    for (int k = 0; k < d.boundary_nodes; ++k)
      hits.push_back(ray_hit(k, M_PI / 2 + 2 * M_PI * k / d.boundary_nodes));
  } else {
    // Node 0 where the reference ray leaves the disk, the others at equal fractions of the rim's 3D length
    // from it, counter-clockwise in the map.
    const Hit h0 = ray_hit(0, M_PI / 2);
    const int nl = static_cast<int>(loop.size());
    std::vector<double> cum(nl + 1, 0.0);
    double area = 0;
    for (int i = 0; i < nl; ++i) {
      cum[i + 1] = cum[i] + (s.mesh.V.row(loop[(i + 1) % nl]) - s.mesh.V.row(loop[i])).norm();
      const Eigen::Vector2d p = e.uv[loop[i]], q = e.uv[loop[(i + 1) % nl]];
      area += p.x() * q.y() - q.x() * p.y();
    }
    const double total = cum[nl], dir = area > 0 ? 1.0 : -1.0;
    const double s0 = cum[h0.i] + h0.lambda * (cum[h0.i + 1] - cum[h0.i]);
    hits.push_back(h0);
    for (int k = 1; k < d.boundary_nodes; ++k) {
      double sk = std::fmod(s0 + dir * total * k / d.boundary_nodes, total);
      if (sk < 0) sk += total;
      const int i = std::clamp(
          static_cast<int>(std::upper_bound(cum.begin(), cum.end(), sk) - cum.begin()) - 1, 0, nl - 1);
      const double len = cum[i + 1] - cum[i];
      hits.push_back({k, i, len > 0 ? std::clamp((sk - cum[i]) / len, 0.0, 1.0) : 0.0});
    }
  }
  // Insert on boundary edges (several nodes on one edge: in order along it).
  std::map<int, std::vector<std::pair<double, int>>> on_edge;
  for (const auto& h : hits) on_edge[h.i].push_back({h.lambda, h.k});
  const Mesh& m = s.mesh;
  std::vector<int> new_loop;
  std::vector<std::array<int, 4>> face_splits;  // face, corner index of the edge start, new vertex, (unused)
  std::vector<std::pair<int, std::vector<int>>> edge_new;  // loop index -> new vertices in order
  for (size_t i = 0; i < loop.size(); ++i) {
    new_loop.push_back(loop[i]);
    auto it = on_edge.find(static_cast<int>(i));
    if (it == on_edge.end()) continue;
    auto pts = it->second;
    std::sort(pts.begin(), pts.end());
    const int u = loop[i], w = loop[(i + 1) % loop.size()];
    std::vector<int> made;
    for (auto [l, k] : pts) {
      int v;
      const double len = (e.uv[w] - e.uv[u]).norm();
      if (l * len < 1e-9)
        v = u;
      else if ((1 - l) * len < 1e-9)
        v = w;
      else
        v = app.lerp(u, w, l), made.push_back(v), new_loop.push_back(v);
      for (int kk = 0; kk < d.boundary_nodes; ++kk)
        if (e.node_vertex[L + kk] == v)
          throw InvalidInputError(what + ": boundary nodes " + std::to_string(kk) + " and " +
                                  std::to_string(k) + " coincide");
      e.node_vertex[L + k] = v;
    }
    if (!made.empty()) edge_new.push_back({static_cast<int>(i), made});
  }
  app.finish();
  // Split the one face of each boundary edge into a fan over the new vertices.
  for (auto& [i, made] : edge_new) {
    const int u = loop[i], w = loop[(i + 1) % loop.size()];
    int face = -1, k0 = -1;
    for (int f = 0; f < m.num_faces() && face < 0; ++f)
      for (int k = 0; k < 3; ++k)
        if ((m.F(f, k) == u && m.F(f, (k + 1) % 3) == w) || (m.F(f, k) == w && m.F(f, (k + 1) % 3) == u))
          face = f, k0 = k;
    const int p = s.mesh.F(face, k0), q = s.mesh.F(face, (k0 + 1) % 3), o = s.mesh.F(face, (k0 + 2) % 3);
    std::vector<int> chain{p};
    if (p == u)
      chain.insert(chain.end(), made.begin(), made.end());
    else
      chain.insert(chain.end(), made.rbegin(), made.rend());
    chain.push_back(q);
    const int nf = s.mesh.num_faces(), extra = static_cast<int>(chain.size()) - 2;
    s.mesh.F.row(face) << chain[0], chain[1], o;
    s.mesh.F.conservativeResize(nf + extra, 3);
    s.face_labels.conservativeResize(nf + extra);
    for (int j = 0; j < extra; ++j) {
      s.mesh.F.row(nf + j) << chain[j + 1], chain[j + 2], o;
      s.face_labels[nf + j] = s.face_labels[face];
      s.face_origin.push_back(s.face_origin[face]);
    }
  }
  e.boundary_loop = new_loop;
  // Distinct node positions.
  std::vector<int> ids;
  for (int i : d.nodes) ids.push_back(i);
  for (int k = 0; k < d.boundary_nodes; ++k) ids.push_back(L + k);
  for (size_t i = 0; i < ids.size(); ++i)
    for (size_t j = i + 1; j < ids.size(); ++j)
      if ((e.uv[e.node_vertex[ids[i]]] - e.uv[e.node_vertex[ids[j]]]).norm() < 1e-9)
        throw InvalidInputError(what + ": " + node_name(d, ids[i]) + " and " + node_name(d, ids[j]) +
                                " coincide in the disk map");
}

}  // namespace

const char* common_domain_name(CommonDomain c) {
  switch (c) {
    case CommonDomain::Off:
      return "off";
    case CommonDomain::Elastic:
      return "elastic";
    case CommonDomain::Plastic:
      return "plastic";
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
    for (CommonDomain m : {CommonDomain::Off, CommonDomain::Elastic, CommonDomain::Plastic})
      if (c == common_domain_name(m)) d.common_domain = m, known = true;
    if (!known)
      throw IoError(path + ": common_domain " + c.dump() + " is not \"off\", \"elastic\" or \"plastic\"");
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

SurfaceGraphPair build_surface_graphs(LabeledSurface sa, const std::vector<int>& vertex_a, LabeledSurface sb,
                                      const std::vector<int>& vertex_b, const SurfaceGraphDesign& d,
                                      const std::string& name_a, const std::string& name_b) {
  const int L = d.landmarks, B = d.boundary_nodes;
  if (static_cast<int>(vertex_a.size()) != L || static_cast<int>(vertex_b.size()) != L)
    throw InvalidInputError("the two surfaces have " + std::to_string(vertex_a.size()) + " and " +
                            std::to_string(vertex_b.size()) + " landmarks; the graph needs " +
                            std::to_string(L) + " on each");
  if (d.nodes.size() < 3)
    throw InvalidInputError("too few landmarks for a feature graph: " + std::to_string(d.nodes.size()) +
                            " (at least 3)");
  if (B < 3) throw InvalidInputError("a feature graph needs at least 3 boundary nodes");
  SurfaceGraphPair out;
  Embedding ea = disk_embedding(sa, vertex_a, d, name_a), eb = disk_embedding(sb, vertex_b, d, name_b);
  if (d.common_domain != CommonDomain::Off) draw_in_common_domain(sa, ea, sb, eb, d, name_a, name_b);
  place_boundary_nodes(sa, ea, d, name_a);
  place_boundary_nodes(sb, eb, d, name_b);
  std::vector<int> ids(d.nodes);
  for (int k = 0; k < B; ++k) ids.push_back(L + k);
  const auto pos = [&](const Embedding& e, int id) { return e.uv[e.node_vertex[id]]; };
  const auto ename = [&](const std::array<int, 2>& e) {
    return node_name(d, e[0]) + " – " + node_name(d, e[1]);
  };
  const auto share = [](const std::array<int, 2>& p, const std::array<int, 2>& q) {
    return p[0] == q[0] || p[0] == q[1] || p[1] == q[0] || p[1] == q[1];
  };
  const auto meets = [&](const std::array<int, 2>& p, const std::array<int, 2>& q, const Embedding& e) {
    if (share(p, q)) {
      // Edges from one node: overlapping when collinear and pointing the same way.
      const int c = (p[0] == q[0] || p[0] == q[1]) ? p[0] : p[1];
      const int x = p[0] == c ? p[1] : p[0], y = q[0] == c ? q[1] : q[0];
      if (x == y) return true;
      const Eigen::Vector2d u = pos(e, x) - pos(e, c), w = pos(e, y) - pos(e, c);
      return std::abs(orient(Eigen::Vector2d::Zero(), u, w)) <= 1e-12 * u.norm() * w.norm() && u.dot(w) > 0;
    }
    return segments_meet(pos(e, p[0]), pos(e, p[1]), pos(e, q[0]), pos(e, q[1]));
  };
  // Required edges must be plane in both surfaces; nodes not on them.
  std::vector<std::array<int, 2>> req;
  for (auto e : d.edges) {
    if (e[0] > e[1]) std::swap(e[0], e[1]);
    if (std::find(req.begin(), req.end(), e) == req.end()) req.push_back(e);
  }
  for (size_t i = 0; i < req.size(); ++i) {
    for (const Embedding* e : {&ea, &eb}) {
      for (size_t j = i + 1; j < req.size(); ++j)
        if (meets(req[i], req[j], *e))
          throw InvalidInputError("graph edges " + ename(req[i]) + " and " + ename(req[j]) +
                                  " cross in the disk map of " + (e == &ea ? name_a : name_b));
      for (int id : ids)
        if (id != req[i][0] && id != req[i][1]) {
          const Eigen::Vector2d p = pos(*e, req[i][0]), q = pos(*e, req[i][1]), x = pos(*e, id);
          const double t = (x - p).dot(q - p) / (q - p).squaredNorm();
          if (std::abs(orient(p, q, x)) <= 1e-12 * (q - p).squaredNorm() && t > 0 && t < 1)
            throw InvalidInputError("graph edge " + ename(req[i]) + " passes through " + node_name(d, id) +
                                    " in the disk map of " + (e == &ea ? name_a : name_b));
        }
    }
  }
  std::vector<std::array<int, 2>> edges = req;
  std::vector<char> required(edges.size(), 1);
  if (d.complete) {
    Cdt cdt;
    std::map<int, Cdt::Vertex_handle> vh;
    for (int id : ids) {
      const Eigen::Vector2d m = 0.5 * (pos(ea, id) + pos(eb, id));
      vh[id] = cdt.insert(Cdt::Point(m.x(), m.y()));
      vh[id]->info() = id;
    }
    if (cdt.number_of_vertices() != ids.size())
      throw InvalidInputError("two graph nodes coincide in the mean disk map");
    for (int k = 0; k < B; ++k) cdt.insert_constraint(vh[L + k], vh[L + (k + 1) % B]);
    for (auto e : req) {
      bool ok = true;  // a required edge crossing a boundary chord in the mean drawing is left out of the
                       // constraints
      for (int k = 0; k < B; ++k) {
        const std::array<int, 2> c{L + k, L + (k + 1) % B};
        if (!share(e, c) &&
            segments_meet(0.5 * (pos(ea, e[0]) + pos(eb, e[0])), 0.5 * (pos(ea, e[1]) + pos(eb, e[1])),
                          0.5 * (pos(ea, c[0]) + pos(eb, c[0])), 0.5 * (pos(ea, c[1]) + pos(eb, c[1]))))
          ok = false;
      }
      if (ok) cdt.insert_constraint(vh[e[0]], vh[e[1]]);
    }
    for (auto it = cdt.finite_edges_begin(); it != cdt.finite_edges_end(); ++it) {
      int i = it->first->vertex(Cdt::cw(it->second))->info(),
          j = it->first->vertex(Cdt::ccw(it->second))->info();
      if (i < 0 || j < 0) throw InvalidInputError("required graph edges cross in the mean disk map");
      if (i >= L && j >= L)
        continue;  // boundary arcs are added below; chords between boundary nodes are not edges
      if (i > j) std::swap(i, j);
      const std::array<int, 2> e{i, j};
      if (std::find(edges.begin(), edges.end(), e) != edges.end()) continue;
      edges.push_back(e);
      required.push_back(0);
    }
    // In node order, not CGAL's: its face order follows the addresses of its blocks, so the same input gave a
    // different edge order (and so a different cut and map) from run to run.
    std::sort(edges.begin() + static_cast<std::ptrdiff_t>(req.size()), edges.end());
    // Drop completion edges that meet another edge in either surface, most meetings first (the meeting pairs
    // found once through a grid, the counts kept up to date as edges go).
    std::vector<char> alive(edges.size(), 1);
    std::vector<std::vector<int>> partners(edges.size());
    std::vector<int> count(edges.size(), 0);
    for (const Embedding* e : {&ea, &eb})
      for (auto [i, j] : meeting_pairs(
               edges, [&](int id) { return pos(*e, id); },
               [&](int i, int j) { return meets(edges[i], edges[j], *e); })) {
        if (required[i] && required[j]) continue;
        if (std::find(partners[i].begin(), partners[i].end(), j) != partners[i].end()) continue;
        partners[i].push_back(j), partners[j].push_back(i), ++count[i], ++count[j];
      }
    while (true) {
      int worst = -1;
      for (size_t e = 0; e < edges.size(); ++e) {
        if (!alive[e] || required[e] || count[e] == 0) continue;
        if (worst < 0 || count[e] > count[worst]) worst = static_cast<int>(e);
      }
      if (worst < 0) break;
      alive[worst] = 0;
      for (int f : partners[worst])
        if (alive[f]) --count[f];
      count[worst] = 0;
      ++out.dropped_edges;
    }
    std::vector<std::array<int, 2>> kept;
    for (size_t e = 0; e < edges.size(); ++e)
      if (alive[e]) kept.push_back(edges[e]);
    edges = kept;
  }
  // Every landmark node needs 3 edges, every boundary node one besides its two arcs.
  std::map<int, int> degree;
  for (auto [a, b] : edges) ++degree[a], ++degree[b];
  for (int id : ids) {
    const int need = id < L ? 3 : 1;
    if (degree[id] < need)
      throw InvalidInputError("the feature graph leaves " + node_name(d, id) + " with " +
                              std::to_string(degree[id]) + " edge(s) (at least " + std::to_string(need) +
                              (id < L ? "" : " besides the boundary") +
                              " needed): add edges at it, or let the graph be completed");
  }
  // Planarity of the final graph in both surfaces (for a given graph without completion this is the check).
  for (const Embedding* e : {&ea, &eb}) {
    const auto pairs = meeting_pairs(
        edges, [&](int id) { return pos(*e, id); },
        [&](int i, int j) { return meets(edges[i], edges[j], *e); });
    if (!pairs.empty())
      throw InvalidInputError("graph edges " + ename(edges[pairs[0].first]) + " and " +
                              ename(edges[pairs[0].second]) + " cross in the disk map of " +
                              (e == &ea ? name_a : name_b) + " (" + std::to_string(pairs.size()) +
                              " crossing pairs in all)");
  }
  const size_t inner_edges = edges.size();
  for (int k = 0; k < B; ++k) edges.push_back({L + k, L + (k + 1) % B});
  out.edges = edges;
  // Insert the chains and label the regions on each surface.
  std::vector<std::string> seg_names;
  for (size_t i = 0; i < inner_edges; ++i) seg_names.push_back(ename(edges[i]));
  std::vector<std::vector<int>> keys_a, keys_b;
  for (int side = 0; side < 2; ++side) {
    LabeledSurface& s = side == 0 ? sa : sb;
    Embedding& e = side == 0 ? ea : eb;
    EmbeddedGraph& g = side == 0 ? out.a : out.b;
    std::vector<Segment> segs;
    for (size_t i = 0; i < inner_edges; ++i)
      segs.push_back({e.node_vertex[edges[i][0]], e.node_vertex[edges[i][1]], static_cast<int>(i)});
    g.chains = cut_segments(s, e.uv, segs, seg_names, g.crossing_vertices);
    // Boundary arcs: along the loop from b_k to b_{k+1}.
    const Topology t(s.mesh);
    if (!t.is_disk()) throw TopologyError("inserting the graph edges broke the disk (a bug)");
    const std::vector<int>& loop = t.boundary_loops()[0];
    std::map<int, int> at;
    for (size_t i = 0; i < loop.size(); ++i) at[loop[i]] = static_cast<int>(i);
    for (int k = 0; k < B; ++k) {
      const int from = e.node_vertex[L + k], to = e.node_vertex[L + (k + 1) % B];
      std::vector<int> best;
      for (int dir : {1, -1}) {
        std::vector<int> c{from};
        int i = at.at(from);
        bool ok = true;
        while (true) {
          i = (i + dir + static_cast<int>(loop.size())) % static_cast<int>(loop.size());
          c.push_back(loop[i]);
          if (loop[i] == to) break;
          for (int kk = 0; kk < B; ++kk)
            if (loop[i] == e.node_vertex[L + kk]) ok = false;
          if (!ok) break;
        }
        if (ok && (best.empty() || c.size() < best.size())) best = c;
      }
      if (best.empty()) throw TopologyError("boundary arc " + std::to_string(k) + " not found (a bug)");
      g.chains.push_back(best);
    }
    // Check the chains: consecutive vertices are mesh edges; interiors disjoint and free of nodes.
    std::set<std::pair<int, int>> mesh_edges;
    for (int f = 0; f < s.mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int u = s.mesh.F(f, k), w = s.mesh.F(f, (k + 1) % 3);
        mesh_edges.insert({std::min(u, w), std::max(u, w)});
      }
    std::set<int> node_vertices(e.node_vertex.begin(), e.node_vertex.end());
    std::map<int, int> owner;
    std::set<std::pair<int, int>> graph_edges;
    for (size_t c = 0; c < g.chains.size(); ++c) {
      const auto& ch = g.chains[c];
      const std::string nm = ename(edges[c]);
      for (size_t i = 0; i + 1 < ch.size(); ++i) {
        const std::pair<int, int> me{std::min(ch[i], ch[i + 1]), std::max(ch[i], ch[i + 1])};
        if (!mesh_edges.count(me))
          throw TopologyError("graph edge " + nm + " is not a chain of mesh edges (a bug)");
        graph_edges.insert(me);
      }
      for (size_t i = 1; i + 1 < ch.size(); ++i) {
        if (node_vertices.count(ch[i]))
          throw InvalidInputError("graph edge " + nm + " touches another node on " +
                                  (side ? name_b : name_a));
        if (auto it = owner.find(ch[i]); it != owner.end())
          throw InvalidInputError("graph edges " + ename(edges[it->second]) + " and " + nm + " touch on " +
                                  (side ? name_b : name_a));
        owner[ch[i]] = static_cast<int>(c);
      }
    }
    // Regions: faces connected across non-graph edges; key: the nodes on the region.
    std::map<int, std::vector<int>> node_of_vertex;
    for (size_t n = 0; n < e.node_vertex.size(); ++n)
      if (e.node_vertex[n] >= 0) node_of_vertex[e.node_vertex[n]].push_back(static_cast<int>(n));
    std::vector<int> region(s.mesh.num_faces(), -1);
    std::vector<std::vector<int>> keys;
    for (int f0 = 0; f0 < s.mesh.num_faces(); ++f0) {
      if (region[f0] >= 0) continue;
      const int id = static_cast<int>(keys.size());
      std::set<int> key;
      std::vector<int> q{f0};
      region[f0] = id;
      for (size_t qi = 0; qi < q.size(); ++qi) {
        const int f = q[qi];
        for (int k = 0; k < 3; ++k) {
          const int v = s.mesh.F(f, k);
          if (auto it = node_of_vertex.find(v); it != node_of_vertex.end())
            key.insert(it->second.begin(), it->second.end());
          const int h = t.twin(3 * f + k);
          if (h < 0) continue;
          const int u = s.mesh.F(f, k), w = s.mesh.F(f, (k + 1) % 3);
          if (graph_edges.count({std::min(u, w), std::max(u, w)})) continue;
          const int g2 = Topology::face_of(h);
          if (region[g2] < 0) region[g2] = id, q.push_back(g2);
        }
      }
      keys.emplace_back(key.begin(), key.end());
    }
    for (int f = 0; f < s.mesh.num_faces(); ++f) s.face_labels[f] = region[f];
    (side == 0 ? keys_a : keys_b) = keys;
    g.disk_uv.resize(static_cast<int>(e.uv.size()), 2);
    for (size_t v = 0; v < e.uv.size(); ++v) g.disk_uv.row(static_cast<int>(v)) = e.uv[v].transpose();
    g.node_vertex = e.node_vertex;
    g.disk_map_spread_vertices = e.spread_vertices;
    g.common_domain_distance = e.common_domain_distance;
    g.common_domain_warp = e.common_domain_warp;
  }
  // Three-connectivity of the graph with an outside node joined to the boundary nodes (node ids compacted),
  // from its faces on the source: the regions and the triangles outside node – b_k – b_k+1.
  {
    std::map<int, int> compact;
    for (int id : ids) compact[id] = static_cast<int>(compact.size());
    const int o = static_cast<int>(ids.size());
    std::vector<std::array<int, 2>> ce;
    for (auto [a, b] : edges) ce.push_back({compact[a], compact[b]});
    std::vector<std::vector<int>> faces;
    for (const auto& k : keys_a) {
      std::vector<int> f;
      for (int id : k) f.push_back(compact[id]);
      faces.push_back(std::move(f));
    }
    for (int k = 0; k < B; ++k) {
      ce.push_back({compact[L + k], o});
      faces.push_back({o, compact[L + k], compact[L + (k + 1) % B]});
    }
    out.three_connected = is_three_connected_plane(o + 1, ce, faces);
  }
  // Same regions on both surfaces, numbered in key order and named.
  std::vector<std::vector<int>> sorted_a = keys_a, sorted_b = keys_b;
  std::sort(sorted_a.begin(), sorted_a.end());
  std::sort(sorted_b.begin(), sorted_b.end());
  if (sorted_a != sorted_b)
    throw InvalidInputError("the feature graph has " + std::to_string(keys_a.size()) +
                            " regions on the source and " + std::to_string(keys_b.size()) +
                            " on the target, or regions with different nodes");
  for (size_t i = 0; i + 1 < sorted_a.size(); ++i)
    if (sorted_a[i] == sorted_a[i + 1])
      throw InvalidInputError(
          "two regions of the feature graph have the same nodes; add edges to tell them apart");
  LabelTable table;
  for (size_t r = 0; r < sorted_a.size(); ++r) {
    std::map<std::string, int> votes;
    bool outer = false;
    for (int n : sorted_a[r]) {
      if (n >= L)
        outer = true;
      else if (!d.groups.empty() && !d.groups[n].empty())
        ++votes[d.groups[n]];
    }
    std::string g = "region";
    int best = 0;
    for (auto& [k, c] : votes)
      if (c > best) best = c, g = k;
    if (outer) g = "outer";
    const std::string nm = g + "_" + std::to_string(r);
    out.region_names.push_back(nm);
    table.entries.push_back(make_label_entry(static_cast<int>(r), nm));
  }
  for (int side = 0; side < 2; ++side) {
    LabeledSurface& s = side == 0 ? sa : sb;
    const auto& keys = side == 0 ? keys_a : keys_b;
    std::vector<int> relabel(keys.size());
    for (size_t k = 0; k < keys.size(); ++k)
      relabel[k] =
          static_cast<int>(std::lower_bound(sorted_a.begin(), sorted_a.end(), keys[k]) - sorted_a.begin());
    for (int f = 0; f < s.mesh.num_faces(); ++f) s.face_labels[f] = relabel[s.face_labels[f]];
    s.table = table;
    split_graph_chords(s);
    EmbeddedGraph& g = side == 0 ? out.a : out.b;
    g.surface = std::move(s);
  }
  for (EmbeddedGraph* g : {&out.a, &out.b}) {
    const Topology t(g->surface.mesh);
    g->stats = connectivity_stats(extract_atlas_graph(g->surface.mesh, t, g->surface.face_labels));
  }
  out.comparison = compare_surfaces(out.a.surface, out.b.surface);
  if (!out.comparison.consistent())
    throw InvalidInputError("the feature graphs of the two surfaces are not isomorphic (" +
                            std::to_string(out.comparison.matched_edges()) + " edges matched)");
  return out;
}

}  // namespace gcmap::morph
