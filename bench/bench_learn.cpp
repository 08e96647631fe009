// Cohort learning at the sizes of issue 10: the full nested 10-fold protocol with forward selection over 595
// features × 100 subjects (target ≤ 30 s), and TFCE with 1000 Freedman-Lane permutations on a 10k-vertex mesh
// × 100 subjects (target ≤ 60 s). One iteration each: run with --benchmark_filter to pick one.
#include <benchmark/benchmark.h>

#include <random>

#include "gcmap/cohort/learn/features.hpp"
#include "gcmap/cohort/learn/group_stats.hpp"
#include "gcmap/cohort/learn/validate.hpp"

using namespace gcmap::learn;

static void BM_NestedForward595x100(benchmark::State& state) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> N(0, 1);
  Eigen::MatrixXd X(100, 595);
  Eigen::VectorXi y(100);
  for (int i = 0; i < 100; ++i) {
    y(i) = i % 2;
    for (int j = 0; j < 595; ++j) X(i, j) = N(rng) + (j < 20 && y(i) ? 0.8 : 0.0);
  }
  ClassifierSpec s;
  CvOptions o;
  o.folds = 10;
  o.selection.method = Selector::Forward;
  o.selection.max_features = 20;
  o.threads = static_cast<int>(state.range(0));
  double bacc = 0;
  for (auto _ : state) bacc = cross_validate(X, y, s, o).pooled.balanced_accuracy;
  state.counters["balanced_accuracy"] = bacc;
}
BENCHMARK(BM_NestedForward595x100)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

static void BM_Tfce1000Perm10kx100(benchmark::State& state) {
  // A 101 × 101 grid of vertices (10,201), two triangles per cell.
  const int n = 100;
  Eigen::MatrixX3i F(2 * n * n, 3);
  int f = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j, b = a + 1, c = a + n + 1, d = c + 1;
      F.row(f++) << a, b, d;
      F.row(f++) << a, d, c;
    }
  const int V = (n + 1) * (n + 1);
  const auto edges = mesh_edges(F, V);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> N(0, 1);
  Eigen::MatrixXd noise(V, 100);
  for (int v = 0; v < V; ++v)
    for (int s = 0; s < 100; ++s) noise(v, s) = N(rng);
  const Eigen::MatrixXd Y = smooth_on_mesh(noise, edges, 3).transpose();
  Eigen::VectorXi g(100);
  Eigen::MatrixXd C(100, 2);
  for (int s = 0; s < 100; ++s) {
    g(s) = s % 2;
    C(s, 0) = 50 + 10 * N(rng);
    C(s, 1) = s % 3 == 0;
  }
  GroupMapOptions o;
  o.permutations = 1000;
  o.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(group_maps(Y, g, C, edges, o).p_tfce.minCoeff());
}
BENCHMARK(BM_Tfce1000Perm10kx100)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

BENCHMARK_MAIN();
