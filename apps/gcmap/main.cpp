// gcmap command line: a thin layer over the library, one file per command (cmd_*.cpp). Errors become one line
// on stderr and exit code 1; usage errors exit with 2.
#include <iostream>
#include <new>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <vector>

#include "common.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/temporaries.hpp"

namespace gcmap::cli {
/// classify and plant under the given `cohort` node (cmd_cohort_learn.cpp).
std::vector<Command> add_cohort_learn_commands(CLI::App* parent);
/// stats under the given `cohort` node (cmd_cohort_stats.cpp).
std::vector<Command> add_cohort_stats_commands(CLI::App* parent);
}  // namespace gcmap::cli

int main(int argc, char** argv) {
  using namespace gcmap::cli;
#if defined(__GLIBC__)
  // Work arrays of large meshes (a 140k-vertex topology is a dozen arrays of 0.5-3 MB) are reused from the
  // heap instead of being mapped and unmapped per call: the page faults of fresh mappings were a third of a
  // cohort subject's time on a virtual machine (docs/cohort.md). Freed memory is kept up to 1 GiB.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
  gcmap::io::clean_temporaries_on_signals();  // hidden temporaries are removed on
                                              // SIGINT/SIGTERM/SIGHUP/SIGXFSZ
  CLI::App app{"gcmap: graph-constrained surface mapping (read, prepare, synthesise, convert, render)"};
  app.require_subcommand(1);
  app.footer("Run 'gcmap COMMAND --help' for the options and an example of each command.");
  std::vector<Command> commands = {
      add_info_command(app),        add_convert_command(app),  add_prepare_command(app),
      add_synth_command(app),       add_render_command(app),   add_graph_command(app),
      add_map_command(app),         add_compare_command(app),  add_refine_command(app),
      add_register_command(app),    add_transfer_command(app), add_dump_command(app),
      add_morph_image_command(app), add_morph_command(app),    add_cohort_command(app),
  };
  // Cohort learning (classify, plant: cmd_cohort_learn.cpp; stats: cmd_cohort_stats.cpp) under the same
  // `cohort` node as `cohort register`; listed first, so their own nodes are tried before the cohort
  // command's dispatch.
  std::vector<Command> learn = add_cohort_learn_commands(app.get_subcommand("cohort"));
  const std::vector<Command> stats = add_cohort_stats_commands(app.get_subcommand("cohort"));
  learn.insert(learn.end(), stats.begin(), stats.end());
  commands.insert(commands.begin(), learn.begin(), learn.end());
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
