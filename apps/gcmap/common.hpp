#pragma once
// The part every gcmap command shares: output guards, JSON, loading and preparing a labelled surface, and the
// Command type each cmd_*.cpp file returns to main.cpp.
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gcmap/eval/dice.hpp"
#include "gcmap/graph/atlas_graph.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/mesh/labels.hpp"
#include "gcmap/prepare/prepare.hpp"

namespace gcmap::cli {

using nlohmann::json;

/// A subcommand: its CLI11 node and what runs when it was chosen (returns the exit code).
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

/// Refuses to write over any of the inputs.
/// The non-empty items of a comma-separated option value.
std::vector<std::string> split(const std::string& s);

void guard_outputs(const std::vector<std::string>& inputs, const std::vector<std::string>& outputs);
void write_json(const std::string& path, const json& j);

/// Runs `fn`; an InvalidInputError or TopologyError from it (validation, preparation: "non-manifold edge
/// ...") is rethrown as the same type with "FILE: " in front, so that every message names the file.
void naming_file(const std::string& file, const std::function<void()>& fn);

/// What a data file holds, for commands that take any of the three.
enum class Kind { Surface, Labels, Values };
Kind kind_of(const std::string& path);

/// A surface read with its labels and prepared (METHOD §1).
struct Loaded {
  io::SurfaceFile input;
  Labels labels;
  PreparedSurface prepared;
};
/// `keep_topology`: as PrepareOptions::keep_topology (for a command that maps the prepared surface next).
Loaded load_and_prepare(const std::string& surf, const std::string& labels_path,
                        const std::vector<std::string>& cut, bool keep_topology = false);

void print_stats(const std::string& what, const ConnectivityStats& s);
/// Up to n entries of a JSON string array, joined, with the count of the rest.
std::string list_some(const json& a, size_t n);

Command add_info_command(CLI::App& app);
Command add_convert_command(CLI::App& app);
Command add_prepare_command(CLI::App& app);
Command add_synth_command(CLI::App& app);
Command add_render_command(CLI::App& app);
Command add_graph_command(CLI::App& app);
Command add_map_command(CLI::App& app);
Command add_compare_command(CLI::App& app);
Command add_refine_command(CLI::App& app);
Command add_register_command(CLI::App& app);
Command add_transfer_command(CLI::App& app);
Command add_dump_command(CLI::App& app);
Command add_morph_image_command(CLI::App& app);
Command add_morph_command(CLI::App& app);
Command add_cohort_command(CLI::App& app);

}  // namespace gcmap::cli
