// The measurements of docs/morph-image.md: folds of the in-between meshes against the piecewise-affine recipe
// at growing deformations, ground-truth error on the swirled horse, held-out landmark error. Usage:
//   gcmap_morph_report DATA_DIR [PICTURE_DIR]
#include <cmath>
#include <cstdio>
#include <string>

#include "gcmap/morph/face_landmarks.hpp"
#include "gcmap/morph/image_io.hpp"
#include "gcmap/morph/known_warp.hpp"
#include "gcmap/morph/morph_images.hpp"
#include "gcmap/render/animation.hpp"

using namespace gcmap;
using namespace gcmap::morph;

namespace {

io::ImageLandmarks grid_landmarks(int w, int h, int nx, int ny) {
  io::ImageLandmarks l;
  l.points.resize(nx * ny, 2);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      l.points.row(j * nx + i) << (i + 1.0 + 0.3 * (j % 2)) * (w - 1) / (nx + 1.3),
          (j + 1.0) * (h - 1) / (ny + 1);
  return l;
}

// Piecewise-affine correspondence: the triangle of A containing p, the same barycentric weights in B.
Eigen::MatrixX2d classic_carry(const ClassicMorph& m, const Eigen::MatrixX2d& pts) {
  Eigen::MatrixX2d out(pts.rows(), 2);
  for (int i = 0; i < pts.rows(); ++i) {
    const Eigen::Vector2d p = pts.row(i);
    int best = -1;
    double best_min = -1e300;
    Eigen::Vector3d bb;
    for (int f = 0; f < m.triangles.rows(); ++f) {
      const Eigen::Vector2d a = m.a.row(m.triangles(f, 0)), b = m.a.row(m.triangles(f, 1)),
                            c = m.a.row(m.triangles(f, 2));
      const double d = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
      const double w1 = ((p - a).x() * (c - a).y() - (p - a).y() * (c - a).x()) / d;
      const double w2 = ((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x()) / d;
      const Eigen::Vector3d w(1 - w1 - w2, w1, w2);
      if (w.minCoeff() > best_min) best_min = w.minCoeff(), best = f, bb = w;
    }
    out.row(i) = bb[0] * m.b.row(m.triangles(best, 0)) + bb[1] * m.b.row(m.triangles(best, 1)) +
                 bb[2] * m.b.row(m.triangles(best, 2));
  }
  return out;
}

struct Err {
  double mean = 0, max = 0;
};
Err error(const Eigen::MatrixX2d& got, const Eigen::MatrixX2d& truth) {
  Err e;
  for (int i = 0; i < got.rows(); ++i) {
    const double d = (got.row(i) - truth.row(i)).norm();
    e.mean += d, e.max = std::max(e.max, d);
  }
  e.mean /= std::max<Eigen::Index>(1, got.rows());
  return e;
}

// A subset of the graph points: the landmarks in `keep` plus corners and border points.
FeatureGraphPair subset_graph(const io::ImageLandmarks& la, int wa, int ha, const io::ImageLandmarks& lb,
                              int wb, int hb, const std::vector<int>& keep, const PairGraphOptions& o) {
  io::ImageLandmarks sa, sb;
  sa.points.resize(keep.size(), 2), sb.points.resize(keep.size(), 2);
  for (size_t i = 0; i < keep.size(); ++i)
    sa.points.row(i) = la.points.row(keep[i]), sb.points.row(i) = lb.points.row(keep[i]);
  return pair_landmark_graph(sa, wa, ha, sb, wb, hb, o);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: gcmap_morph_report DATA_DIR [PICTURE_DIR]\n");
    return 2;
  }
  const std::string data = argv[1], pics = argc > 2 ? argv[2] : "";
  const RgbImage horse = read_image(data + "/images/horse.png");
  const int w = horse.width, h = horse.height;
  const io::ImageLandmarks la = grid_landmarks(w, h, 6, 5);
  // Sample points for the ground truth: every 4th pixel.
  std::vector<Eigen::Vector2d> samples;
  for (int y = 0; y < h; y += 4)
    for (int x = 0; x < w; x += 4) samples.emplace_back(x, y);
  Eigen::MatrixX2d S(samples.size(), 2);
  for (size_t i = 0; i < samples.size(); ++i) S.row(i) = samples[i].transpose();

  std::printf(
      "## Folds and ground truth: horse.png (%d×%d) swirled, 30 grid landmarks + 4 corners + 12 border "
      "points\n\n",
      w, h);
  std::printf(
      "| swirl (rad) | graph edges dropped | ours: flips of h / composed / in-between over t | "
      "piecewise-affine: folded triangles over t (of n) | ours: error mean / max (px) | piecewise-affine: "
      "error mean / max (px) |\n|---|---|---|---|---|---|\n");
  for (double s : {0.5, 1.0, 2.0, 3.0, 4.0}) {
    const SwirlWarp warp = SwirlWarp::for_image(w, h, s);
    const RgbImage b = warp_image(horse, warp);
    io::ImageLandmarks lb;
    lb.points = warp.apply(la.points);
    const FeatureGraphPair g = pair_landmark_graph(la, w, h, lb, w, h);
    const ImageRegistration r = register_images(triangulate_image(g.a), triangulate_image(g.b));
    const int between =
        folds_between(r.a.image.mesh.F, r.a.image.mesh.V.leftCols<2>(), inbetween_positions(r, 1.0));
    const ClassicMorph cm = classic_morph(g.a, g.b);
    const Eigen::MatrixX2d truth = warp.apply(S);
    const Err eo = error(carry_points(r, S), truth), ec = error(classic_carry(cm, S), truth);
    std::printf("| %.1f | %d | %d / %d / %d | %d of %d | %.2f / %.1f | %.2f / %.1f |\n", s, g.dropped_edges,
                r.h_checks.flipped, r.warped_flips, between, cm.folded, static_cast<int>(cm.triangles.rows()),
                eo.mean, eo.max, ec.mean, ec.max);
    if (!pics.empty() && s == 3.0) {
      // Frame at t = 1 of both, meshes drawn, folded triangles in red.
      const RgbImage ours = draw_graph_over(morph_frame(r, horse, b, 1.0), r.a, inbetween_positions(r, 1.0));
      const RgbImage classic = draw_mesh_over(classic_frame(cm, horse, b, 1.0), cm.triangles, cm.b);
      write_png(pics + "/morph-fold-sheet.png", contact_sheet({classic, ours}, 2, 400));
    }
  }

  std::printf("\n## Held-out landmarks: constrain with half, score the other half\n\n");
  std::printf(
      "| pair | landmarks kept / scored | ours: error mean / max (px) | piecewise-affine: mean / max (px) "
      "|\n|---|---|---|---|\n");
  {
    for (double s : {1.0, 2.0}) {
      const SwirlWarp warp = SwirlWarp::for_image(w, h, s);
      io::ImageLandmarks dense = grid_landmarks(w, h, 8, 7), lb;
      lb.points = warp.apply(dense.points);
      std::vector<int> keep, held;
      for (int i = 0; i < dense.points.rows(); ++i) ((i % 2) ? held : keep).push_back(i);
      const FeatureGraphPair g = subset_graph(dense, w, h, lb, w, h, keep, {});
      const ImageRegistration r = register_images(triangulate_image(g.a), triangulate_image(g.b));
      Eigen::MatrixX2d ha(held.size(), 2), hb(held.size(), 2);
      for (size_t i = 0; i < held.size(); ++i)
        ha.row(i) = dense.points.row(held[i]), hb.row(i) = lb.points.row(held[i]);
      const Err eo = error(carry_points(r, ha), hb),
                ec = error(classic_carry(classic_morph(g.a, g.b), ha), hb);
      std::printf("| horse, swirl %.0f rad (56-point grid) | %zu / %zu | %.2f / %.1f | %.2f / %.1f |\n", s,
                  keep.size(), held.size(), eo.mean, eo.max, ec.mean, ec.max);
    }
  }
  try {
    const RgbImage a = read_image(data + "/images/astronaut.png"),
                   b = read_image(data + "/images/messi5.jpg");
    const FaceDetection da = detect_face_landmarks(a, "astronaut.png"),
                        db = detect_face_landmarks(b, "messi5.jpg");
    // Keep the jaw's even points, the brows' ends, the eye corners, the nose tip and base ends, the mouth
    // corners.
    std::vector<int> keep = {0,  2,  4,  6,  8,  10, 12, 14, 16, 17, 21,
                             22, 26, 30, 31, 35, 36, 39, 42, 45, 48, 54},
                     held;
    for (int i = 0; i < 68; ++i)
      if (std::find(keep.begin(), keep.end(), i) == keep.end()) held.push_back(i);
    PairGraphOptions o;
    const FeatureGraphPair g =
        subset_graph(da.landmarks, a.width, a.height, db.landmarks, b.width, b.height, keep, o);
    const ImageRegistration r = register_images(triangulate_image(g.a), triangulate_image(g.b));
    Eigen::MatrixX2d ha(held.size(), 2), hb(held.size(), 2);
    for (size_t i = 0; i < held.size(); ++i)
      ha.row(i) = da.landmarks.points.row(held[i]), hb.row(i) = db.landmarks.points.row(held[i]);
    const ClassicMorph cm = classic_morph(g.a, g.b);
    const Err eo = error(carry_points(r, ha), hb), ec = error(classic_carry(cm, ha), hb);
    std::printf("| astronaut → messi5 (dlib, 68) | %zu / %zu | %.2f / %.1f | %.2f / %.1f |\n", keep.size(),
                held.size(), eo.mean, eo.max, ec.mean, ec.max);
    // Whole-face folds on the real pair.
    PairGraphOptions full;
    full.required_edges = ibug68_curves();
    const FeatureGraphPair gf =
        pair_landmark_graph(da.landmarks, a.width, a.height, db.landmarks, b.width, b.height, full);
    const ImageRegistration rf = register_images(triangulate_image(gf.a), triangulate_image(gf.b));
    std::printf(
        "\nastronaut → messi5, all 68 landmarks: %d graph edges dropped; ours %d folds over t; "
        "piecewise-affine %d of %d triangles fold\n",
        gf.dropped_edges,
        folds_between(rf.a.image.mesh.F, rf.a.image.mesh.V.leftCols<2>(), inbetween_positions(rf, 1.0)),
        classic_morph(gf.a, gf.b).folded, static_cast<int>(classic_morph(gf.a, gf.b).triangles.rows()));
  } catch (const std::exception& e) {
    std::printf("faces skipped: %s\n", e.what());
  }
  return 0;
}
