// Write-then-read round trips of every format, exact.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "gcmap/errors.hpp"
#include "gcmap/io/gifti.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/util/text_encoding.hpp"
#include "test_support.hpp"

using namespace gcmap;
using gcmap::test::TempDir;

namespace {

// Coordinates exactly representable in float32, so single-precision formats round-trip exactly too.
Mesh sample_mesh() {
  Mesh m;
  m.V.resize(5, 3);
  m.V << 0.5, -1.25, 3.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.125, 0.0, -1.0, 2.75;
  m.F.resize(4, 3);
  m.F << 0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1;
  return m;
}

Labels sample_labels() {
  Labels l;
  l.ids.resize(5);
  l.ids << 0, 1, 1, 7, -1;
  l.table.entries = {
      {0, "unknown", 25, 5, 25, 255}, {1, "precentral", 60, 20, 220, 255}, {7, "insula", 255, 192, 32, 200}};
  return l;
}

void expect_same_mesh(const Mesh& a, const Mesh& b) {
  ASSERT_EQ(a.V.rows(), b.V.rows());
  ASSERT_EQ(a.F.rows(), b.F.rows());
  EXPECT_TRUE(a.V == b.V);
  EXPECT_TRUE(a.F == b.F);
}

}  // namespace

TEST(Formats, FreeSurferSurfaceRoundTrip) {
  TempDir d;
  io::write_surface(d / "lh.white", sample_mesh());
  EXPECT_EQ(io::detect_format(d / "lh.white"), io::Format::FreeSurferSurface);
  expect_same_mesh(io::read_surface(d / "lh.white").mesh, sample_mesh());
}

TEST(Formats, GzipIsTransparent) {
  TempDir d;
  io::write_surface(d / "lh.white.gz", sample_mesh());
  const std::string raw = test::read_text(d / "lh.white.gz");
  ASSERT_GE(raw.size(), 2u);
  EXPECT_EQ(static_cast<unsigned char>(raw[0]), 0x1f);
  expect_same_mesh(io::read_surface(d / "lh.white.gz").mesh, sample_mesh());
  io::write_surface(d / "m.obj.gz", sample_mesh());
  expect_same_mesh(io::read_surface(d / "m.obj.gz").mesh, sample_mesh());
}

TEST(Formats, CurvRoundTrip) {
  TempDir d;
  Eigen::VectorXd v(5);
  v << 2.5, 0.0, -1.75, 3.125, 1e-3f;
  v[4] = static_cast<float>(v[4]);
  io::write_values(d / "lh.thickness", v);
  EXPECT_EQ(io::detect_format(d / "lh.thickness"), io::Format::FreeSurferCurv);
  EXPECT_TRUE(io::read_values(d / "lh.thickness", 5) == v);
  io::write_values(d / "t.csv", v);
  EXPECT_TRUE(io::read_values(d / "t.csv") == v);
  io::write_values(d / "t.shape.gii", v);
  EXPECT_TRUE(io::read_values(d / "t.shape.gii", 5) == v);
}

TEST(Formats, AnnotRoundTrip) {
  TempDir d;
  const Labels l = sample_labels();
  io::write_labels(d / "lh.test.annot", l);
  const Labels r = io::read_labels(d / "lh.test.annot", 5);
  EXPECT_TRUE(r.ids == l.ids);
  ASSERT_EQ(r.table.entries.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.table.entries[i].id, l.table.entries[i].id);
    EXPECT_EQ(r.table.entries[i].name, l.table.entries[i].name);
    EXPECT_EQ(r.table.entries[i].r, l.table.entries[i].r);
    EXPECT_EQ(r.table.entries[i].b, l.table.entries[i].b);
    EXPECT_EQ(r.table.entries[i].a, l.table.entries[i].a);
  }
}

TEST(Formats, AnnotMakesRepeatedColoursUnique) {
  TempDir d;
  Labels l = sample_labels();
  l.table.entries[2].r = 60, l.table.entries[2].g = 20, l.table.entries[2].b = 220;  // same as id 1
  io::write_labels(d / "x.annot", l);
  const Labels r = io::read_labels(d / "x.annot");
  EXPECT_TRUE(r.ids == l.ids);  // still distinguishable
}

TEST(Formats, GiftiRoundTrip) {
  TempDir d;
  io::write_surface(d / "s.surf.gii", sample_mesh());
  expect_same_mesh(io::read_surface(d / "s.surf.gii").mesh, sample_mesh());
  const Labels l = sample_labels();
  io::write_labels(d / "s.label.gii", l);
  const Labels r = io::read_labels(d / "s.label.gii", 5);
  EXPECT_TRUE(r.ids == l.ids);
  ASSERT_EQ(r.table.entries.size(), 3u);
  EXPECT_EQ(r.table.entries[1].name, "precentral");
  EXPECT_EQ(r.table.entries[2].g, 192);
}

TEST(Formats, Base64AndHuffmanCodedShapeValues) {
  // RFC 4648 test vectors: every padding case.
  EXPECT_EQ(util::base64_encode(""), "");
  EXPECT_EQ(util::base64_encode("f"), "Zg==");
  EXPECT_EQ(util::base64_encode("fo"), "Zm8=");
  EXPECT_EQ(util::base64_encode("foo"), "Zm9v");
  EXPECT_EQ(util::base64_encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(util::base64_encode("fooba"), "Zm9vYmE=");
  // Per-vertex values (written Huffman-only) read back exactly, for sizes of every residue mod 3 bytes.
  TempDir d;
  for (int n : {1, 2, 3, 1000, 1001}) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = std::sin(0.37 * i) * 3.5 + (i % 7 == 0 ? 1e-3 : 0.0);
    io::write_values(d / "v.shape.gii", v, "x");
    const Eigen::VectorXd r = io::read_values(d / "v.shape.gii", n);
    ASSERT_EQ(r.size(), n);
    for (int i = 0; i < n; ++i) EXPECT_EQ(r[i], static_cast<double>(static_cast<float>(v[i])));
  }
}

