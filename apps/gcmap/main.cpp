// gcmap command line: a thin layer over the library, one file per command (cmd_*.cpp). Errors become one line on
// stderr and exit code 1; usage errors exit with 2.
#include <iostream>
#include <new>
#include <vector>

#include "common.hpp"
#include "gcmap/errors.hpp"

namespace gcmap::cli {
/// classify, stats and plant under the given `cohort` node (cmd_cohort_learn.cpp).
std::vector<Command> add_cohort_learn_commands(CLI::App* parent);
}  // namespace gcmap::cli

int main(int argc, char** argv) {
  using namespace gcmap::cli;
  CLI::App app{"gcmap: graph-constrained surface mapping (read, prepare, synthesise, convert, render)"};
  app.require_subcommand(1);
  app.footer("Run 'gcmap COMMAND --help' for the options and an example of each command.");
  std::vector<Command> commands = {
      add_info_command(app),    add_convert_command(app), add_prepare_command(app),  add_synth_command(app),
      add_render_command(app),  add_graph_command(app),   add_map_command(app),      add_compare_command(app),
      add_refine_command(app),  add_register_command(app), add_transfer_command(app), add_dump_command(app),
  };
  // Cohort learning (issue 10). Until the cohort stage's `cohort` command exists, its node is made here; once it does,
  // call add_cohort_learn_commands on that node in cmd_cohort.cpp and drop these lines.
  CLI::App* cohort = app.add_subcommand("cohort", "cohort studies: classify, vertex-wise group maps");
  cohort->require_subcommand(1);
  for (Command& c : add_cohort_learn_commands(cohort)) commands.push_back(c);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    for (const Command& c : commands)
      if (*c.app) return c.run();
  } catch (const gcmap::Error& e) {
    std::cerr << "gcmap: error: " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "gcmap: error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "gcmap: error: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
