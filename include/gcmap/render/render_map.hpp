#pragma once
// Pictures of planar maps (METHOD §4): regions in atlas colours, graph edges as lines, nodes as dots; and the
// side-by-side figure (3D surface, disk map, uniform map, intrinsic map) of Fig. 3.1 / Fig. 4.1.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "gcmap/graph/atlas_graph.hpp"
#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"

namespace gcmap {

/// One planar panel: the map `uv` of `mesh` whose regions (per-face labels `face_labels`) are drawn filled in
/// the colours of `table`; `graph` (optional) is drawn on top: constraint edges solid, nodes as dots.
struct MapPanel {
  const Mesh* mesh = nullptr;
  const Eigen::MatrixX2d* uv = nullptr;
  const Eigen::VectorXi* face_labels = nullptr;
  const LabelTable* table = nullptr;
  const AtlasGraph* graph = nullptr;
  std::string title;
};

struct FigureOptions {
  int panel_size = 520;
  std::string title;
  /// Optional 3D panel first: the surface with per-vertex labels, lateral view.
  const Mesh* surface3d = nullptr;
  const Labels* labels3d = nullptr;
};

/// Writes the panels side by side as PNG, SVG or PDF (by extension), atomically. Throws IoError.
void render_map_figure(const std::string& path, const std::vector<MapPanel>& panels,
                       const FigureOptions& options = {});
/// The same figure as PNG bytes (for HTML pages and Python), nothing written. Throws InvalidInputError,
/// IoError.
std::string render_map_figure_png(const std::vector<MapPanel>& panels, const FigureOptions& options = {});

}  // namespace gcmap
