#pragma once
// Feature graphs of images (dissertation §6.4, §6.5.1): straight-line plane graphs over landmarks, the image corners and
// points on the image border, built alike for two images so the two graphs are isomorphic by construction.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace gcmap::morph {

/// Points in pixel coordinates (x right, y down; pixel centres at integers).
struct Landmarks {
  Eigen::MatrixX2d points;  ///< #L×2
};

/// Reads landmarks: CSV with one `x,y` pair per line (a header line and `#` comments allowed, extra columns ignored),
/// or JSON: `[[x, y], ...]`, `{"points": [[x, y], ...]}` or menpo's `{"landmarks": {"points": [...]}}`.
/// Throws IoError naming the file and line / element.
Landmarks read_landmarks(const std::string& path);

/// A straight-line plane graph over `points`.
struct FeatureGraph {
  Eigen::MatrixX2d points;  ///< #P×2 pixels: the landmarks (0..landmarks−1), the 4 corners, then border points
  int landmarks = 0;
  std::array<int, 4> corners{};  ///< indices of (0, 0), (w−1, 0), (w−1, h−1), (0, h−1)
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

/// The graphs of a landmark pair: a constrained Delaunay triangulation of the mean of the two landmark sets (each
/// normalised to its image), required edges first, with every edge that crosses another in either image removed
/// (most crossings first), so that both straight-line drawings are plane and combinatorially equal.
struct FeatureGraphPair {
  FeatureGraph a, b;
  int dropped_edges = 0;  ///< Delaunay edges removed because they crossed another edge in one of the images
};
/// Throws InvalidInputError (naming the landmark) for different counts, fewer than 1 landmark, points outside the
/// image or within 0.5 px of its border, or two landmarks closer than 0.5 px.
FeatureGraphPair pair_landmark_graph(const Landmarks& la, int width_a, int height_a, const Landmarks& lb, int width_b,
                                     int height_b, const PairGraphOptions& options = {});

/// The built-in iBUG-68 design: the curves of the 68-point scheme (jaw line, brows, nose bridge and base, eye and
/// lip contours) as required edges.
std::vector<std::array<int, 2>> ibug68_curves();

/// Delaunay triangles of a point set (CGAL), counter-clockwise in (x, y): the classic piecewise-affine morph's mesh.
Eigen::MatrixX3i delaunay_triangles(const Eigen::MatrixX2d& points);

}  // namespace gcmap::morph
