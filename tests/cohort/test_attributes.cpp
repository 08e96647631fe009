// Attribute formulas against analytic surfaces (sphere, cylinder, a slab), and the two mean-curvature
// estimators against each other on real fsaverage5 data.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "gcmap/cohort/attributes.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/io.hpp"
#include "test_support.hpp"

namespace gcmap {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Latitude–longitude grid of a sphere (radius r) or an open cylinder (radius r, height h); outward triangles.
Mesh grid_surface(bool sphere, double r, int nu, int nv, double h = 0) {
  Mesh m;
  const int rows = nv + 1;
  m.V.resize(nu * rows, 3);
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < nu; ++i) {
      const double th = 2 * kPi * i / nu;
      if (sphere) {
        const double ph = 0.15 + (kPi - 0.3) * j / nv;  // away from the poles
        m.V.row(j * nu + i) << r * std::sin(ph) * std::cos(th), r * std::sin(ph) * std::sin(th),
            r * std::cos(ph);
      } else {
        m.V.row(j * nu + i) << r * std::cos(th), r * std::sin(th), h * j / nv;
      }
    }
  m.F.resize(2 * nu * nv, 3);
  int f = 0;
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int a = j * nu + i, b = j * nu + (i + 1) % nu, c = (j + 1) * nu + i,
                d = (j + 1) * nu + (i + 1) % nu;
      if (sphere)
        m.F.row(f++) << a, c, b, m.F.row(f++) << b, c, d;  // z decreases with j: flip for outward
      else
        m.F.row(f++) << a, b, c, m.F.row(f++) << b, d, c;
    }
  return m;
}

bool interior(const Mesh& m, int v, int nu, int nv) {
  const int j = v / nu;
  (void)m;
  return j >= 3 && j <= nv - 3;
}

TEST(Attributes, SphereHasEqualNegativePrincipalCurvatures) {
  const double r = 10;
  const int nu = 120, nv = 60;
  const Mesh m = grid_surface(true, r, nu, nv);
  // Orientation: normals point away from the centre.
  const Eigen::MatrixX3d n = vertex_normals(m);
  ASSERT_GT(n.row(nu * 30).dot(m.V.row(nu * 30)), 0);
  const PrincipalCurvatures k = principal_curvatures(m);
  const CurvatureMeasures c = curvature_measures(k);
  const Eigen::VectorXd hc = cotangent_mean_curvature(m);
  int checked = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (!interior(m, v, nu, nv)) continue;
    ++checked;
    EXPECT_NEAR(k.k1[v], -1 / r, 0.002) << v;
    EXPECT_NEAR(k.k2[v], -1 / r, 0.002) << v;
    EXPECT_GE(k.k1[v], k.k2[v]);
    EXPECT_NEAR(c.mean[v], -1 / r, 0.002);
    EXPECT_NEAR(c.gaussian[v], 1 / (r * r), 4e-4);
    EXPECT_NEAR(c.curvedness[v], 1 / r, 0.002);
    EXPECT_NEAR(c.bending_energy[v], 2 / (r * r), 8e-4);
    EXPECT_NEAR(c.sharpness[v], 0, 1e-5);
    EXPECT_NEAR(c.folding_index[v], 0, 1e-4);
    EXPECT_NEAR(hc[v], -1 / r, 0.003) << v;
  }
  EXPECT_GT(checked, 5000);
}

