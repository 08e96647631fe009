#pragma once
// Dice overlap of two labellings of one surface (METHOD §7, dissertation §4.5.3).
#include <Eigen/Core>
#include <map>

#include "gcmap/mesh/mesh.hpp"

namespace gcmap {

struct DiceResult {
  std::map<int, double> per_region;  ///< label -> 2|A∩B| / (|A| + |B|), area-weighted
  double overall = 0;                ///< Σ 2|A_i∩B_i| / Σ (|A_i| + |B_i|)
  double mean = 0;                   ///< unweighted mean over regions
};

/// Dice between per-face labellings a and b (#F each) of `mesh`, area-weighted. Labels in `ignore` are left
/// out.
DiceResult dice_per_region(const Mesh& mesh, const Eigen::VectorXi& a, const Eigen::VectorXi& b,
                           const std::vector<int>& ignore = {});

}  // namespace gcmap
