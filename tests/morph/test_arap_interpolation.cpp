// As-rigid-as-possible interpolation: both ends reproduced to rounding, a rigid motion interpolated rigidly
// (the linear blend shrinks it), an isometric hairpin bend unfolded without collapsing or passing through
// itself, and bad input rejected.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "gcmap/errors.hpp"
#include "gcmap/morph/arap_interpolation.hpp"
#include "gcmap/morph/self_intersections.hpp"
#include "test_support.hpp"

using namespace gcmap;
using morph::ArapInterpolator;

namespace {

// A strip [0, 1] × [0, 0.2] in n × n/5 cells.
Mesh strip(int n) {
  Mesh g = test::planar_grid(n);
  g.V.col(1) *= 0.2;
  return g;
}

// The strip bent isometrically into a hairpin: flat to x = 0.4, a half circle of arc 0.2, then back over
// itself.
Eigen::MatrixX3d hairpin(const Eigen::MatrixX3d& V) {
  const double r = 0.2 / M_PI;
  Eigen::MatrixX3d W = V;
  for (int v = 0; v < V.rows(); ++v) {
    const double x = V(v, 0), y = V(v, 1);
    if (x <= 0.4) continue;
    if (x < 0.6) {
      const double th = (x - 0.4) / r;
      W.row(v) << 0.4 + r * std::sin(th), y, r - r * std::cos(th);
    } else {
      W.row(v) << 0.4 - (x - 0.6), y, 2 * r;
    }
  }
  return W;
}

double min_area_ratio(const Eigen::MatrixX3d& V0, const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  double m = 1e300;
  for (int f = 0; f < F.rows(); ++f) {
    auto area = [&](const Eigen::MatrixX3d& X) {
      return (X.row(F(f, 1)) - X.row(F(f, 0))).cross(X.row(F(f, 2)) - X.row(F(f, 0))).norm();
    };
    m = std::min(m, area(V) / area(V0));
  }
  return m;
}

double max_edge_strain(const Eigen::MatrixX3d& V0, const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  double m = 0;
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      m = std::max(m, std::abs((V.row(a) - V.row(b)).norm() / (V0.row(a) - V0.row(b)).norm() - 1));
    }
  return m;
}

}  // namespace

TEST(ArapInterpolation, EndsAreReproducedToRounding) {
  Mesh g = test::planar_grid(16);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.01);
  for (int v = 0; v < g.V.rows(); ++v) g.V(v, 2) = 0.2 * std::sin(3 * g.V(v, 0)) * std::cos(2 * g.V(v, 1));
  Eigen::MatrixX3d V1 =
      g.V * Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  V1.col(0) *= 1.5;
  for (int v = 0; v < V1.rows(); ++v) V1.row(v) += Eigen::RowVector3d(noise(rng), noise(rng), noise(rng) + 3);
  const ArapInterpolator arap(g.V, V1, g.F);
  EXPECT_LT((arap.positions(0) - g.V).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((arap.positions(1) - V1).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(arap.stats().components, 1);
  EXPECT_EQ(arap.stats().degenerate_faces, 0);
  EXPECT_NEAR(arap.stats().global_angle, 2.0, 0.05);
  // Half way is not the linear blend.
  EXPECT_GT((arap.positions(0.5) - 0.5 * (g.V + V1)).norm(), 0.1);
}

TEST(ArapInterpolation, RigidMotionStaysRigidWhereTheLinearBlendShrinks) {
  Mesh g = test::planar_grid(10);
  for (int v = 0; v < g.V.rows(); ++v) g.V(v, 2) = 0.3 * g.V(v, 0) * g.V(v, 1);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.9 * M_PI, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  const Eigen::MatrixX3d V1 = (g.V * R.transpose()).rowwise() + Eigen::RowVector3d(1, 0, 0);
  const ArapInterpolator arap(g.V, V1, g.F);
  for (double t : {0.25, 0.5, 0.75}) EXPECT_LT(max_edge_strain(g.V, arap.positions(t), g.F), 1e-9) << t;
  EXPECT_GT(max_edge_strain(g.V, 0.5 * (g.V + V1), g.F), 0.8);  // cos(81°) ≈ 0.16 of the length left
}

TEST(ArapInterpolation, HairpinUnfoldsWithoutCollapsingOrPassingThroughItself) {
  const Mesh s = strip(40);
  const Eigen::MatrixX3d V1 = hairpin(s.V);
  ASSERT_EQ(morph::count_self_intersections(V1, s.F).crossings, 0);
  const ArapInterpolator arap(s.V, V1, s.F);
  double worst_arap = 1e300, worst_linear = 1e300;
  for (int i = 1; i < 10; ++i) {
    const double t = i / 10.0;
    const Eigen::MatrixX3d P = arap.positions(t);
    EXPECT_EQ(morph::count_self_intersections(P, s.F).crossings, 0) << t;
    worst_arap = std::min(worst_arap, min_area_ratio(s.V, P, s.F));
    worst_linear = std::min(worst_linear, min_area_ratio(s.V, (1 - t) * s.V + t * V1, s.F));
  }
  EXPECT_GT(worst_arap, 0.8);     // the bend rolls along: faces keep their size
  EXPECT_LT(worst_linear, 0.15);  // the folded half collapses onto a line half way
}

TEST(ArapInterpolation, BadInputThrows) {
  const Mesh g = test::planar_grid(3);
  EXPECT_THROW(ArapInterpolator(g.V, g.V.topRows(4), g.F), InvalidInputError);
  Eigen::MatrixX3i F = g.F;
  F(0, 0) = 99;
  EXPECT_THROW(ArapInterpolator(g.V, g.V, F), InvalidInputError);
  Eigen::MatrixX3d V = g.V;
  V(2, 1) = std::nan("");
  EXPECT_THROW(ArapInterpolator(g.V, V, g.F), InvalidInputError);
}
