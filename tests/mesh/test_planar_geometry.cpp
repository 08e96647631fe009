// The shared planar predicates (mesh/planar_geometry.hpp): exact orientation, closed segment intersection,
// flip count.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gcmap/mesh/planar_geometry.hpp"

using namespace gcmap;
using V2 = Eigen::Vector2d;

TEST(PlanarGeometry, OrientationSignsOfPlainTriangles) {
  EXPECT_EQ(orientation(V2(0, 0), V2(1, 0), V2(0, 1)), 1);
  EXPECT_EQ(orientation(V2(0, 0), V2(0, 1), V2(1, 0)), -1);
  EXPECT_EQ(orientation(V2(0, 0), V2(1, 1), V2(3, 3)), 0);
  EXPECT_EQ(orientation(V2(0.1, 0.1), V2(0.2, 0.2), V2(0.3, 0.3)), 0);  // on y = x whatever the rounding
  EXPECT_DOUBLE_EQ(signed_area2(V2(0, 0), V2(2, 0), V2(0, 3)), 6.0);
  EXPECT_EQ(orientation(V2(0, 0), V2(1, 0), V2(std::nan(""), 1)), 0);
}

TEST(PlanarGeometry, OrientationIsExactWhereRoundedArithmeticGetsTheSignWrong) {
  // Kettner et al.'s classic configuration: a point 41 and 48 units u = 2^-53 from (0.5, 0.5), against the
  // line through (12, 12) and (24, 24). Exactly, det = (11.5 − 41u)(23.5 − 48u) − (11.5 − 48u)(23.5 − 41u) =
  // 84u > 0 (a is left of b→c); the rounded determinant is negative.
  const V2 a(0x1.0000000000029p-1, 0x1.0000000000030p-1), b(12, 12), c(24, 24);
  const double rounded = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
  ASSERT_LT(rounded, 0) << "the example no longer shows the rounding error";
  EXPECT_EQ(orientation(a, b, c), 1);
  EXPECT_EQ(orientation(b, c, a), 1);  // cyclic permutations agree
  EXPECT_EQ(orientation(c, a, b), 1);
  EXPECT_EQ(orientation(b, a, c), -1);  // a swap flips the sign
  // One unit in the last place below the line on the other side, and exactly on it.
  EXPECT_EQ(orientation(V2(0.5, std::nextafter(0.5, 0.0)), b, c), -1);
  EXPECT_EQ(orientation(V2(0.5, 0.5), b, c), 0);
}

TEST(PlanarGeometry, ClosedSegmentsIntersectWhenTheyCrossTouchOrOverlap) {
  EXPECT_TRUE(segments_intersect(V2(0, 0), V2(2, 2), V2(0, 2), V2(2, 0)));     // crossing
  EXPECT_TRUE(segments_intersect(V2(0, 0), V2(2, 0), V2(1, 0), V2(1, 5)));     // an end on the other segment
  EXPECT_TRUE(segments_intersect(V2(0, 0), V2(2, 0), V2(2, 0), V2(3, 1)));     // a shared end
  EXPECT_TRUE(segments_intersect(V2(0, 0), V2(2, 0), V2(1, 0), V2(3, 0)));     // collinear overlap
  EXPECT_FALSE(segments_intersect(V2(0, 0), V2(1, 0), V2(2, 0), V2(3, 0)));    // collinear, apart
  EXPECT_FALSE(segments_intersect(V2(0, 0), V2(2, 0), V2(0, 1), V2(2, 1)));    // parallel
  EXPECT_FALSE(segments_intersect(V2(0, 0), V2(2, 2), V2(3, 0), V2(2, 0.5)));  // would cross only if extended
}

TEST(PlanarGeometry, FlippedFacesAreCountedAgainstTheWantedOrientation) {
  Eigen::MatrixX2d uv(5, 2);
  uv << 0, 0, 1, 0, 0, 1, 1, 1, 2, 2;
  Eigen::MatrixX3i F(3, 3);
  F << 0, 1, 2,  // counter-clockwise
      1, 0, 3,   // clockwise
      0, 3, 4;   // degenerate (on y = x)
  EXPECT_FALSE(face_flipped(F, uv, 0));
  EXPECT_TRUE(face_flipped(F, uv, 1));
  EXPECT_TRUE(face_flipped(F, uv, 2));
  EXPECT_EQ(count_flipped_faces(F, uv), 2);
  EXPECT_EQ(count_flipped_faces(F, uv, -1), 2);  // a clockwise map: the first and the degenerate face
  EXPECT_DOUBLE_EQ(face_signed_area2(F, uv, 1), -1.0);
  uv(2, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(face_flipped(F, uv, 0));  // a corner that is not finite
}
