// Unconstrained maps to the unit disk (baselines).
#include <chrono>

#include "gcmap/errors.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/map/region_solve.hpp"

namespace gcmap {

const char* map_method_name(MapMethod m) {
  switch (m) {
    case MapMethod::Disk:
      return "disk";
    case MapMethod::Harmonic:
      return "harmonic";
    case MapMethod::Uniform:
      return "uniform";
    case MapMethod::Intrinsic:
      return "intrinsic";
    case MapMethod::Area:
      return "area";
  }
  return "?";
}

const char* map_spread_name(MapSpread s) {
  switch (s) {
    case MapSpread::Auto:
      return "auto";
    case MapSpread::Always:
      return "always";
    case MapSpread::Off:
      return "off";
  }
  return "?";
}

MapSpread parse_map_spread(const std::string& name) {
  for (MapSpread s : {MapSpread::Auto, MapSpread::Always, MapSpread::Off})
    if (name == map_spread_name(s)) return s;
  throw InvalidInputError("unknown spread mode '" + name + "' (auto, always or off)");
}

MapMethod parse_map_method(const std::string& name) {
  for (MapMethod m :
       {MapMethod::Disk, MapMethod::Harmonic, MapMethod::Uniform, MapMethod::Intrinsic, MapMethod::Area})
    if (name == map_method_name(m)) return m;
  throw InvalidInputError("unknown map method '" + name + "' (disk, harmonic, uniform, intrinsic or area)");
}

PlanarMap disk_map(const Mesh& mesh, const Topology& t, MapMethod weights, const MapOptions& options) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  PlanarMap m;
  m.method = weights == MapMethod::Harmonic ? MapMethod::Harmonic : MapMethod::Disk;
  m.uv = Eigen::MatrixX2d::Zero(mesh.num_vertices(), 2);
  m.corners = place_boundary(mesh, t, options, m.uv);
  std::vector<char> fixed(mesh.num_vertices(), 0);
  for (int v : t.boundary_loops()[0]) fixed[v] = 1;
  const std::vector<int> group(mesh.num_vertices(), 0);
  m.regions_solved =
      detail::solve_free_vertices(mesh, t, fixed, group, 1,
                                  weights == MapMethod::Harmonic ? detail::InteriorWeights::Cotangent
                                                                 : detail::InteriorWeights::MeanValue,
                                  options.threads, m.uv);
  m.interior_unknowns = mesh.num_vertices() - static_cast<int>(t.boundary_loops()[0].size());
  m.seconds_solve = std::chrono::duration<double>(clock::now() - t0).count();
  m.checks = check_map(mesh, m.uv, nullptr);
  return m;
}

}  // namespace gcmap
