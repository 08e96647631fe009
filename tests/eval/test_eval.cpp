// The evaluation stage (eval/): area-weighted Dice and discrete Gaussian curvature against hand-computed and
// analytic values.
#include <gtest/gtest.h>

#include <cmath>

#include "gcmap/eval/curvature.hpp"
#include "gcmap/eval/dice.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/synth/synth_cortex.hpp"

using namespace gcmap;

TEST(Eval, DiceCountsAreaWeightedOverlap) {
  Mesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 2, 3;
  Eigen::VectorXi a(2), b(2);
  a << 1, 2;
  b << 1, 1;
  const DiceResult d = dice_per_region(m, a, b);
  EXPECT_NEAR(d.per_region.at(1), 2 * 0.5 / (0.5 + 1.0), 1e-12);
  EXPECT_NEAR(d.per_region.at(2), 0.0, 1e-12);
  EXPECT_NEAR(d.overall, 2 * 0.5 / 2.0, 1e-12);
}

TEST(Eval, GaussianCurvatureSatisfiesGaussBonnet) {
  SynthOptions o;
  o.vertices = 5000;
  const SynthSurface s = synth_hemisphere(o);
  const Topology t(s.mesh);
  const Eigen::VectorXd g = gaussian_curvature(s.mesh, t);
  Eigen::VectorXd area = Eigen::VectorXd::Zero(s.mesh.num_vertices());
  const Eigen::VectorXd fa = face_areas(s.mesh);
  for (int f = 0; f < s.mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) area[s.mesh.F(f, k)] += fa[f] / 3;
  EXPECT_NEAR(g.dot(area), 4 * M_PI, 1e-9);  // closed genus 0: total curvature 2πχ = 4π
  EXPECT_DOUBLE_EQ(curvature_accuracy(g, g), 0.0);
}

TEST(Eval, CurvatureAgainstHandComputedAndAnalyticValues) {
  // Hand-checked: the octahedron with vertices ±e_i. Four equilateral faces of side √2 meet at each vertex:
  // angle defect 2π − 4·π/3 = 2π/3, a third of the four faces' area 4·(√3/2)/3, so K = (2π/3) / (2√3/3) =
  // π/√3 everywhere.
  Mesh oct;
  oct.V.resize(6, 3);
  oct.V << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  oct.F.resize(8, 3);
  oct.F << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  const Eigen::VectorXd k = gaussian_curvature(oct, Topology(oct));
  for (int v = 0; v < 6; ++v) EXPECT_NEAR(k[v], M_PI / std::sqrt(3.0), 1e-12) << v;
  // d = mean of (g1 − g2)²: against 1.5·K, (0.5·π/√3)² = π²/12.
  EXPECT_NEAR(curvature_accuracy(k, Eigen::VectorXd(1.5 * k)), M_PI * M_PI / 12, 1e-12);
  // A boundary vertex (g == 0) is left out: one vertex off, the mean over the other five is unchanged.
  Eigen::VectorXd k0 = 1.5 * k;
  k0[3] = 0;
  EXPECT_NEAR(curvature_accuracy(k, k0), M_PI * M_PI / 12, 1e-12);
  // Analytic: a fine sphere of radius R has K = 1/R² (the cube-sphere's eight valence-3 corners are 50% off,
  // the other vertices close), so the accuracy between the spheres of radius 1 and 2 (the same vertex on
  // both) is close to (1 − 1/4)² = 0.5625.
  SynthOptions o;
  o.vertices = 5000;
  const SynthSurface s = synth_hemisphere(o);
  const Mesh unit{s.sphere, s.mesh.F};
  const Mesh twice{2.0 * s.sphere, s.mesh.F};
  const Eigen::VectorXd g1 = gaussian_curvature(unit, Topology(unit)),
                        g2 = gaussian_curvature(twice, Topology(twice));
  EXPECT_NEAR(g1.mean(), 1.0, 0.02);
  EXPECT_NEAR(g2.mean(), 0.25, 0.005);
  EXPECT_NEAR(curvature_accuracy(g1, g2), 0.5625, 0.02);
}
