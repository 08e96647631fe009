#pragma once
// Planar maps of a labelled disk (METHOD §3): the unconstrained disk and harmonic maps, the uniform convex
// map of Chapter 3 (Tutte embedding + constrained harmonic map) and the intrinsic graph-constrained map
// (§4.4.2).
#include <Eigen/Core>
#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gcmap/graph/constraint_graph.hpp"
#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap {

enum class MapMethod { Disk, Harmonic, Uniform, Intrinsic, Area };
const char* map_method_name(MapMethod m);
/// Whether `m` straightens the atlas graph (uniform, intrinsic, area) rather than being an unconstrained
/// baseline (disk, harmonic).
inline bool is_constrained_method(MapMethod m) {
  return m == MapMethod::Uniform || m == MapMethod::Intrinsic || m == MapMethod::Area;
}
/// "disk", "harmonic", "uniform", "intrinsic" or "area"; anything else throws InvalidInputError naming the
/// string.
MapMethod parse_map_method(const std::string& name);

/// Area floors of check_map: a face of positive area counts as degenerate when its planar area is below
/// kFaceAreaFloorOfMedian × the median planar face area, or below kFaceAreaFloorOfDomain × the domain's area
/// (the sum of all face areas). At 1e-14 of a unit domain a triangle's height is ~1e-12 or less at edge
/// lengths ~1e-2, within a few thousand ulps of its coordinates: barycentric coordinates of points in it keep
/// almost no correct digits.
inline constexpr double kFaceAreaFloorOfMedian = 1e-8;
inline constexpr double kFaceAreaFloorOfDomain = 1e-14;

/// Quality of a planar map (METHOD §3.4).
struct MapChecks {
  int flipped = 0,
      degenerate = 0;        ///< faces with negative / zero signed area (relative to their size), degenerate
                             ///< including those below the area floors (kFaceAreaFloorOfMedian/OfDomain)
  int below_area_floor = 0;  ///< faces of positive area below an area floor (counted in `degenerate` too)
  double min_face_area_ratio = 0;  ///< smallest planar face area / median planar face area (0 if any is ≤ 0)
  double max_edge_deviation =
      0;                  ///< max distance of a constraint-edge vertex from its segment, / domain diameter
  int crooked_edges = 0;  ///< constraint edges above 1e-9
  int nonconvex_regions = 0;            ///< constraint regions whose boundary turns clockwise somewhere
  double mean_angle_distortion = 0;     ///< mean |θ2D − θ3D| over corners, radians
  double mean_log_area_distortion = 0;  ///< mean |log(a2D / a3D)| with both normalised to total area 1
  double dirichlet_energy = 0;          ///< cotangent Dirichlet energy of the map, 3D area normalised to 1
  bool bijective() const { return flipped == 0 && degenerate == 0; }
  bool ok(bool constrained) const {
    return bijective() && (!constrained || (crooked_edges == 0 && nonconvex_regions == 0));
  }
};

/// One constraint region the injective spread (map/injective_spread.hpp) worked on: its label and what
/// happened.
struct RegionSpreadReport {
  int label = -1;
  int faces = 0, free_vertices = 0, iterations = 0;
  int flipped_before = 0, flipped_after = 0;
  double min_area_over_median_before = 0,
         min_area_over_median_after = 0;                     ///< over the whole map's median face
  double mean_log_area_before = 0, mean_log_area_after = 0;  ///< within the region
  bool untangled = false, valid = true;
};

