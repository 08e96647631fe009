#pragma once
// Shared test helpers: the real-data folder, temporary folders and running the CLI.
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/labeled_surface.hpp"
#include "gcmap/mesh/mesh.hpp"

namespace gcmap::test {

/// ../shared/data (or $GCMAP_DATA) when present.
std::optional<std::string> data_root();
bool data_required();
std::string data_hint();

/// A fresh folder under the system temp dir, removed at destruction.
struct TempDir {
  TempDir();
  ~TempDir();
  std::string path;
  std::string operator/(const std::string& name) const { return path + "/" + name; }
  /// Names of the entries in the folder (to check that no temporary or partial file was left).
  std::vector<std::string> entries() const;
};

/// The unit square as an n×n grid of quads split into counter-clockwise triangles (vertex (j, i) at index
/// i(n+1)+j).
Mesh planar_grid(int n);
/// planar_grid(n) labelled in four regions (stripes x < 0.34: "a", x > 0.67: "d", between them "b" below y =
/// 0.5 and "c" above) and prepared: a disk whose atlas graph has 6 nodes and 9 edges (counted by hand in
/// tests/graph/).
LabeledSurface planar_labelled_grid(int n);

struct CliResult {
  int exit_code;
  std::string output;  ///< stdout and stderr together
};
CliResult run_cli(const std::string& args);

/// Runs the CLI in a forked child (through /bin/sh, so `args` may quote) with a file-size limit
/// (RLIMIT_FSIZE, bytes; < 0: none) and SIGXFSZ ignored, so that writes past the limit fail with EFBIG as on
/// a full disk.
CliResult run_cli_limited(const std::string& args, long long fsize_limit);
/// Starts the CLI in the background (stdout and stderr to /dev/null); returns its PID.
int start_cli(const std::string& args);
/// Waits for a child started by start_cli; returns the raw wait status.
int wait_child(int pid);

/// Runs `fn` in a forked child under a file-size limit with SIGXFSZ ignored; the child's exit code is fn's
/// return value (an uncaught exception exits with 99).
int in_child_with_fsize_limit(long long fsize_limit, const std::function<int()>& fn);

std::string read_text(const std::string& path);

/// The message of the gcmap::Error that fn() throws, or "" when it throws none.
template <typename Fn>
std::string error_of(Fn fn) {
  try {
    fn();
  } catch (const gcmap::Error& e) {
    return e.what();
  }
  return "";
}
void write_text(const std::string& path, const std::string& text);

/// The vertex of `m` nearest to (x, y) in the xy plane (the first of equals).
int nearest_vertex(const Mesh& m, double x, double y);

/// A different heap layout for what is allocated while it lives: blocks of many sizes are taken and every
/// other one given back, so later allocations land in holes, in another address order than without it. For
/// tests that the same input gives the same result whatever the addresses (CGAL orders its faces by its
/// blocks' addresses).
class HeapShuffle {
 public:
  explicit HeapShuffle(unsigned seed, int blocks = 4000);

 private:
  std::vector<std::unique_ptr<char[]>> kept_;
};

}  // namespace gcmap::test

/// Declares std::string VAR holding the data root; skips (or fails with GCMAP_REQUIRE_DATA=1) when absent.
#define GCMAP_DATA_OR_SKIP(VAR)                                                                      \
  std::string VAR;                                                                                   \
  if (auto root_ = ::gcmap::test::data_root()) {                                                     \
    VAR = *root_;                                                                                    \
  } else if (::gcmap::test::data_required()) {                                                       \
    FAIL() << "GCMAP_REQUIRE_DATA=1 but the real data is missing at " << ::gcmap::test::data_hint(); \
  } else {                                                                                           \
    GTEST_SKIP() << "real data not found at " << ::gcmap::test::data_hint()                          \
                 << " (set GCMAP_DATA to run this test)";                                            \
  }
