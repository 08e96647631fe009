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

/// What `gcmap map` prints: counts, checks, distortion (with the baseline's when given), the injective
/// spread's five worst regions and the time. `name` names the surface.
std::string map_summary(const SurfaceMap& sm, MapMethod method, MapSpread spread, const PlanarMap* baseline,
                        const std::string& name);

/// Why the map fails its checks, in the user's words (flipped / degenerate faces per region, crooked edges,
/// non-convex regions) with the option to try; empty when it passes.
std::string map_failure(const SurfaceMap& sm, MapMethod method, MapSpread spread, const std::string& name);

}  // namespace gcmap
