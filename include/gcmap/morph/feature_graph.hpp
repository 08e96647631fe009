#pragma once
// Feature graphs of images (dissertation §6.4, §6.5.1): straight-line plane graphs over landmarks, the image
// corners and points on the image border, built alike for two images so the two graphs are isomorphic by
// construction.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "gcmap/io/image_landmarks.hpp"

namespace gcmap::morph {

/// A straight-line plane graph over `points`.
struct FeatureGraph {
  Eigen::MatrixX2d
      points;  ///< #P×2 pixels: the landmarks (0..landmarks−1), the 4 corners, then border points
  int landmarks = 0;
  std::array<int, 4> corners{};           ///< indices of (0, 0), (w−1, 0), (w−1, h−1), (0, h−1)
  std::vector<std::array<int, 2>> edges;  ///< point index pairs; includes the border segments
  int width = 0, height = 0;
};

struct PairGraphOptions {
  int border_points_per_side = 3;  ///< extra nodes on each image side, at the same fractions in both images
  std::string name_a = "A", name_b = "B";          ///< the images' file names, for messages
  std::string landmarks_name_a, landmarks_name_b;  ///< the landmark files ("" : none, e.g. detected faces)
  /// Edges (landmark index pairs) the graph must keep when they cross nothing, e.g. ibug68_curves().
  std::vector<std::array<int, 2>> required_edges;
};

/// The graphs of a landmark pair: ONE triangulation, the constrained Delaunay triangulation of the mean of
/// the two landmark sets (each normalised to its image) with the border points and the required edges, used
/// as the connectivity of both images. A triangle whose corners turn the other way (or collapse) in one image
/// is merged with a neighbour across one of its edges (the merge that leaves a region simple and
/// counter-clockwise in both images first, then edges that are not required, then the longest), until every
/// region is a simple counter-clockwise polygon in both drawings. By the degree argument both straight-line
/// drawings are then plane with the same regions.
struct FeatureGraphPair {
  FeatureGraph a, b;
  int dropped_edges = 0;      ///< triangulation edges removed to merge regions that flip in one of the images
  int flipped_triangles = 0;  ///< triangles of the common triangulation that turn the other way in A or in B
};
/// Throws InvalidInputError (naming the landmark, its name and line in its file) for different counts, fewer
/// than 1 landmark, points outside the image or within 0.5 px of its border, two landmarks closer than 0.5
/// px, and for a flipped triangle that no merge can hold (naming its landmarks and what to do).
FeatureGraphPair pair_landmark_graph(const io::ImageLandmarks& la, int width_a, int height_a,
                                     const io::ImageLandmarks& lb, int width_b, int height_b,
                                     const PairGraphOptions& options = {});

/// The built-in iBUG-68 design: the curves of the 68-point scheme (jaw line, brows, nose bridge and base, eye
/// and lip contours) as required edges.
std::vector<std::array<int, 2>> ibug68_curves();

/// Delaunay triangles of a point set (CGAL), counter-clockwise in (x, y): the classic piecewise-affine
/// morph's mesh.
Eigen::MatrixX3i delaunay_triangles(const Eigen::MatrixX2d& points);

}  // namespace gcmap::morph
