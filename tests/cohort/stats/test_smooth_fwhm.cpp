// Smoothing by FWHM on a surface: a delta on a flat patch spreads into a kernel of the requested width
// (second moment and half-maximum profile), the total is kept, non-finite vertices stay out, and widths that
// cannot be meant are refused.
#include <gtest/gtest.h>

#include <cmath>

#include "gcmap/cohort/stats/smooth_fwhm.hpp"
#include "gcmap/errors.hpp"
#include "test_support.hpp"

using namespace gcmap;
using namespace gcmap::stats;

namespace {

// An n×n grid of 1 mm squares (n+1 vertices a side), triangulated as test::planar_grid.
Mesh mm_grid(int n) {
  Mesh m = test::planar_grid(n);
  m.V *= n;
  return m;
}

// The full width at half maximum of the kernel at the centre row: the two crossings of half the peak,
// interpolated.
double half_max_width(const Eigen::VectorXd& u, int n) {
  const int c = n / 2, row = c * (n + 1);
  const double half = u(row + c) / 2;
  auto crossing = [&](int dir) {
    for (int j = c; j >= 0 && j <= n; j += dir) {
      const int k = j + dir;
      if (u(row + k) < half) return j + dir * (u(row + j) - half) / (u(row + j) - u(row + k));
    }
    return std::nan("");
  };
  return crossing(1) - crossing(-1);
}

}  // namespace

TEST(SmoothFwhm, DeltaOnFlatPatchHasTheRequestedWidth) {
  const int n = 80;
  const Mesh m = mm_grid(n);
  const int V = m.num_vertices(), centre = (n / 2) * (n + 1) + n / 2;
  for (double fwhm : {6.0, 10.0}) {
    Eigen::MatrixXd delta = Eigen::MatrixXd::Zero(V, 1);
    delta(centre, 0) = 1;
    SmoothOptions o;
    o.fwhm = fwhm;
    const SmoothResult r = smooth_fwhm(m, delta, o);
    const Eigen::VectorXd u = r.values.col(0);
    EXPECT_GT(r.steps, 1);
    // Interior vertices all have area 1 mm² and the kernel does not reach the border: the plain sum is the
    // total.
    EXPECT_NEAR(u.sum(), 1.0, 1e-9);
    double sxx = 0, syy = 0;
    for (int v = 0; v < V; ++v) {
      sxx += u(v) * std::pow(m.V(v, 0) - m.V(centre, 0), 2);
      syy += u(v) * std::pow(m.V(v, 1) - m.V(centre, 1), 2);
    }
    const double k = 2 * std::sqrt(2 * std::log(2.0));
    std::printf("FWHM %.1f mm: second-moment width x %.3f, y %.3f, half-maximum width %.3f mm (%d steps)\n",
                fwhm, k * std::sqrt(sxx), k * std::sqrt(syy), half_max_width(u, n), r.steps);
    EXPECT_NEAR(k * std::sqrt(sxx), fwhm, 0.02 * fwhm);
    EXPECT_NEAR(k * std::sqrt(syy), fwhm, 0.02 * fwhm);
    EXPECT_NEAR(half_max_width(u, n), fwhm, 0.05 * fwhm);
  }
}

TEST(SmoothFwhm, ScaleOfTheMeshScalesTheKernel) {
  // The same grid at 2 mm spacing and twice the width gives the same values: the width is in the mesh's
  // units.
  const int n = 40;
  Mesh a = mm_grid(n), b = a;
  b.V *= 2;
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(a.num_vertices(), 1);
  x((n / 2) * (n + 1) + n / 2, 0) = 1;
  SmoothOptions oa, ob;
  oa.fwhm = 5;
  ob.fwhm = 10;
  EXPECT_LT((smooth_fwhm(a, x, oa).values - smooth_fwhm(b, x, ob).values).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(SmoothFwhm, NonFiniteVerticesStayOutAndKeepTheTotal) {
  const int n = 30;
  const Mesh m = mm_grid(n);
  Eigen::MatrixXd x = Eigen::MatrixXd::Constant(m.num_vertices(), 1, 1.0);
  for (int i = 0; i <= n; ++i) x(i * (n + 1) + n / 2, 0) = std::nan("");  // a wall down the middle
  x(3 * (n + 1) + 3, 0) = 50;
  SmoothOptions o;
  o.fwhm = 4;
  const Eigen::MatrixXd y = smooth_fwhm(m, x, o).values;
  double left = 0, right = 0;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const int v = i * (n + 1) + j;
      if (j == n / 2) {
        EXPECT_TRUE(std::isnan(y(v, 0)));
        continue;
      }
      (j < n / 2 ? left : right) += y(v, 0);
    }
  EXPECT_GT(y(3 * (n + 1) + 4, 0), 1.5);  // the peak spread to its neighbours
  EXPECT_NEAR(right, (n / 2) * (n + 1),
              1e-9 * right);  // but not across the wall (the right half stays all ones)
}

TEST(SmoothFwhm, RefusesWidthsThatCannotBeMeant) {
  const Mesh m = mm_grid(10);
  const Eigen::MatrixXd x = Eigen::MatrixXd::Ones(m.num_vertices(), 2);
  SmoothOptions o;
  for (double w : {-5.0, std::nan(""), HUGE_VAL, 2e9}) {
    o.fwhm = w;
    EXPECT_THROW(smooth_fwhm(m, x, o), InvalidInputError) << w;
  }
  o.fwhm = 10;
  o.max_steps = 3;
  EXPECT_NE(test::error_of([&] { smooth_fwhm(m, x, o); }).find("diffusion steps"), std::string::npos);
  o.fwhm = 0;
  EXPECT_EQ(smooth_fwhm(m, x, o).values, x);
}
