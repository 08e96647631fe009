// Faults a user meets (issue 15): write errors under a file-size limit, special files as input or output,
// gzip bombs, huge GIfTI dimensions, kills mid-run. Write failures use RLIMIT_FSIZE in a forked child
// (SIGXFSZ ignored: the write fails with EFBIG, as on a full disk); kills use a child process and a signal.
// No tmpfs.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "gcmap/errors.hpp"
#include "gcmap/io/formats.hpp"
#include "gcmap/io/gifti.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/io/temporaries.hpp"
#include "test_support.hpp"

using namespace gcmap;
using gcmap::test::TempDir;
namespace fs = std::filesystem;

namespace {

// A bumpy grid: its files do not compress to almost nothing.
Mesh bumpy_grid(int n) {
  Mesh m = test::planar_grid(n);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  for (int v = 0; v < m.num_vertices(); ++v) m.V(v, 2) = u(rng);
  return m;
}

Labels some_labels(int n) {
  Labels l;
  l.ids.resize(n);
  for (int i = 0; i < n; ++i) l.ids[i] = (i * 7919) % 5;
  for (int k = 0; k < 5; ++k)
    l.table.entries.push_back({k, "region & <" + std::to_string(k) + ">", 10, 20, 30, 255});
  return l;
}

using gcmap::test::error_of;

int lines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

std::string gzip_bytes(const std::string& raw) {
  z_stream zs{};
  deflateInit2(&zs, 1, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&zs, raw.size()) + 64, '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(raw.data()));
  zs.avail_in = static_cast<uInt>(raw.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

}  // namespace

// Item 1: every writer, GIfTI included, fails with one IoError naming the file and leaves nothing behind.
TEST(Faults, EveryWriterFailsCleanlyUnderAFileSizeLimit) {
  const Mesh m = bumpy_grid(60);
  const Labels l = some_labels(m.num_vertices());
  const Eigen::VectorXd values = m.V.col(2);
  struct Case {
    const char* name;
    std::function<void(const std::string&)> write;
  };
  const std::vector<Case> cases = {
      {"x.surf.gii", [&](const std::string& p) { io::write_surface(p, m); }},
      {"x.label.gii", [&](const std::string& p) { io::write_labels(p, l); }},
      {"x.func.gii", [&](const std::string& p) { io::write_values(p, values); }},
      {"lh.white", [&](const std::string& p) { io::write_surface(p, m); }},
      {"x.ply", [&](const std::string& p) { io::write_surface(p, m); }},
      {"x.obj", [&](const std::string& p) { io::write_surface(p, m); }},
      {"x.annot", [&](const std::string& p) { io::write_labels(p, l); }},
      {"x.csv", [&](const std::string& p) { io::write_values(p, values); }},
      {"x.surf.gii.gz", [&](const std::string& p) { io::write_surface(p, m); }},
  };
  for (const auto& c : cases) {
    TempDir d;
    const std::string path = d / c.name;
    const int rc = test::in_child_with_fsize_limit(512, [&] {
      const std::string msg = error_of([&] { c.write(path); });
      if (msg.empty()) return 1;                                      // no error
      if (msg.find(path) == std::string::npos) return 2;              // does not name the file
      if (msg.find("File too large") == std::string::npos) return 3;  // lost the reason
      if (msg.find(".tmp") != std::string::npos) return 4;            // names the hidden temporary
      return 0;
    });
    EXPECT_EQ(rc, 0) << c.name;
    EXPECT_TRUE(d.entries().empty()) << c.name << ": left " << (d.entries().empty() ? "" : d.entries()[0]);
    // Without the limit the same writer works, and the file reads back.
    c.write(path);
    EXPECT_GT(fs::file_size(path), 512u) << c.name;
    EXPECT_NO_THROW((void)io::detect_format(path)) << c.name;
  }
}

TEST(Faults, CliConvertToGiftiUnderAFileSizeLimit) {
  TempDir d;
  io::write_surface(d / "lh.white", bumpy_grid(60));
  const auto r = test::run_cli_limited("convert " + (d / "lh.white") + " " + (d / "x.surf.gii"), 4096);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(lines(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("x.surf.gii"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find(".tmp"), std::string::npos) << r.output;
  EXPECT_EQ(d.entries().size(), 1u);
}

TEST(Faults, GiftiWriterRoundTripsLabelsValuesAndSurfaces) {
  TempDir d;
  const Mesh m = bumpy_grid(20);
  const Labels l = some_labels(m.num_vertices());
  io::write_surface(d / "s.surf.gii", m);
  io::write_labels(d / "l.label.gii", l);
  io::write_values(d / "v.func.gii", m.V.col(2));
  const auto s = io::read_surface(d / "s.surf.gii");
  EXPECT_EQ(s.mesh.F, m.F);
  EXPECT_LT((s.mesh.V - m.V).cwiseAbs().maxCoeff(), 1e-6);
  const Labels back = io::read_labels(d / "l.label.gii", m.num_vertices());
  EXPECT_EQ(back.ids, l.ids);
  ASSERT_EQ(back.table.entries.size(), 5u);
  EXPECT_EQ(back.table.entries[3].name, "region & <3>");
  EXPECT_EQ(back.table.entries[3].g, 20);
  EXPECT_LT((io::read_values(d / "v.func.gii", m.num_vertices()) - m.V.col(2)).cwiseAbs().maxCoeff(), 1e-6);
}

// Item 7: the decompression limit stops inflating at the limit, and a stream that starts like no format is
// refused after its first block.
TEST(Faults, GzipGuardStopsAtTheLimitAndChecksTheStart) {
  TempDir d;
  // 64 MiB of zeros: refused after the first block, not inflated. With a 1 MiB limit, a reader that inflated
  // first would report the limit; the format check on the start comes before it (no timing: that is for
  // benchmarks).
  io::set_inflate_limit_for_testing(size_t(1) << 20);
  test::write_text(d / "bomb.white.gz", gzip_bytes(std::string(64 << 20, '\0')));
  const std::string msg = error_of([&] { (void)io::read_surface(d / "bomb.white.gz"); });
  EXPECT_NE(msg.find("does not start like any supported format"), std::string::npos) << msg;
  EXPECT_NE(msg.find("bomb.white.gz"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("exceeds the limit"), std::string::npos) << msg;
  // A plausible start (a text file) that inflates past the limit: stopped at the limit.
  test::write_text(d / "big.obj.gz", gzip_bytes(std::string(3 << 20, 'v')));
  const std::string big = error_of([&] { (void)io::read_surface(d / "big.obj.gz"); });
  EXPECT_NE(big.find("exceeds the limit of 1 MiB"), std::string::npos) << big;
  // Just under the limit is fine.
  test::write_text(d / "ok.csv.gz", gzip_bytes(std::string((1 << 20) - 2, '1').insert(0, "1\n")));
  EXPECT_NO_THROW((void)io::read_file_bytes(d / "ok.csv.gz"));
  io::set_inflate_limit_for_testing(size_t(4) << 30);
}

// Item 13: trailing zeros after a gzip member are ignored, as gzip does; other trailing garbage is refused.
TEST(Faults, GzipWithTrailingZerosIsRead) {
  TempDir d;
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  test::write_text(d / "a.obj.gz", gzip_bytes(obj) + std::string(1000, '\0'));
  EXPECT_EQ(io::read_surface(d / "a.obj.gz").mesh.num_faces(), 1);
  test::write_text(d / "b.obj.gz", gzip_bytes(obj) + gzip_bytes("v 0 0 1\n"));
  EXPECT_EQ(io::read_surface(d / "b.obj.gz").mesh.num_vertices(), 4);  // concatenated members
  test::write_text(d / "c.obj.gz", gzip_bytes(obj) + "garbage");
  EXPECT_THROW((void)io::read_surface(d / "c.obj.gz"), IoError);
}

// Item 8: a FIFO or a device as input is refused at once (before: open() blocked forever / read until out of
// memory).
TEST(Faults, NonRegularInputsAreRefused) {
  TempDir d;
  ASSERT_EQ(mkfifo((d / "fifo.white").c_str(), 0600), 0);
  const auto t0 = std::chrono::steady_clock::now();
  std::string msg = error_of([&] { (void)io::read_surface(d / "fifo.white"); });
  EXPECT_NE(msg.find("not a regular file"), std::string::npos) << msg;
  EXPECT_NE(msg.find("fifo.white"), std::string::npos) << msg;
  msg = error_of([&] { (void)io::read_labels("/dev/zero"); });
  EXPECT_NE(msg.find("/dev/zero: is not a regular file"), std::string::npos) << msg;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  const auto r = test::run_cli("info " + (d / "fifo.white"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(lines(r.output), 1) << r.output;
}

// Item 9: GIfTI dimensions whose product overflows (or exceeds what the file can hold) give a clear error.
TEST(Faults, GiftiDimensionProductOverflow) {
  TempDir d;
  for (const char* dims : {"Dim0=\"2147483648\" Dim1=\"2147483648\"", "Dim0=\"2147483647\" Dim1=\"3\""}) {
    for (const char* enc : {"ASCII", "Base64Binary", "GZipBase64Binary"}) {
      const std::string doc =
          std::string(
              "<?xml version=\"1.0\"?><GIFTI Version=\"1.0\" NumberOfDataArrays=\"1\">"
              "<DataArray Intent=\"NIFTI_INTENT_POINTSET\" DataType=\"NIFTI_TYPE_FLOAT32\" "
              "ArrayIndexingOrder=\"RowMajorOrder\" Dimensionality=\"2\" ") +
          dims + " Encoding=\"" + enc + "\" Endian=\"LittleEndian\"><Data>AAAA</Data></DataArray></GIFTI>";
      test::write_text(d / "huge.surf.gii", doc);
      const std::string msg = error_of([&] { (void)io::read_surface(d / "huge.surf.gii"); });
      EXPECT_NE(msg.find("huge.surf.gii: data array 0"), std::string::npos) << enc << ": " << msg;
      EXPECT_NE(msg.find("dimensions"), std::string::npos) << enc << ": " << msg;
    }
  }
}

// Item 12: special output paths. A FIFO, a device or a folder is refused clearly (outputs are regular files
// written atomically); a symbolic link to a regular file is written through.
TEST(Faults, SpecialOutputPaths) {
  TempDir d;
  io::write_surface(d / "in.ply", bumpy_grid(4));
  ASSERT_EQ(mkfifo((d / "out.ply").c_str(), 0600), 0);
  auto r = test::run_cli("convert " + (d / "in.ply") + " " + (d / "out.ply"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("out.ply: is not a regular file"), std::string::npos) << r.output;
  struct stat st {};
  ASSERT_EQ(lstat((d / "out.ply").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));  // still the FIFO
  fs::create_symlink("/dev/stdout", d / "stdout.ply");
  r = test::run_cli("convert " + (d / "in.ply") + " " + (d / "stdout.ply"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("is not a regular file"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_symlink(d / "stdout.ply"));
  fs::create_directory(d / "folder.ply");
  r = test::run_cli("convert " + (d / "in.ply") + " " + (d / "folder.ply"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("folder.ply: is a folder"), std::string::npos) << r.output;
  // A symlink to a regular file: the file it names is replaced, the link stays.
  io::write_surface(d / "target.obj", bumpy_grid(2));
  fs::create_symlink("target.obj", d / "link.obj");
  r = test::run_cli("convert " + (d / "in.ply") + " " + (d / "link.obj"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::is_symlink(d / "link.obj"));
  EXPECT_EQ(io::read_surface(d / "target.obj").mesh.num_vertices(), 25);
  for (const auto& e : d.entries()) EXPECT_EQ(e.find(".tmp"), std::string::npos) << e;
}

// Item 11: errno survives into "cannot move the finished file into place".
TEST(Faults, CommitKeepsTheSystemReason) {
  TempDir d;
  const std::string tmp = io::temp_path_for(d / "x.csv");
  test::write_text(tmp, "1\n");
  // The destination folder vanished: the reason is the system's, not "Success".
  const std::string msg = error_of([&] { io::commit_temp(tmp, d / "gone/x.csv"); });
  EXPECT_NE(msg.find("gone/x.csv: cannot move the finished file into place: No such file or directory"),
            std::string::npos)
      << msg;
  EXPECT_FALSE(fs::exists(tmp));
  // An existing folder under the final name is refused by name.
  const std::string tmp2 = io::temp_path_for(d / "y.csv");
  test::write_text(tmp2, "1\n");
  fs::create_directories(d / "y.csv/sub");
  const std::string msg2 = error_of([&] { io::commit_temp(tmp2, d / "y.csv"); });
  EXPECT_NE(msg2.find("y.csv: is a folder"), std::string::npos) << msg2;
  EXPECT_FALSE(fs::exists(tmp2));
}

// Item 5: temporaries are removed when the run is stopped by SIGTERM, SIGINT or SIGXFSZ, and a later run
// removes the stale temporaries of a run killed with SIGKILL.
TEST(Faults, TemporariesAreCleanedOnSignalsAndByTheNextRun) {
  for (int sig : {SIGTERM, SIGINT, SIGXFSZ}) {
    TempDir d;
    fs::create_directory(d / "out");
    const std::string tmp_path = d / "out";
    fflush(nullptr);
    const pid_t pid = fork();
    if (pid == 0) {
      std::signal(sig, SIG_DFL);  // as a fresh process has it, whatever the test runner ignores
      io::clean_temporaries_on_signals();
      const std::string t1 = io::temp_path_for(tmp_path + "/a.ply");
      test::write_text(t1, "partial");
      const std::string stage = io::staging_folder_for(tmp_path + "/run");
      fs::create_directory(stage);
      test::write_text(stage + "/b.csv", "partial");
      test::write_text(tmp_path + "/ready", "");
      pause();
      _exit(0);
    }
    for (int i = 0; i < 500 && !fs::exists(tmp_path + "/ready"); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    kill(pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << sig;  // the signal is still reported
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(tmp_path)) left.push_back(e.path().filename().string());
    EXPECT_EQ(left, std::vector<std::string>{"ready"})
        << "signal " << sig << " left " << left.size() << " entries";
  }
  // SIGKILL cannot be caught: the next write into the folder removes what the dead run left.
  TempDir d;
  const std::string dir = d.path;
  fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    test::write_text(io::temp_path_for(dir + "/a.ply"), "partial");
    fs::create_directory(io::staging_folder_for(dir + "/run"));
    test::write_text(dir + "/ready", "");
    pause();
    _exit(0);
  }
  for (int i = 0; i < 500 && !fs::exists(dir + "/ready"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(pid, SIGKILL);
  test::wait_child(pid);
  EXPECT_EQ(d.entries().size(), 3u);
  // Someone else's hidden file that only looks similar is left alone.
  test::write_text(d / ".notes.tmp", "mine");
  TempDir in;
  io::write_surface(in / "in.ply", bumpy_grid(4));
  const auto r = test::run_cli("convert " + (in / "in.ply") + " " + (d / "out.obj"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto names = d.entries();
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{".notes.tmp", "out.obj", "ready"}));
}

// ---- the command line: messages (item 11), smaller items (13) and runs as a set (item 4)
// ----------------------------

namespace {
// A small synthetic base and one subject (FreeSurfer layout) under d/s.
void small_pair(const TempDir& d, int vertices = 3000) {
  const auto r = test::run_cli("synth -o " + (d / "s") + " --vertices " + std::to_string(vertices) +
                               " --regions 10 --subjects 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
}
std::vector<std::string> hidden_entries(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".gcmap-") != std::string::npos) out.push_back(e.path().string());
  return out;
}
}  // namespace

TEST(Faults, MessagesNameTheFileAndTheCause) {
  TempDir d;
  // Non-manifold edge: named with the file (prepare, map) and one line.
  test::write_text(d / "nm.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 0 0 -1\nf 1 2 3\nf 1 2 4\nf 1 2 5\n");
  test::write_text(d / "l5.csv", "1\n1\n1\n2\n2\n");
  for (const char* cmd : {"prepare", "map"}) {
    const auto r =
        test::run_cli(std::string(cmd) + " " + (d / "nm.obj") + " --labels " + (d / "l5.csv") + " -o " +
                      (d / "o.ply") + (std::string(cmd) == "map" ? " --method uniform" : ""));
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("nm.obj: non-manifold edge"), std::string::npos) << r.output;
    EXPECT_EQ(lines(r.output), 1) << r.output;
  }
  auto r = test::run_cli("info " + (d / "nm.obj"));
  EXPECT_NE(r.output.find("nm.obj: non-manifold edge"), std::string::npos) << r.output;
  // Non-finite coordinates: refused on reading, named; render too (item 13: it drew an empty picture).
  test::write_text(d / "nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n");
  r = test::run_cli("render " + (d / "nan.obj") + " -o " + (d / "x.png"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("nan.obj: vertex 1 has a non-finite coordinate"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "x.png"));
  // An annot with a negative vertex count is reported as an annot, not as "a FreeSurfer curv file".
  test::write_text(d / "neg.annot", std::string("\xff\xff\xff\xf0\0\0\0\0", 8));
  const std::string msg = error_of([&] { (void)io::read_labels(d / "neg.annot"); });
  EXPECT_NE(msg.find("neg.annot: non-positive vertex count -16"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("curv"), std::string::npos) << msg;
  // A FreeSurfer .label given as --labels says what to give instead.
  test::write_text(d / "lh.V1.label", "#!ascii label\n1\n0 0.0 0.0 0.0 0.0\n");
  const std::string lab = error_of([&] { (void)io::read_labels(d / "lh.V1.label"); });
  EXPECT_NE(lab.find("lh.V1.label: is a FreeSurfer .label file"), std::string::npos) << lab;
  EXPECT_NE(lab.find(".annot"), std::string::npos) << lab;
}

TEST(Faults, SmallerItems) {
  TempDir d;
  small_pair(d);
  const std::string white = d / "s/base/surf/lh.white", annot = d / "s/base/label/lh.aparc.annot";
  // --min-region-faces that merges everything is an error, not a one-region disk.
  auto r = test::run_cli("prepare " + white + " --labels " + annot + " --min-region-faces 100000000 -o " +
                         (d / "p.ply"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--min-region-faces"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "p.ply"));
  // Two equally large components: the dropped one is said on the terminal.
  const Mesh m = io::read_surface(white).mesh;
  Mesh two;
  two.V.resize(2 * m.num_vertices(), 3);
  two.V << m.V, (m.V.rowwise() + Eigen::RowVector3d(500, 0, 0));
  two.F.resize(2 * m.num_faces(), 3);
  two.F << m.F, (m.F.array() + m.num_vertices()).matrix();
  io::write_surface(d / "two.ply", two);
  const Labels l = io::read_labels(annot, m.num_vertices());
  Labels l2 = l;
  l2.ids.resize(2 * m.num_vertices());
  l2.ids << l.ids, l.ids;
  io::write_labels(d / "two.annot", l2);
  r = test::run_cli("map " + (d / "two.ply") + " --labels " + (d / "two.annot") + " --method uniform -o " +
                    (d / "m.ply"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("note: " + (d / "two.ply") + ": 2 connected components"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("as large or nearly"), std::string::npos) << r.output;
}

// Item 4: a run's outputs appear together or not at all.
TEST(Faults, FailedRunsLeaveNothing) {
  TempDir d;
  small_pair(d);
  const std::string base = d / "s/base", sub = d / "s/sub-001";
  // A register that fails on a bad --truth (read after the registration) leaves no folder and no file.
  auto r = test::run_cli("register " + sub + "/surf/lh.white " + base + "/surf/lh.white --labels-src " + sub +
                         "/label/lh.aparc.annot --labels-tgt " + base + "/label/lh.aparc.annot --truth " +
                         (d / "none.csv") + " -o " + (d / "reg"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_FALSE(fs::exists(d / "reg")) << "a failed register left its output folder";
  // map --figure with a format that cannot be written: refused before any work, nothing written.
  r = test::run_cli("map " + base + "/surf/lh.white --labels " + base + "/label/lh.aparc.annot -o " +
                    (d / "m.ply") + " --figure " + (d / "f.bmp"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("f.bmp"), std::string::npos) << r.output;
  for (const char* f : {"m.ply", "m.json", "m.png", "m.annot"}) EXPECT_FALSE(fs::exists(d / f)) << f;
  EXPECT_TRUE(hidden_entries(d.path).empty());
}

TEST(Faults, TwoRunsIntoOneFolderDoNotMix) {
  TempDir d;
  const auto a = test::run_cli("synth -o " + (d / "a") + " --vertices 2000 --regions 8");
  const auto b = test::run_cli("synth -o " + (d / "b") + " --vertices 6000 --regions 8");
  ASSERT_EQ(a.exit_code + b.exit_code, 0) << a.output << b.output;
  for (int attempt = 0; attempt < 4; ++attempt) {
    const std::string out = d / ("out" + std::to_string(attempt));
    fs::create_directory(out);
    const int p1 = test::start_cli("prepare " + (d / "a/base/surf/lh.white") + " --labels " +
                                   (d / "a/base/label/lh.aparc.annot") + " -o " + out + "/disk.ply");
    std::this_thread::sleep_for(std::chrono::milliseconds(10 * attempt));
    const int p2 = test::start_cli("prepare " + (d / "b/base/surf/lh.white") + " --labels " +
                                   (d / "b/base/label/lh.aparc.annot") + " -o " + out + "/disk.ply");
    const int s1 = test::wait_child(p1), s2 = test::wait_child(p2);
    ASSERT_TRUE(WIFEXITED(s1) && WEXITSTATUS(s1) == 0 && WIFEXITED(s2) && WEXITSTATUS(s2) == 0);
    // Whichever run came last, the four files are its own: they agree on the vertex count.
    const int nv = io::read_surface(out + "/disk.ply").mesh.num_vertices();
    EXPECT_EQ(io::read_labels(out + "/disk.annot").ids.size(), nv) << attempt;
    const auto report = nlohmann::json::parse(test::read_text(out + "/disk.json"));
    EXPECT_EQ(report["output"]["vertices"].get<int>(), nv) << attempt;
    // vertex_map.csv: one row per non-zero weight of the prolongation, every prepared vertex listed.
    const auto rows = io::parse_csv(test::read_text(out + "/disk.vertex_map.csv"), "map").columns[0];
    EXPECT_EQ(rows.empty() ? 0 : static_cast<int>(*std::max_element(rows.begin(), rows.end())) + 1, nv)
        << attempt;
    EXPECT_TRUE(hidden_entries(out).empty());
  }
}

TEST(Faults, AStoppedReRunKeepsTheOlderSet) {
  TempDir d;
  auto r = test::run_cli("synth -o " + (d / "s") + " --vertices 2000 --regions 8");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string before = test::read_text(d / "s/synth.json");
  const std::string white = test::read_text(d / "s/base/surf/lh.white");
  for (int sig : {SIGTERM, SIGINT}) {
    const int pid = test::start_cli("synth -o " + (d / "s") + " --vertices 400000 --regions 8 --subjects 2");
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    kill(pid, sig);
    const int status = test::wait_child(pid);
    EXPECT_TRUE(WIFSIGNALED(status)) << "the run finished before the signal; the test proves nothing";
    EXPECT_EQ(test::read_text(d / "s/synth.json"), before);
    EXPECT_EQ(test::read_text(d / "s/base/surf/lh.white"), white);
    EXPECT_FALSE(fs::exists(d / "s/sub-001"));
    EXPECT_TRUE(hidden_entries(d.path).empty()) << hidden_entries(d.path)[0];
  }
}
