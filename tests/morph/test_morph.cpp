// Image registration and morphing: triangulation constraints, rectangle maps, morph end states, ground truth, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/morph/feature_graph.hpp"
#include "gcmap/morph/image_io.hpp"
#include "gcmap/morph/known_warp.hpp"
#include "gcmap/morph/morph_images.hpp"
#include "gcmap/morph/register_images.hpp"
#include "gcmap/morph/triangulate_image.hpp"
#include "gcmap/render/animation.hpp"
#include "test_support.hpp"

using namespace gcmap;
using namespace gcmap::morph;

namespace {

Landmarks grid_landmarks(int w, int h, int nx, int ny) {
  Landmarks l;
  l.points.resize(nx * ny, 2);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      l.points.row(j * nx + i) << (i + 1.0) * (w - 1) / (nx + 1) + 3.0 * ((i + j) % 2), (j + 1.0) * (h - 1) / (ny + 1);
  return l;
}

}  // namespace

TEST(MorphScratch, Horse) {
  GCMAP_DATA_OR_SKIP(root);
  const RgbImage a = read_image(root + "/images/horse.png");
  for (double s : {0.5, 1.0, 2.0, 3.0}) {
    const SwirlWarp w = SwirlWarp::for_image(a.width, a.height, s);
    const RgbImage b = warp_image(a, w);
    const Landmarks la = grid_landmarks(a.width, a.height, 6, 5);
    Landmarks lb;
    lb.points = w.apply(la.points);
    const FeatureGraphPair g = pair_landmark_graph(la, a.width, a.height, lb, b.width, b.height);
    const ImageMesh ma = triangulate_image(g.a), mb = triangulate_image(g.b);
    const ImageRegistration r = register_images(ma, mb);
    double mean = 0, mx = 0;
    for (int v = 0; v < r.a.image.mesh.num_vertices(); ++v) {
      const Eigen::Vector2d p = r.a.image.mesh.V.row(v).head<2>().transpose();
      const double e = (w.apply(p) - Eigen::Vector2d(r.warped.row(v).transpose())).norm();
      mean += e, mx = std::max(mx, e);
    }
    mean /= r.a.image.mesh.num_vertices();
    const ClassicMorph cm = classic_morph(g.a, g.b);
    std::printf("s=%.1f dropped=%d verts=%d/%d regions=%d flips h=%d warped=%d crooked=%d nonconvex=%d between=%d  err mean %.2f max %.2f  classic folded %d  %.3fs\n",
                s, g.dropped_edges, ma.mesh.num_vertices(), mb.mesh.num_vertices(), ma.regions, r.h_checks.flipped,
                r.warped_flips, r.h_checks.crooked_edges, r.h_checks.nonconvex_regions,
                folds_between(r.a.image.mesh.F, r.a.image.mesh.V.leftCols<2>(), inbetween_positions(r, 1.0)), mean, mx,
                cm.folded, r.seconds);
    std::printf("   phiA flips %d crooked %d nonconvex %d fallbacks %d; phiB flips %d crooked %d nonconvex %d\n",
                r.a.map.checks.flipped, r.a.map.checks.crooked_edges, r.a.map.checks.nonconvex_regions,
                r.a.map.node_fallbacks, r.b.map.checks.flipped, r.b.map.checks.crooked_edges,
                r.b.map.checks.nonconvex_regions);
    if (s == 2.0) {
      auto frames = morph_frames(r, a, b, 6);
      write_png("/tmp/image-horse-sheet.png", contact_sheet(frames, 6, 200));
      write_png("/tmp/image-horse-mapA.png", draw_image_map(r.a, a));
      write_png("/tmp/image-horse-mapB.png", draw_image_map(r.b, b));
      write_gif("/tmp/image-horse.gif", frames);
      write_png("/tmp/image-classic.png", draw_mesh_over(classic_frame(cm, a, b, 0.5), cm.triangles, 0.5 * cm.a + 0.5 * cm.b));
    }
  }
}
