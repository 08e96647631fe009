#include "test_support.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "gcmap/prepare/prepare.hpp"

namespace fs = std::filesystem;

namespace gcmap::test {

std::string data_hint() {
  const char* env = std::getenv("GCMAP_DATA");
  return env && *env ? env : GCMAP_DEFAULT_DATA;
}

std::optional<std::string> data_root() {
  const std::string p = data_hint();
  std::error_code ec;
  if (fs::is_directory(p + "/fsaverage5", ec)) return p;
  return std::nullopt;
}

bool data_required() {
  const char* env = std::getenv("GCMAP_REQUIRE_DATA");
  return env && std::string(env) == "1";
}

TempDir::TempDir() {
  std::random_device rd;
  for (int i = 0; i < 100; ++i) {
    const fs::path p = fs::temp_directory_path() / ("gcmap-test-" + std::to_string(rd()));
    std::error_code ec;
    if (fs::create_directory(p, ec)) {
      path = p.string();
      return;
    }
  }
  throw std::runtime_error("cannot create a temporary folder");
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path, ec);
}

std::vector<std::string> TempDir::entries() const {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(path)) out.push_back(e.path().filename().string());
  return out;
}

CliResult run_cli(const std::string& args) {
  const std::string cmd = std::string("\"") + GCMAP_CLI + "\" " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, "popen failed"};
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

namespace {
void limit_file_size(long long fsize_limit) {
  std::signal(SIGXFSZ, SIG_IGN);
  if (fsize_limit >= 0) {
    struct rlimit rl {
      static_cast<rlim_t>(fsize_limit), static_cast<rlim_t>(fsize_limit)
    };
    setrlimit(RLIMIT_FSIZE, &rl);
  }
}
}  // namespace

CliResult run_cli_limited(const std::string& args, long long fsize_limit) {
  int fds[2];
  if (pipe(fds) != 0) return {-1, "pipe failed"};
  const std::string cmd = std::string("exec \"") + GCMAP_CLI + "\" " + args;
  const pid_t pid = fork();
  if (pid == 0) {
    limit_file_size(fsize_limit);
    dup2(fds[1], 1);
    dup2(fds[1], 2);
    close(fds[0]);
    close(fds[1]);
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fds[1]);
  std::string out;
  char buf[4096];
  ssize_t n;
  while ((n = read(fds[0], buf, sizeof buf)) > 0) out.append(buf, static_cast<size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

int start_cli(const std::string& args) {
  const std::string cmd = std::string("exec \"") + GCMAP_CLI + "\" " + args + " >/dev/null 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    // Signals ignored by whoever runs the tests stay ignored across exec; the kill tests need them live.
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, SIG_DFL);
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

int wait_child(int pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

int in_child_with_fsize_limit(long long fsize_limit, const std::function<int()>& fn) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    limit_file_size(fsize_limit);
    int rc = 99;
    try {
      rc = fn();
    } catch (...) {
    }
    std::fflush(nullptr);
    _exit(rc);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

Mesh planar_grid(int n) {
  Mesh m;
  m.V.resize((n + 1) * (n + 1), 3);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) m.V.row(i * (n + 1) + j) << double(j) / n, double(i) / n, 0;
  m.F.resize(2 * n * n, 3);
  int t = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j, b = a + 1, c = a + n + 1, d = c + 1;
      m.F.row(t++) << a, b, d;
      m.F.row(t++) << a, d, c;
    }
  return m;
}

LabeledSurface planar_labelled_grid(int n) {
  const Mesh m = planar_grid(n);
  Eigen::VectorXi vl(m.V.rows());
  for (int v = 0; v < m.V.rows(); ++v) {
    const double x = m.V(v, 0), y = m.V(v, 1);
    vl[v] = x < 0.34 ? 1 : (x < 0.67 ? (y < 0.5 ? 2 : 3) : 4);
  }
  Labels l;
  l.ids = vl;
  l.table.entries = {make_label_entry(1, "a"), make_label_entry(2, "b"), make_label_entry(3, "c"),
                     make_label_entry(4, "d")};
  return prepare_labeled_surface(m, l).surface;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

int nearest_vertex(const Mesh& m, double x, double y) {
  int best = 0;
  for (int v = 1; v < m.num_vertices(); ++v)
    if (std::hypot(m.V(v, 0) - x, m.V(v, 1) - y) < std::hypot(m.V(best, 0) - x, m.V(best, 1) - y)) best = v;
  return best;
}

HeapShuffle::HeapShuffle(unsigned seed, int blocks) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> size(16, 48 * 1024);
  std::vector<std::unique_ptr<char[]>> all;
  for (int i = 0; i < blocks; ++i) {
    const int n = size(rng);
    all.emplace_back(new char[static_cast<size_t>(n)]);
    all.back()[0] = static_cast<char>(n);  // touched, so that nothing is optimised away
  }
  for (size_t i = 0; i < all.size(); ++i)
    if ((i + seed) % 2 == 0) kept_.push_back(std::move(all[i]));
}

}  // namespace gcmap::test
