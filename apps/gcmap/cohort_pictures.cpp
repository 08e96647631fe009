// Pictures on a cohort store's template shared by `cohort classify` and `cohort stats`.
#include "cohort_pictures.hpp"

#include <iostream>

#include "gcmap/errors.hpp"
#include "gcmap/map/map_surface.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/render/render_map.hpp"

namespace gcmap::cli {

void draw_on_template(const std::string& path, const CohortStore& c, const Labels& cls,
                      const std::string& panel_title, const std::string& title) {
  const Mesh& mesh = c.template_mesh;
  const Labels& tl = c.template_labels;
  try {
    const PreparedSurface ps = prepare_labeled_surface(mesh, tl);
    const SurfaceMap sm = map_labeled_surface(ps.surface, MapMethod::Intrinsic);
    Eigen::VectorXi fl(sm.surface.mesh.num_faces());
    for (int f = 0; f < fl.size(); ++f) {
      const int fo = sm.surface.face_origin[static_cast<size_t>(f)];
      int best = 0;
      for (int k = 0; k < 3; ++k) {
        const int x = cls.ids[mesh.F(fo, k)];
        if ((x == 1 || x == 2) || (x == 3 && best == 0)) best = (best == 1 || best == 2) ? best : x;
      }
      fl[f] = best;
    }
    MapPanel panel;
    panel.mesh = &sm.surface.mesh;
    panel.uv = &sm.map.uv;
    panel.face_labels = &fl;
    panel.table = &cls.table;
    panel.graph = &sm.graph.graph;
    panel.title = panel_title;
    FigureOptions fo;
    fo.surface3d = &mesh;
    fo.labels3d = &cls;
    fo.title = title;
    render_map_figure(path, {panel}, fo);
  } catch (const TopologyError& e) {
    std::cerr << "gcmap: warning: no planar map of the template (" << e.what() << ")\n";
  }
}

}  // namespace gcmap::cli
