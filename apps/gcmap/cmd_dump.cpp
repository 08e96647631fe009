// gcmap dump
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
#include "gcmap/io/gifti.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

int cmd_dump(const std::string& file, const std::string& out) {
  json j;
  const Kind k = kind_of(file);
  if (k == Kind::Surface) {
    const io::SurfaceFile s = io::read_surface(file);
    j["kind"] = "surface";
    json v = json::array(), f = json::array();
    for (int i = 0; i < s.mesh.num_vertices(); ++i)
      v.push_back({s.mesh.V(i, 0), s.mesh.V(i, 1), s.mesh.V(i, 2)});
    for (int i = 0; i < s.mesh.num_faces(); ++i)
      f.push_back({s.mesh.F(i, 0), s.mesh.F(i, 1), s.mesh.F(i, 2)});
    j["vertices"] = v;
    j["faces"] = f;
  } else if (k == Kind::Labels) {
    const Labels l = io::read_labels(file);
    j["kind"] = "labels";
    j["ids"] = std::vector<int>(l.ids.data(), l.ids.data() + l.ids.size());
    json t = json::array();
    for (const auto& e : l.table.entries)
      t.push_back({{"id", e.id}, {"name", e.name}, {"rgba", {e.r, e.g, e.b, e.a}}});
    j["table"] = t;
  } else {
    const Eigen::VectorXd v = io::read_values(file);
    j["kind"] = "values";
    j["values"] = std::vector<double>(v.data(), v.data() + v.size());
  }
  if (out.empty() || out == "-")
    std::cout << j.dump() << "\n";
  else
    write_json(out, j);
  return 0;
}

}  // namespace

Command add_dump_command(CLI::App& app) {
  struct Opts {
    std::string file, out;
  };
  auto o = std::make_shared<Opts>();
  auto* c = app.add_subcommand("dump", "Print a file's arrays as JSON (for scripts and tests)");
  c->add_option("FILE", o->file, "surface, label or per-vertex data file")->required();
  c->add_option("-o,--output", o->out, "JSON file (default: standard output)");
  c->footer("Example: gcmap dump lh.thickness -o thickness.json");
  return {c, [o] { return cmd_dump(o->file, o->out); }};
}

}  // namespace gcmap::cli
