#include "gcmap/map/map_report.hpp"

#include <algorithm>
#include <sstream>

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
  const bool constrained = is_constrained_method(method);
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

std::string map_summary(const SurfaceMap& sm, MapMethod method, MapSpread spread, const PlanarMap* baseline,
                        const std::string& name) {
  const LabeledSurface& s = sm.surface;
  const bool constrained = is_constrained_method(method);
  std::ostringstream os;
  const MapChecks& c = sm.map.checks;
  os << map_method_name(method) << " map of " << name << ": " << s.mesh.num_vertices() << " vertices, "
     << s.mesh.num_faces() << " faces, " << connectivity_stats(sm.graph.graph).regions << " regions, "
     << connectivity_stats(sm.graph.graph).nodes << " nodes\n"
     << "  flipped " << c.flipped << ", degenerate " << c.degenerate << " (below the area floor "
     << c.below_area_floor << "; smallest / median face " << c.min_face_area_ratio << ")";
  if (constrained)
    os << ", crooked edges " << c.crooked_edges << " (max deviation " << c.max_edge_deviation
       << "), non-convex regions " << c.nonconvex_regions << ", node fallbacks " << sm.map.node_fallbacks;
  os << "\n  angle distortion " << c.mean_angle_distortion << " rad, log-area distortion "
     << c.mean_log_area_distortion;
  if (baseline)
    os << " (unconstrained disk map: " << baseline->checks.mean_angle_distortion << " rad, "
       << baseline->checks.mean_log_area_distortion << ")";
  if (constrained && spread != MapSpread::Off) {
    os << "\n  injective spread (" << map_spread_name(spread) << "): " << sm.map.spread.size() << " of "
       << sm.map.spread_regions_checked << " regions in " << sm.map.seconds_spread << " s";
    // The worst regions before, with their figures after.
    std::vector<const RegionSpreadReport*> worst;
    for (const auto& r : sm.map.spread) worst.push_back(&r);
    std::sort(worst.begin(), worst.end(), [](const auto* a, const auto* b) {
      return a->min_area_over_median_before < b->min_area_over_median_before;
    });
    for (size_t i = 0; i < worst.size() && i < 5; ++i)
      os << "\n    " << s.table.name_of(worst[i]->label) << ": smallest / median face "
         << worst[i]->min_area_over_median_before << " -> " << worst[i]->min_area_over_median_after
         << ", mean |log area ratio| " << worst[i]->mean_log_area_before << " -> "
         << worst[i]->mean_log_area_after << (worst[i]->valid ? "" : " (could not be repaired)");
    if (worst.size() > 5) os << "\n    ... " << worst.size() - 5 << " more in the report";
  }
  os << "\n  mapped in " << sm.seconds_total << " s\n";
  return os.str();
}

std::string map_failure(const SurfaceMap& sm, MapMethod method, MapSpread spread, const std::string& name) {
  const LabeledSurface& s = sm.surface;
  const bool constrained = is_constrained_method(method);
  if (sm.map.checks.ok(constrained)) return "";
  // Say what failed and where: faces (flipped / degenerate, per region), then the graph checks.
  const MapChecks& c = sm.map.checks;
  std::string what;
  auto add = [&](const std::string& part) { what += (what.empty() ? "" : "; ") + part; };
  if (c.flipped + c.degenerate > 0) {
    std::string part = std::to_string(c.flipped) + " flipped and " + std::to_string(c.degenerate) +
                       " degenerate faces (" + std::to_string(c.below_area_floor) +
                       " of them of positive area below the area floor: crowded, not folded)";
    if (constrained) part += " in " + describe_faults(region_faults(s.mesh, sm.map.uv, sm.graph), s.table);
    add(part);
  }
  if (constrained && c.crooked_edges > 0) add(std::to_string(c.crooked_edges) + " crooked graph edges");
  if (constrained && c.nonconvex_regions > 0)
    add(std::to_string(c.nonconvex_regions) + " non-convex regions");
  std::string hint;
  if (!constrained)
    hint = "the unconstrained maps are baselines; --method intrinsic or area straightens the graph";
  else if (spread == MapSpread::Off)
    hint = "--spread auto (the default) or always spreads crowded regions";
  else if (spread == MapSpread::Auto)
    hint = "--spread always spreads every region";
  else
    hint =
        "those regions could not be spread; --method area, or merge them into a neighbour (a coarser "
        "parcellation)";
  return std::string("the ") + map_method_name(method) + " map of " + name + " fails its checks: " + what +
         ". Try " + hint;
}

}  // namespace gcmap