TEST(Attributes, CylinderHasOneZeroCurvature) {
  const double r = 5;
  const int nu = 100, nv = 40;
  const Mesh m = grid_surface(false, r, nu, nv, 20);
  const PrincipalCurvatures k = principal_curvatures(m);
  const CurvatureMeasures c = curvature_measures(k);
  int checked = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (!interior(m, v, nu, nv)) continue;
    ++checked;
    EXPECT_NEAR(k.k1[v], 0, 1e-3) << v;
    EXPECT_NEAR(k.k2[v], -1 / r, 2e-3) << v;
    EXPECT_NEAR(c.mean[v], -0.5 / r, 2e-3);
    EXPECT_NEAR(c.gaussian[v], 0, 2e-4);
    EXPECT_NEAR(c.curvedness[v], std::sqrt(0.5) / r, 2e-3);
    EXPECT_NEAR(c.sharpness[v], 1 / (r * r), 1e-3);
    // |k1|(|k1| − |k2|) with k1 ≈ 0.
    EXPECT_NEAR(c.folding_index[v], 0, 1e-4);
  }
  EXPECT_GT(checked, 3000);
  // Turned inside out (a groove, as in a sulcus): signs swap, k1 = +1/r, and the folding index is 1/r².
  Mesh inv = m;
  inv.F.col(1).swap(inv.F.col(2));
  const CurvatureMeasures ci = curvature_measures(principal_curvatures(inv));
  const int v = nu * 20 + 7;
  EXPECT_NEAR(ci.mean[v], 0.5 / r, 2e-3);
  EXPECT_NEAR(ci.folding_index[v], 1 / (r * r), 2e-3);
}

TEST(Attributes, AreasAndVolumeOfASlab) {
  Mesh white = test::planar_grid(10);  // unit square, area 1
  Mesh pial = white;
  pial.V.col(2).array() += 2.5;
  const Eigen::VectorXd a = vertex_areas(white);
  EXPECT_NEAR(a.sum(), 1.0, 1e-12);
  const Eigen::VectorXd vol = vertex_volumes(white, pial);
  EXPECT_NEAR(vol.sum(), 2.5, 1e-12);
  for (int v = 0; v < white.num_vertices(); ++v) EXPECT_NEAR(vol[v], 2.5 * a[v], 1e-12);
  Mesh bad = pial;
  bad.V.conservativeResize(bad.V.rows() - 1, 3);
  EXPECT_THROW(vertex_volumes(white, bad), InvalidInputError);
}

TEST(Attributes, SubjectAttributesFillWhatTheyCan) {
  const Mesh m = grid_surface(true, 10, 40, 20);
  SubjectShape s;
  s.white = m;
  Eigen::MatrixXd a = subject_attributes(s);
  const auto& names = cohort_attribute_names();
  ASSERT_EQ(a.cols() + 1, static_cast<long>(names.size()));
  EXPECT_EQ(names.back(), "region");
  auto col = [&](const std::string& n) {
    return static_cast<int>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  EXPECT_TRUE(std::isnan(a(50, col("thickness"))));  // no pial, no file
  EXPECT_TRUE(std::isnan(a(50, col("sulc"))));
  s.pial = m;
  s.pial->V *= 1.2;  // 2 mm further out
  s.files["sulc"] = Eigen::VectorXd::Constant(m.num_vertices(), 3.0);
  a = subject_attributes(s);
  EXPECT_NEAR(a(400, col("thickness")), 2.0, 1e-9);
  EXPECT_EQ(a(400, col("sulc")), 3.0);
  EXPECT_GT(a(400, col("volume")), 0);
  s.files["sulc"] = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(subject_attributes(s), InvalidInputError);
}

TEST(Attributes, QuadricAgreesWithCotangentOnFsaverage5) {
  GCMAP_DATA_OR_SKIP(root);
  const Mesh m = io::read_surface(root + "/fsaverage5/surf/lh.white").mesh;
  const CurvatureMeasures c = curvature_measures(principal_curvatures(m));
  const Eigen::VectorXd h = cotangent_mean_curvature(m);
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  int n = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (!std::isfinite(c.mean[v]) || !std::isfinite(h[v])) continue;
    const double x = c.mean[v], y = h[v];
    sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y, ++n;
  }
  const double corr = (sxy - sx * sy / n) / std::sqrt((sxx - sx * sx / n) * (syy - sy * sy / n));
  std::printf("fsaverage5 lh.white: Pearson r(quadric H, cotangent H) = %.4f over %d vertices\n", corr, n);
  EXPECT_GT(corr, 0.85);
  EXPECT_GT(n, 10000);
}

}  // namespace
}  // namespace gcmap
