// Table 6.1 for surfaces on this machine: registration of a 16k-vertex face-like pair through its landmark
// graph (graphs built beforehand, as the dissertation times registration) and a 20-frame morph without
// pictures (positions and colours of every frame). Also the shipped james -> template pair when the data is
// there.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "gcmap/io/io.hpp"
#include "gcmap/io/landmarks.hpp"
#include "gcmap/morph/morph_surfaces.hpp"

using namespace gcmap;
using namespace gcmap::morph;

namespace {

Eigen::Vector2d swirl(const Eigen::Vector2d& p) {
  const Eigen::Vector2d c(0.5, 0.5), d = p - c;
  const double a = 0.6 * std::exp(-d.squaredNorm() / 0.08);
  return c + Eigen::Vector2d(std::cos(a) * d.x() - std::sin(a) * d.y(),
                             std::sin(a) * d.x() + std::cos(a) * d.y());
}

// An n×n-cell height field (a bump at bump_x), its plane positions carried by `warp` when `warped`.
Mesh field(int n, double bump_x, bool warped) {
  Mesh m;
  m.V.resize((n + 1) * (n + 1), 3);
  m.F.resize(2 * n * n, 3);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      Eigen::Vector2d p(double(j) / n, double(i) / n);
      if (warped) p = swirl(p);
      m.V.row(i * (n + 1) + j) << p.x(), p.y(),
          0.3 * std::exp(-((p.x() - bump_x) * (p.x() - bump_x) + (p.y() - 0.5) * (p.y() - 0.5)) / 0.05);
    }
  int f = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j, b = a + 1, c = a + n + 1, d = c + 1;
      m.F.row(f++) << a, b, d;
      m.F.row(f++) << a, d, c;
    }
  return m;
}

Eigen::MatrixX3d landmarks(double bump_x, bool warped) {
  Eigen::MatrixX3d l(25, 3);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      Eigen::Vector2d p(0.15 + 0.175 * j + 0.011 * i, 0.15 + 0.175 * i + 0.006 * j);
      if (warped) p = swirl(p);
      l.row(i * 5 + j) << p.x(), p.y(),
          0.3 * std::exp(-((p.x() - bump_x) * (p.x() - bump_x) + (p.y() - 0.5) * (p.y() - 0.5)) / 0.05);
    }
  return l;
}

struct Prepared {
  SurfaceGraphPair g;
  Registration r;
  Eigen::MatrixXd c0, c1;
};

const Prepared& synthetic() {
  static const Prepared p = [] {
    Prepared q;
    // 114 × 114 cells: 13225 vertices before the graph, about 16k after its chains are inserted.
    const PreparedFace a = prepare_face(field(114, 0.4, false), landmarks(0.4, false), "a");
    const PreparedFace b = prepare_face(field(114, 0.6, true), landmarks(0.6, true), "b");
    q.g = build_surface_graphs(a.scan.surface, a.landmarks.vertex, b.scan.surface, b.landmarks.vertex,
                               automatic_design(25, 8));
    q.r = register_surfaces(q.g.a.surface, q.g.b.surface);
    q.c0 = Eigen::MatrixXd::Constant(q.r.source.surface.mesh.num_vertices(), 3, 120.0);
    q.c1 = Eigen::MatrixXd::Constant(q.r.target.surface.mesh.num_vertices(), 3, 200.0);
    return q;
  }();
  return p;
}

void BM_FaceRegister16k(benchmark::State& st) {
  const Prepared& p = synthetic();
  for (auto _ : st) {
    Registration r = register_surfaces(p.g.a.surface, p.g.b.surface);
    benchmark::DoNotOptimize(r.deformed.data());
  }
  st.counters["source_vertices"] = p.g.a.surface.mesh.num_vertices();
  st.counters["target_vertices"] = p.g.b.surface.mesh.num_vertices();
}
BENCHMARK(BM_FaceRegister16k)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

void BM_FaceMorph20Frames(benchmark::State& st) {
  const Prepared& p = synthetic();
  for (auto _ : st) {
    const Eigen::MatrixXd carried = p.r.correspondence.transfer_values(p.c1);
    double sum = 0;
    for (int i = 0; i < 20; ++i) {
      const double t = i / 19.0;
      const Eigen::MatrixX3d V = morph_positions(p.r, t);
      const Eigen::MatrixXd C = (1 - t) * p.c0 + t * carried;
      sum += V(0, 0) + C(0, 0);
    }
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_FaceMorph20Frames)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

void BM_FaceGraph16k(benchmark::State& st) {
  const PreparedFace a = prepare_face(field(114, 0.4, false), landmarks(0.4, false), "a");
  const PreparedFace b = prepare_face(field(114, 0.6, true), landmarks(0.6, true), "b");
  for (auto _ : st) {
    SurfaceGraphPair g = build_surface_graphs(a.scan.surface, a.landmarks.vertex, b.scan.surface,
                                              b.landmarks.vertex, automatic_design(25, 8));
    benchmark::DoNotOptimize(g.edges.data());
  }
}
BENCHMARK(BM_FaceGraph16k)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

void BM_JamesOntoTemplateRegister(benchmark::State& st) {
  const char* env = std::getenv("GCMAP_DATA");
  const std::string f = std::string(env ? env : "../shared/data") + "/faces_menpo3d/";
  if (!std::filesystem::exists(f + "james.obj")) {
    st.SkipWithError("faces_menpo3d not found (set GCMAP_DATA)");
    return;
  }
  static const SurfaceGraphPair g = [&] {
    const Mesh a = io::read_surface(f + "james.obj").mesh;
    Mesh b = io::read_surface(f + "template.ply").mesh;
    const Eigen::MatrixX3d la = io::read_landmarks_3d(f + "james.ljson").points;
    Eigen::MatrixX3d lb = io::read_landmarks_3d(f + "template.ljson").points;
    const Similarity s = fit_similarity(lb, la);
    b.V = s.apply(b.V), lb = s.apply(lb);
    const PreparedFace pa = prepare_face(a, la, "james"), pb = prepare_face(b, lb, "template");
    return build_surface_graphs(pa.scan.surface, pa.landmarks.vertex, pb.scan.surface, pb.landmarks.vertex,
                                ibug68_design());
  }();
  for (auto _ : st) {
    Registration r = register_surfaces(g.a.surface, g.b.surface);
    benchmark::DoNotOptimize(r.deformed.data());
  }
  st.counters["source_vertices"] = g.a.surface.mesh.num_vertices();
  st.counters["target_vertices"] = g.b.surface.mesh.num_vertices();
}
BENCHMARK(BM_JamesOntoTemplateRegister)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

}  // namespace

BENCHMARK_MAIN();
