#pragma once
// Registration of two labelled surfaces through their atlas graphs (METHOD §6, dissertation §4.4.3, Algorithm
// 3): f = φ2⁻¹ ∘ h ∘ φ1 with φ1, φ2 intrinsic maps and h the constrained map of the source into the target's
// straight-line graph.
#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gcmap/map/injective_spread.hpp"
#include "gcmap/map/map_surface.hpp"
#include "gcmap/mesh/correspondence.hpp"
#include "gcmap/mesh/point_locator.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/register/compare_graphs.hpp"
#include "gcmap/register/pull_points.hpp"

namespace gcmap {

enum class RegistrationMethod { Intrinsic, Uniform, Disk, Area };
const char* registration_method_name(RegistrationMethod m);
/// "intrinsic", "uniform", "disk" or "area" (the target mapped by area_map: the area layout of the graph,
/// region interiors by mean-value weights unless MapOptions::region_area_iterations > 0, the source's alike);
/// anything else throws InvalidInputError naming the string and the choices.
RegistrationMethod parse_registration_method(const std::string& name);

struct RegistrationOptions {
  RegistrationMethod method = RegistrationMethod::Intrinsic;
  MapOptions map;
  /// Relaxation η (dissertation §4.4.4): source vertices (source indexing) that lie on virtual curves, i.e.
  /// were touched by refinement. Empty: no relaxation.
  std::vector<char> virtual_vertices;
  /// The same for the target (target indexing): its virtual curves relax in its own map φ2 alike, so that
  /// both sides are treated the same and a surface registered onto itself (same refinement on both) gives the
  /// identity.
  std::vector<char> target_virtual_vertices;
  int relax_range = 2;   ///< rings over which λ ramps up from the ends of a virtual curve (1..3)
  int relax_extent = 8;  ///< rings of region interior around the virtual curves that relax with them
  bool keep_unrelaxed =
      false;  ///< also compose h before relaxation (Registration::unrelaxed), for comparison
  /// (source vertex, target vertex) pairs that should correspond but are no graph nodes (a face landmark
  /// left out of its graph): after h and its repair, each source vertex is pulled one-to-one onto its target
  /// vertex's place in φ2 (pull_points, graph nodes and the boundary held; chains in the way bend).
  std::vector<std::array<int, 2>> pulls;
};

/// h composed with φ2⁻¹: where the source lands, with the checks of h.
struct RegistrationStage {
  Eigen::MatrixX2d h;
  MapChecks h_checks;
  Correspondence correspondence;
  Eigen::MatrixX3d deformed;
  int located_by_nearest = 0;
};

struct Registration {
  SurfaceMap source, target;    ///< φ1 (source) and φ2 (target) with their constraint graphs
  GraphComparison constraints;  ///< matching of the two constraint graphs (consistent)
  Eigen::MatrixX2d h;           ///< source vertices placed in the target's planar domain
  MapChecks h_checks;           ///< flips of h over the source mesh
  /// Per source vertex (IndexSpace::Prepared: source.surface and target.surface indexing); data moves along
  /// it by its transfer_values / transfer_labels (target per-vertex data onto the source vertices).
  Correspondence correspondence;
  Eigen::MatrixX3d deformed;   ///< source vertices moved onto the target surface (M1')
  int located_by_nearest = 0;  ///< points that fell (by rounding) outside every target triangle
  /// Relaxation η diagnostics: vertices relaxed, solves, and triangles whose fold held their vertices back.
  int relaxed_vertices = 0, relax_iterations = 0, relax_rejected = 0;
  int target_relaxed_vertices = 0;  ///< target vertices moved by the relaxation of φ2
  /// The injective spread of h (map/injective_spread.hpp), as φ2 is spread (MapOptions::spread): source
  /// regions whose interior h crowded, spread with their polygon held.
  std::vector<RegionSpreadReport> h_spread;
  /// Repairs of h after relaxation: source regions with flipped or degenerate faces re-solved from their
  /// boundary (Tutte weights, then the injective spread). `valid` false: the region could not be repaired.
  std::vector<RegionSpreadReport> h_repairs;
  int h_repaired_vertices = 0, h_repaired_faces = 0;
  PullPointsResult h_pull;  ///< options.pulls: what the pull moved and how near it came
  /// When relaxation ran and options.keep_unrelaxed: the same registration without it, composed on the way.
  std::optional<RegistrationStage> unrelaxed;
  double seconds = 0;
};

/// The target side of a registration, built once and used for any number of sources (a cohort registers N
/// subjects onto one template): φ2 (the target's map with its constraint graph, for `method`), the topology
/// of its surface, a point locator over its planar triangulation, and the region merges its graph needed (by
/// name, applied to every source). Immutable after construction, so register_source may run from several
/// threads at once.
class RegistrationTarget {
 public:
  /// Maps prepared `target` with the map of `method`. Throws as map_labeled_surface.
  RegistrationTarget(const LabeledSurface& target, RegistrationMethod method = RegistrationMethod::Intrinsic,
                     const MapOptions& map = {});
  RegistrationMethod method() const { return method_; }
  const SurfaceMap& map() const { return map_; }
  const Topology& topology() const { return *topology_; }
  const PointLocator& locator() const { return locator_; }
  /// Registers prepared `source` onto this target; options.method must be method() (InvalidInputError
  /// otherwise), options.map applies to the source. Throws as register_surfaces. Registration::seconds
  /// excludes the target.
  Registration register_source(const LabeledSurface& source, const RegistrationOptions& options = {}) const;

 private:
  RegistrationMethod method_;
  SurfaceMap map_;
  std::shared_ptr<const Topology> topology_;
  PointLocator locator_;
  std::vector<std::pair<std::string, std::string>> merges_;
};

/// Registers prepared `source` onto prepared `target` (one RegistrationTarget, used once). Their label tables
/// are matched by name. Throws InvalidInputError when the tables share no region, TopologyError naming the
/// unmatched edges when the two graphs are not consistent (refine them first), and SolverError if a system
/// cannot be solved.
Registration register_surfaces(const LabeledSurface& source, const LabeledSurface& target,
                               const RegistrationOptions& options = {});

/// Where h fails its checks: region_faults of h over the source mesh and its constraint regions (source label
/// ids).
std::vector<RegionFault> h_faults(const Registration& r);

/// The target's own labels pulled back to the source faces, expressed in the source's label ids (matched by
/// name; target labels unknown to the source become kUnlabeled). Compare with source.surface.face_labels for
/// Dice.
Eigen::VectorXi pulled_back_face_labels(const Registration& r);

/// The registration as a correspondence between the two *input* surfaces: per source input vertex that
/// survived preparation (original vertices), the target input face its image lies in and the barycentric
/// weights of that point in the input face (exact: prepared target faces lie inside their input face). Input
/// vertices cut away before mapping are unmapped. `c` is the prepared-indexing correspondence
/// (r.correspondence or a stage's), `deformed` the matching source positions on the target.
Correspondence input_correspondence(const Registration& r, const Correspondence& c,
                                    const Eigen::MatrixX3d& deformed, int source_input_vertices,
                                    const Mesh& target_input);
inline Correspondence input_correspondence(const Registration& r, int source_input_vertices,
                                           const Mesh& target_input) {
  return input_correspondence(r, r.correspondence, r.deformed, source_input_vertices, target_input);
}

}  // namespace gcmap
