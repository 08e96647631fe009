// Faults of the newer commands (issue 24): `cohort register` and `synth --cohort` under a file-size limit,
// run twice at once, with outputs that would replace inputs, stopped by signals; the shared store reader on a
// FIFO and on a store whose header claims too much; correspondences written the documented ways. The patterns
// are those of tests/io/test_faults.cpp: RLIMIT_FSIZE in a forked child with SIGXFSZ ignored, real signals to
// a child process, concurrent runs of the real CLI.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <thread>

#include "gcmap/cohort/cohort_store.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/correspondence.hpp"
#include "gcmap/io/limits.hpp"
#include "gcmap/io/output_set.hpp"
#include "gcmap/io/write_file.hpp"
#include "test_support.hpp"

using namespace gcmap;
using gcmap::test::TempDir;
namespace fs = std::filesystem;

namespace {

int lines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

// Every path under `dir` whose name carries gcmap's temporary tag.
std::vector<std::string> hidden_under(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().filename().string().find(".gcmap-") != std::string::npos)
      out.push_back(it->path().string());
  return out;
}

// A small synthetic cohort study (3 subjects of 2000 vertices, seconds to register).
void small_study(const std::string& dir, int seed = 1, int subjects = 3, int vertices = 2000) {
  const auto r = test::run_cli("synth -o " + dir + " --vertices " + std::to_string(vertices) + " --cohort " +
                               std::to_string(subjects) + " --seed " + std::to_string(seed));
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

}  // namespace

