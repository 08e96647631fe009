// gcmap render
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "common.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/prepare/face_labels.hpp"
#include "gcmap/render/render_surface.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

int cmd_render(const std::string& surf, const std::string& labels_path, const std::string& out,
               const std::string& title, const std::string& hemi) {
  guard_outputs({surf, labels_path}, {out});
  const io::SurfaceFile s = io::read_surface(surf);
  Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> colors;
  if (!labels_path.empty()) {
    colors = label_colors(io::read_labels(labels_path, s.mesh.num_vertices()));
  } else if (s.colors.rows() == s.mesh.num_vertices()) {
    colors = s.colors.leftCols(3);
  } else {
    colors.setConstant(s.mesh.num_vertices(), 3, 200);
  }
  RenderOptions ro;
  ro.title = title.empty() ? fs::path(surf).filename().string() : title;
  if (hemi == "rh")
    ro.views = {Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(1, 0, 0)};
  else if (hemi == "none")
    ro.views = {Eigen::Vector3d(0, 0, -1)}, ro.view_titles = {"top"}, ro.up = Eigen::Vector3d::UnitY();
  render_surface_png(out, s.mesh, colors, ro);
  std::cout << "wrote " << out << "\n";
  return 0;
}

}  // namespace

Command add_render_command(CLI::App& app) {
  struct Opts {
    std::string file, labels, out, title, hemi = "lh";
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("render", "3D preview picture of a labelled surface (PNG)");
  c->add_option("SURF", o->file, "surface")->required();
  c->add_option("--labels", o->labels, "per-vertex labels (atlas colours)");
  c->add_option("-o,--output", o->out, "PNG file")->required();
  c->add_option("--title", o->title, "title");
  c->add_option("--hemi", o->hemi, "lh, rh (lateral/medial views) or none (one view from above)")
      ->check(CLI::IsMember({"lh", "rh", "none"}));
  c->footer("Example: gcmap render lh.pial --labels lh.aparc.annot -o lh.png");
  return {c, [o] { return cmd_render(o->file, o->labels, o->out, o->title, o->hemi); }};
}

}  // namespace gcmap::cli
