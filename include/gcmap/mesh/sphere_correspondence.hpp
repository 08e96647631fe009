#pragma once
// FreeSurfer-style spherical correspondence (the baseline of METHOD §7): each source vertex's
// registered-sphere position (?h.sphere.reg) located on the target's registered sphere.
#include <Eigen/Core>

#include "gcmap/mesh/correspondence.hpp"
#include "gcmap/mesh/mesh.hpp"

namespace gcmap {

/// For every vertex of `source_sphere`, the face of `target_sphere` its direction passes through and
/// barycentric coordinates (every row mapped). Both spheres are centred at the origin (any radius). The
/// spheres share the vertices and faces of their white/pial surfaces, so this is an input-indexed
/// correspondence between those surfaces. Throws InvalidInputError if a direction meets no target face (the
/// target sphere does not cover the sphere).
Correspondence sphere_correspondence(const Mesh& source_sphere, const Mesh& target_sphere);

}  // namespace gcmap
