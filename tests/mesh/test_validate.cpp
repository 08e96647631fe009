#include <gtest/gtest.h>

#include <cmath>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/mesh/validate.hpp"

using namespace gcmap;

namespace {

Mesh strip() {
  // Four triangles in a row: vertices 0..5.
  Mesh m;
  m.V.resize(6, 3);
  m.V << 0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0;
  m.F.resize(4, 3);
  m.F << 0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4;
  return m;
}

bool has(const ValidationReport& r, const std::string& kind) {
  for (const auto& f : r.findings)
    if (f.kind == kind) return true;
  return false;
}

}  // namespace

TEST(Validate, CleanMeshHasNoFindings) {
  Mesh m = strip();
  const auto r = validate_and_repair(m);
  EXPECT_TRUE(r.findings.empty());
  EXPECT_EQ(m.num_faces(), 4);
  EXPECT_NO_THROW(Topology{m});
}

TEST(Validate, RemovesDuplicateAndDegenerateFaces) {
  Mesh m = strip();
  m.F.conservativeResize(6, 3);
  m.F.row(4) << 4, 0, 1;  // duplicate of face 0 (rotated)
  m.F.row(5) << 2, 2, 5;  // repeated vertex
  const auto r = validate_and_repair(m);
  EXPECT_TRUE(has(r, "duplicate_faces"));
  EXPECT_TRUE(has(r, "degenerate_faces"));
  EXPECT_EQ(m.num_faces(), 4);
  EXPECT_NO_THROW(Topology{m});
}

TEST(Validate, EveryCopyOfAFaceButTheFirstIsRemovedWhateverItsOrientation) {
  // Three extra copies of face 1 (one reversed, one rotated, one as is) and two of face 3: 5 removed, the
  // first occurrence kept, so the strip is what it was.
  const Mesh clean = strip();
  Mesh m = clean;
  m.F.conservativeResize(9, 3);
  m.F.row(4) << clean.F(1, 0), clean.F(1, 2), clean.F(1, 1);
  m.F.row(5) << clean.F(1, 1), clean.F(1, 2), clean.F(1, 0);
  m.F.row(6) = clean.F.row(3);
  m.F.row(7) = clean.F.row(1);
  m.F.row(8) << clean.F(3, 2), clean.F(3, 1), clean.F(3, 0);
  const auto r = validate_and_repair(m);
  ASSERT_TRUE(has(r, "duplicate_faces"));
  for (const auto& f : r.findings)
    if (f.kind == "duplicate_faces") EXPECT_EQ(f.count, 5);
  ASSERT_EQ(m.num_faces(), 4);
  EXPECT_EQ(m.F, clean.F);
}

TEST(Validate, ReorientsFlippedFace) {
  Mesh m = strip();
  std::swap(m.F(2, 1), m.F(2, 2));
  const auto r = validate_and_repair(m);
  EXPECT_TRUE(has(r, "inconsistent_orientation"));
  EXPECT_NO_THROW(Topology{m});
  // The majority orientation is kept: face 0 unchanged.
  EXPECT_EQ(m.F(0, 1), 1);
}

TEST(Validate, KeepsLargestComponentAndMapsVertices) {
  Mesh m = strip();
  m.V.conservativeResize(9, 3);
  m.V.bottomRows(3) << 5, 5, 5, 6, 5, 5, 5, 6, 5;
  m.F.conservativeResize(5, 3);
  m.F.row(4) << 6, 7, 8;
  const auto r = validate_and_repair(m);
  EXPECT_TRUE(has(r, "components"));
  EXPECT_TRUE(has(r, "unreferenced_vertices"));
  EXPECT_EQ(m.num_vertices(), 6);
  ASSERT_EQ(r.vertex_map.size(), 6u);
  for (int v = 0; v < 6; ++v) EXPECT_EQ(r.vertex_map[v], v);
}

TEST(Validate, SplitsBowTieVertex) {
  // A band of five triangles whose two ends meet only at vertex 0: one edge-connected component, two fans at
  // 0.
  Mesh m;
  m.V.resize(6, 3);
  m.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 2, 1, 1, 1, 2, 1, 0, 1, 1;
  m.F.resize(5, 3);
  m.F << 0, 1, 2, 2, 1, 3, 2, 3, 4, 4, 3, 5, 4, 5, 0;
  EXPECT_THROW(Topology{m}, TopologyError);
  ValidateOptions strict;
  strict.split_nonmanifold_vertices = false;
  Mesh copy = m;
  EXPECT_THROW(validate_and_repair(copy, strict), TopologyError);
  const auto r = validate_and_repair(m);
  EXPECT_TRUE(has(r, "nonmanifold_vertices"));
  EXPECT_EQ(m.num_vertices(), 7);
  EXPECT_EQ(r.vertex_map[6], 0);
  const Topology t(m);
  EXPECT_EQ(t.boundary_loops().size(), 1u);
}

TEST(Validate, ErrorsNameTheElement) {
  Mesh m = strip();
  m.V(3, 1) = std::nan("");
  try {
    validate_and_repair(m);
    FAIL();
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 3"), std::string::npos) << e.what();
  }
  Mesh m2 = strip();
  m2.F(1, 2) = 42;
  try {
    validate_and_repair(m2);
    FAIL();
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("face 1"), std::string::npos) << e.what();
  }
  Mesh empty;
  empty.V.resize(3, 3);
  empty.V.setZero();
  EXPECT_THROW(validate_and_repair(empty), InvalidInputError);
}

TEST(Validate, RejectsNonManifoldEdge) {
  Mesh m = strip();
  m.V.conservativeResize(7, 3);
  m.V.row(6) << 1, -1, 1;
  m.F.conservativeResize(5, 3);
  m.F.row(4) << 0, 6, 1;  // third face on edge (0,1)... 0-1 has faces 0 and now 4; add one more
  m.F.conservativeResize(6, 3);
  m.V.conservativeResize(8, 3);
  m.V.row(7) << 1, -1, -1;
  m.F.row(5) << 0, 7, 1;
  EXPECT_THROW(validate_and_repair(m), TopologyError);
}
