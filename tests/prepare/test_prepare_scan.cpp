// Scan preparation (largest component, bow-ties, inner loops filled and marked), landmark files and landmark
// insertion: on hand-built meshes with known answers and on the shipped face and nose scans.
#include <gtest/gtest.h>

#include <cmath>

#include "gcmap/errors.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/io/landmarks.hpp"
#include "gcmap/mesh/insert_points.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/prepare/prepare_scan.hpp"
#include "test_support.hpp"

using namespace gcmap;

namespace {

// An n×n grid of the unit square with the quads of cells in [lo, hi)² removed (a square hole).
Mesh grid_with_hole(int n, int lo, int hi) {
  Mesh g = test::planar_grid(n);
  std::vector<int> keep;
  for (int f = 0; f < g.num_faces(); ++f) {
    const int cell = f / 2, i = cell / n, j = cell % n;
    if (!(i >= lo && i < hi && j >= lo && j < hi)) keep.push_back(f);
  }
  Mesh m;
  m.V = g.V;
  m.F.resize(static_cast<int>(keep.size()), 3);
  for (size_t k = 0; k < keep.size(); ++k) m.F.row(static_cast<int>(k)) = g.F.row(keep[k]);
  return m;
}

double total_area(const Mesh& m) {
  return face_areas(m).sum();
}

}  // namespace

TEST(PrepareScan, FillsAnInnerHoleAndMarksIt) {
  // Grid planar_grid's face order is two triangles per cell, row by row: check that assumption first.
  Mesh g = test::planar_grid(8);
  ASSERT_EQ(g.num_faces(), 128);
  const Mesh holed = grid_with_hole(8, 3, 5);  // a 2×2-cell hole: a loop of 8 edges
  ASSERT_EQ(Topology(holed).boundary_loops().size(), 2u);
  const PreparedScan p = prepare_scan(holed);
  const Topology t(p.surface.mesh);
  EXPECT_TRUE(t.is_disk());
  EXPECT_EQ(p.filled_loops, 1);
  EXPECT_EQ(p.outer_loop_edges, 32);
  // The fill covers exactly the hole: the disk has the area of the whole square, the fill faces that of the
  // hole.
  EXPECT_NEAR(total_area(p.surface.mesh), 1.0, 1e-12);
  double fill_area = 0;
  const Eigen::VectorXd a = face_areas(p.surface.mesh);
  int fill_faces = 0;
  for (int f = 0; f < p.surface.mesh.num_faces(); ++f)
    if (p.surface.face_origin[f] < 0) fill_area += a[f], ++fill_faces;
  EXPECT_EQ(fill_faces, p.fill_faces);
  EXPECT_NEAR(fill_area, 4.0 / 64.0, 1e-12);
  // Consistent orientation: every fill face has the same normal (+z) as the grid.
  const Eigen::MatrixX3d n = face_normals(p.surface.mesh);
  for (int f = 0; f < p.surface.mesh.num_faces(); ++f) EXPECT_GT(n(f, 2), 0.99) << "face " << f;
  // Prolongation rows reproduce the fill vertices from the input vertices exactly.
  const Eigen::MatrixXd back = p.surface.prolong(holed.V);
  EXPECT_LT((back - p.surface.mesh.V).cwiseAbs().maxCoeff(), 1e-12);
  // Dropping the fill gives back the input faces.
  const UnfilledMesh u = drop_filled(p.surface);
  EXPECT_EQ(u.mesh.num_faces(), holed.num_faces());
  EXPECT_NEAR(total_area(u.mesh), total_area(holed), 1e-12);
  ASSERT_EQ(p.findings.size(), 2u);
  EXPECT_EQ(p.findings[1].kind, "holes_filled");
  EXPECT_EQ(p.findings[1].value("largest_loop_edges"), 8);
}

