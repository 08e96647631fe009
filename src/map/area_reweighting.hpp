#pragma once
// The solves are declared in the public header (register/ uses them too); the in-region area reweighting is
// shared by the area map and solve_region_interiors only.
#include <vector>

#include "gcmap/map/region_solve.hpp"

namespace gcmap::detail {

/// Given a map whose regions were just solved (every region convex), `rounds` times: each face's planar share
/// of its region over its 3D share ρ_f multiplies the face's weight scale by ρ_f (bounded to 1e±3; compressed
/// faces soften, so they grow), and every region is solved again with those scales
/// (solve_constraint_regions).
void reweight_region_areas(const Mesh& mesh, const Topology& t, const ConstraintGraph& cg, int rounds,
                           int threads, Eigen::MatrixX2d& uv);

}  // namespace gcmap::detail
