#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/synth/synth_cortex.hpp"
#include "test_support.hpp"

using namespace gcmap;

namespace {

Mesh tetrahedron() {
  Mesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  m.F.resize(4, 3);
  m.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return m;
}

}  // namespace

TEST(Topology, ClosedTetrahedron) {
  const Topology t(tetrahedron());
  EXPECT_EQ(t.num_edges(), 6);
  EXPECT_EQ(t.euler_characteristic(), 2);
  EXPECT_TRUE(t.boundary_loops().empty());
  EXPECT_EQ(t.num_components(), 1);
  for (int v = 0; v < 4; ++v) EXPECT_EQ(t.ring_size(v), 3);
  for (int h = 0; h < 12; ++h) {
    ASSERT_GE(t.twin(h), 0);
    EXPECT_EQ(t.twin(t.twin(h)), h);
    EXPECT_EQ(t.tail(t.twin(h)), t.head(h));
  }
}

TEST(Topology, GridIsDiskWithCounterClockwiseRings) {
  const Mesh m = test::planar_grid(5);
  const Topology t(m);
  EXPECT_TRUE(t.is_disk());
  ASSERT_EQ(t.boundary_loops().size(), 1u);
  EXPECT_EQ(t.boundary_loops()[0].size(), 20u);
  for (int v = 0; v < m.num_vertices(); ++v) {
    auto [b, e] = t.ring(v);
    const int n = static_cast<int>(e - b);
    const int faces = t.is_boundary_vertex(v) ? n - 1 : n;
    for (int i = 0; i < faces; ++i) {
      const Eigen::Vector3d p = m.V.row(v), a = m.V.row(b[i]), c = m.V.row(b[(i + 1) % n]);
      EXPECT_GT((a - p).cross(c - p).z(), 0) << "ring of " << v << " not counter-clockwise at " << i;
    }
    if (t.is_boundary_vertex(v)) {
      // First and last ring entries are the two boundary neighbours.
      const int first = b[0], last = b[n - 1];
      EXPECT_TRUE(t.is_boundary_vertex(first) && t.is_boundary_vertex(last));
    }
  }
}

TEST(Topology, RejectsNonManifoldEdge) {
  Mesh m = tetrahedron();
  m.V.conservativeResize(5, 3);
  m.V.row(4) << 1, 1, 1;
  m.F.conservativeResize(5, 3);
  m.F.row(4) << 0, 1, 4;  // third face on edge (0,1)
  EXPECT_THROW(Topology{m}, TopologyError);
}

TEST(Topology, RejectsInconsistentOrientation) {
  Mesh m = test::planar_grid(2);
  std::swap(m.F(0, 1), m.F(0, 2));
  try {
    Topology t(m);
    FAIL() << "expected TopologyError";
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("orientation"), std::string::npos) << e.what();
  }
}

TEST(Topology, RejectsBowTie) {
  Mesh m;
  m.V.resize(5, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 3, 4;
  EXPECT_THROW(Topology{m}, TopologyError);
}

TEST(Topology, RejectsIndexOutOfRange) {
  Mesh m = tetrahedron();
  m.F(2, 1) = 9;
  EXPECT_THROW(Topology{m}, InvalidInputError);
}

TEST(Topology, GeneratedSphereHasGenusZero) {
  SynthOptions o;
  o.vertices = 3000;
  const SynthSurface s = synth_hemisphere(o);
  const Topology t(s.mesh);
  EXPECT_EQ(t.euler_characteristic(), 2);
  EXPECT_EQ(t.num_components(), 1);
  EXPECT_EQ(t.num_edges(), 3 * s.mesh.num_faces() / 2);
}
