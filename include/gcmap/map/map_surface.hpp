#pragma once
// One call from a prepared labelled disk to a checked planar map.
#include "gcmap/graph/constraint_graph.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/prepare/labeled_surface.hpp"

namespace gcmap {

struct SurfaceMap {
  LabeledSurface surface;  ///< the prepared surface, with any extra chord splits the constraint graph needed
  ConstraintGraph graph;
  PlanarMap map;
  int extra_chords_split = 0;
  double seconds_total = 0;
};

/// Builds the constraint graph (resolving bad regions), splits chords of merged constraint edges, and computes the
/// map with `method`. Precondition: `surface` is the output of prepare_labeled_surface. For Disk/Harmonic the graph
/// is still built (for the report) but not used as a constraint.
SurfaceMap map_labeled_surface(LabeledSurface surface, MapMethod method, const MapOptions& options = {});

}  // namespace gcmap