struct PlanarMap {
  MapMethod method = MapMethod::Intrinsic;
  Eigen::MatrixX2d uv;  ///< #V×2 planar positions
  MapChecks checks;
  int node_fallbacks = 0;  ///< intrinsic: nodes where mean-value weights were replaced by positive ones
  int virtual_boundary_nodes = 0;  ///< uniform: boundary nodes added to make the outer polygon proper
  std::array<int, 4> corners{-1, -1, -1, -1};  ///< rectangle domain: the corner vertices used
  double seconds_graph = 0, seconds_assembly = 0, seconds_solve = 0;
  int graph_unknowns = 0, interior_unknowns = 0, regions_solved = 0;
  int area_layout_rounds = 0;  ///< area: graph layouts solved
  double area_layout_error =
      0;  ///< area: Σ_r share_r |log(planar share_r / surface share_r)| of the layout kept
  /// Injective spread (MapOptions::spread): the regions it changed, and its time.
  std::vector<RegionSpreadReport> spread;
  int spread_regions_checked = 0;  ///< regions looked at (the spread changed those in `spread`)
  double seconds_spread = 0;
};

/// When the constrained maps (uniform, intrinsic, area) spread their regions with the injective spread
/// afterwards. Auto: the regions whose smallest face is below kSpreadTriggerOfMedian × the median face (or
/// that have flipped or zero-area faces); Always: every region; Off: none (the map as its method alone makes
/// it).
enum class MapSpread { Auto, Always, Off };
const char* map_spread_name(MapSpread s);
/// "auto", "always" or "off"; anything else throws InvalidInputError naming the string.
MapSpread parse_map_spread(const std::string& name);
/// 100× the area floor of the checks (kFaceAreaFloorOfMedian): maps that come near the floor are spread, the
/// rest keep their method's map and cost nothing more (spreading every mildly crowded region multiplied the
/// 1M map's time by 15).
inline constexpr double kSpreadTriggerOfMedian = 1e-6;

/// The planar domain a map's boundary goes to.
/// Circle: the unit circle, by arc length. Rectangle (images, dissertation §6.4.1): [0, aspect] × [0, 1] with
/// four boundary vertices as its corners, each side straight, the vertices between two corners spaced by arc
/// length.
enum class MapDomain { Circle, Rectangle };

struct MapOptions {
  int threads = 0;  ///< regions solved in parallel; 0: hardware concurrency
  MapDomain domain = MapDomain::Circle;
  /// Rectangle: the corner vertices in boundary order (counter-clockwise); corners[0] goes to (0, 0),
  /// corners[1] to (aspect, 0), ... All -1: the four boundary vertices where the boundary turns most sharply,
  /// starting from the one nearest the mesh's lowest x + y. For an image mesh those are its four corners; a
  /// corner should be a graph node (the sides must not cross a region boundary in their middle), else the
  /// regions at that corner are not convex.
  std::array<int, 4> corners{-1, -1, -1, -1};
  double aspect =
      0;  ///< Rectangle: width / height; 0: mean length of sides 0 and 2 over mean length of sides 1 and 3
  /// Area map: at most this many reweighting rounds of the graph layout (each one sparse solve of the graph
  /// vertices).
  int area_layout_iterations = 200;
  /// Rounds of area reweighting inside every region after the mean-value solve (each one more solve of every
  /// region); -1: the method's default (area map: kAreaRegionIterations; every other map and
  /// solve_region_interiors: 0).
  int region_area_iterations = -1;
  MapSpread spread = MapSpread::Auto;  ///< the injective spread after the method's map (map_labeled_surface)
};
inline constexpr int kAreaRegionIterations = 1;

/// Unconstrained map to the unit disk (or the rectangle of options.domain): boundary on the circle by arc
/// length, interior by mean-value (Disk) or cotangent (Harmonic) weights. Precondition: a disk (TopologyError
/// otherwise). Cotangent weights can be negative, so a Harmonic map may fold: check `checks`.
PlanarMap disk_map(const Mesh& mesh, const Topology& topo, MapMethod weights = MapMethod::Disk,
                   const MapOptions& = {});

/// Uniform convex map (Algorithm 1): Tutte embedding of the constraint graph, then every region a Dirichlet
/// problem. Circle domain only (InvalidInputError for a rectangle).
PlanarMap uniform_map(const Mesh& mesh, const Topology& topo, const ConstraintGraph& graph,
                      const MapOptions& = {});

