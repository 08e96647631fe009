#pragma once
// Pulling chosen source vertices of h onto given positions of the target's domain, one-to-one: how a landmark
// left out of a face graph (its edges cross in one drawing) is still brought onto its partner.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "gcmap/map/injective_spread.hpp"

namespace gcmap {

struct PullPointsResult {
  int free_vertices = 0;  ///< vertices the pull could move (the window around the pulls)
  double max_distance_before = 0, max_distance_after = 0;  ///< largest distance to a goal (domain units)
  int iterations = 0;
  bool folded_start = false;  ///< h already folded in the window: nothing was moved
  /// Stages of the growing pull kept (10, 6 or 3; 0: none, h unchanged); weakened: a stronger pull crushed
  /// faces below the area floor and was not kept.
  int stages = 0;
  bool weakened = false;
  double seconds = 0;
};

/// Moves h (#V×2, one-to-one over F) so that each `pulls` vertex approaches its goal position, by
/// injective_attract (flip-free steps, plastic rest shape): the result is one-to-one as h was. `fixed`
/// (#V, nonzero: held — the domain's boundary and the graph nodes) stays where it is; of the rest only the
/// vertices within a window around each pull (its start and goal, with a margin of half their distance or
/// three local edges) move, so the cost follows the pull, not the mesh. Graph chains crossing the window
/// bend: only for graphs whose edges carry no meaning of their own (a completion, as the face design's).
/// Where h folds inside the window already, nothing moves (folded_start); a pull that would crush a face
/// below the registration's area floor is weakened (stages), or not made. Throws InvalidInputError when
/// sizes disagree or a pulled vertex is fixed.
PullPointsResult pull_points(const Eigen::MatrixX3i& F, Eigen::MatrixX2d& h, const std::vector<char>& fixed,
                             const std::vector<PointTarget>& pulls);

}  // namespace gcmap
