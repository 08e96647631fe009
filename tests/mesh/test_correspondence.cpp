// Correspondence: invariants, transfer against hand-computed values, and its file formats (round trips and
// every kind of damage the fault probe tried on the old CSV: scaled, negative and NaN weights, fractional or
// huge indices, wrong headers, missing rows, data longer than the target).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "gcmap/errors.hpp"
#include "gcmap/io/correspondence.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/mesh/correspondence.hpp"
#include "test_support.hpp"

using namespace gcmap;
using gcmap::test::run_cli;
using gcmap::test::TempDir;

namespace {

// Three source vertices onto a target of 4 vertices / 2 faces: a corner, an edge midpoint, unmapped.
Correspondence small() {
  Correspondence c = Correspondence::unmapped(3, 4, 2);
  c.target_face << 0, 1, -1;
  c.corners.row(0) << 0, 1, 2;
  c.weights.row(0) << 1, 0, 0;
  c.corners.row(1) << 1, 3, 2;
  c.weights.row(1) << 0.25, 0.25, 0.5;
  return c;
}

}  // namespace

TEST(Correspondence, TransferValuesAndLabelsByHand) {
  const Correspondence c = small();
  c.validate("small");
  EXPECT_EQ(c.mapped_count(), 2);
  Eigen::MatrixXd x(4, 2);
  x << 1, 10, 2, 20, 3, 30, 4, 40;
  const Eigen::MatrixXd y = c.transfer_values(x);
  ASSERT_EQ(y.rows(), 3);
  EXPECT_DOUBLE_EQ(y(0, 0), 1);
  EXPECT_DOUBLE_EQ(y(0, 1), 10);
  EXPECT_DOUBLE_EQ(y(1, 0), 0.25 * 2 + 0.25 * 4 + 0.5 * 3);
  EXPECT_DOUBLE_EQ(y(1, 1), 0.25 * 20 + 0.25 * 40 + 0.5 * 30);
  EXPECT_TRUE(std::isnan(y(2, 0)));
  Eigen::VectorXi l(4);
  l << 7, 8, 9, 5;
  const Eigen::VectorXi m = c.transfer_labels(l, -1);
  EXPECT_EQ(m[0], 7);
  EXPECT_EQ(m[1], 9);  // dominant corner, never an average
  EXPECT_EQ(m[2], -1);
  EXPECT_THROW(c.transfer_values(Eigen::MatrixXd::Zero(5, 1)), InvalidInputError);
  EXPECT_THROW(c.transfer_labels(Eigen::VectorXi::Zero(3)), InvalidInputError);
}

TEST(Correspondence, SetFillsCornersFromTheTargetFacesAndDominantCornerFollowsTheWeights) {
  Eigen::MatrixX3i F(2, 3);
  F << 0, 1, 2, 2, 1, 3;
  Correspondence c = Correspondence::unmapped(2, 4, 2, IndexSpace::Prepared);
  EXPECT_EQ(c.space, IndexSpace::Prepared);
  EXPECT_EQ(c.dominant_corner(0), -1);  // unmapped
  c.set(0, 1, F, Eigen::Vector3d(0.2, 0.7, 0.1));
  EXPECT_EQ(c.target_face[0], 1);
  EXPECT_EQ(c.corners.row(0), Eigen::RowVector3i(2, 1, 3));
  EXPECT_EQ(c.dominant_corner(0), 1);  // the corner of weight 0.7: target vertex 1
  c.set(1, 0, F, Eigen::Vector3d(0.1, 0.3, 0.6));
  EXPECT_EQ(c.dominant_corner(1), 2);
  c.validate("set");
  EXPECT_EQ(c.mapped_count(), 2);
}

TEST(Correspondence, ValidateNamesTheRow) {
  auto expect_bad = [](Correspondence c, const char* needle) {
    try {
      c.validate("x.gcmcorr");
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const InvalidInputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("row 1"), std::string::npos) << e.what();
    }
  };
  Correspondence c = small();
  c.weights.row(1) *= 5;
  expect_bad(c, "outside [0, 1]");
  c = small();
  c.weights.row(1) << 0.5, 0.5, 0.5;
  expect_bad(c, "summing");
  c = small();
  c.weights.row(1) << -0.5, 1, 0.5;
  expect_bad(c, "outside [0, 1]");
  c = small();
  c.weights(1, 2) = std::nan("");
  expect_bad(c, "non-finite");
  c = small();
  c.corners(1, 1) = 4;
  expect_bad(c, "target vertex 4");
  c = small();
  c.corners(1, 1) = 1;
  expect_bad(c, "repeats");
  c = small();
  c.target_face[1] = 2;
  expect_bad(c, "target face 2");
}

