#include "gcmap/render/map_page.hpp"

#include <cmath>

#include "gcmap/mesh/topology.hpp"
#include "gcmap/render/html_page.hpp"
#include "gcmap/render/render_map.hpp"

namespace gcmap {

void render_map_comparison_figure(const std::string& path, const PreparedSurface& prepared,
                                  const SurfaceMap& sm, MapMethod method, const Mesh& input,
                                  const Labels& input_labels, const std::string& name) {
  // Fig. 3.1 / 4.1: 3D surface, disk map, uniform map, intrinsic map.
  const SurfaceMap uni =
      method == MapMethod::Uniform ? sm : map_labeled_surface(prepared.surface, MapMethod::Uniform);
  const SurfaceMap intr =
      method == MapMethod::Intrinsic ? sm : map_labeled_surface(prepared.surface, MapMethod::Intrinsic);
  const Topology tu(uni.surface.mesh), ti(intr.surface.mesh);
  const PlanarMap disk = disk_map(uni.surface.mesh, tu, MapMethod::Disk);
  std::vector<MapPanel> panels = {{&uni.surface.mesh, &disk.uv, &uni.surface.face_labels, &sm.surface.table,
                                   nullptr, "disk map (unconstrained)"},
                                  {&uni.surface.mesh, &uni.map.uv, &uni.surface.face_labels,
                                   &sm.surface.table, &uni.graph.graph, "uniform map"},
                                  {&intr.surface.mesh, &intr.map.uv, &intr.surface.face_labels,
                                   &sm.surface.table, &intr.graph.graph, "intrinsic map"}};
  FigureOptions ff;
  ff.title = name + ": surface, disk, uniform and intrinsic maps";
  ff.surface3d = &input;
  ff.labels3d = &input_labels;
  render_map_figure(path, panels, ff);
}

void write_map_page(const std::string& path, const SurfaceMap& sm, MapMethod method,
                    const Labels& vertex_labels, const nlohmann::json& report, const std::string& name) {
  const LabeledSurface& s = sm.surface;
  // The 3D surface with its atlas and the per-vertex area distortion, the map with region names on hover,
  // the report.
  const Eigen::VectorXd fa = face_areas(s.mesh);
  Mesh flat{Eigen::MatrixX3d::Zero(s.mesh.num_vertices(), 3), s.mesh.F};
  flat.V.leftCols(2) = sm.map.uv;
  const Eigen::VectorXd pa = face_areas(flat);
  Eigen::VectorXd logratio = Eigen::VectorXd::Zero(s.mesh.num_vertices()), count = logratio;
  for (int f = 0; f < s.mesh.num_faces(); ++f) {
    const double r = std::log((pa[f] / pa.sum()) / (fa[f] / fa.sum()));
    for (int k = 0; k < 3; ++k) logratio[s.mesh.F(f, k)] += r, count[s.mesh.F(f, k)] += 1;
  }
  logratio = logratio.cwiseQuotient(count.cwiseMax(1.0));
  HtmlPage page;
  page.title = name + " — " + map_method_name(method) + " map";
  page.surfaces.push_back(
      {"surface", &s.mesh, {{"atlas", &vertex_labels}}, {{"log area ratio (planar / 3D)", logratio}}});
  page.maps.push_back({std::string(map_method_name(method)) + " map", &sm.map.uv, &sm.graph.graph, &s.table});
  page.tables.push_back({"Map checks", report["map"]});
  page.tables.push_back({"Graph", report["graph"]});
  page.tables.push_back({"Preparation", report["prepare"]});
  write_html_page(path, page);
}

}  // namespace gcmap
