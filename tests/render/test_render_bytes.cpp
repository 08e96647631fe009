// Pictures returned as PNG bytes are the pictures written to a path.
#include <gtest/gtest.h>

#include "gcmap/errors.hpp"
#include "gcmap/render/render_map.hpp"
#include "gcmap/render/render_surface.hpp"
#include "test_support.hpp"

using namespace gcmap;

TEST(RenderBytes, PngBytesEqualTheWrittenFile) {
  const Mesh m = test::planar_grid(6);
  const Labels labels{Eigen::VectorXi::Zero(m.num_vertices()), LabelTable{{make_label_entry(0, "a")}}};
  const auto colors = label_colors(labels);
  RenderOptions ro;
  ro.width = 200;
  ro.height = 160;
  test::TempDir dir;
  const std::string bytes = render_surface_png_bytes(m, colors, ro);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  render_surface_png(dir / "s.png", m, colors, ro);
  EXPECT_EQ(test::read_text(dir / "s.png"), bytes);
  const std::string two = render_surfaces_png_bytes({{&m, &colors, "one"}, {&m, &colors, "two"}}, ro);
  render_surfaces_png(dir / "two.png", {{&m, &colors, "one"}, {&m, &colors, "two"}}, ro);
  EXPECT_EQ(test::read_text(dir / "two.png"), two);
  // A map figure: the grid's own xy as its map.
  const Eigen::MatrixX2d uv = m.V.leftCols(2);
  const Eigen::VectorXi fl = Eigen::VectorXi::Zero(m.num_faces());
  const MapPanel p{&m, &uv, &fl, &labels.table, nullptr, "grid"};
  FigureOptions fo;
  fo.panel_size = 120;
  const std::string fig = render_map_figure_png({p}, fo);
  render_map_figure(dir / "f.png", {p}, fo);
  EXPECT_EQ(test::read_text(dir / "f.png"), fig);
  EXPECT_THROW(render_surfaces_png_bytes({}, ro), InvalidInputError);
}
