// A corpus of malformed files: each must give one clear IoError/InvalidInputError/TopologyError naming the
// file.
#include <gtest/gtest.h>

#include <limits>

#include "gcmap/errors.hpp"
#include "gcmap/io/cursor.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/mesh/validate.hpp"
#include "test_support.hpp"

using namespace gcmap;
using gcmap::test::TempDir;

namespace {

Mesh tri_mesh() {
  Mesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  m.F.resize(4, 3);
  m.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return m;
}

using gcmap::test::error_of;

#define EXPECT_ERROR_MENTIONS(call, file, word)                                                  \
  do {                                                                                           \
    const std::string msg_ = error_of([&] { (void)(call); });                                    \
    EXPECT_FALSE(msg_.empty()) << "no error from " #call;                                        \
    EXPECT_NE(msg_.find(file), std::string::npos) << "message lacks the file: " << msg_;         \
    EXPECT_NE(msg_.find(word), std::string::npos) << "message lacks '" << word << "': " << msg_; \
    EXPECT_EQ(msg_.find('\n'), std::string::npos) << "message is not one line: " << msg_;        \
  } while (0)

}  // namespace

TEST(BadInput, TruncatedFiles) {
  TempDir d;
  const std::string surf = io::serialize_freesurfer_surface(tri_mesh());
  for (size_t cut : {size_t(2), size_t(20), surf.size() - 30, surf.size() - 1}) {
    test::write_text(d / "lh.cut", surf.substr(0, cut));
    EXPECT_THROW(io::read_surface(d / "lh.cut"), IoError) << cut;
  }
  test::write_text(d / "lh.cut", surf.substr(0, surf.size() - 5));
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "lh.cut"), "lh.cut", "truncated");
  Labels l;
  l.ids = Eigen::VectorXi::Zero(4);
  l.table.entries = {{0, "a", 1, 2, 3, 255}};
  const std::string annot = io::serialize_freesurfer_annot(l, "x");
  test::write_text(d / "t.annot", annot.substr(0, annot.size() - 7));
  EXPECT_ERROR_MENTIONS(io::read_labels(d / "t.annot"), "t.annot", "truncated");
  const std::string curv = io::serialize_freesurfer_curv(Eigen::VectorXd::Ones(10));
  test::write_text(d / "lh.curv", curv.substr(0, curv.size() - 3));
  EXPECT_THROW(io::read_values(d / "lh.curv"), IoError);
  io::SurfaceFile s{tri_mesh(), {}, {}, {}};
  const std::string ply = io::serialize_ply(s, true);
  test::write_text(d / "t.ply", ply.substr(0, ply.size() - 4));
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "t.ply"), "t.ply", "truncated");
  test::write_text(d / "t.gii", "<?xml version=\"1.0\"?><GIFTI><DataArray");
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "t.gii"), "t.gii", "GIfTI");
  // Regression (found by fuzzing): a Data element cut into the next DataArray crashed gifticlib's streaming
  // parser.
  io::write_surface(d / "ok.surf.gii", tri_mesh());
  std::string gii = test::read_text(d / "ok.surf.gii");
  const size_t cut_at = gii.find("</Data>");
  ASSERT_NE(cut_at, std::string::npos);
  gii = gii.substr(0, cut_at - 4) + gii.substr(gii.find("<DataArray", cut_at) + 2);
  test::write_text(d / "spliced.gii", gii);
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "spliced.gii"), "spliced.gii", "malformed XML");
  // Regression (found by fuzzing): text after a label's CDATA crashed gifticlib; compressed data shorter than
  // its dimensions must be refused before use.
  Labels gl;
  gl.ids = Eigen::VectorXi::Zero(4);
  gl.table.entries = {{0, "unknown", 1, 2, 3, 255}};
  io::write_labels(d / "l.label.gii", gl);
  std::string lg = test::read_text(d / "l.label.gii");
  const size_t cdata_end = lg.find("]]></Label>");
  ASSERT_NE(cdata_end, std::string::npos);
  lg.insert(cdata_end + 3, "MD");
  test::write_text(d / "mixed.label.gii", lg);
  const Labels mixed = io::read_labels(d / "mixed.label.gii");
  EXPECT_EQ(mixed.table.entries[0].name, "unknownMD");
  std::string shortdata = test::read_text(d / "l.label.gii");
  shortdata.replace(shortdata.find("Dim0=\"4\""), 8, "Dim0=\"40\"");
  test::write_text(d / "short.label.gii", shortdata);
  EXPECT_ERROR_MENTIONS(io::read_labels(d / "short.label.gii"), "short.label.gii", "dimensions");
  test::write_text(d / "t.obj.gz", std::string("\x1f\x8b\x08\x00garbage", 12));
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "t.obj.gz"), "t.obj.gz", "gzip");
}

