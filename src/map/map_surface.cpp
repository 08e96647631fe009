#include "gcmap/map/map_surface.hpp"

#include <chrono>

#include "gcmap/graph/split_chords.hpp"
#include "gcmap/map/injective_spread.hpp"

namespace gcmap {

ConstrainedSurface constrain_surface(LabeledSurface surface,
                                     const std::vector<std::pair<std::string, std::string>>& merges,
                                     std::shared_ptr<const Topology> topo) {
  if (!topo) topo = std::make_shared<const Topology>(surface.mesh);
  ConstraintGraph graph =
      build_constraint_graph(surface.mesh, *topo, surface.face_labels, surface.table, merges);
  // Released edges can merge chains into longer straight edges: split their chords too.
  Eigen::VectorXi regions = graph.face_regions;
  const int extra = split_graph_chords(surface, regions, topo.get());
  if (extra > 0) {
    topo.reset();  // never two alive at once
    topo = std::make_shared<const Topology>(surface.mesh);
    graph = build_constraint_graph(surface.mesh, *topo, surface.face_labels, surface.table, merges);
  }
  return {std::move(surface), std::move(topo), std::move(graph), extra};
}

SurfaceMap map_labeled_surface(LabeledSurface surface, MapMethod method, const MapOptions& options,
                               const std::vector<std::pair<std::string, std::string>>& merges,
                               std::shared_ptr<const Topology> topology) {
  const auto t0 = std::chrono::steady_clock::now();
  ConstrainedSurface c = constrain_surface(std::move(surface), merges, std::move(topology));
  SurfaceMap out;
  out.graph = std::move(c.graph);
  out.extra_chords_split = c.extra_chords_split;
  const double graph_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  switch (method) {
    case MapMethod::Disk:
    case MapMethod::Harmonic:
      out.map = disk_map(c.surface.mesh, *c.topology, method, options);
      break;
    case MapMethod::Uniform:
      out.map = uniform_map(c.surface.mesh, *c.topology, out.graph, options);
      break;
    case MapMethod::Intrinsic:
      out.map = intrinsic_map(c.surface.mesh, *c.topology, out.graph, options);
      break;
    case MapMethod::Area:
      out.map = area_map(c.surface.mesh, *c.topology, out.graph, options);
      break;
  }
  if (is_constrained_method(method)) {
    const auto ts = std::chrono::steady_clock::now();
    out.map.spread = spread_map_regions(c.surface.mesh, out.graph, options.spread, options.threads,
                                        out.map.uv, &out.map.spread_regions_checked);
    if (!out.map.spread.empty())
      out.map.checks =
          check_map(c.surface.mesh, out.map.uv, &out.graph, options.domain == MapDomain::Rectangle);
    out.map.seconds_spread = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
  }
  out.map.seconds_graph = graph_seconds;
  out.surface = std::move(c.surface);
  out.seconds_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace gcmap
