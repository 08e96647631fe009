// Table 6.1 on this machine: registration of a 3k-vertex image pair and a 20-frame 512×512 morph.
#include <benchmark/benchmark.h>

#include "gcmap/morph/known_warp.hpp"
#include "gcmap/morph/morph_images.hpp"
#include "gcmap/morph/register_images.hpp"
#include "gcmap/morph/triangulate_image.hpp"

using namespace gcmap;
using namespace gcmap::morph;

namespace {

struct Pair {
  RgbImage a, b;
  ImageMesh ma, mb;
};

// A 512×512 pattern and its swirl (strength 1) with 30 grid landmarks; meshes of about 3k vertices.
const Pair& pair() {
  static const Pair p = [] {
    Pair q;
    q.a = RgbImage(512, 512);
    for (int y = 0; y < 512; ++y)
      for (int x = 0; x < 512; ++x) {
        std::uint8_t* px = q.a.at(x, y);
        px[0] = static_cast<std::uint8_t>(x / 2), px[1] = static_cast<std::uint8_t>(y / 2),
        px[2] = ((x / 16 + y / 16) % 2) * 200;
      }
    const SwirlWarp w = SwirlWarp::for_image(512, 512, 1.0);
    q.b = warp_image(q.a, w);
    io::ImageLandmarks la;
    la.points.resize(30, 2);
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 6; ++i)
        la.points.row(j * 6 + i) << (i + 1.0 + 0.3 * (j % 2)) * 511 / 7.3, (j + 1.0) * 511 / 6;
    io::ImageLandmarks lb;
    lb.points = w.apply(la.points);
    const FeatureGraphPair g = pair_landmark_graph(la, 512, 512, lb, 512, 512);
    ImageMeshOptions o;
    o.max_edge = 15;  // about 3k vertices on 512×512
    q.ma = triangulate_image(g.a, o);
    q.mb = triangulate_image(g.b, o);
    return q;
  }();
  return p;
}

void BM_TriangulateImage(benchmark::State& state) {
  const Pair& p = pair();
  (void)p;
  io::ImageLandmarks la;
  la.points.resize(30, 2);
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 6; ++i)
      la.points.row(j * 6 + i) << (i + 1.0 + 0.3 * (j % 2)) * 511 / 7.3, (j + 1.0) * 511 / 6;
  const FeatureGraphPair g = pair_landmark_graph(la, 512, 512, la, 512, 512);
  ImageMeshOptions o;
  o.max_edge = 15;
  for (auto _ : state) benchmark::DoNotOptimize(triangulate_image(g.a, o));
}
BENCHMARK(BM_TriangulateImage)->Unit(benchmark::kMillisecond);

void BM_RegisterImagePair(benchmark::State& state) {
  const Pair& p = pair();
  MapOptions o;
  o.threads = 1;
  for (auto _ : state) benchmark::DoNotOptimize(register_images(p.ma, p.mb, o));
  state.counters["vertices_a"] = p.ma.mesh.num_vertices();
  state.counters["vertices_b"] = p.mb.mesh.num_vertices();
}
BENCHMARK(BM_RegisterImagePair)->Unit(benchmark::kMillisecond);

void BM_Morph20Frames512(benchmark::State& state) {
  const Pair& p = pair();
  const ImageRegistration r = register_images(p.ma, p.mb);
  for (auto _ : state) benchmark::DoNotOptimize(morph_frames(r, p.a, p.b, 20));
}
BENCHMARK(BM_Morph20Frames512)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