TEST(BadInput, WrongMagicAndUnknownFormat) {
  TempDir d;
  std::string surf = io::serialize_freesurfer_surface(tri_mesh());
  surf[2] = 'x';
  test::write_text(d / "lh.bad", surf);
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "lh.bad"), "lh.bad", "unknown file format");
  test::write_text(d / "m.xyz", "1 2 3\n");
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "m.xyz"), "m.xyz", "unknown file format");
  test::write_text(d / "m.off", "OFX\n3 1 0\n");
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "m.off"), "m.off", "not an OFF");
  test::write_text(d / "m.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n");
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "m.ply"), "m.ply", "unknown format");
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "nothing.obj"), "nothing.obj", "no such file");
  // A curv file is not a surface.
  test::write_text(d / "lh.thickness", io::serialize_freesurfer_curv(Eigen::VectorXd::Ones(4)));
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "lh.thickness"), "lh.thickness", "not a surface");
}

TEST(BadInput, HeaderCountsLargerThanTheFile) {
  TempDir d;
  std::string surf = io::serialize_freesurfer_surface(tri_mesh());
  const size_t counts = surf.find("\n\n") + 2;
  surf[counts] = 0x40;  // vertex count ≈ 1e9
  test::write_text(d / "lh.huge", surf);
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "lh.huge"), "lh.huge", "header says");
  std::string annot;
  io::put_be_i32(annot, 0x7fffffff);
  test::write_text(d / "h.annot", annot);
  EXPECT_ERROR_MENTIONS(io::read_labels(d / "h.annot"), "h.annot", "header says");
  test::write_text(d / "h.off", "OFF\n2000000000 1 0\n0 0 0\n");
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "h.off"), "h.off", "exceed");
  test::write_text(d / "h.ply",
                   "ply\nformat ascii 1.0\nelement vertex 99999999999\nproperty float x\nproperty float y\n"
                   "property float z\nend_header\n0 0 0\n");
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "h.ply"), "h.ply", "more than the file holds");
  test::write_text(d / "h.label", "#!ascii\n100000000\n1 0 0 0 0\n");
  EXPECT_ERROR_MENTIONS(io::read_freesurfer_label(d / "h.label"), "h.label", "more than the file can hold");
}

TEST(BadInput, IndicesOutOfRange) {
  TempDir d;
  test::write_text(d / "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "m.obj"), "m.obj", "out of range");
  test::write_text(d / "m.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "m.off"), "m.off", "face 0");
  test::write_text(d / "m.ply",
                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                   "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                   "0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n");
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "m.ply"), "m.ply", "face 0");
  // Regression (found by fuzzing): a huge float index must not overflow while the error is formatted.
  test::write_text(d / "big.ply",
                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                   "property float z\nelement face 1\nproperty list uchar float vertex_indices\nend_header\n"
                   "0 0 0\n1 0 0\n0 1 0\n3 0 1 3e26\n");
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "big.ply"), "big.ply", "3e+26");
  Mesh m = tri_mesh();
  m.F(3, 2) = 4;
  test::write_text(d / "lh.idx", io::serialize_freesurfer_surface(m));
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "lh.idx"), "lh.idx", "face 3");
}

TEST(BadInput, NaNCoordinatesAreRejectedByValidation) {
  TempDir d;
  test::write_text(d / "m.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n");
  // Refused on reading, naming the file (issue 15, item 11: the message named no file).
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "m.obj"), "m.obj: vertex 1", "non-finite");
  Mesh m = tri_mesh();
  m.V(1, 1) = std::numeric_limits<double>::quiet_NaN();
  const std::string msg = error_of([&] { validate_and_repair(m); });
  EXPECT_NE(msg.find("vertex 1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("non-finite"), std::string::npos) << msg;
}

TEST(BadInput, LabelCountDiffersFromVertexCount) {
  TempDir d;
  Labels l;
  l.ids = Eigen::VectorXi::Zero(7);
  l.table.entries = {{0, "a", 1, 2, 3, 255}};
  io::write_labels(d / "l.annot", l);
  EXPECT_ERROR_MENTIONS(io::read_labels(d / "l.annot", 4), "l.annot", "7 labels");
}

TEST(BadInput, EmptyNonManifoldAndSeveralComponents) {
  TempDir d;
  test::write_text(d / "e.obj", "v 0 0 0\nv 1 0 0\n");
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "e.obj"), "e.obj", "no faces");
  test::write_text(d / "e.obj", "# nothing\n");
  EXPECT_ERROR_MENTIONS(io::read_surface(d / "e.obj"), "e.obj", "no vertices");
  test::write_text(d / "nm.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n");
  Mesh nm = io::read_surface(d / "nm.obj").mesh;
  EXPECT_THROW(validate_and_repair(nm), TopologyError);
  test::write_text(d / "two.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\nv 6 5 5\nv 5 6 5\nf 1 2 3\nf 4 5 6\n");
  Mesh two = io::read_surface(d / "two.obj").mesh;
  const auto r = validate_and_repair(two);
  ASSERT_FALSE(r.findings.empty());
  EXPECT_EQ(r.findings[0].kind, "components");
  ValidateOptions strict;
  strict.keep_largest_component = false;
  Mesh two2 = io::read_surface(d / "two.obj").mesh;
  EXPECT_THROW(validate_and_repair(two2, strict), TopologyError);
}