TEST(Correspondence, BinaryAndCsvRoundTrip) {
  TempDir d;
  const Correspondence c = small();
  io::write_correspondence(d / "c.gcmcorr", c);
  io::write_correspondence(d / "c.csv", c);
  const Correspondence b = io::read_correspondence(d / "c.gcmcorr");
  EXPECT_EQ(b.source_vertices, 3);
  EXPECT_EQ(b.target_vertices, 4);
  EXPECT_EQ(b.target_faces, 2);
  EXPECT_EQ(b.corners, c.corners);
  EXPECT_EQ(b.target_face, c.target_face);
  EXPECT_EQ(b.weights, c.weights);  // bit-exact
  const Correspondence t = io::read_correspondence(d / "c.csv", 4);
  EXPECT_EQ(t.corners, c.corners);
  EXPECT_EQ(t.weights, c.weights);                              // shortest round-trip decimal text
  EXPECT_THROW(io::read_correspondence(d / "c.csv"), IoError);  // a CSV needs the target's vertex count
  EXPECT_TRUE(io::is_correspondence_file(d / "c.gcmcorr"));
  EXPECT_FALSE(io::is_correspondence_file(d / "c.csv"));
}

TEST(Correspondence, DamagedBinaryFilesAreRefused) {
  const std::string good = io::serialize_correspondence(small());
  auto refuse = [](std::string bytes, const char* needle) {
    try {
      io::parse_correspondence(bytes, "bad.gcmcorr");
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.gcmcorr"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  refuse(good.substr(0, good.size() - 40), "bytes of rows");  // half the rows / truncated
  refuse(good + std::string(40, '\0'), "bytes of rows");      // trailing rows
  refuse("GCMCORR", "magic");
  std::string v = good;
  v[8] = 2;
  refuse(v, "version 2");
  std::string huge = good;
  const std::int64_t n = std::int64_t(1) << 40;
  std::memcpy(huge.data() + 16, &n, 8);  // the format is little-endian, as this host
  refuse(huge, "implausible");
  std::string w = good;
  const double five = 5;
  std::memcpy(w.data() + 40 + 40 + 16, &five, 8);  // row 1, weight 0
  refuse(w, "row 1");
  std::string idx = good;
  const std::int32_t far = 1 << 30;
  std::memcpy(idx.data() + 40 + 40 + 4, &far, 4);  // row 1, corner 0
  refuse(idx, "target vertex 1073741824");
}

TEST(Correspondence, DamagedCsvFilesAreRefused) {
  const std::string good = io::serialize_correspondence_csv(small());
  auto refuse = [](const std::string& text, const char* needle) {
    try {
      io::parse_correspondence_csv(text, "bad.csv", 4);
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  refuse("a,b,c,d,e,f\n0,1,2,1,0,0\n", "6 columns");
  refuse("target_v0,target_v1,target_v2,w0,w1,w2\n0.5,1,2,1,0,0\n", "not a vertex index");
  refuse("target_v0,target_v1,target_v2,w0,w1,w2\n1e300,1,2,1,0,0\n", "not a vertex index");
  refuse("target_v0,target_v1,target_v2,w0,w1,w2\n0,1,2,5,5,5\n", "outside [0, 1]");
  refuse("target_v0,target_v1,target_v2,w0,w1,w2\n0,1,2,0.5,0.5,0.5\n", "summing");
  refuse("target_v0,target_v1,target_v2,w0,w1,w2\n0,1,2,-1,1,1\n", "outside [0, 1]");
  refuse("target_v0,target_v1,target_v2,w0,w1,w2\n0,1,2,nan,0,1\n", "partly empty");
}

TEST(Correspondence, CliTransferRefusesMismatchedData) {
  TempDir d;
  io::write_correspondence(d / "c.gcmcorr", small());
  io::write_values(d / "v4.csv", Eigen::VectorXd::LinSpaced(4, 0, 3));
  io::write_values(d / "v5.csv", Eigen::VectorXd::LinSpaced(5, 0, 4));
  auto r = run_cli("transfer " + (d / "c.gcmcorr") + " " + (d / "v4.csv") + " -o " + (d / "o.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Eigen::VectorXd o = io::read_values(d / "o.csv");
  ASSERT_EQ(o.size(), 3);
  EXPECT_DOUBLE_EQ(o[1], 0.25 * 1 + 0.25 * 3 + 0.5 * 2);
  r = run_cli("transfer " + (d / "c.gcmcorr") + " " + (d / "v5.csv") + " -o " + (d / "o5.csv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("target of 4"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(d / "o5.csv"));
  // A damaged file through the CLI: one line naming it, nothing written.
  std::string bytes = io::read_file_bytes(d / "c.gcmcorr");
  bytes.resize(bytes.size() - 20);
  gcmap::test::write_text(d / "cut.gcmcorr", bytes);
  r = run_cli("transfer " + (d / "cut.gcmcorr") + " " + (d / "v4.csv") + " -o " + (d / "o6.csv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("cut.gcmcorr"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(d / "o6.csv"));
}
