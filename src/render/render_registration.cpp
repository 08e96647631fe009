#include "gcmap/render/render_registration.hpp"

#include <cmath>
#include <set>

#include "gcmap/prepare/face_labels.hpp"
#include "gcmap/render/render_map.hpp"
#include "gcmap/render/render_surface.hpp"

namespace gcmap {

std::string registration_figure_png(const Registration& r, const std::vector<std::string>& merged_regions,
                                    const std::string& title) {
  const LabeledSurface& s = r.source.surface;
  const LabeledSurface& t = r.target.surface;
  std::vector<MapPanel> panels{
      {&s.mesh, &r.h, &s.face_labels, &s.table, nullptr, "source in the target domain (h)"},
      {&t.mesh, &r.target.map.uv, &t.face_labels, &t.table, &r.target.graph.graph, "target map"}};
  LabelTable relaxed_table = t.table;
  if (!merged_regions.empty()) {
    const std::set<std::string> merged(merged_regions.begin(), merged_regions.end());
    for (LabelEntry& e : relaxed_table.entries)
      if (!merged.count(e.name))
        e.r = static_cast<std::uint8_t>(215 + e.r / 10), e.g = static_cast<std::uint8_t>(215 + e.g / 10),
        e.b = static_cast<std::uint8_t>(215 + e.b / 10);
    panels.push_back({&t.mesh, &r.target.map.uv, &t.face_labels, &relaxed_table, &r.target.graph.graph,
                      "relaxed: merged constraint regions in colour"});
  }
  FigureOptions fo;
  fo.title = title;
  return render_map_figure_png(panels, fo);
}

std::string carried_figure_png(const Registration& r, const std::string& title) {
  const LabeledSurface& s = r.source.surface;
  const Labels sl{vertex_labels_from_faces(s.mesh, s.face_labels), s.table};
  Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> checker = label_colors(sl);
  for (int v = 0; v < checker.rows(); ++v) {
    const int cell =
        static_cast<int>(std::floor((r.h(v, 0) + 1) * 8)) + static_cast<int>(std::floor((r.h(v, 1) + 1) * 8));
    if (cell % 2) checker.row(v) = (checker.row(v).cast<double>() * 0.55).cast<unsigned char>();
  }
  const Mesh deformed{r.deformed, s.mesh.F};
  const LabeledSurface& t = r.target.surface;
  const Labels tl{vertex_labels_from_faces(t.mesh, t.face_labels), t.table};
  const Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> target_colors = label_colors(tl);
  RenderOptions ro;
  ro.width = 1500;
  ro.height = 480;
  ro.views.resize(1);
  ro.title = title;
  return render_surfaces_png_bytes({{&s.mesh, &checker, "source"},
                                    {&deformed, &checker, "source on the target"},
                                    {&t.mesh, &target_colors, "target"}},
                                   ro);
}

}  // namespace gcmap
