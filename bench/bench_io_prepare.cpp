// Reading, validating and preparing a FreeSurfer-sized hemisphere; generating synthetic surfaces.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "gcmap/io/io.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/mesh/validate.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/synth/synth_cortex.hpp"

using namespace gcmap;

namespace {

// A generated hemisphere written once as FreeSurfer lh.white + lh.aparc.annot.
struct Files {
  std::string dir, white, annot;
  explicit Files(int vertices) {
    dir = (std::filesystem::temp_directory_path() / ("gcmap-bench-" + std::to_string(vertices))).string();
    SynthOptions o;
    o.vertices = vertices;
    const SynthSurface s = synth_hemisphere(o);
    write_synth_subject(dir, s, nullptr);
    white = dir + "/surf/lh.white";
    annot = dir + "/label/lh.aparc.annot";
  }
};
const Files& files150k() {
  static const Files f(150000);
  return f;
}

void BM_ReadValidatePrepare(benchmark::State& st) {
  const Files& f = files150k();
  for (auto _ : st) {
    const io::SurfaceFile s = io::read_surface(f.white);
    const Labels l = io::read_labels(f.annot, s.mesh.num_vertices());
    const PreparedSurface p = prepare_labeled_surface(s.mesh, l);
    benchmark::DoNotOptimize(p.surface.mesh.V.data());
    st.counters["vertices"] = s.mesh.num_vertices();
  }
}
BENCHMARK(BM_ReadValidatePrepare)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_ReadSurfaceAndAnnot(benchmark::State& st) {
  const Files& f = files150k();
  for (auto _ : st) {
    const io::SurfaceFile s = io::read_surface(f.white);
    const Labels l = io::read_labels(f.annot, s.mesh.num_vertices());
    benchmark::DoNotOptimize(l.ids.data());
  }
}
BENCHMARK(BM_ReadSurfaceAndAnnot)->Unit(benchmark::kMillisecond);

void BM_ValidateAndTopology(benchmark::State& st) {
  const Mesh m = io::read_surface(files150k().white).mesh;
  for (auto _ : st) {
    Mesh c = m;
    validate_and_repair(c);
    const Topology t(c);
    benchmark::DoNotOptimize(t.num_edges());
  }
}
BENCHMARK(BM_ValidateAndTopology)->Unit(benchmark::kMillisecond);

void BM_SynthHemisphere(benchmark::State& st) {
  SynthOptions o;
  o.vertices = static_cast<int>(st.range(0));
  for (auto _ : st) {
    const SynthSurface s = synth_hemisphere(o);
    benchmark::DoNotOptimize(s.mesh.V.data());
  }
}
BENCHMARK(BM_SynthHemisphere)->Arg(10000)->Arg(150000)->Arg(1000000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
