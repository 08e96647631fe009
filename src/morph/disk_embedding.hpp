// Internal to gcmap_morph: the disk maps a surface graph is drawn in, one per surface (used by
// surface_graph.cpp).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "gcmap/mesh/labeled_surface.hpp"
#include "gcmap/morph/surface_graph.hpp"

namespace gcmap::morph::detail {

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
                         const SurfaceGraphDesign& d, const std::string& what);

// Moves the landmark nodes of both disk maps one-to-one (circles held) to one layout of the landmarks (their
// mean 3D shape seen from the front, placed onto the mean of the two drawings). Two scans whose disk maps
// order some landmarks differently (eye corners on a face crop and on a head) admit no straight-line graph
// planar in both; drawn in this common domain, one drawing serves both.
void draw_in_common_domain(LabeledSurface& sa, Embedding& ea, LabeledSurface& sb, Embedding& eb,
                           const SurfaceGraphDesign& d, const std::string& name_a, const std::string& name_b);

// Boundary nodes inserted into s where the rays from the landmarks' centre leave its disk map (or by arc
// length).
void place_boundary_nodes(LabeledSurface& s, Embedding& e, const SurfaceGraphDesign& d,
                          const std::string& what);

}  // namespace gcmap::morph::detail
