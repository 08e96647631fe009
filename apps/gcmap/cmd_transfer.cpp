// gcmap transfer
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
#include "gcmap/io/correspondence.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

int cmd_transfer(const std::string& corr_path, const std::string& data, const std::string& out,
                 bool labels_mode) {
  guard_outputs({corr_path, data}, {out});
  const Kind kind = kind_of(data);
  if (labels_mode || kind == Kind::Labels) {
    const Labels l = io::read_labels(data);
    const Correspondence c = io::read_correspondence(corr_path, l.ids.size());
    if (c.target_vertices != l.ids.size())
      throw InvalidInputError(data + ": has " + std::to_string(l.ids.size()) + " vertices, but " + corr_path +
                              " maps onto a target of " + std::to_string(c.target_vertices));
    io::write_labels(out, Labels{c.transfer_labels(l.ids, kUnlabeled), l.table});
  } else {
    const Eigen::VectorXd x = io::read_values(data);
    const Correspondence c = io::read_correspondence(corr_path, x.size());
    if (c.target_vertices != x.size())
      throw InvalidInputError(data + ": has " + std::to_string(x.size()) + " values, but " + corr_path +
                              " maps onto a target of " + std::to_string(c.target_vertices) + " vertices");
    io::write_values(out, c.transfer_values(x).col(0));
  }
  std::cout << "wrote " << out << "\n";
  return 0;
}

}  // namespace

Command add_transfer_command(CLI::App& app) {
  struct Opts {
    std::string corr, data, out;
    bool as_labels = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c =
      app.add_subcommand("transfer", "Move per-vertex target data to the source through a correspondence");
  c->add_option("CORRESPONDENCE", o->corr,
                "correspondence.gcmcorr (or its .csv export) written by 'gcmap register'")
      ->required();
  c->add_option("DATA", o->data, "per-vertex data of the target (labels or values, any supported format)")
      ->required();
  c->add_option("-o,--output", o->out, "output file (per source vertex)")->required();
  c->add_flag("--labels", o->as_labels, "treat DATA as labels (dominant corner) even if stored as values");
  c->footer(
      "Example: gcmap transfer reg/correspondence.gcmcorr fsLR.thickness.shape.gii -o lh.thickness.csv");
  return {c, [o] { return cmd_transfer(o->corr, o->data, o->out, o->as_labels); }};
}

}  // namespace gcmap::cli