TEST(PrepareScan, KeepsTheLargestComponentAndSplitsBowTies) {
  // A 3×3-cell grid without its centre cell and its corner cell (0, 0): cells (0, 1) and (1, 0) touch only at
  // vertex (1, 1), a bow-tie whose hole opens into the outer boundary there; plus a separate small triangle.
  Mesh g = test::planar_grid(3), m;
  std::vector<int> keep;
  for (int f = 0; f < g.num_faces(); ++f) {
    const int cell = f / 2;
    if (cell != 4 && cell != 0) keep.push_back(f);
  }
  const int ng = g.num_vertices();
  m.V.resize(ng + 3, 3);
  m.V.topRows(ng) = g.V;
  m.V.bottomRows(3) << 5, 5, 0, 6, 5, 0, 5, 6, 0;
  m.F.resize(static_cast<int>(keep.size()) + 1, 3);
  for (size_t k = 0; k < keep.size(); ++k) m.F.row(static_cast<int>(k)) = g.F.row(keep[k]);
  m.F.row(static_cast<int>(keep.size())) << ng, ng + 1, ng + 2;
  const PreparedScan p = prepare_scan(m);
  EXPECT_TRUE(Topology(p.surface.mesh).is_disk());
  EXPECT_EQ(p.filled_loops, 0);
  bool components = false, bowtie = false;
  for (const auto& f : p.validation.findings) {
    components = components || (f.kind == "components" && f.repaired);
    bowtie = bowtie || (f.kind == "nonmanifold_vertices" && f.repaired);
  }
  EXPECT_TRUE(components);
  EXPECT_TRUE(bowtie);
  EXPECT_EQ(p.surface.mesh.num_faces(), 14);
  EXPECT_EQ(p.surface.mesh.num_vertices(), 16 - 1 + 1);  // vertex (0, 0) unused, (1, 1) split in two
}

TEST(PrepareScan, RefusesClosedSurfacesAndHandles) {
  // A closed octahedron: no boundary to keep.
  Mesh o;
  o.V.resize(6, 3);
  o.V << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  o.F.resize(8, 3);
  o.F << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  EXPECT_NE(test::error_of([&] { prepare_scan(o); }).find("closed surface"), std::string::npos);
}

TEST(PrepareScan, RealScans) {
  GCMAP_DATA_OR_SKIP(root);
  {
    const auto james = io::read_surface(root + "/faces_menpo3d/james.obj");
    const PreparedScan p = prepare_scan(james.mesh);
    EXPECT_TRUE(Topology(p.surface.mesh).is_disk());
    EXPECT_EQ(p.surface.input_vertices(), 6393);
    // 6 components: the largest kept (6339 vertices before the bow-tie split).
    bool components = false;
    for (const auto& f : p.validation.findings) components = components || f.kind == "components";
    EXPECT_TRUE(components);
    EXPECT_GE(p.surface.mesh.num_vertices(), 6339);
  }
  {
    const auto t = io::read_surface(root + "/faces_menpo3d/template.ply");
    const PreparedScan p = prepare_scan(t.mesh);
    EXPECT_TRUE(Topology(p.surface.mesh).is_disk());
    EXPECT_EQ(p.filled_loops, 1);
    EXPECT_EQ(drop_filled(p.surface).mesh.num_faces(), 106111);
  }
  {
    const auto n = io::read_surface(root + "/nose_morpho/converted/shortnose.mesh.ply");
    const PreparedScan p = prepare_scan(n.mesh);
    EXPECT_TRUE(Topology(p.surface.mesh).is_disk());
    EXPECT_EQ(p.filled_loops, 2);
  }
}

TEST(Landmarks, CsvLjsonAndPp) {
  test::TempDir d;
  test::write_text(d / "a.csv", "\"name\",\"x\",\"y\",\"z\"\n1,0.5,1,2\n2,3,4,5e-1\n");
  auto a = io::read_landmarks_3d(d / "a.csv");
  ASSERT_EQ(a.points.rows(), 2);
  EXPECT_EQ(a.points(0, 0), 0.5);
  EXPECT_EQ(a.points(1, 2), 0.5);
  test::write_text(d / "b.csv", "1 2 3\n4 5 6\n7 8 9\n");
  EXPECT_EQ(io::read_landmarks_3d(d / "b.csv").points(2, 1), 8);
  test::write_text(d / "c.pp",
                   "<!DOCTYPE PickedPoints>\n<PickedPoints>\n <point x=\"1\" y=\"2\" z=\"3\" active=\"1\" "
                   "name=\"nose\"/>\n"
                   " <point x=\"4\" y=\"5\" z=\"6\" active=\"0\" name=\"off\"/>\n <point z=\"9\" y=\"8\" "
                   "x=\"7\" name=\"c\"/>\n"
                   "</PickedPoints>\n");
  auto c = io::read_landmarks_3d(d / "c.pp");
  ASSERT_EQ(c.points.rows(), 2);
  EXPECT_EQ(c.points(1, 0), 7);
  EXPECT_EQ(c.names[0], "nose");
  test::write_text(d / "d.ljson",
                   R"({"version": 2, "landmarks": {"points": [[1, 2, 3], [4, 5, 6]]}, "labels": []})");
  EXPECT_EQ(io::read_landmarks_3d(d / "d.ljson").points(1, 1), 5);
  // Bad input: one line naming the file and the element.
  test::write_text(d / "bad.csv", "1,2,3\n4,5\n");
  EXPECT_NE(test::error_of([&] { io::read_landmarks_3d(d / "bad.csv"); }).find("bad.csv: line 2"),
            std::string::npos);
  test::write_text(d / "bad2.csv", "1,2,3\n4,5,x\n");
  EXPECT_NE(
      test::error_of([&] { io::read_landmarks_3d(d / "bad2.csv"); }).find("bad2.csv: line 2: bad number"),
      std::string::npos);
  test::write_text(d / "bad.ljson", R"({"landmarks": {"points": [[1, 2, 3], null]}})");
  EXPECT_NE(test::error_of([&] { io::read_landmarks_3d(d / "bad.ljson"); }).find("landmark 1"),
            std::string::npos);
  test::write_text(d / "empty.csv", "x,y,z\n");
  EXPECT_NE(test::error_of([&] { io::read_landmarks_3d(d / "empty.csv"); }).find("no landmarks"),
            std::string::npos);
}