TEST(Formats, ObjRoundTripWithTextureAndColour) {
  TempDir d;
  io::SurfaceFile s{sample_mesh(), {}, {}, {}};
  s.uv.resize(5, 2);
  s.uv << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0;
  s.colors.resize(5, 4);
  for (int v = 0; v < 5; ++v) s.colors.row(v) << 10 * v, 20 * v, 255 - v, 255;
  io::write_surface(d / "m.obj", s);
  const io::SurfaceFile r = io::read_surface(d / "m.obj");
  expect_same_mesh(r.mesh, s.mesh);
  EXPECT_TRUE(r.uv == s.uv);
  EXPECT_TRUE(r.colors == s.colors);
}

TEST(Formats, PlyRoundTripBinaryAndAscii) {
  TempDir d;
  io::SurfaceFile s{sample_mesh(), {}, {}, {}};
  s.mesh.V(2, 1) = 0.1;  // not float-representable: PLY stores doubles
  s.colors.resize(5, 4);
  for (int v = 0; v < 5; ++v) s.colors.row(v) << 1, 2, 3, 4 * v;
  s.labels.resize(5);
  s.labels << 3, -1, 7, 7, 2000000;
  for (bool binary : {true, false}) {
    io::SurfaceWriteOptions o;
    o.ply_binary = binary;
    io::write_surface(d / "m.ply", s, o);
    const io::SurfaceFile r = io::read_surface(d / "m.ply");
    expect_same_mesh(r.mesh, s.mesh);
    EXPECT_TRUE(r.colors == s.colors);
    EXPECT_TRUE(r.labels == s.labels);
    EXPECT_TRUE(io::read_labels(d / "m.ply", 5).ids == s.labels);
  }
}

TEST(Formats, OffRoundTrip) {
  TempDir d;
  Mesh m = sample_mesh();
  m.V(1, 2) = 1.0 / 3.0;
  io::write_surface(d / "m.off", m);
  expect_same_mesh(io::read_surface(d / "m.off").mesh, m);
}

TEST(Formats, LabelsCsvRoundTrip) {
  TempDir d;
  io::write_labels(d / "l.csv", sample_labels());
  EXPECT_TRUE(io::read_labels(d / "l.csv", 5).ids == sample_labels().ids);
}

TEST(Formats, VtkHasPointData) {
  TempDir d;
  io::SurfaceWriteOptions o;
  Eigen::VectorXd t(5);
  t << 1, 2, 3, 4, 5;
  o.point_data = {{"thickness", t}};
  io::SurfaceFile s{sample_mesh(), {}, {}, sample_labels().ids};
  io::write_surface(d / "m.vtk", s, o);
  const std::string text = test::read_text(d / "m.vtk");
  EXPECT_NE(text.find("POINTS 5 double"), std::string::npos);
  EXPECT_NE(text.find("POLYGONS 4 16"), std::string::npos);
  EXPECT_NE(text.find("SCALARS label double 1"), std::string::npos);
  EXPECT_NE(text.find("SCALARS thickness double 1"), std::string::npos);
}

TEST(Formats, ObjPolygonsAndRelativeIndices) {
  TempDir d;
  test::write_text(d / "q.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4 -3 -2 -1\n");
  const io::SurfaceFile s = io::read_surface(d / "q.obj");
  ASSERT_EQ(s.mesh.num_faces(), 2);
  EXPECT_EQ(s.mesh.F.row(1), Eigen::RowVector3i(0, 2, 3));
}

TEST(Formats, AtomicWriteLeavesNothingOnFailure) {
  // The write fails after its temporary exists and has received data: a child process under a 200-byte
  // file-size limit (EFBIG, as on a full disk) replaces an existing output. The old file must stay as it was
  // and no temporary may be left next to it.
  TempDir d;
  io::write_surface(d / "ok.ply", sample_mesh());
  const std::string before = test::read_text(d / "ok.ply");
  Mesh big = test::planar_grid(20);  // ~440 vertices: far more than 200 bytes in any format
  const int rc = test::in_child_with_fsize_limit(200, [&] {
    try {
      io::write_surface(d / "ok.ply", big);
    } catch (const IoError& e) {
      // "File too large": the failure came from writing the temporary, not from opening it.
      return std::string(e.what()).find("File too large") != std::string::npos ? 0 : 2;
    }
    return 1;
  });
  EXPECT_EQ(rc, 0) << "1: no error, 2: not a write error";
  const auto entries = d.entries();
  ASSERT_EQ(entries.size(), 1u) << "temporary left behind: "
                                << (entries.size() > 1 ? entries[1] : entries[0]);
  EXPECT_EQ(entries[0], "ok.ply");
  EXPECT_EQ(test::read_text(d / "ok.ply"), before);
  // A target folder that does not exist is an IoError too, before any temporary.
  EXPECT_THROW(io::write_surface(d / "missing-folder/lh.white", sample_mesh()), IoError);
  EXPECT_EQ(d.entries().size(), 1u);
}

TEST(Formats, OutputFormatFromName) {
  EXPECT_EQ(io::output_format("/x/lh.white"), io::Format::FreeSurferSurface);
  EXPECT_EQ(io::output_format("a.surf.gii"), io::Format::Gifti);
  EXPECT_EQ(io::output_format("a.PLY"), io::Format::Ply);
  EXPECT_THROW(io::output_format("a.xyz"), IoError);
}
