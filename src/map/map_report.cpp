#include "gcmap/map/map_report.hpp"

#include "gcmap/graph/atlas_graph.hpp"

namespace gcmap {

nlohmann::json planar_map_to_json(const PlanarMap& m) {
  nlohmann::json j = map_checks_to_json(m.checks);
  j["method"] = map_method_name(m.method);
  j["node_fallbacks"] = m.node_fallbacks;
  j["virtual_boundary_nodes"] = m.virtual_boundary_nodes;
  j["graph_unknowns"] = m.graph_unknowns;
  j["interior_unknowns"] = m.interior_unknowns;
  j["regions_solved"] = m.regions_solved;
  if (m.method == MapMethod::Area) {
    j["area_layout_rounds"] = m.area_layout_rounds;
    j["area_layout_error"] = m.area_layout_error;
  }
  j["seconds"] = {{"graph", m.seconds_graph},
                  {"assembly", m.seconds_assembly},
                  {"solve", m.seconds_solve},
                  {"spread", m.seconds_spread}};
  return j;
}

nlohmann::json map_spread_to_json(const PlanarMap& m, const LabelTable& table, MapSpread mode) {
  nlohmann::json regions = nlohmann::json::array();
  for (const RegionSpreadReport& r : m.spread)
    regions.push_back({{"region", table.name_of(r.label)},
                       {"faces", r.faces},
                       {"free_vertices", r.free_vertices},
                       {"iterations", r.iterations},
                       {"untangled", r.untangled},
                       {"repaired", r.valid},
                       {"flipped_faces_before", r.flipped_before},
                       {"flipped_faces_after", r.flipped_after},
                       {"min_face_area_over_median_before", r.min_area_over_median_before},
                       {"min_face_area_over_median_after", r.min_area_over_median_after},
                       {"mean_log_area_distortion_before", r.mean_log_area_before},
                       {"mean_log_area_distortion_after", r.mean_log_area_after}});
  return {{"mode", map_spread_name(mode)},
          {"trigger_min_face_area_over_median", mode == MapSpread::Auto ? kSpreadTriggerOfMedian : 0.0},
          {"regions_checked", m.spread_regions_checked},
          {"regions_spread", m.spread.size()},
          {"seconds", {{"total", m.seconds_spread}}},
          {"regions", regions}};
}

nlohmann::json map_report(const SurfaceMap& sm, MapMethod method, MapSpread spread,
                          const PlanarMap* baseline) {
  const LabeledSurface& s = sm.surface;
  const bool constrained =
      method == MapMethod::Uniform || method == MapMethod::Intrinsic || method == MapMethod::Area;
  nlohmann::json rep;
  rep["graph"] = {{"atlas", stats_to_json(sm.graph.original)},
                  {"constraint", stats_to_json(connectivity_stats(sm.graph.graph))}};
  rep["graph"]["released"] = released_to_json(sm.graph.merges, s.table);
  rep["extra_chords_split"] = sm.extra_chords_split;
  rep["map"] = planar_map_to_json(sm.map);
  if (constrained) rep["map"]["spread"] = map_spread_to_json(sm.map, s.table, spread);
  if (baseline) rep["disk_map_baseline"] = planar_map_to_json(*baseline);
  rep["ok"] = sm.map.checks.ok(constrained);
  return rep;
}

}  // namespace gcmap
