#pragma once
// Image morphing (dissertation §6.5.1, Algorithm 5 on images): frames along V(t) = (1 − t)·V_A + t·f(V_A) on
// A's mesh, both images warped onto each in-between mesh and cross-dissolved; and the classic
// piecewise-affine baseline.
#include <vector>

#include "gcmap/morph/feature_graph.hpp"
#include "gcmap/morph/register_images.hpp"
#include "gcmap/morph/warp.hpp"
#include "gcmap/render/rgb_image.hpp"

namespace gcmap::morph {

/// The in-between mesh at t in A's frame: V(t) with B's pixels scaled to A's size (frames have A's size).
Eigen::MatrixX2d inbetween_positions(const ImageRegistration& r, double t);

/// Frame at t ∈ [0, 1] at A's size: t = 0 reproduces A, t = 1 reproduces B (resampled to A's size).
RgbImage morph_frame(const ImageRegistration& r, const RgbImage& a, const RgbImage& b, double t,
                     WarpStats* stats = nullptr);

/// `count` ≥ 2 frames at t = i / (count − 1).
std::vector<RgbImage> morph_frames(const ImageRegistration& r, const RgbImage& a, const RgbImage& b,
                                   int count);

/// The classic recipe: one Delaunay triangulation of A's graph points (landmarks, corners, border points)
/// used in both images, one affine map per triangle.
struct ClassicMorph {
  Eigen::MatrixX3i triangles;
  Eigen::MatrixX2d a, b;  ///< the points in A's and in B's pixels
  int folded = 0;         ///< triangles folded somewhere along t ∈ [0, 1]
};
ClassicMorph classic_morph(const FeatureGraph& a, const FeatureGraph& b);
RgbImage classic_frame(const ClassicMorph& m, const RgbImage& a, const RgbImage& b, double t,
                       WarpStats* stats = nullptr);

/// φ of an image drawn on its rectangle (scaled to `height` pixels high): the image carried into the domain,
/// the mesh edges faint, the graph edges and nodes on top.
RgbImage draw_image_map(const ImageMap& m, const RgbImage& image, int height = 400);
/// `frame` with the graph edges of m drawn at vertex positions `at` (#V×2, e.g. an in-between mesh), nodes as
/// dots.
RgbImage draw_graph_over(const RgbImage& frame, const ImageMap& m, const Eigen::MatrixX2d& at);
/// Picture of a warp: `frame` with the edges of (F, at) drawn, folded triangles outlined in red.
RgbImage draw_mesh_over(const RgbImage& frame, const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& at);

}  // namespace gcmap::morph
