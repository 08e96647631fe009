#pragma once
// Injective spreading of a planar map (issue 22 §1): harmonic and mean-value maps shrink long thin regions
// and protrusions exponentially. Inside each group of faces (a constraint region), with the fixed vertices
// held (its convex boundary polygon), this minimises the symmetric Dirichlet energy Σ_f A_f (|J_f|² +
// |J_f⁻¹|²) of the map with respect to the 3D triangles, scaled so that each group's 3D area equals its
// planar area. The energy grows without bound as a triangle degenerates, so a crowded face is pushed apart.
// Each step is a SLIM proxy solve (Rabinovich et al. 2017) followed by a line search whose step never exceeds
// the maximal flip-free step (Smith & Schaefer 2015: the smallest positive root of every face's signed-area
// quadratic), so a valid map stays valid. Very crowded starts use a progressive reference (Liu et al. 2018):
// a face's reference triangle is the 3D one rescaled so that its area is within a factor
// `reference_ratio_bound` of the face's current area, renewed every stage until no face needs it. With
// `active_rings`, a stage solves only the neighbourhood of the crowded faces (the rest of the group held),
// whose flip-free bound limits every step of the whole group anyway.
#include <Eigen/Core>
#include <vector>

#include "gcmap/graph/constraint_graph.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/mesh/mesh.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap {

struct InjectiveSpreadOptions {
  int max_iterations = 200;  ///< proxy solves per group, over all stages
  int stage_iterations = 6;  ///< proxy solves per progressive stage (references renewed between stages)
  double tolerance = 1e-3;   ///< a stage ends when an iteration lowers the energy by less than this fraction
  double reference_ratio_bound = 1e3;  ///< progressive reference: current / reference area kept in [1/b, b]
  /// Groups whose smallest face area over the median face area (over all faces of the map) is at least this,
  /// and that have no flipped or degenerate face, are left as they are; 0: every group is spread.
  double trigger_area_ratio = 0;
  /// A group stops between stages once its smallest face area over the median face area (over all faces of
  /// the map) is at least this: spread far enough from crowding, not to convergence; 0: to convergence (or
  /// max_iterations).
  double stop_area_ratio = 0;
  /// A group with flipped or zero-area faces is first re-solved from its fixed vertices with uniform (Tutte)
  /// weights, one-to-one when those vertices form a convex polygon; then spread. false: such a group is left
  /// as it is.
  bool untangle = true;
  /// Each stage solves only the free vertices within this many rings of a crowded face (planar area below
  /// `active_area_ratio` of its rest area), the others held, when that is at most half the group's free
  /// vertices; 0: the whole group every stage.
  int active_rings = 0;
  double active_area_ratio = 0.1;
  int threads = 0;  ///< groups solved in parallel; 0: hardware concurrency
};

/// What happened in one group. Area ratios are relative to the median planar face area of the whole map
/// (before: of the input map, after: of the output); the mean |log area ratio| is within the group (planar
/// and 3D areas each normalised by the group's total).
struct GroupSpread {
  int group = -1;
  int faces = 0, free_vertices = 0;
  int flipped_before = 0, flipped_after = 0;  ///< faces of non-positive signed area
  double min_area_over_median_before = 0, min_area_over_median_after = 0;
  double mean_log_area_before = 0, mean_log_area_after = 0;
  double energy_after =
      0;               ///< symmetric Dirichlet energy per unit area w.r.t. the 3D triangles (4: isometric)
  int iterations = 0;  ///< proxy solves
  bool untangled = false;  ///< re-solved by Tutte weights first (the start had flipped or zero-area faces)
  bool spread = false;     ///< the energy minimisation ran (false: left as it was, see `valid`)
  bool valid = true;       ///< false: the group's start could not be made one-to-one; left unchanged
};

struct InjectiveSpreadResult {
  Eigen::MatrixX2d uv;              ///< the new map (#V×2); vertices outside spread groups are unchanged
  std::vector<GroupSpread> groups;  ///< every group that has free vertices, in increasing group id
  int groups_spread = 0, groups_untangled = 0, groups_failed = 0;
  int flipped_before = 0, flipped_after = 0;  ///< over the faces of the groups
  double seconds = 0;
};

