// Faults of `gcmap morph-image` and of image reading (issue 24): the outputs as one set (a file-size limit,
// two runs into one folder, SIGTERM), bounded options and sizes, and images read as they are (a truncated
// JPEG, a float TIFF, a PNG whose header claims 20000² pixels).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "gcmap/errors.hpp"
#include "gcmap/morph/image_io.hpp"
#include "gcmap/render/animation.hpp"
#include "test_support.hpp"

using namespace gcmap;
using gcmap::test::TempDir;
namespace fs = std::filesystem;

namespace {

std::string shipped(const std::string& name) {
  return std::string(GCMAP_TEST_DATA) + "/morph/" + name;
}

int lines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

std::vector<std::string> frames_in(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename().string().rfind("frame_", 0) == 0) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

bool no_hidden(const std::string& dir) {
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().filename().string().find(".gcmap-") != std::string::npos) return false;
  return true;
}

RgbImage gradient(int w, int h) {
  RgbImage im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = im.at(x, y);
      p[0] = static_cast<std::uint8_t>(x * 255 / (w - 1)),
      p[1] = static_cast<std::uint8_t>(y * 255 / (h - 1)), p[2] = 90;
    }
  return im;
}

}  // namespace

// Item 5: morph-image goes through the OutputSet: under a file-size limit that only morph.gif exceeds it
// leaves nothing (it left every frame after exit 1), and the message names morph.gif, not the staging path.
TEST(MorphImageFaults, AFailedWriteLeavesNoFrame) {
  GCMAP_DATA_OR_SKIP(root);
  TempDir d;
  const std::string args = "morph-image " + root + "/images/astronaut.png " + root +
                           "/images/chelsea.png --landmarks-a " + shipped("astronaut.csv") +
                           " --landmarks-b " + shipped("chelsea.csv") + " --frames 4 -q -o ";
  auto r = test::run_cli(args + (d / "ref"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  long long largest = 0, gif = static_cast<long long>(fs::file_size(d / "ref/morph.gif"));
  for (const auto& e : fs::directory_iterator(d / "ref"))
    if (e.path().filename() != "morph.gif")
      largest = std::max<long long>(largest, static_cast<long long>(e.file_size()));
  ASSERT_LT(largest, gif);
  r = test::run_cli_limited(args + (d / "out"), largest + 1);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(lines(r.output), 1) << r.output;
  EXPECT_NE(r.output.find(d / "out/morph.gif"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find(".gcmap-"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out")) << frames_in(d / "out").size() << " frames left";
  EXPECT_TRUE(no_hidden(d.path));
}

// Item 5: two runs into one folder never mix their frames: after a run of 3 frames the folder holds 3 (a run
// of 6 before it left 6), also when both run at once; a SIGTERM leaves nothing or a whole set.
TEST(MorphImageFaults, RunsIntoOneFolderNeverMixFrames) {
  GCMAP_DATA_OR_SKIP(root);
  TempDir d;
  const std::string args = "morph-image " + root + "/images/astronaut.png " + root +
                           "/images/chelsea.png --landmarks-a " + shipped("astronaut.csv") +
                           " --landmarks-b " + shipped("chelsea.csv") + " -q -o " + (d / "out");
  ASSERT_EQ(test::run_cli(args + " --frames 6").exit_code, 0);
  ASSERT_EQ(frames_in(d / "out").size(), 6u);
  ASSERT_EQ(test::run_cli(args + " --frames 3").exit_code, 0);
  EXPECT_EQ(frames_in(d / "out"),
            (std::vector<std::string>{"frame_000.png", "frame_001.png", "frame_002.png"}));
  const int p1 = test::start_cli(args + " --frames 7"), p2 = test::start_cli(args + " --frames 4");
  const int s1 = test::wait_child(p1), s2 = test::wait_child(p2);
  ASSERT_TRUE(WIFEXITED(s1) && WEXITSTATUS(s1) == 0 && WIFEXITED(s2) && WEXITSTATUS(s2) == 0);
  const size_t n = frames_in(d / "out").size();
  EXPECT_TRUE(n == 7 || n == 4) << n;
  const auto rep = nlohmann::json::parse(test::read_text(d / "out/report.json"));
  EXPECT_EQ(rep["frames"].size(), n) << "report.json of one run, frames of the other";
  for (int delay_ms : {1500}) {
    const std::string out = d / ("k" + std::to_string(delay_ms));
    const int pid = test::start_cli("morph-image " + root + "/images/astronaut.png " + root +
                                    "/images/chelsea.png --landmarks-a " + shipped("astronaut.csv") +
                                    " --landmarks-b " + shipped("chelsea.csv") + " -q --frames 12 -o " + out);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    kill(pid, SIGTERM);
    const int status = test::wait_child(pid);
    const size_t k = frames_in(out).size();
    EXPECT_TRUE(k == 0 || (k == 12 && WIFEXITED(status))) << delay_ms << " ms: " << k << " frames";
  }
  EXPECT_TRUE(no_hidden(d.path));
}

// Items 6, 8 and 12: options out of range are refused before any work, in one line naming the option; the
// mesh size is estimated before meshing; with 100 border points per side none lies outside the image (one was
// rounded past it).
TEST(MorphImageFaults, OptionsAreBoundedAndCheckedFirst) {
  GCMAP_DATA_OR_SKIP(root);
  TempDir d;
  const std::string args = "morph-image " + root + "/images/astronaut.png " + root +
                           "/images/chelsea.png --landmarks-a " + shipped("astronaut.csv") +
                           " --landmarks-b " + shipped("chelsea.csv") + " -q -o " + (d / "out");
  for (const auto& [opt, needle] : std::vector<std::pair<std::string, std::string>>{
           {"--gif-delay 70000", "--gif-delay"},
           {"--gif-delay -1", "--gif-delay"},
           {"--max-edge 0.3", "--max-edge"},
           {"--max-edge inf", "--max-edge"},
           {"--boundary-tolerance nan", "--boundary-tolerance"},
           {"--boundary-tolerance -1", "--boundary-tolerance"}}) {
    const auto r = test::run_cli(args + " " + opt);
    EXPECT_NE(r.exit_code, 0) << opt << "\n" << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << opt << "\n" << r.output;
    EXPECT_FALSE(fs::exists(d / "out")) << opt;
  }
  // The estimate, with its way out: a larger limit lets a finer mesh through the check (then refused by size
  // only when it would really be large).
  const auto r = test::run_cli(args + " --max-edge 0.3");
  EXPECT_NE(r.output.find("--max-mesh-vertices"), std::string::npos) << r.output;
  // 100 border points per side: no border point lies outside the image any more (main: "graph point 124 lies
  // outside the image"). The pair may still be refused for its graphs (issue 22, item 4), then naming both
  // files.
  const auto bp = test::run_cli(args + " --border-points 100 --frames 2");
  EXPECT_EQ(bp.output.find("lies outside the image"), std::string::npos) << bp.output;
  if (bp.exit_code != 0) EXPECT_NE(bp.output.find("chelsea.png"), std::string::npos) << bp.output;
}

// Item 8: a truncated JPEG is refused naming the file (it was shown with a flat grey bottom third); the whole
// file reads.
TEST(ImageFaults, TruncatedJpegIsRefused) {
  TempDir d;
  const std::string jpeg = morph::encode_jpeg(gradient(120, 90), 90);
  test::write_text(d / "whole.jpg", jpeg);
  test::write_text(d / "cut.jpg", jpeg.substr(0, jpeg.size() * 2 / 3));
  EXPECT_EQ(morph::read_image(d / "whole.jpg").width, 120);
  const std::string m = test::error_of([&] { (void)morph::read_image(d / "cut.jpg"); });
  EXPECT_NE(m.find("cut.jpg"), std::string::npos) << m;
  EXPECT_NE(m.find("truncated"), std::string::npos) << m;
  // Bytes after the end-of-image marker (some cameras pad) are allowed.
  test::write_text(d / "padded.jpg", jpeg + std::string(100, '\0'));
  EXPECT_EQ(morph::read_image(d / "padded.jpg").height, 90);
}

// Item 8: a 32-bit float TIFF with values in [0, 1] is scaled to 0..255 (it became black).
TEST(ImageFaults, FloatTiffInTheUnitRangeIsRead) {
  TempDir d;
  const int w = 4, h = 4;
  std::string t = std::string("II*\0", 4);
  auto u16 = [&](int v) { t += char(v & 0xff), t += char((v >> 8) & 0xff); };
  auto u32 = [&](long v) { u16(int(v & 0xffff)), u16(int((v >> 16) & 0xffff)); };
  u32(8);
  const int entries = 10;
  const long data_at = 8 + 2 + entries * 12 + 4;
  u16(entries);
  auto entry = [&](int tag, int type, long value) {
    u16(tag), u16(type), u32(1);
    if (type == 3)
      u16(int(value)), u16(0);
    else
      u32(value);
  };
  entry(256, 3, w), entry(257, 3, h), entry(258, 3, 32), entry(259, 3, 1), entry(262, 3, 1);
  entry(273, 4, data_at), entry(277, 3, 1), entry(278, 3, h), entry(279, 4, w * h * 4), entry(339, 3, 3);
  u32(0);
  ASSERT_EQ(static_cast<long>(t.size()), data_at);
  for (int i = 0; i < w * h; ++i) {
    const float v = i / float(w * h - 1);
    char b[4];
    std::memcpy(b, &v, 4);
    t.append(b, 4);
  }
  test::write_text(d / "f.tif", t);
  const RgbImage im = morph::read_image(d / "f.tif");
  ASSERT_EQ(im.width, w);
  EXPECT_EQ(im.at(0, 0)[0], 0);
  EXPECT_EQ(im.at(w - 1, h - 1)[0], 255);
  EXPECT_NEAR(im.at(3, 1)[1], 7 * 255.0 / 15, 1.0);
}

// Item 7: a PNG whose header claims 20000² pixels is refused at once naming the file and the limit (a 390 KB
// file grew the process to 3.6 GB); the limit is documented and overridable.
TEST(ImageFaults, PixelCountsAreCheckedInTheHeaderFirst) {
  TempDir d;
  std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + std::string("\0\0\0\x0dIHDR", 8);
  auto be32 = [&](std::uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) png += char((v >> s) & 0xff);
  };
  be32(20000), be32(20000);
  png += std::string("\x08\x02\0\0\0", 5) + std::string(4, '\0');  // 8-bit RGB; CRC not checked first
  test::write_text(d / "huge.png", png);
  const std::string m = test::error_of([&] { (void)morph::read_image(d / "huge.png"); });
  EXPECT_NE(m.find("huge.png"), std::string::npos) << m;
  EXPECT_NE(m.find("20000×20000"), std::string::npos) << m;
  EXPECT_NE(m.find("GCMAP_MAX_PIXELS"), std::string::npos) << m;
  const std::vector<std::uint8_t> small = encode_png(gradient(8, 8));
  test::write_text(d / "small.png", std::string(small.begin(), small.end()));
  EXPECT_EQ(morph::read_image(d / "small.png").width, 8);
  setenv("GCMAP_MAX_PIXELS", "50", 1);
  const std::string m2 = test::error_of([&] { (void)morph::read_image(d / "small.png"); });
  unsetenv("GCMAP_MAX_PIXELS");
  EXPECT_NE(m2.find("8×8"), std::string::npos) << m2;
}
