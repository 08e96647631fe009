#pragma once
// FreeSurfer-style spherical correspondence (the baseline of METHOD §7): each source vertex's
// registered-sphere position (?h.sphere.reg) located on the target's registered sphere.
#include <Eigen/Core>

#include "gcmap/mesh/correspondence.hpp"
#include "gcmap/mesh/mesh.hpp"

namespace gcmap {

/// For every vertex of `source_sphere`, the face of `target_sphere` its direction passes through and
/// barycentric coordinates. Both spheres are centred at the origin (any radius). Throws InvalidInputError if
/// a direction meets no target face (the target sphere does not cover the sphere).
Correspondence sphere_correspondence(const Mesh& source_sphere, const Mesh& target_sphere);

/// The same as a SurfaceCorrespondence between the surfaces the spheres belong to (same vertices and faces as
/// their white/pial surfaces, so input indexing).
SurfaceCorrespondence sphere_surface_correspondence(const Mesh& source_sphere, const Mesh& target_sphere);

}  // namespace gcmap
