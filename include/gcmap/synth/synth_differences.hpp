#pragma once
// Non-local atlas-graph differences planted into a generated surface's parcellation, with the truth (issue
// 16): the cases local refinement (flip contraction, METHOD §5) cannot resolve and the merge fallback must.
#include <cstdint>
#include <string>
#include <vector>

#include "gcmap/synth/synth_cortex.hpp"

namespace gcmap {

struct DifferenceOptions {
  /// A band of region A laid along the whole shared boundary of B and C (A meets both at one end), so B
  /// touches A instead of C along a long boundary.
  int long_contacts = 0;
  int splits = 0;   ///< a region cut in two labels by a plane through its middle ("NAME_b" is the new one)
  int missing = 0;  ///< a region absent: its vertices go to the nearest other region
  std::uint64_t seed = 3;
  /// Band width of a long contact, in mean mesh edge lengths.
  double band_width = 2.5;
  /// Only boundaries of at least this many mesh edges are used for a long contact.
  int min_boundary_edges = 8;
};

/// One planted difference: kind "long_contact" (regions A, B, C: A now separates B from C), "split" (X, X_b)
/// or "missing" (X), by label name.
struct PlantedDifference {
  std::string kind;
  std::vector<std::string> regions;
};

/// Plants the differences into `labels` (per vertex of `mesh`; `sphere`: #V×3 unit vectors, the surface's
/// spherical parameter, used for the split planes). Regions of different differences are disjoint; the medial
/// wall (id 0) is never used. Returns what was planted — fewer than requested when the parcellation has no
/// more suitable regions.
std::vector<PlantedDifference> plant_differences(const Mesh& mesh, const Eigen::MatrixX3d& sphere,
                                                 Labels& labels, const DifferenceOptions& options);

}  // namespace gcmap
