// Planar maps of a FreeSurfer-sized generated hemisphere (~140k vertices / 280k faces), and CGAL's mean-value
// parameterizer on the same disk mesh in the same run when CGAL is available.
#include <benchmark/benchmark.h>

#include <future>

#include "gcmap/map/map_surface.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/register/refine_graphs.hpp"
#include "gcmap/register/register_surfaces.hpp"
#include "gcmap/synth/synth_cortex.hpp"

#ifdef GCMAP_BENCH_CGAL
#include <CGAL/Eigen_solver_traits.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_parameterization/Circular_border_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Mean_value_coordinates_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include <Eigen/UmfPackSupport>
#endif

using namespace gcmap;

namespace {

const PreparedSurface& prepared(int vertices) {
  static std::map<int, PreparedSurface> cache;
  auto it = cache.find(vertices);
  if (it == cache.end()) {
    SynthOptions o;
    o.vertices = vertices;
    const SynthSurface s = synth_hemisphere(o);
    it = cache.emplace(vertices, prepare_labeled_surface(s.mesh, s.labels)).first;
  }
  return it->second;
}

void BM_IntrinsicMap(benchmark::State& st) {
  const PreparedSurface& p = prepared(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    const SurfaceMap m = map_labeled_surface(p.surface, MapMethod::Intrinsic);
    if (!m.map.checks.ok(true)) st.SkipWithError("map failed its checks");
    benchmark::DoNotOptimize(m.map.uv.data());
  }
  st.counters["vertices"] = p.surface.mesh.num_vertices();
  st.counters["faces"] = p.surface.mesh.num_faces();
}
BENCHMARK(BM_IntrinsicMap)->Arg(150000)->Unit(benchmark::kMillisecond)->MinTime(3.0);

// The area map (docs/area.md) on the same surface: issue 14 asks for at most 2× the intrinsic map's time.
void BM_AreaMap(benchmark::State& st) {
  const PreparedSurface& p = prepared(static_cast<int>(st.range(0)));
  int rounds = 0;
  for (auto _ : st) {
    const SurfaceMap m = map_labeled_surface(p.surface, MapMethod::Area);
    if (!m.map.checks.ok(true)) st.SkipWithError("map failed its checks");
    rounds = m.map.area_layout_rounds;
    benchmark::DoNotOptimize(m.map.uv.data());
  }
  st.counters["vertices"] = p.surface.mesh.num_vertices();
  st.counters["layout_rounds"] = rounds;
}
BENCHMARK(BM_AreaMap)->Arg(150000)->Unit(benchmark::kMillisecond)->MinTime(3.0);

void BM_UniformMap(benchmark::State& st) {
  const PreparedSurface& p = prepared(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    const SurfaceMap m = map_labeled_surface(p.surface, MapMethod::Uniform);
    benchmark::DoNotOptimize(m.map.uv.data());
  }
}
BENCHMARK(BM_UniformMap)->Arg(150000)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_DiskMap(benchmark::State& st) {
  const PreparedSurface& p = prepared(static_cast<int>(st.range(0)));
  const Topology t(p.surface.mesh);
  for (auto _ : st) {
    const PlanarMap m = disk_map(p.surface.mesh, t, MapMethod::Disk);
    benchmark::DoNotOptimize(m.uv.data());
  }
}
BENCHMARK(BM_DiskMap)->Arg(150000)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// End to end registration of a generated subject with planted graph flips onto its base (excluding file
// reading): prepare both, compare graphs, refine, both maps, h, relaxation of the virtual curves,
// composition.
void BM_RegisterPair(benchmark::State& st) {
  SynthOptions base;
  base.vertices = static_cast<int>(st.range(0));
  base.seed = 2;
  const SynthSurface b = synth_hemisphere(base);
  SubjectOptions so;
  so.seed = 1002;
  so.flips = 3;
  const SynthSubject s = synth_subject(base, so);
  int contractions = 0;
  for (auto _ : st) {
    // As gcmap register does: both surfaces prepared at the same time.
    auto pending =
        std::async(std::launch::async, [&] { return prepare_labeled_surface(b.mesh, b.labels).surface; });
    LabeledSurface src = prepare_labeled_surface(s.surface.mesh, s.surface.labels).surface;
    LabeledSurface tgt = pending.get();
    RegistrationOptions o;
    if (!compare_surfaces(src, tgt).consistent()) {
      const RefineReport rr = refine_pair(src, tgt);
      if (!rr.consistent) st.SkipWithError("refinement did not converge");
      contractions = rr.contracted_a + rr.contracted_b;
      o.virtual_vertices = virtual_vertices(src.mesh, rr.virtual_faces_a);
    }
    const Registration r = register_surfaces(src, tgt, o);
    if (r.h_checks.flipped) st.SkipWithError("registration folded");
    benchmark::DoNotOptimize(r.deformed.data());
  }
  st.counters["vertices"] = b.mesh.num_vertices();
  st.counters["contractions"] = contractions;
}
BENCHMARK(BM_RegisterPair)->Arg(16000)->Arg(140000)->Unit(benchmark::kMillisecond)->MinTime(2.0);

#ifdef GCMAP_BENCH_CGAL
using Kernel = CGAL::Simple_cartesian<double>;
using CgalMesh = CGAL::Surface_mesh<Kernel::Point_3>;
namespace SMP = CGAL::Surface_mesh_parameterization;

// CGAL's whole-mesh mean-value system, factored once per coordinate (CGAL calls linear_solver for u, then for
// v). same_settings: UMFPACK with the controls of our solves (symmetric strategy, no iterative refinement),
// for the like-for-like comparison with BM_DiskMap (our one system, factored once, two right-hand sides).
void cgal_mean_value(benchmark::State& st, bool same_settings) {
  const PreparedSurface& p = prepared(static_cast<int>(st.range(0)));
  CgalMesh sm;
  std::vector<CgalMesh::Vertex_index> vid;
  const Mesh& m = p.surface.mesh;
  for (int v = 0; v < m.num_vertices(); ++v)
    vid.push_back(sm.add_vertex(Kernel::Point_3(m.V(v, 0), m.V(v, 1), m.V(v, 2))));
  for (int f = 0; f < m.num_faces(); ++f) sm.add_face(vid[m.F(f, 0)], vid[m.F(f, 1)], vid[m.F(f, 2)]);
  using Border = SMP::Circular_border_arc_length_parameterizer_3<CgalMesh>;
  using Solver = CGAL::Eigen_solver_traits<Eigen::UmfPackLU<CGAL::Eigen_sparse_matrix<double>::EigenType>>;
  using Parameterizer = SMP::Mean_value_coordinates_parameterizer_3<CgalMesh, Border, Solver>;
  const auto bhd = CGAL::Polygon_mesh_processing::longest_border(sm).first;
  for (auto _ : st) {
    Solver solver;
    if (same_settings) {
      solver.solver().umfpackControl()(UMFPACK_STRATEGY) = UMFPACK_STRATEGY_SYMMETRIC;
      solver.solver().umfpackControl()(UMFPACK_IRSTEP) = 0;
    }
    auto uv = sm.add_property_map<CgalMesh::Vertex_index, Kernel::Point_2>("v:uv").first;
    const auto status = SMP::parameterize(sm, Parameterizer(Border(), solver), bhd, uv);
    if (status != SMP::OK) st.SkipWithError("CGAL parameterization failed");
    benchmark::DoNotOptimize(&uv);
    sm.remove_property_map(uv);
  }
  st.counters["vertices"] = m.num_vertices();
}
void BM_CgalMeanValueUmfpack(benchmark::State& st) {
  cgal_mean_value(st, false);
}
BENCHMARK(BM_CgalMeanValueUmfpack)->Arg(150000)->Unit(benchmark::kMillisecond)->MinTime(3.0);
void BM_CgalMeanValueUmfpackOurSettings(benchmark::State& st) {
  cgal_mean_value(st, true);
}
BENCHMARK(BM_CgalMeanValueUmfpackOurSettings)->Arg(150000)->Unit(benchmark::kMillisecond)->MinTime(3.0);
#endif

}  // namespace

BENCHMARK_MAIN();
