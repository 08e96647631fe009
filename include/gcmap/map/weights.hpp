#pragma once
// Convex-combination weights (METHOD §3.1).
#include <vector>

#include "gcmap/mesh/mesh.hpp"

namespace gcmap {

/// Floater's mean-value weights of v0 over the neighbours `nbrs` (in cyclic order when `cyclic`), angles
/// measured in 3D. Returns false (and leaves `w` unspecified) when an angle is within 1e-6 of π or an edge
/// has zero length, where the weights are unusable; then the caller falls back to positive weights. Weights
/// are normalised to sum 1.
bool mean_value_weights(const Mesh& mesh, int v0, const int* nbrs, int count, bool cyclic, double* w);

/// Inverse-distance weights, normalised: the positive fallback.
void inverse_distance_weights(const Mesh& mesh, int v0, const int* nbrs, int count, double* w);

}  // namespace gcmap
