// Internal to gcmap_morph: drawing two surfaces' landmark graphs in one common domain (used by
// disk_embedding.cpp).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "gcmap/mesh/mesh.hpp"

namespace gcmap::morph::detail {

/// One planar layout for the landmarks of two surfaces: the mean of their 3D positions (the second brought
/// onto the first by a least-squares similarity) projected onto its best-fitting plane, seen from the side
/// the first surface's normals point to (so it is wound like the surfaces' disk maps), then placed by a 2D
/// similarity onto the mean of the two disk-map layouts `ua`, `ub` and scaled to lie within `max_radius` of
/// the origin. pa, pb: L×3 landmark positions (L ≥ 3, not collinear); normal: the first surface's
/// area-weighted mean normal.
/// The mean of the two drawings `ua`, `ub` (one point per landmark), scaled as common_layout's to lie within
/// `max_radius` of the centre (clear of the rim): the layout of CommonDomain::PlasticMean.
std::vector<Eigen::Vector2d> mean_layout(const std::vector<Eigen::Vector2d>& ua,
                                         const std::vector<Eigen::Vector2d>& ub, double max_radius = 0.8);

std::vector<Eigen::Vector2d> common_layout(const Eigen::MatrixX3d& pa, const Eigen::MatrixX3d& pb,
                                           const Eigen::Vector3d& normal,
                                           const std::vector<Eigen::Vector2d>& ua,
                                           const std::vector<Eigen::Vector2d>& ub, double max_radius = 0.8);

struct DiskWarp {
  int coarse_vertices = 0;  // of the auxiliary triangulation the warp is solved on
  int iterations = 0;       // proxy solves of the injective pull
  double max_distance = 0;  // farthest landmark from its target afterwards (disk units)
  int flipped_faces =
      0;  // faces of the surface the piecewise-linear warp turned over (then repaired locally)
  bool applied = false;
  bool whole_mesh = false;  // solved on the surface's own disk map (warp_whole_disk_map)
  double seconds = 0;
};

/// Moves the disk map `uv` (one per vertex of `mesh`, a topological disk whose boundary loop `rim` is mapped
/// to a convex polygon) by a one-to-one warp of the polygon that holds its boundary and takes vertex
/// `vertices[i]` to `targets[i]`. The warp is piecewise linear on an auxiliary triangulation of the polygon
/// (its boundary vertices, the landmarks and a grid of `grid` points across; solved by the injective pull, so
/// cost does not grow with the surface; `renew_rest`: InjectiveAttractOptions::renew_rest), applied to every
/// vertex by point location; faces it turns over are repaired by re-solving a patch around them. Applied only
/// when no face of the surface is left turned over (`applied`).
DiskWarp warp_disk_map(const Mesh& mesh, const std::vector<int>& rim, std::vector<Eigen::Vector2d>& uv,
                       const std::vector<int>& vertices, const std::vector<Eigen::Vector2d>& targets,
                       bool renew_rest = false, int grid = 40);

/// The same warp solved on the surface's own disk map (every vertex; rest: the disk map itself): one-to-one
/// at every step by construction, nothing carried, and fine enough for pulls a coarse triangulation cannot
/// follow (a landmark turned about another: a piecewise-linear map on 40 or 80 grid points stops 0.05–0.1
/// short); costs the whole mesh per proxy solve (30–40 s on a 60k-vertex scan against 1–2 s), so it comes
/// last.
DiskWarp warp_whole_disk_map(const Mesh& mesh, const std::vector<int>& rim, std::vector<Eigen::Vector2d>& uv,
                             const std::vector<int>& vertices, const std::vector<Eigen::Vector2d>& targets,
                             bool renew_rest = false);

}  // namespace gcmap::morph::detail
