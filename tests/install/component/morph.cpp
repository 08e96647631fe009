// Triangulates a 40×30 image whose feature graph is its border plus the polyline corner (0, 0) – landmark
// (20, 15) – corner (39, 29) through the installed gcmap::morph (CGAL's constrained Delaunay mesher); exit 0
// when the mesh keeps every graph point as a vertex and each of the two regions has exactly its polygon's
// area.
#include <cmath>
#include <cstdio>
#include <gcmap/morph/triangulate_image.hpp>

int main() {
  gcmap::morph::FeatureGraph g;
  g.width = 40;
  g.height = 30;
  g.landmarks = 1;
  g.points.resize(5, 2);
  // The landmark, then the corners counter-clockwise from (0, 0).
  g.points << 20, 15, 0, 0, 39, 0, 39, 29, 0, 29;
  g.corners = {1, 2, 3, 4};
  g.edges = {{1, 2}, {2, 3}, {3, 4}, {4, 1}, {1, 0}, {0, 3}};
  gcmap::morph::ImageMeshOptions options;
  options.max_edge = 4;  // a coarse mesh: a few hundred faces
  const gcmap::morph::ImageMesh m = gcmap::morph::triangulate_image(g, options);
  double area[2] = {0, 0};
  for (int f = 0; f < m.mesh.num_faces(); ++f) {
    const auto a = m.mesh.V.row(m.mesh.F(f, 0)), b = m.mesh.V.row(m.mesh.F(f, 1)),
               c = m.mesh.V.row(m.mesh.F(f, 2));
    const double twice = (b(0) - a(0)) * (c(1) - a(1)) - (b(1) - a(1)) * (c(0) - a(0));
    // A clockwise face or an unknown region fails at once.
    if (twice <= 0 || m.face_regions(f) < 0 || m.face_regions(f) > 1) return 1;
    area[m.face_regions(f)] += twice / 2;
  }
  // Regions in key order: {0, 1, 2, 3} (below the polyline, shoelace area 568) before {0, 1, 3, 4} (above it,
  // 563).
  std::printf("%d vertices, %d faces, %d regions, areas %.6f %.6f\n", m.mesh.num_vertices(),
              m.mesh.num_faces(), m.regions, area[0], area[1]);
  bool ok = m.regions == 2 && std::abs(area[0] - 568) < 1e-6 && std::abs(area[1] - 563) < 1e-6;
  for (int p = 0; p < 5; ++p)
    ok = ok && m.point_vertex[p] >= 0 &&
         (m.mesh.V.row(m.point_vertex[p]).head<2>() - g.points.row(p)).norm() == 0;
  return ok ? 0 : 1;
}
