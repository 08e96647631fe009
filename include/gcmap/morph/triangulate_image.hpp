#pragma once
// An image rectangle triangulated with a feature graph's edges as constraints (CGAL's 2D constrained Delaunay
// mesher), so that every graph edge is a chain of mesh edges; faces labelled by the graph region they lie in.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "gcmap/mesh/mesh.hpp"
#include "gcmap/morph/feature_graph.hpp"

namespace gcmap::morph {

struct ImageMeshOptions {
  double max_edge = 0;         ///< longest triangle edge in pixels; 0: (width + height) / 80
  double angle_bound = 0.125;  ///< CGAL's B = 1 / (4 sin² θ_min): 0.125 is θ_min ≈ 20.7°
  /// Extra mesh vertices on a small circle round each landmark (radius a quarter of the distance to its
  /// nearest graph point), so that no mesh triangle spans a wide corner of a region there; 0: none.
  int landmark_fan = 0;
};

struct ImageMesh {
  int width = 0, height = 0;
  Mesh mesh;                     ///< V: #V×3 = (x, y, 0) in pixels; F counter-clockwise in (x, y)
  Eigen::VectorXi face_regions;  ///< #F: region of the graph the face lies in (0..regions−1, see below)
  int regions = 0;
  /// Per region its key: the sorted graph points on its boundary. Regions are numbered in key order, so two
  /// images with equal graphs get equal numbers.
  std::vector<std::vector<int>> region_keys;
  std::vector<int> point_vertex;  ///< per graph point: its mesh vertex
  std::vector<int> vertex_point;  ///< per mesh vertex: its graph point or −1 (points inserted by the mesher)
  std::vector<char>
      pinned;  ///< #V: graph points (nodes whatever their labels: corners, two-region landmarks)
  std::array<int, 4> corners{};  ///< mesh vertices of the image corners, counter-clockwise from (0, 0)
  std::string name;              ///< the image's file name, for messages ("" : "image")
  int landmarks = -1;  ///< graph points 0..landmarks−1 are the landmarks in file order (−1: unknown)
};

/// "region 14 of NAME (bounded by landmarks 3, 5 (rows of the landmark file, from 1) and 2 border points)": a
/// region in the user's words, for messages.
std::string describe_image_region(const ImageMesh& m, int region);

/// Triangulates [0, w−1] × [0, h−1] (graph.width × graph.height) with graph.edges as constraints and refines
/// it to the size and angle bounds. Guarantees: every graph edge is a chain of mesh edges, every graph point
/// a vertex. Throws InvalidInputError when two graph edges cross (naming them).
ImageMesh triangulate_image(const FeatureGraph& graph, const ImageMeshOptions& options = {});

}  // namespace gcmap::morph
