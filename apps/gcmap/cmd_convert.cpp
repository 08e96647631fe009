// gcmap convert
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
#include "gcmap/render/render_surface.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

int cmd_convert(const std::string& in, const std::string& out, const std::string& labels_path, bool ascii) {
  guard_outputs({in, labels_path}, {out});
  const Kind k = kind_of(in);
  if (k == Kind::Surface) {
    io::SurfaceFile s = io::read_surface(in);
    io::SurfaceWriteOptions wo;
    wo.ply_binary = !ascii;
    if (!labels_path.empty()) {
      const Labels l = io::read_labels(labels_path, s.mesh.num_vertices());
      s.labels = l.ids;
      const auto c = label_colors(l);
      s.colors.resize(c.rows(), 4);
      s.colors.leftCols(3) = c;
      s.colors.col(3).setConstant(255);
    }
    io::write_surface(out, s, wo);
  } else if (k == Kind::Labels) {
    io::write_labels(out, io::read_labels(in));
  } else {
    io::write_values(out, io::read_values(in));
  }
  std::cout << "wrote " << out << "\n";
  return 0;
}

}  // namespace

Command add_convert_command(CLI::App& app) {
  struct Opts {
    std::string in, out, labels;
    bool ascii = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("convert", "Convert a surface, label or per-vertex data file");
  c->add_option("IN", o->in, "input file")->required();
  c->add_option("OUT", o->out, "output file; the format follows the extension")->required();
  c->add_option("--labels", o->labels,
                "labels to embed in a PLY (property 'label' and colours) or VTK output");
  c->add_flag("--ascii", o->ascii, "write ASCII PLY");
  c->footer("Example: gcmap convert lh.white lh.white.ply --labels lh.aparc.annot");
  return {c, [o] { return cmd_convert(o->in, o->out, o->labels, o->ascii); }};
}

}  // namespace gcmap::cli