TEST(Landmarks, RealFilesAndIbugOrder) {
  GCMAP_DATA_OR_SKIP(root);
  const auto j = io::read_landmarks_3d(root + "/faces_menpo3d/james.ljson");
  const auto t = io::read_landmarks_3d(root + "/faces_menpo3d/template.ljson");
  ASSERT_EQ(j.points.rows(), 68);
  ASSERT_EQ(t.points.rows(), 68);
  // james.ljson lists its groups as chin, leye, reye, leyebrow, nose, reyebrow, mouth: put in iBUG order; the
  // template is already in it.
  EXPECT_TRUE(j.reordered);
  EXPECT_FALSE(t.reordered);
  // After reordering, the right eye (36–41) is a closed contour of 6 points: its points are nearer their
  // centre than the brow's (17–21) are to theirs.
  const auto spread = [&](int a, int b) {
    const Eigen::RowVector3d c = j.points.middleRows(a, b - a).colwise().mean();
    return (j.points.middleRows(a, b - a).rowwise() - c).rowwise().norm().maxCoeff();
  };
  EXPECT_LT(spread(36, 42), spread(17, 22));
  const auto s = io::read_landmarks_3d(root + "/nose_morpho/converted/shortnose.lm.csv");
  EXPECT_EQ(s.points.rows(), 623);
}

TEST(InsertPoints, SplitsTheFaceOrEdgeAndReportsTheDistance) {
  LabeledSurface s;
  s.mesh = test::planar_grid(2);
  s.face_labels = Eigen::VectorXi::Zero(s.mesh.num_faces());
  s.set_identity_origin();
  const Mesh input = s.mesh;
  Eigen::MatrixX3d p(3, 3);
  p << 0.3, 0.1, 0.2,  // above the inside of a face, 0.2 off the plane
      0.25, 0.0, 0.0,  // on a boundary edge
      0.5, 0.5, 0.0;   // on a vertex
  InsertOptions io;
  io.max_distance = 0.5;
  const PointInsertion r = insert_points(s, p, io);
  EXPECT_EQ(r.faces_split, 1);
  EXPECT_EQ(r.edges_split, 1);
  EXPECT_EQ(r.on_vertices, 1);
  EXPECT_NEAR(r.distance[0], 0.2, 1e-12);
  EXPECT_NEAR(r.distance[1], 0.0, 1e-12);
  EXPECT_EQ(r.vertex[2], 4);
  EXPECT_NEAR((s.mesh.V.row(r.vertex[0]) - Eigen::RowVector3d(0.3, 0.1, 0)).norm(), 0, 1e-12);
  EXPECT_TRUE(Topology(s.mesh).is_disk());
  EXPECT_NEAR(face_areas(s.mesh).sum(), 1.0, 1e-12);
  EXPECT_LT((s.prolong(input.V) - s.mesh.V).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(s.mesh.num_faces(), 8 + 2 + 1);
  // Errors name the point.
  LabeledSurface s2 = s;
  Eigen::MatrixX3d far(1, 3);
  far << 0.5, 0.5, 3.0;
  EXPECT_NE(test::error_of([&] { insert_points(s2, far, io); }).find("landmark 0 is 3"), std::string::npos);
  Eigen::MatrixX3d same(2, 3);
  same << 0.7, 0.7, 0, 0.7, 0.7, 1e-4;
  EXPECT_NE(test::error_of([&] { insert_points(s2, same); }).find("landmarks 0 and 1 coincide"),
            std::string::npos);
}
