#pragma once
// In-region alignment of folding features (issue 25): after h and the relaxation, the source vertices' planar
// positions move inside their constraint regions so that the source's features (sulcal depth, mean curvature,
// or the user's own maps) agree with the target's features read at those positions in the target's planar map
// — a demons registration, coarse (smoothed features) to fine, on the planar domain where both surfaces are
// already sampled. Graph and boundary vertices never move; every step is cut so that no source triangle flips
// or collapses (the maximal fold-free step of Smith & Schaefer, "Bijective parameterization with free
// boundaries", 2015, with a floor on each triangle's area), so the aligned map stays a bijection onto the
// target domain.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "gcmap/mesh/mesh.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap {

enum class FeatureKind { Sulc, Curv };
const char* feature_kind_name(FeatureKind k);
/// "sulc,curv" (any order, no repeats) → the kinds; "" or "none" → none. Anything else throws
/// InvalidInputError naming the word and the choices.
std::vector<FeatureKind> parse_feature_kinds(const std::string& list);

/// Sulcal depth as computed here (no ?h.sulc given): the signed distance of every vertex from a smoothed copy
/// of the surface (`smoothing_iterations` rounds of uniform Laplacian smoothing, boundary held), measured
/// along the smoothed surface's vertex normal; positive inward (deep in a sulcus), as FreeSurfer's sulc.
/// Units of the mesh (mm).
Eigen::VectorXd computed_sulcal_depth(const Mesh& mesh, const Topology& topo, int smoothing_iterations = 200);
/// Mean curvature per vertex, |Δx|/2 by cotangent weights over the Voronoi-ish area (a third of the incident
/// area), signed positive where the surface is convex outward (a gyral crown; FreeSurfer's curv is positive
/// in sulci, so this is its negative). Boundary vertices take the mean of their interior neighbours (0 if
/// none). 1/mm.
Eigen::VectorXd mean_curvature(const Mesh& mesh, const Topology& topo);
/// The features of `kinds` as columns (#V × kinds.size()).
Eigen::MatrixXd surface_features(const Mesh& mesh, const Topology& topo,
                                 const std::vector<FeatureKind>& kinds);

struct AlignOptions {
  /// Feature smoothing of each level, coarse to fine, as a fraction of sqrt(surface area) (about 280 mm for a
  /// hemisphere's white surface: 0.04 ≈ 11 mm). The same physical scale on both surfaces, whatever their
  /// resolution.
  std::vector<double> scales = {0.04, 0.02, 0.01};
  int iterations = 12;  ///< demons steps per level
  /// The regularisation weight λ: after every step the total displacement D is replaced by the solution of
  /// (I + λL) D' = D (L the graph Laplacian of the source mesh, D' = 0 on the graph and the boundary), a
  /// membrane prior as in diffusion-like demons; it smooths over about sqrt(λ) rings. Larger: a smoother,
  /// smaller warp. 0: no regularisation (not recommended). 10: chosen on generated pairs (docs/register.md).
  double smoothing = 10;
  /// A step moves a vertex at most this fraction of its mean planar edge length (before the fold-free cut).
  double max_step = 0.5;
  /// No source triangle's planar area may fall below this fraction of its area before the alignment (a floor
  /// on the discrete Jacobian; the step is cut to respect it).
  double min_area_ratio = 0.1;
};

struct FeatureAlignment {
  Eigen::MatrixX2d h;      ///< the aligned planar positions (graph and boundary rows equal to the input's)
  int moved_vertices = 0;  ///< free vertices (not on the graph or the boundary)
  int steps = 0;           ///< demons steps taken (all levels)
  int cut_steps = 0;       ///< steps shortened by the fold-free bound
  int flipped = 0;  ///< source triangles with non-positive planar area after alignment (0 by construction)
  double mismatch_before =
      0;  ///< mean over free vertices of Σ_k (S_k − T_k∘h)², features z-scored, finest level
  double mismatch_after = 0;
  double mean_displacement = 0, max_displacement = 0;  ///< planar displacement of the free vertices
  double seconds = 0;
};

/// Aligns the planar positions `h` (#V_s × 2) of the source mesh inside the target's planar map (`target`
/// with its planar positions `target_uv`, #V_t × 2, counter-clockwise faces) so that `source_features` (#V_s
/// × k) agree with `target_features` (#V_t × k) read at the new positions. `fixed[v]` (#V_s): never moved
/// (graph, boundary). Preconditions: h has no flipped face and lies inside the target map. Throws
/// InvalidInputError on mismatched sizes or a non-finite feature (naming the side and the vertex).
FeatureAlignment align_features(const Mesh& source, const Topology& source_topo,
                                const std::vector<char>& fixed, const Eigen::MatrixX2d& h,
                                const Eigen::MatrixXd& source_features, const Mesh& target,
                                const Topology& target_topo, const Eigen::MatrixX2d& target_uv,
                                const Eigen::MatrixXd& target_features, const AlignOptions& options = {});

}  // namespace gcmap
