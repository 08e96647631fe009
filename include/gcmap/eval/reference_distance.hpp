#pragma once
// How far a registration lands from a reference registration of the same pair (issue 25: FreeSurfer's or the
// HCP's spherical registrations, given as two spheres): per source vertex, the distance on the target between
// our image and the reference's.
#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "gcmap/mesh/labeled_surface.hpp"

namespace gcmap {

struct ReferenceDistance {
  double mean = 0, median = 0, p90 = 0, max = 0;  ///< Euclidean, in the target's units (mm)
  int vertices = 0;                               ///< source vertices compared (original input vertices only)
};

/// `ours` and `reference` (#V of `source` × 3): the target positions of every prepared source vertex. Only
/// vertices that are input vertices kept as they were are compared (split-edge vertices have no reference of
/// their own). Throws InvalidInputError when the row counts differ from the source's vertices.
ReferenceDistance reference_distance(const LabeledSurface& source, const Eigen::MatrixX3d& ours,
                                     const Eigen::MatrixX3d& reference);
/// {"mean", "median", "p90", "max", "vertices"}.
nlohmann::json reference_distance_to_json(const ReferenceDistance& d);

}  // namespace gcmap
