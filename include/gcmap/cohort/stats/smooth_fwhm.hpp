#pragma once
// Smoothing per-vertex maps on a template surface by a full width at half maximum in mm (FreeSurfer's
// mri_surf2surf --fwhm, BrainStat's mesh_smooth): heat diffusion, the surface analogue of a Gaussian kernel.
//
// Method. The heat equation du/dt = Δu spreads a delta into a Gaussian of variance 2t per direction, so a
// kernel of full width w (σ = w / (2√(2 ln 2))) is reached at t = σ²/2 = w² / (16 ln 2). Δ is the cotangent
// Laplacian with a lumped (barycentric) mass, its weights clamped at 0 on obtuse triangles so that every step
// is an average of the vertex and its one-ring (no new extrema); the time is covered in n equal explicit
// steps, each at most half of the stability limit. Non-finite vertices (a cut medial wall, a vertex no
// subject image covered) are left out: they neither give nor receive heat and stay non-finite, and the total
// heat over the finite vertices is kept.
#include <Eigen/Core>

#include "gcmap/mesh/mesh.hpp"

namespace gcmap::stats {

struct SmoothOptions {
  double fwhm = 0;  ///< full width at half maximum, in the units of the mesh (mm)
  int max_steps =
      20000;  ///< more diffusion steps than this are refused (a width far beyond the mesh's spacing)
};

struct SmoothResult {
  Eigen::MatrixXd values;  ///< V×k smoothed
  int steps = 0;           ///< explicit diffusion steps taken
  double time = 0;         ///< diffusion time w² / (16 ln 2)
};

/// Smooths each column of `values` (V×k) on `mesh`. fwhm 0 returns the values unchanged. Throws
/// InvalidInputError for a negative or non-finite width, one wider than the mesh's bounding-box diagonal,
/// more than max_steps steps, or a values matrix of the wrong height.
SmoothResult smooth_fwhm(const Mesh& mesh, const Eigen::MatrixXd& values, const SmoothOptions& options);

}  // namespace gcmap::stats
