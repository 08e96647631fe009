#pragma once
// Internal to the map stage: the median planar face area, the scale the injective spread measures crowding
// against (injective_spread.cpp) and that the region driver's Auto test uses (spread_map_regions.cpp).
#include <Eigen/Core>

namespace gcmap::detail {

/// The median signed planar area of the faces F (#F×3) in the map uv (#V×2); 0 without faces.
double median_face_area(const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& uv);

}  // namespace gcmap::detail
