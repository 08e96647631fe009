#pragma once
// One call from a prepared labelled disk to a checked planar map.
#include <memory>

#include "gcmap/graph/constraint_graph.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/mesh/labeled_surface.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap {

struct SurfaceMap {
  LabeledSurface surface;  ///< the prepared surface, with any extra chord splits the constraint graph needed
  ConstraintGraph graph;
  PlanarMap map;
  int extra_chords_split = 0;
  double seconds_total = 0;
};

/// The constraint graph of a prepared surface, with the chords of merged constraint edges split (the surface
/// may gain vertices), and the topology of the result (never null). `topology`, when given, is the
/// connectivity of surface.mesh as it is (PreparedSurface::topology): used instead of building it again.
struct ConstrainedSurface {
  LabeledSurface surface;
  std::shared_ptr<const Topology> topology;
  ConstraintGraph graph;
  int extra_chords_split = 0;
};
ConstrainedSurface constrain_surface(LabeledSurface surface,
                                     const std::vector<std::pair<std::string, std::string>>& merges = {},
                                     std::shared_ptr<const Topology> topology = nullptr);

/// Builds the constraint graph (resolving bad regions), splits chords of merged constraint edges, and
/// computes the map with `method`. Precondition: `surface` is the output of prepare_labeled_surface. For
/// Disk/Harmonic the graph is still built (for the report) but not used as a constraint. `merges` (label
/// names: region, into) forces the releases another surface made, for registration. `topology`: as for
/// constrain_surface.
SurfaceMap map_labeled_surface(LabeledSurface surface, MapMethod method, const MapOptions& options = {},
                               const std::vector<std::pair<std::string, std::string>>& merges = {},
                               std::shared_ptr<const Topology> topology = nullptr);

}  // namespace gcmap
