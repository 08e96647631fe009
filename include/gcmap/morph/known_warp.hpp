#pragma once
// A smooth warp with an exact inverse, for ground truth: a swirl about the image centre, each point turned by
// θ(r) = strength · exp(−r² / (2σ²)) (r its distance from the centre). A diffeomorphism for any strength (it
// turns every circle about the centre into itself), so an image warped by it has a known correspondence
// everywhere.
#include <Eigen/Core>

#include "gcmap/render/rgb_image.hpp"

namespace gcmap::morph {

struct SwirlWarp {
  Eigen::Vector2d centre{0, 0};
  double strength = 1.0;  ///< peak turn in radians (at the centre)
  double sigma = 100;     ///< pixels

  /// The swirl of an image of the given size: centred, σ = a quarter of the smaller side.
  static SwirlWarp for_image(int width, int height, double strength);
  Eigen::Vector2d apply(const Eigen::Vector2d& p) const;
  Eigen::Vector2d inverse(const Eigen::Vector2d& q) const;
  Eigen::MatrixX2d apply(const Eigen::MatrixX2d& points) const;
};

/// The image carried by the warp: out(q) = image(w⁻¹(q)), bilinear, same size.
RgbImage warp_image(const RgbImage& image, const SwirlWarp& w);

/// A 3D thin-plate spline (kernel |r|, with its affine part) taking control points `from` onto `to` (#P × 3
/// each, P ≥ 4 not coplanar): a smooth warp with a known correspondence for surfaces (a face moved onto
/// another's landmarks, a nose lengthened). Interpolates the control points exactly.
class ThinPlateSpline3 {
 public:
  ThinPlateSpline3(const Eigen::MatrixX3d& from, const Eigen::MatrixX3d& to);
  /// The warped points (#X × 3).
  Eigen::MatrixX3d operator()(const Eigen::MatrixX3d& points) const;

 private:
  Eigen::MatrixX3d from_;
  Eigen::MatrixXd weights_;  // (P + 4) × 3: kernel weights, then the affine part
};

}  // namespace gcmap::morph
