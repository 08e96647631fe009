#pragma once
// Image warping by inverse mapping over a triangulation, bilinear sampling and cross-dissolve (the frames of
// an image morph), the morph's in-between meshes and their fold counts.
#include <Eigen/Core>

#include "gcmap/render/rgb_image.hpp"

namespace gcmap::morph {

/// Bilinear sample of `image` at (x, y) (clamped to the image), into rgb[3] as doubles.
void sample_bilinear(const RgbImage& image, double x, double y, double rgb[3]);

struct WarpStats {
  int uncovered = 0;  ///< output pixels inside no triangle (filled from A at the same place)
  int folded = 0;     ///< triangles with non-positive area at `at` (drawn anyway, as the classic recipe does)
};

/// Renders out_w × out_h: every pixel centre p inside triangle F(i) of `at` (#V×2) gets barycentric weights
/// β; the colour is (1 − t)·A(Σβ·pos_a) + t·B(Σβ·pos_b). Triangles of either orientation are drawn, later
/// ones over earlier ones (the piecewise-affine recipe); a flip-free `at` covers each pixel once.
RgbImage warp_blend(const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& at, const RgbImage& a,
                    const Eigen::MatrixX2d& pos_a, const RgbImage& b, const Eigen::MatrixX2d& pos_b, double t,
                    int out_w, int out_h, WarpStats* stats = nullptr);

/// Triangles whose signed area along V(t) = (1 − t)·P0 + t·P1 is ≤ 0 for some t in [0, 1] (exactly: the area
/// is a quadratic in t, its minimum over [0, 1] is checked). Input triangles counter-clockwise in P0.
int folds_between(const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& P0, const Eigen::MatrixX2d& P1);
/// Triangles with signed area ≤ 0 at positions P.
int folded_triangles(const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& P);

}  // namespace gcmap::morph
