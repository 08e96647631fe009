#pragma once
// The report of one map, written once for `gcmap map`'s JSON and Python's map_surface(...).report.
#include <nlohmann/json.hpp>

#include "gcmap/map/map_surface.hpp"

namespace gcmap {

/// The map's checks and solver figures: map_checks_to_json plus method, node_fallbacks,
/// virtual_boundary_nodes, graph_unknowns, interior_unknowns, regions_solved (area: area_layout_rounds,
/// area_layout_error) and seconds {graph, assembly, solve, spread}.
nlohmann::json planar_map_to_json(const PlanarMap& m);

/// The injective spread's figures: mode, trigger, regions checked and spread, seconds, and per region (named
/// from `table`) faces, free vertices, iterations, smallest face / median and mean |log area ratio| before
/// and after.
nlohmann::json map_spread_to_json(const PlanarMap& m, const LabelTable& table, MapSpread mode);

/// The report of a map of a prepared surface: graph {atlas, constraint, released}, extra_chords_split, map
/// (planar_map_to_json, with spread for the constrained methods), ok, and disk_map_baseline when `baseline`
/// is given. `sm.map.checks` must have its distortion measured (measure_distortion). The front-ends add the
/// file names, the preparation report and the timings of their own stages.
nlohmann::json map_report(const SurfaceMap& sm, MapMethod method, MapSpread spread,
                          const PlanarMap* baseline = nullptr);

}  // namespace gcmap
