#include "gcmap/map/map_surface.hpp"

#include <chrono>

#include "gcmap/graph/split_chords.hpp"

namespace gcmap {

SurfaceMap map_labeled_surface(LabeledSurface surface, MapMethod method, const MapOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  SurfaceMap out;
  Topology topo(surface.mesh);
  out.graph = build_constraint_graph(surface.mesh, topo, surface.face_labels, surface.table);
  // Released edges can merge chains into longer straight edges: split their chords too.
  Eigen::VectorXi regions = out.graph.face_regions;
  out.extra_chords_split = split_graph_chords(surface, regions, &topo);
  if (out.extra_chords_split > 0) {
    topo = Topology(surface.mesh);
    out.graph = build_constraint_graph(surface.mesh, topo, surface.face_labels, surface.table);
  }
  const double graph_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  switch (method) {
    case MapMethod::Disk:
    case MapMethod::Harmonic: out.map = disk_map(surface.mesh, topo, method, options); break;
    case MapMethod::Uniform: out.map = uniform_map(surface.mesh, topo, out.graph, options); break;
    case MapMethod::Intrinsic: out.map = intrinsic_map(surface.mesh, topo, out.graph, options); break;
  }
  out.map.seconds_graph = graph_seconds;
  out.surface = std::move(surface);
  out.seconds_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace gcmap
