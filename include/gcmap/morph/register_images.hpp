#pragma once
// Graph-constrained registration of two images through the intrinsic map onto the rectangle (dissertation
// §6.4.1, Algorithm 3 with a rectangle domain): f = φ_B⁻¹ ∘ h ∘ φ_A.
#include <Eigen/Core>

#include "gcmap/graph/constraint_graph.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/morph/triangulate_image.hpp"

namespace gcmap::morph {

/// An image mesh with its constraint graph and its intrinsic map onto the rectangle [0, w/h] × [0, 1].
struct ImageMap {
  ImageMesh image;
  Topology topology{Eigen::MatrixX3i(0, 3), 0};
  ConstraintGraph graph;
  PlanarMap map;
};

/// Intrinsic map of an image mesh on the rectangle (corners fixed at the image corners, each side straight).
/// Throws TopologyError when the graph has a region with fewer than 3 nodes or a hole.
ImageMap map_image(ImageMesh image, const MapOptions& options = {});

struct ImageRegistration {
  ImageMap a, b;       ///< φ_A, φ_B
  Eigen::MatrixX2d h;  ///< #V_A×2: A's vertices in B's rectangle (nodes on B's nodes, edges on B's edges)
  MapChecks h_checks;  ///< flips, straight edges (boundary included) and convex regions of h
  Eigen::MatrixX2d warped;     ///< #V_A×2: A's vertices carried into B's pixels (f)
  int warped_flips = 0;        ///< A's triangles with non-positive area at `warped`
  int located_by_nearest = 0;  ///< points of h that fell (by rounding) outside every triangle of φ_B
  double seconds_map_a = 0, seconds_map_b = 0, seconds = 0;
};

/// Registers image mesh `a` onto `b`. Their graphs must be equal (same points, same regions by key):
/// InvalidInputError naming the first difference otherwise.
ImageRegistration register_images(ImageMesh a, ImageMesh b, const MapOptions& options = {});

/// Points of A (pixels, #P×2) carried to B through the registration (located in A's mesh, then interpolated).
Eigen::MatrixX2d carry_points(const ImageRegistration& r, const Eigen::MatrixX2d& points_a);

}  // namespace gcmap::morph