/// Intrinsic graph-constrained map (Algorithm 2): graph vertices solved first as a closed subsystem, then
/// each region. On a rectangle domain the boundary graph edges are checked for straightness too.
PlanarMap intrinsic_map(const Mesh& mesh, const Topology& topo, const ConstraintGraph& graph,
                        const MapOptions& = {});

/// Area-preserving graph-constrained map (docs/area.md): the intrinsic map's graph system with positive
/// weights reweighted, round after round, until every region's planar share of the domain is close to its
/// share of the surface area (boundary nodes move along the domain boundary likewise), then every region by
/// mean-value weights reweighted `region_area_iterations` times towards equal area. All weights stay
/// positive, so as for the intrinsic map every region is convex, every graph edge straight and the map
/// one-to-one. Circle or rectangle domain.
PlanarMap area_map(const Mesh& mesh, const Topology& topo, const ConstraintGraph& graph,
                   const MapOptions& = {});

/// The checks of METHOD §3.4 for any planar map (flips, degenerate faces; with `graph`: straight edges and
/// convex regions). Every map function runs them; the distortion fields stay zero (see measure_distortion).
/// `straight_boundary`: also check the graph edges on the boundary (rectangle domains, where each lies on a
/// side).
MapChecks check_map(const Mesh& mesh, const Eigen::MatrixX2d& uv, const ConstraintGraph* graph,
                    bool straight_boundary = false);

/// Places the boundary loop of a disk on options.domain (circle or rectangle, see MapOptions) in uv (#V×2,
/// other rows untouched) and returns the corner vertices used (rectangle; all -1 for a circle). Throws
/// TopologyError unless the mesh is a disk, InvalidInputError when given corners are not four distinct
/// boundary vertices in boundary order.
std::array<int, 4> place_boundary(const Mesh& mesh, const Topology& topo, const MapOptions& options,
                                  Eigen::MatrixX2d& uv);

/// Given every graph vertex and boundary vertex of uv, places the interior of every constraint region by
/// mean-value weights (one Dirichlet problem per region, in parallel), then options.region_area_iterations
/// rounds of area reweighting (-1: none). One-to-one when each region's boundary is a convex polygon in uv.
/// How a map into another surface's domain (registration, image morphing) fills its regions.
void solve_region_interiors(const Mesh& mesh, const Topology& topo, const ConstraintGraph& graph,
                            const MapOptions& options, Eigen::MatrixX2d& uv);

/// Where a map fails its face checks: per constraint region (label id of graph.face_regions), its flipped and
/// degenerate faces (degenerate including those below the area floors), by the tests of check_map; worst
/// first. Empty when no face fails.
struct RegionFault {
  int label = -1;
  int flipped = 0, degenerate = 0;
};
std::vector<RegionFault> region_faults(const Mesh& mesh, const Eigen::MatrixX2d& uv,
                                       const ConstraintGraph& graph);
/// One line naming the regions of `faults` (names from `table`, at most `max_named`) with their counts, e.g.
/// "region_07: 3 flipped, 1 degenerate; region_12: 2 degenerate".
std::string describe_faults(const std::vector<RegionFault>& faults, const LabelTable& table,
                            int max_named = 6);

/// The checks as JSON, the key names every report uses (flipped_faces, degenerate_faces,
/// faces_below_area_floor, min_face_area_over_median, max_edge_deviation, crooked_edges, nonconvex_regions,
/// mean_angle_distortion_rad, mean_log_area_distortion, dirichlet_energy).
nlohmann::json map_checks_to_json(const MapChecks& checks);

/// Fills the distortion figures of `checks` (angle, area, Dirichlet energy) for the map uv of mesh.
void measure_distortion(const Mesh& mesh, const Eigen::MatrixX2d& uv, MapChecks& checks);

}  // namespace gcmap
