#pragma once
// The part of a target surface a source patch maps onto (issue 22 §3): a face scan morphed onto a whole head
// must meet the head's face, not its neck. The target is cut down to the region its landmarks span, as far
// around each landmark as the source reaches around the corresponding one, so that the two boundaries
// correspond; or to a region the user gives (a per-vertex mask).
//
// The rule. On each surface, the inside of the landmarks' convex hull: the vertices whose projection onto the
// landmarks' best-fit plane lies inside the hull of the projected landmarks, reached from the landmarks
// through such vertices only (the back of a head projects inside too, but is not reached). Geodesic
// (edge-path) distances from that inside, and landmark cells (each vertex's nearest landmark by geodesic
// distance). On the source, r_i is the median distance from the hull of the source boundary vertices in
// landmark i's cell (cells that meet no boundary take the median over the whole boundary): how far the source
// reaches beyond its landmarks there. A target vertex in landmark i's cell is kept when its distance from the
// target's hull is at most r_i + margin · spread, spread the RMS distance of the source landmarks from their
// centroid (margin 0.1 by default). The target's faces with three kept corners, of the edge-connected piece
// holding the most landmarks, make the region. Both surfaces must be in one frame (the target moved onto the
// source by the landmark similarity).
//
// Automatic: the target is restricted when it has no boundary (a closed head) or when the median distance of
// its boundary vertices from its landmarks' hull exceeds `auto_ratio` (1.5) times the source's.
// register_face_pair falls back to the whole target when an automatic region is refused by the registration
// (a landmark on its rim).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "gcmap/mesh/mesh.hpp"

namespace gcmap::morph {

struct TargetRegionOptions {
  enum class Mode { Automatic, Always, None, Given };
  Mode mode = Mode::Automatic;
  double margin = 0.1;      ///< extra reach beyond the source's, as a fraction of the landmark spread
  double auto_ratio = 1.5;  ///< Automatic restricts when the target boundary is this much farther
  /// Mode::Given: per target vertex, non-zero: inside the region.
  std::vector<char> mask;
  std::string mask_name = "target region";  ///< the mask's file, in messages
  /// Throws InvalidInputError naming the option when a value is out of range.
  void validate() const;
};

struct TargetRegion {
  bool restricted = false;     ///< whether `mesh` is a part of the target (else it is the whole target)
  std::string mode;            ///< "automatic", "always", "given" or "none"
  std::string reason;          ///< why automatic did or did not restrict, in words
  Mesh mesh;                   ///< the region (the whole target when not restricted)
  std::vector<int> vertex_of;  ///< region vertex → target vertex
  std::vector<int> face_of;    ///< region face → target face
  /// Median geodesic distance of the boundary vertices from their nearest landmark (-1: no boundary).
  double source_boundary_distance = 0, target_boundary_distance = 0;
  double spread = 0;  ///< RMS distance of the source landmarks from their centroid
};

/// The region of `target` (landmarks `target_landmarks`, same rows as `source_landmarks`) the source maps
/// onto. Throws InvalidInputError naming `target_name` (or the mask) when a mask has the wrong length or the
/// region is empty or holds fewer than 3 of the landmarks' nearest vertices.
TargetRegion restrict_target_region(const Mesh& source, const Eigen::MatrixX3d& source_landmarks,
                                    const Mesh& target, const Eigen::MatrixX3d& target_landmarks,
                                    const std::string& target_name, const TargetRegionOptions& options = {});

}  // namespace gcmap::morph
