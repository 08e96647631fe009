#pragma once
// Pictures of cohort results: ROC curves (AUC in the legend, Fig. 5.5), accuracy against the number of
// selected features (Fig. 5.3), and a per-vertex map on the template surface with a colour bar.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"
#include "gcmap/render/render_surface.hpp"

namespace gcmap::learn {

/// One line of a chart: its legend text and its points.
struct Series {
  std::string label;
  std::vector<double> x, y;
};

/// A line chart in [x0, x1] × [y0, y1] written as PNG or SVG (by extension), atomically. `diagonal`: the
/// chance line y = x (ROC). Throws IoError.
struct ChartOptions {
  std::string title, xlabel, ylabel;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  bool diagonal = false;
  int width = 640, height = 520;
};
void plot_lines(const std::string& path, const std::vector<Series>& series, const ChartOptions& options);

/// Per-vertex values on the template (NaN: grey), diverging colours symmetric around 0 over ±`range` (≤ 0:
/// the largest |value|), views of options, a colour bar with `bar_label` below. PNG, atomically. Throws
/// IoError.
void render_vertex_map(const std::string& path, const Mesh& mesh, const Eigen::VectorXd& values, double range,
                       const std::string& bar_label, const RenderOptions& options = {});

/// The diverging colour of value/range (−1 blue, 0 white, +1 red; NaN grey), for other pictures.
Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> diverging_colors(const Eigen::VectorXd& values, double range);

/// Per-vertex classes `cls` (#V of `mesh`, its table's colours) drawn on the template `mesh` with its atlas
/// `atlas` in 3D and on its planar (intrinsic) map with the atlas graph; a face takes the class of its most
/// telling corner (classes 1 and 2 first, then 3). Returns a warning instead of throwing when the template
/// cannot be mapped (the numbers a picture goes with are written already), else "".
std::string draw_on_template(const std::string& path, const Mesh& mesh, const Labels& atlas,
                             const Labels& cls, const std::string& panel_title, const std::string& title);

}  // namespace gcmap::learn
