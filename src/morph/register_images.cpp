// Registration of two image meshes through their intrinsic maps onto the rectangle.
#include "gcmap/morph/register_images.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/planar_geometry.hpp"
#include "gcmap/mesh/point_locator.hpp"

namespace gcmap::morph {

ImageMap map_image(ImageMesh image, const MapOptions& options) {
  Topology topo(image.mesh);
  ConstraintGraph cg;
  cg.face_regions = image.face_regions;
  cg.graph = extract_atlas_graph(image.mesh, topo, cg.face_regions, &image.pinned);
  cg.original = connectivity_stats(cg.graph);
  for (const auto& r : cg.graph.regions) {
    const char* what = nullptr;
    switch (r.kind) {
      case RegionKind::Good:
        break;
      case RegionKind::TwoNodes:
        what = "has only 2 nodes on its boundary";
        break;
      case RegionKind::OneNode:
        what = "has only 1 node on its boundary";
        break;
      case RegionKind::NoNodes:
        what = "has no node on its boundary (it is enclosed by another)";
        break;
      case RegionKind::WithHoles:
        what = "encloses other regions";
        break;
    }
    if (what)
      throw TopologyError("the image graph's " + describe_image_region(image, r.label) + " " + what +
                          ": every region needs at least 3 nodes and no hole");
  }
  MapOptions o = options;
  o.domain = MapDomain::Rectangle;
  o.corners = image.corners;
  o.aspect = double(image.width - 1) / (image.height - 1);
  PlanarMap map = intrinsic_map(image.mesh, topo, cg, o);
  return {std::move(image), std::move(topo), std::move(cg), std::move(map)};
}

ImageRegistration register_images(ImageMesh a, ImageMesh b, const MapOptions& options) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  if (a.point_vertex.size() != b.point_vertex.size())
    throw InvalidInputError("the two image graphs have " + std::to_string(a.point_vertex.size()) + " and " +
                            std::to_string(b.point_vertex.size()) + " points");
  if (a.region_keys != b.region_keys) {
    size_t i = 0;
    while (i < std::min(a.region_keys.size(), b.region_keys.size()) && a.region_keys[i] == b.region_keys[i])
      ++i;
    throw InvalidInputError("the two image graphs differ: " + (a.name.empty() ? std::string("A") : a.name) +
                            " has " + std::to_string(a.regions) + " regions, " +
                            (b.name.empty() ? std::string("B") : b.name) + " " + std::to_string(b.regions) +
                            "; the first that differs is " + describe_image_region(a, int(i)) + " against " +
                            describe_image_region(b, int(i)));
  }
  ImageRegistration r;
  r.a = map_image(std::move(a), options);
  const auto t1 = clock::now();
  r.b = map_image(std::move(b), options);
  const auto t2 = clock::now();
  r.seconds_map_a = std::chrono::duration<double>(t1 - t0).count();
  r.seconds_map_b = std::chrono::duration<double>(t2 - t1).count();
  const ImageMesh& ia = r.a.image;
  const ImageMesh& ib = r.b.image;
  const AtlasGraph& ga = r.a.graph.graph;
  const Mesh& ma = ia.mesh;
  // Nodes are graph points in both (pinned), so they match through the point index.
  r.h = Eigen::MatrixX2d::Zero(ma.num_vertices(), 2);
  for (const auto& n : ga.nodes) {
    const int p = ia.vertex_point[n.vertex];
    const int vb = p >= 0 ? ib.point_vertex[p] : -1;
    if (vb < 0 || r.b.graph.graph.node_of_vertex[vb] < 0)
      throw InvalidInputError("graph node at vertex " + std::to_string(n.vertex) + " of " +
                              (ia.name.empty() ? std::string("A") : ia.name) + " has no node in " +
                              (ib.name.empty() ? std::string("B") : ib.name));
    r.h.row(n.vertex) = r.b.map.uv.row(vb);
  }
  // Every edge (boundary ones included: corners are nodes, so each lies on one side) straight between its
  // nodes in B's domain, spaced by A's arc length.
  for (const auto& e : ga.edges) {
    if (e.from < 0) throw TopologyError("image graph has a loop without nodes");
    const Eigen::RowVector2d pa = r.h.row(e.vertices.front()), pb = r.h.row(e.vertices.back());
    double acc = 0;
    for (size_t k = 1; k + 1 < e.vertices.size(); ++k) {
      acc += (ma.V.row(e.vertices[k]) - ma.V.row(e.vertices[k - 1])).norm();
      const double f = e.length > 0 ? acc / e.length : double(k) / (e.vertices.size() - 1);
      r.h.row(e.vertices[k]) = (1 - f) * pa + f * pb;
    }
  }
  solve_region_interiors(ma, r.a.topology, r.a.graph, options, r.h);
  r.h_checks = check_map(ma, r.h, &r.a.graph, true);
  // φ_B⁻¹.
  const PointLocator loc(ib.mesh.F, r.b.map.uv);
  r.warped.resize(ma.num_vertices(), 2);
  for (int v = 0; v < ma.num_vertices(); ++v) {
    const PointLocation pl = loc.locate(r.h.row(v).transpose());
    const int f = pl.face;
    const Eigen::Vector3d& bc = pl.bary;
    if (f < 0 || pl.outside > 1e-6)
      throw SolverError("vertex " + std::to_string(v) + " of A maps outside B's rectangle");
    r.located_by_nearest += !pl.exact;
    r.warped.row(v) = Eigen::RowVector2d::Zero();
    for (int k = 0; k < 3; ++k) r.warped.row(v) += bc[k] * ib.mesh.V.row(ib.mesh.F(f, k)).head<2>();
  }
  r.warped_flips = count_flipped_faces(ma.F, r.warped);
  r.seconds = std::chrono::duration<double>(clock::now() - t0).count();
  return r;
}

Eigen::MatrixX2d carry_points(const ImageRegistration& r, const Eigen::MatrixX2d& pts) {
  const Mesh& ma = r.a.image.mesh;
  const Eigen::MatrixX2d va = ma.V.leftCols<2>();
  const PointLocator loc(ma.F, va);
  Eigen::MatrixX2d out(pts.rows(), 2);
  for (int i = 0; i < pts.rows(); ++i) {
    const PointLocation pl = loc.locate(pts.row(i).transpose());
    const int f = pl.face;
    const Eigen::Vector3d& bc = pl.bary;
    if (f < 0 || pl.outside > 1e-6)
      throw InvalidInputError("point " + std::to_string(i) + " lies outside image A");
    out.row(i) = Eigen::RowVector2d::Zero();
    for (int k = 0; k < 3; ++k) out.row(i) += bc[k] * r.warped.row(ma.F(f, k));
  }
  return out;
}

}  // namespace gcmap::morph