/// Spreads the planar map `uv` (#V×2) of the triangle mesh (V #V×3, F #F×3) inside each face group. `fixed`
/// (#V, nonzero: held) marks the vertices that do not move. `face_group` (#F; empty: all faces are group 0)
/// gives each face's group (≥ 0) or −1 (not touched). A vertex moves only when it is not fixed and every face
/// around it belongs to the same group. Throws InvalidInputError when sizes disagree.
InjectiveSpreadResult injective_spread(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                                       const Eigen::MatrixX2d& uv, const std::vector<char>& fixed,
                                       const Eigen::VectorXi& face_group = {},
                                       const InjectiveSpreadOptions& options = {});

/// A vertex that injective_attract pulls toward a planar position.
struct PointTarget {
  int vertex = -1;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
};

struct InjectiveAttractOptions {
  int max_stages = 10;       ///< the pull's weight grows by `weight_growth` per stage
  int stage_iterations = 8;  ///< proxy solves per stage
  double first_weight = 10;  ///< pull weight of the first stage, per unit of the map's area
  double weight_growth = 10;
  /// Stops once every target vertex is within this distance (relative to the square root of the map's area).
  double tolerance = 1e-5;
  double reference_ratio_bound = 1e3;  ///< progressive reference, as in InjectiveSpreadOptions
  /// Each stage after the first measures distortion against the map the previous stage ended with (the rest
  /// shape renewed): deformation accumulates stage by stage instead of against the start, so pulls far larger
  /// than the triangles still converge. false: always against R.
  bool renew_rest = false;
};

struct InjectiveAttractResult {
  Eigen::MatrixX2d uv;  ///< the moved map (#V×2), one-to-one like the start
  double max_distance_before = 0, max_distance_after = 0;  ///< largest target distance (map units)
  int iterations = 0;                                      ///< proxy solves
  double seconds = 0;
};

/// Moves the free vertices of the one-to-one planar map `uv` (#V×2) of the triangle mesh (rest shape R #V×3,
/// F #F×3) so that each target vertex approaches its position: minimises the symmetric Dirichlet energy
/// w.r.t. the rest triangles (pass the 3D surface to lower distortion too, or the start map lifted to z = 0
/// to move it as little as possible) plus w Σ |x_t − p_t|², w raised stage by stage, each step flip-free as
/// in injective_spread. So the result stays one-to-one; a target that could only be reached through a fold
/// stays short of it (max_distance_after says how far). `fixed` (#V, nonzero: held) must not hold a target
/// vertex. Used to draw two disk maps' landmarks in one common domain. Throws InvalidInputError when sizes
/// disagree, a target is fixed or out of range, or the start has a face of non-positive area.
InjectiveAttractResult injective_attract(const Eigen::MatrixX3d& R, const Eigen::MatrixX3i& F,
                                         const Eigen::MatrixX2d& uv, const std::vector<char>& fixed,
                                         const std::vector<PointTarget>& targets,
                                         const InjectiveAttractOptions& options = {});

/// A group's figures as the report of the region whose label id is `label`.
RegionSpreadReport region_spread_report(const GroupSpread& g, int label);

/// The spread of a constrained planar map: every constraint region of `graph` is a group, its graph and
/// boundary vertices fixed (each region's convex polygon). `mode` picks the regions (MapSpread; Off: returns
/// at once). Returns the regions the spread changed or could not repair (label ids of graph.face_regions);
/// `checked` gets the number of regions looked at. Used by map_labeled_surface after the method's map and by
/// registration on h.
std::vector<RegionSpreadReport> spread_map_regions(const Mesh& mesh, const ConstraintGraph& graph,
                                                   MapSpread mode, int threads, Eigen::MatrixX2d& uv,
                                                   int* checked = nullptr);

}  // namespace gcmap
