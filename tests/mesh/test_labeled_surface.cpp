// Shared types every stage uses: exact provenance of prepared vertices, point location, one label space.
#include <gtest/gtest.h>

#include <random>

#include "gcmap/errors.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/mesh/label_space.hpp"
#include "gcmap/mesh/labeled_surface.hpp"
#include "gcmap/mesh/point_locator.hpp"
#include "gcmap/mesh/split_edges.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/register/register_surfaces.hpp"
#include "test_support.hpp"

using namespace gcmap;

TEST(LabeledSurface, ProvenanceIsExactAfterSeveralRoundsOfSplits) {
  LabeledSurface s;
  s.mesh = test::planar_grid(4);
  s.face_labels = Eigen::VectorXi::Zero(s.mesh.num_faces());
  s.set_identity_origin();
  const Mesh input = s.mesh;
  const int nv = s.mesh.num_vertices();
  // Round 1: edge {0, 1}; round 2: an edge from that midpoint; round 3: an edge between two midpoints.
  const int m1 = split_edges(s, {{0, 1}}).midpoint[0];
  const Topology t1(s.mesh);
  int w = -1;  // a neighbour of m1 that is not one of its ends
  for (const int* p = t1.ring(m1).first; p != t1.ring(m1).second; ++p)
    if (*p != 0 && *p != 1) w = *p;
  const int m2 = split_edges(s, {{m1, w}}).midpoint[0];
  const int m3 = split_edges(s, {{m1, m2}}).midpoint[0];
  EXPECT_EQ(m1, nv);
  // Weights by hand: m1 = (x0 + x1)/2, m2 = (m1 + w)/2, m3 = (m1 + m2)/2 = 3/4 m1 + 1/4 w (w an input
  // vertex).
  ASSERT_LT(w, nv);
  EXPECT_EQ(s.prolongation.coeff(m2, w), 0.5);
  EXPECT_EQ(s.prolongation.coeff(m3, 0), 0.375);
  EXPECT_EQ(s.prolongation.coeff(m3, 1), 0.375);
  EXPECT_EQ(s.prolongation.coeff(m3, w), 0.25);
  for (int v = 0; v < s.mesh.num_vertices(); ++v)
    EXPECT_EQ(Eigen::RowVectorXd(s.prolongation.row(v)).sum(), 1.0) << "row " << v;
  EXPECT_LT((s.prolong(input.V) - s.mesh.V).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(s.original_vertex(5), 5);
  EXPECT_EQ(s.original_vertex(m3), -1);
  EXPECT_EQ(s.input_vertex(m3), 0);  // 0.375 on 0 and on 1: the tie goes to the smaller index
  EXPECT_EQ(s.input_vertex(m2), w);
  // Data declares its indexing: input data is prolonged, prepared data restricted (NaN where no input vertex
  // is).
  const VertexField in{IndexSpace::Input, input.V};
  const VertexField prep = s.to_space(in, IndexSpace::Prepared);
  EXPECT_EQ(prep.values.rows(), s.mesh.num_vertices());
  const VertexField back = s.to_space(prep, IndexSpace::Input);
  EXPECT_EQ((back.values - input.V).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_THROW(s.to_space({IndexSpace::Prepared, input.V}, IndexSpace::Input), InvalidInputError);
  EXPECT_THROW(s.prolong(s.mesh.V), InvalidInputError);
  // remap keeps rows by the map, columns (the input) as they were.
  LabeledSurface r = s;
  r.remap({m3, 0}, {0});
  EXPECT_EQ(r.prolongation.rows(), 2);
  EXPECT_EQ(r.prolongation.cols(), nv);
  EXPECT_EQ(r.prolongation.coeff(0, w), 0.25);
  EXPECT_EQ(r.original_vertex(1), 0);
}

TEST(PointLocator, FindsTheContainingFaceAndTheNearestOutside) {
  const Mesh m = test::planar_grid(7);
  const Eigen::MatrixX2d uv = m.V.leftCols(2);
  const PointLocator loc(m.F, uv);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d p(u(rng), u(rng));
    const PointLocation l = loc.locate(p);
    ASSERT_GE(l.face, 0);
    EXPECT_TRUE(l.exact);
    EXPECT_EQ(l.outside, 0);
    EXPECT_GE(l.bary.minCoeff(), 0);
    Eigen::Vector2d q = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k) q += l.bary[k] * uv.row(m.F(l.face, k)).transpose();
    EXPECT_LT((q - p).norm(), 1e-12);
  }
  const PointLocation out = loc.locate(Eigen::Vector2d(1.01, 0.5));
  ASSERT_GE(out.face, 0);
  EXPECT_FALSE(out.exact);
  EXPECT_GT(out.outside, 0);
  EXPECT_LT(std::abs(out.bary.sum() - 1), 1e-12);
  EXPECT_EQ(PointLocator().locate(Eigen::Vector2d(0, 0)).face, -1);
}

TEST(LabelSpace, TranslatesByNameOnce) {
  LabelTable a, b;
  a.entries = {make_label_entry(1, "x"), make_label_entry(2, "y"), make_label_entry(7, "z")};
  b.entries = {make_label_entry(10, "z"), make_label_entry(20, "x"), make_label_entry(30, "w")};
  const LabelSpace space({&a, &b});
  EXPECT_EQ(space.size(), 4);
  EXPECT_EQ(space.name(space.to_common(1, 30)), "w");
  Eigen::VectorXi ids(5);
  ids << 1, 2, 7, kUnlabeled, 99;
  const Eigen::VectorXi t = space.translate(0, 1, ids);
  Eigen::VectorXi expect(5);
  expect << 20, kUnlabeled, 10, kUnlabeled, kUnlabeled;
  EXPECT_EQ(t, expect);
  EXPECT_THROW(space.translate(0, 2, ids), InvalidInputError);
}

TEST(Methods, UnknownNamesAreRefused) {
  EXPECT_EQ(parse_map_method("harmonic"), MapMethod::Harmonic);
  EXPECT_EQ(parse_map_method("uniform"), MapMethod::Uniform);
  EXPECT_THROW(parse_map_method("Harmonic "), InvalidInputError);
  EXPECT_THROW(parse_map_method(""), InvalidInputError);
  EXPECT_EQ(parse_registration_method("disk"), RegistrationMethod::Disk);
  EXPECT_THROW(parse_registration_method("harmonic"), InvalidInputError);
}
