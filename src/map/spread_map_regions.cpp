// Spreading a constrained planar map region by region: which regions the spread looks at (MapSpread), what
// it holds (graph and boundary vertices), and the report per region (see injective_spread.hpp).
#include <algorithm>
#include <map>

#include "gcmap/map/injective_spread.hpp"
#include "gcmap/mesh/planar_geometry.hpp"
#include "median_face_area.hpp"

namespace gcmap {
namespace {

using Vec2 = Eigen::Vector2d;
using detail::median_face_area;

}  // namespace

RegionSpreadReport region_spread_report(const GroupSpread& g, int label) {
  RegionSpreadReport r;
  r.label = label;
  r.faces = g.faces, r.free_vertices = g.free_vertices, r.iterations = g.iterations;
  r.flipped_before = g.flipped_before, r.flipped_after = g.flipped_after;
  r.min_area_over_median_before = g.min_area_over_median_before;
  r.min_area_over_median_after = g.min_area_over_median_after;
  r.mean_log_area_before = g.mean_log_area_before, r.mean_log_area_after = g.mean_log_area_after;
  r.untangled = g.untangled, r.valid = g.valid;
  return r;
}

std::vector<RegionSpreadReport> spread_map_regions(const Mesh& mesh, const ConstraintGraph& cg,
                                                   MapSpread mode, int threads, Eigen::MatrixX2d& uv,
                                                   int* checked) {
  std::vector<RegionSpreadReport> out;
  if (checked) *checked = 0;
  if (mode == MapSpread::Off) return out;
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  std::map<int, int> index;
  std::vector<int> label_of;
  for (const auto& r : cg.graph.regions) {
    index.emplace(r.label, static_cast<int>(label_of.size()));
    label_of.push_back(r.label);
  }
  Eigen::VectorXi group(nf);
  for (int f = 0; f < nf; ++f) {
    const auto it = index.find(cg.face_regions[f]);
    group[f] = it == index.end() ? -1 : it->second;
  }
  // Auto: when no region has a flipped face or one below the trigger (the usual case), nothing below is
  // needed — one pass over the faces decides it (at 1M vertices the full set-up cost 0.3 s for a map it left
  // alone).
  if (mode == MapSpread::Auto) {
    const double median = median_face_area(mesh.F, uv);
    std::vector<char> has(label_of.size(), 0);
    bool any = false;
    for (int f = 0; f < nf && !any; ++f) {
      if (group[f] < 0) continue;
      has[group[f]] = 1;
      const Vec2 p0 = uv.row(mesh.F(f, 0)), p1 = uv.row(mesh.F(f, 1)), p2 = uv.row(mesh.F(f, 2));
      const double a = 0.5 * cross2(p1 - p0, p2 - p0);
      any = !(a > 0) || a < kSpreadTriggerOfMedian * median;
    }
    if (!any) {
      if (checked) *checked = static_cast<int>(std::count(has.begin(), has.end(), 1));
      return out;
    }
  }
  std::vector<char> fixed(nv, 0);
  for (int v = 0; v < nv; ++v) fixed[v] = cg.graph.chains.on_graph[v];
  // Boundary vertices.
  {
    const Topology topo(mesh);
    for (int v = 0; v < nv; ++v)
      if (topo.is_boundary_vertex(v)) fixed[v] = 1;
  }
  InjectiveSpreadOptions o;
  o.threads = threads;
  o.trigger_area_ratio = mode == MapSpread::Auto ? kSpreadTriggerOfMedian : 0.0;
  // Auto spreads a crowded region until its smallest face is 100× the trigger, not to convergence (von
  // Economo on fs_LR: 305 → 72 proxy solves, PE 54 and PD 18, see docs/map.md); Always runs to convergence.
  o.stop_area_ratio = mode == MapSpread::Auto ? 100 * kSpreadTriggerOfMedian : 0.0;
  // Auto solves only the neighbourhood of the crowded faces (2 rings around faces below 0.1 of their rest
  // area) each stage, the rest of the region held: the flip-free step is set by those faces anyway, and PE of
  // von Economo on fs_LR is 4,084 faces of which ~470 are crowded (spread 0.32 → 0.03 s, see docs/map.md).
  o.active_rings = mode == MapSpread::Auto ? 2 : 0;
  InjectiveSpreadResult res = injective_spread(mesh.V, mesh.F, uv, fixed, group, o);
  uv = std::move(res.uv);
  if (checked) *checked = static_cast<int>(res.groups.size());
  for (const GroupSpread& g : res.groups) {
    if (!g.spread && g.valid) continue;
    out.push_back(region_spread_report(g, label_of[g.group]));
  }
  return out;
}

}  // namespace gcmap
