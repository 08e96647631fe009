#include "common.hpp"

#include <filesystem>
#include <iostream>
#include <sstream>

#include "gcmap/errors.hpp"
#include "gcmap/io/file_names.hpp"
#include "gcmap/io/gifti.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/util/list_text.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

void guard_outputs(const std::vector<std::string>& inputs, const std::vector<std::string>& outputs) {
  for (const auto& out : outputs) {
    if (out.empty()) continue;
    std::error_code ec;
    for (const auto& in : inputs)
      if (!in.empty() &&
          ((fs::exists(out, ec) && fs::equivalent(in, out, ec)) ||
           fs::absolute(out, ec).lexically_normal() == fs::absolute(in, ec).lexically_normal()))
        throw InvalidInputError(out + ": output would overwrite the input " + in);
  }
}

void write_json(const std::string& path, const json& j) {
  io::write_file_atomic(path, j.dump(2) + "\n");
}

void naming_file(const std::string& file, const std::function<void()>& fn) {
  auto named = [&](const char* what) {
    const std::string m = what;
    return m.rfind(file, 0) == 0 ? m : file + ": " + m;
  };
  try {
    fn();
  } catch (const TopologyError& e) {
    throw TopologyError(named(e.what()));
  } catch (const InvalidInputError& e) {
    throw InvalidInputError(named(e.what()));
  }
}

Kind kind_of(const std::string& path) {
  switch (io::detect_format(path)) {
    case io::Format::FreeSurferSurface:
    case io::Format::Obj:
    case io::Format::Ply:
    case io::Format::Off:
      return Kind::Surface;
    case io::Format::FreeSurferAnnot:
      return Kind::Labels;
    case io::Format::FreeSurferCurv:
      return Kind::Values;
    case io::Format::Gifti: {
      const io::GiftiContents g = io::read_gifti(path);
      if (g.mesh) return Kind::Surface;
      if (g.labels) return Kind::Labels;
      return Kind::Values;
    }
    case io::Format::Csv:
      return Kind::Values;
    default:
      throw IoError(path + ": cannot convert this kind of file");
  }
}

Loaded load_and_prepare(const std::string& surf, const std::string& labels_path,
                        const std::vector<std::string>& cut, bool keep_topology) {
  Loaded l;
  l.input = io::read_surface(surf);
  l.labels = io::read_labels(labels_path, l.input.mesh.num_vertices());
  PrepareOptions opt;
  opt.cut = cut;
  opt.keep_topology = keep_topology;
  naming_file(surf, [&] { l.prepared = prepare_labeled_surface(l.input.mesh, l.labels, opt); });
  // Components dropped by validation are said on the terminal too, not only in a report.
  for (const auto& f : l.prepared.report.validation.findings)
    if (f.kind == "components") std::cerr << "gcmap: note: " << surf << ": " << f.message << "\n";
  return l;
}

void print_stats(const std::string& what, const ConnectivityStats& s) {
  std::cout << what << ": " << s.regions << " regions, " << s.nodes << " nodes (" << s.boundary_nodes
            << " on the boundary), " << s.edges << " edges; "
            << (s.three_connected() ? "3-connected (good)" : "not 3-connected (bad)") << "\n";
  if (!s.three_connected())
    std::cout << "  bad regions: " << s.two_node_regions << " with 2 nodes, " << s.one_node_regions
              << " with 1 node, " << s.no_node_regions << " with none, " << s.regions_with_holes
              << " enclosing others\n";
}

std::string list_some(const json& a, size_t n) {
  return util::list_some(a.get<std::vector<std::string>>(), n);
}

}  // namespace gcmap::cli