// Item 2: the store's write fails under a file-size limit: one line naming cohort.h5 and the system's reason,
// exit 1 (no SIGSEGV, no HDF5-DIAG lines), and no hidden .cohort.h5.gcmap-*.tmp.h5 left.
TEST(NewCommandFaults, CohortRegisterUnderAFileSizeLimit) {
  TempDir d;
  small_study(d / "study");
  auto r = test::run_cli("cohort register " + (d / "study") + " -o " + (d / "out") + " --no-gifti");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto store_bytes = static_cast<long long>(fs::file_size(d / "out/cohort.h5"));
  long long largest_other = 0;
  for (const auto& e : fs::recursive_directory_iterator(d / "out"))
    if (e.is_regular_file() && e.path().filename() != "cohort.h5")
      largest_other = std::max<long long>(largest_other, static_cast<long long>(e.file_size()));
  ASSERT_LT(largest_other, store_bytes * 3 / 4) << "the limit would not hit the store alone";
  fs::remove(d / "out/cohort.h5");
  // The subjects are done (skipped by their hashes): only the store is written, and it does not fit.
  r = test::run_cli_limited("cohort register " + (d / "study") + " -o " + (d / "out") + " --no-gifti",
                            std::max(largest_other + 1, store_bytes * 3 / 4));
  EXPECT_EQ(r.exit_code, 1) << r.output;  // -1: killed by a signal (the SIGSEGV in H5D_close)
  EXPECT_EQ(lines(r.output), 1) << r.output;
  EXPECT_EQ(r.output.find("HDF5-DIAG"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("cohort.h5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out/cohort.h5"));
  EXPECT_TRUE(hidden_under(d.path).empty()) << hidden_under(d.path)[0];
}

// Item 3: two `cohort register` runs of different studies into one folder at once never mix: the second is
// refused while the first holds the folder, and the first's store holds its own subjects only.
TEST(NewCommandFaults, TwoCohortRegisterRunsIntoOneFolderDoNotMix) {
  TempDir d;
  // A must still be running when B starts: 16 subjects of 12k vertices on one thread take seconds, B is
  // refused within milliseconds (a 4 × 2k study on two threads could finish first on a quiet machine).
  small_study(d / "a", 1, 16, 12000);
  small_study(d / "b", 2, 3);
  const int pa = test::start_cli("cohort register " + (d / "a") + " -o " + (d / "r") + " --no-gifti -j 1");
  for (int i = 0; i < 1000 && !fs::exists(d / "r/subjects"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(fs::exists(d / "r/subjects")) << "the first run never started";
  const auto rb = test::run_cli("cohort register " + (d / "b") + " -o " + (d / "r") + " --no-gifti");
  const int sa = test::wait_child(pa);
  ASSERT_TRUE(WIFEXITED(sa) && WEXITSTATUS(sa) == 0);
  EXPECT_EQ(rb.exit_code, 1) << rb.output;
  EXPECT_NE(rb.output.find("another gcmap cohort run"), std::string::npos) << rb.output;
  EXPECT_EQ(lines(rb.output), 1) << rb.output;
  const CohortStore a = read_cohort_store(d / "r/cohort.h5");
  EXPECT_EQ(a.subject_ids.size(), 16u);
  EXPECT_EQ((a.status.array() == 1).count(), 16);
  // B afterwards, into the same folder: its subjects share A's ids, but A's results are not B's (hash): every
  // row is registered again and the store is B's.
  const auto rb2 = test::run_cli("cohort register " + (d / "b") + " -o " + (d / "r") + " --no-gifti --json");
  ASSERT_EQ(rb2.exit_code, 0) << rb2.output;
  EXPECT_NE(rb2.output.find("\"done\": 3"), std::string::npos) << rb2.output;
  const CohortStore b = read_cohort_store(d / "r/cohort.h5");
  EXPECT_EQ(b.subject_ids.size(), 3u);
  EXPECT_EQ((b.status.array() == 1).count(), 3);
  EXPECT_TRUE(hidden_under(d / "r").empty());
}

// Item 4: outputs never overwrite inputs: a subject list entry that leaves SUBJECTS_DIR is refused; a
// subject's input lying where the run writes is refused before any work and stays as it was; OutputSet
// refuses an input as output.
TEST(NewCommandFaults, CohortOutputsNeverReplaceInputs) {
  TempDir d;
  small_study(d / "study");
  // A SUBJECTS_DIR (no participants table) with a subject list naming a real subject outside it: its results
  // went to OUT/subjects/../../victim, outside -o.
  fs::create_directories(d / "a/sd");
  for (const std::string& n : {std::string("base"), std::string("sub-001")})
    fs::copy(d / ("study/" + n), d / ("a/sd/" + n), fs::copy_options::recursive);
  fs::copy(d / "study/sub-002", d / "victim", fs::copy_options::recursive);
  auto r = test::run_cli("cohort register " + (d / "a/sd") + " --subjects sub-001,../../victim -o " +
                         (d / "a/sd/out"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("../../victim"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "a/sd/out"));
  EXPECT_FALSE(fs::exists(d / "a/sd/victim")) << "wrote outside -o";
  // A participants table whose thickness file of sub-001 lies where the run writes that subject's thickness.
  fs::create_directories(d / "out/subjects/sub-001");
  fs::copy_file(d / "study/sub-001/surf/lh.thickness", d / "out/subjects/sub-001/thickness.shape.gii");
  const std::string before = test::read_text(d / "out/subjects/sub-001/thickness.shape.gii");
  test::write_text(d / "table.tsv",
                   "participant_id\tgroup\tthickness\n"
                   "sub-001\tcontrol\t" +
                       (d / "out/subjects/sub-001/thickness.shape.gii") +
                       "\n"
                       "sub-002\tpatient\t\n");
  r = test::run_cli("cohort register " + (d / "table.tsv") + " --subjects-dir " + (d / "study") +
                    " --template base -o " + (d / "out"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("would replace the input"), std::string::npos) << r.output;
  EXPECT_EQ(test::read_text(d / "out/subjects/sub-001/thickness.shape.gii"), before);
  EXPECT_FALSE(fs::exists(d / "out/cohort.h5"));
  // The general check: an OutputSet output that is one of the run's inputs, by another path or a hard link.
  test::write_text(d / "in.csv", "1\n");
  fs::create_hard_link(d / "in.csv", d / "link.csv");
  for (const std::string& out : {d / "in.csv", d / "./in.csv", d / "link.csv"}) {
    io::OutputSet set;
    set.protect_inputs({d / "in.csv"});
    EXPECT_NE(test::error_of([&] { (void)set.file(out); }).find("would replace the input"), std::string::npos)
        << out;
  }
  {
    io::OutputSet set;  // an input named after the output was declared
    (void)set.file(d / "in.csv");
    EXPECT_NE(test::error_of([&] { set.protect_inputs({d / "link.csv"}); }).find("would replace the input"),
              std::string::npos);
  }
  {
    io::OutputSet
        set;  // a folder output whose files would replace an input: refused at commit, nothing moved
    set.protect_inputs({d / "in.csv"});
    const std::string staged = set.folder(d.path);
    test::write_text(staged + "/in.csv", "2\n");
    test::write_text(staged + "/other.csv", "3\n");
    EXPECT_NE(test::error_of([&] { set.commit(); }).find("would replace the input"), std::string::npos);
    EXPECT_EQ(test::read_text(d / "in.csv"), "1\n");
    EXPECT_FALSE(fs::exists(d / "other.csv"));
  }
  EXPECT_TRUE(hidden_under(d.path).empty());
}

// Item 6: a FIFO as the store is refused at once (it blocked forever in H5Fis_hdf5). Run in a child with an
// alarm, so that a regression fails instead of hanging the suite.
TEST(NewCommandFaults, StoreReaderRefusesAFifo) {
  TempDir d;
  ASSERT_EQ(mkfifo((d / "store.h5").c_str(), 0600), 0);
  fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    alarm(10);
    const std::string m = test::error_of([&] { (void)read_cohort_store(d / "store.h5"); });
    _exit(m.find("store.h5") != std::string::npos && m.find("not a regular file") != std::string::npos ? 0
                                                                                                       : 1);
  }
  const int status = test::wait_child(pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << (WIFSIGNALED(status) ? "blocked until the alarm" : "wrong message");
}

// Item 7: a store whose header claims more than the memory limit is refused naming the file before
// allocating.
TEST(NewCommandFaults, StoreClaimingTooMuchIsRefusedNamingTheFile) {
  TempDir d;
  CohortStore c;
  c.template_mesh.V = Eigen::MatrixX3d::Random(3, 3);
  c.template_mesh.F = Eigen::MatrixX3i(1, 3);
  c.template_mesh.F << 0, 1, 2;
  c.template_labels.ids = Eigen::VectorXi::Zero(3);
  c.attributes = {"thickness"};
  const int S = 4000;
  for (int i = 0; i < S; ++i) c.subject_ids.push_back("s" + std::to_string(i)), c.groups.push_back("control");
  c.status = Eigen::VectorXi::Ones(S);
  c.data.assign(1, Eigen::MatrixXf::Zero(S, 3));
  write_cohort_store(d / "c.h5", c);
  EXPECT_EQ(read_cohort_store(d / "c.h5").subject_ids.size(), static_cast<size_t>(S));
  // 4000 × 3 × 1 floats = 48000 bytes: over a limit of 40000 bytes.
  setenv("GCMAP_MAX_BYTES", "40000", 1);
  const std::string m = test::error_of([&] { (void)read_cohort_store(d / "c.h5"); });
  unsetenv("GCMAP_MAX_BYTES");
  EXPECT_NE(m.find("c.h5"), std::string::npos) << m;
  EXPECT_NE(m.find("4000 subjects"), std::string::npos) << m;
  EXPECT_NE(m.find("GCMAP_MAX_BYTES"), std::string::npos) << m;
  EXPECT_GE(io::max_allocation_bytes(), 1ull << 30);  // the default: the machine's memory
}

// Item 9: a bad template, --labels or --hemi leaves no OUT (no OUT/subjects/); a bad covariate column is
// refused before any subject is registered, naming the table and the column; synth --cohort leaves nothing
// after a refusal or a SIGTERM (never a study without its participants.tsv).
TEST(NewCommandFaults, RefusedCohortRunsLeaveNothing) {
  TempDir d;
  small_study(d / "study");
  for (const std::string& bad : {"--labels nosuch", "--hemi xh", "--template nosuch"}) {
    const auto r = test::run_cli("cohort register " + (d / "study") + " " + bad + " -o " + (d / "out"));
    EXPECT_EQ(r.exit_code, 1) << bad << "\n" << r.output;
    EXPECT_FALSE(fs::exists(d / "out")) << bad << ": left the output folder";
  }
  const std::string table = test::read_text(d / "study/participants.tsv");
  auto with_extra_column = [&](const std::string& name) {
    std::string t;
    bool header = true;
    size_t from = 0;
    for (size_t nl; (nl = table.find('\n', from)) != std::string::npos; from = nl + 1) {
      const std::string line = table.substr(from, nl - from);
      if (line.empty()) continue;
      t += line + "\t" + (header ? name : "1") + "\n";
      header = false;
    }
    return t;
  };
  for (const auto& [name, needle] :
       std::vector<std::pair<std::string, std::string>>{{"age", "repeats column"},
                                                        {"", "empty name"},
                                                        {"a/b", "may not contain '/'"},
                                                        {std::string(300, 'x'), "at most 255"}}) {
    test::write_text(d / "study/bad.tsv", with_extra_column(name));
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = test::run_cli("cohort register " + (d / "study/bad.tsv") + " -o " + (d / "out"));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("bad.tsv: column"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(d / "out")) << name.substr(0, 10) << ": registered subjects (" << s << " s)";
  }
  // synth --cohort: refused options leave nothing (it left base/ and truth/effects.csv).
  auto r = test::run_cli("synth -o " + (d / "s2") + " --cohort 3 --base " + (d / "study/base/surf/lh.white") +
                         " --base-labels " + (d / "study/base/label/lh.aparc.annot") + " --flips 2");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_FALSE(fs::exists(d / "s2"));
  r = test::run_cli("synth -o " + (d / "s3") + " --cohort 3 --base " + (d / "study/base/surf/lh.white") +
                    " --base-labels " + (d / "nosuch.annot"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_FALSE(fs::exists(d / "s3"));
  // SIGTERM in the middle of a cohort: nothing, or the whole study with its participants.tsv.
  for (int delay_ms : {600}) {
    const std::string out = d / ("s4-" + std::to_string(delay_ms));
    const int pid = test::start_cli("synth -o " + out + " --vertices 3000 --cohort 10");
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    kill(pid, SIGTERM);
    const int status = test::wait_child(pid);
    // Stopped before its commit: nothing; during it (the signal is held back until the renames are done): the
    // whole study with its participants.tsv; never a study without it.
    EXPECT_TRUE(!fs::exists(out) || fs::exists(out + "/participants.tsv"))
        << delay_ms << " ms (" << (WIFSIGNALED(status) ? "stopped" : "finished") << "): a partial study";
  }
  // The signal handler removes the staging folder while synth's second writer thread may still be creating
  // folders in it; what that race leaves (its PID no longer runs) is removed by the next run writing into the
  // folder.
  r = test::run_cli("synth -o " + (d / "s5") + " --vertices 1000 --cohort 1");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(hidden_under(d.path).empty()) << hidden_under(d.path)[0];
}

// Item 11: the correspondence CSV as the docs describe it (empty cells for an unmapped row) reads like
// gcmap's own (nan), and .gcmcorr.gz is read (gzip is transparent).
TEST(NewCommandFaults, CorrespondenceCsvWithEmptyCellsAndGzippedBinary) {
  TempDir d;
  test::write_text(d / "c.csv",
                   "target_v0,target_v1,target_v2,w0,w1,w2\n0,1,2,0.2,0.3,0.5\n,,,,,\n 2 ,1,0,1,0,0\n");
  const Correspondence c = io::read_correspondence(d / "c.csv", 3);
  ASSERT_EQ(c.source_vertices, 3);
  EXPECT_TRUE(c.is_mapped(0));
  EXPECT_FALSE(c.is_mapped(1));
  EXPECT_TRUE(c.is_mapped(2));
  test::write_text(d / "partly.csv", "target_v0,target_v1,target_v2,w0,w1,w2\n0,1,,0.2,0.3,0.5\n");
  EXPECT_NE(test::error_of([&] { (void)io::read_correspondence(d / "partly.csv", 3); }).find("partly empty"),
            std::string::npos);
  io::write_correspondence(d / "c.gcmcorr.gz", c);
  const Correspondence z = io::read_correspondence(d / "c.gcmcorr.gz");
  EXPECT_EQ(z.source_vertices, 3);
  EXPECT_EQ(z.corners, c.corners);
  EXPECT_FALSE(z.is_mapped(1));
}

// Item 12: a write error of a staged output names the output, never the hidden staging path.
TEST(NewCommandFaults, StagedWriteErrorsNameTheOutput) {
  TempDir d;
  io::OutputSet set;
  const std::string staged = set.file(d / "out/big.csv");
  EXPECT_NE(staged.find(".gcmap-"), std::string::npos);
  const int rc = test::in_child_with_fsize_limit(100, [&] {
    const std::string m = test::error_of([&] { io::write_file_atomic(staged, std::string(1000, 'x')); });
    if (m.find(d / "out/big.csv") == std::string::npos) return 1;
    if (m.find(".gcmap-") != std::string::npos) return 2;
    return 0;
  });
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(io::public_name(d / ".gcmap-12-0123456789ab.tmp/out/a.png"), d / "out/a.png");
  EXPECT_EQ(io::public_name(d / ".a.png.gcmap-12-0123456789ab.tmp.png"), d / "a.png");
  EXPECT_EQ(io::public_name(d / ".gcmap-notes"), d / ".gcmap-notes");
}
