// In-region alignment of folding features (register/align_features.hpp): a known warp recovered, no fold,
// fixed vertices untouched, and the stage inside register_pair.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gcmap/errors.hpp"
#include "gcmap/eval/reference_distance.hpp"
#include "gcmap/register/align_features.hpp"
#include "gcmap/register/register_pair.hpp"
#include "gcmap/synth/synth_cortex.hpp"
#include "test_support.hpp"

using namespace gcmap;
using namespace gcmap::test;

namespace {

// Two smooth features of the plane whose gradients are nowhere both small.
Eigen::RowVector2d features_at(double x, double y) {
  return {std::sin(2.5 * M_PI * x + 0.4) + 0.3 * y, std::sin(2.5 * M_PI * y + 0.7) + 0.3 * x};
}

// A smooth warp of the unit square that is the identity on its boundary (amplitude a in square units).
Eigen::RowVector2d warp(double x, double y, double a) {
  const double b = 16 * x * (1 - x) * y * (1 - y);
  return {x + a * b * std::cos(3 * y), y + a * b * std::sin(2 * x + 1)};
}

double signed_area2(const Mesh& m, const Eigen::MatrixX2d& uv, int f) {
  const Eigen::Vector2d a = uv.row(m.F(f, 0)), b = uv.row(m.F(f, 1)), c = uv.row(m.F(f, 2));
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

struct SquareCase {
  Mesh mesh;
  Topology topo;
  std::vector<char> fixed;
  Eigen::MatrixX2d uv;  // the identity map: h before alignment and the target's planar map
  Eigen::MatrixXd target_features, source_features;
  Eigen::MatrixX2d truth;  // where each source vertex truly belongs
};

SquareCase square_case(int n, double amplitude) {
  SquareCase c{planar_grid(n), Topology(planar_grid(n)), {}, {}, {}, {}, {}};
  const int nv = c.mesh.num_vertices();
  c.uv = c.mesh.V.leftCols(2);
  c.fixed.assign(nv, 0);
  c.target_features.resize(nv, 2), c.source_features.resize(nv, 2), c.truth.resize(nv, 2);
  for (int v = 0; v < nv; ++v) {
    c.fixed[v] = c.topo.is_boundary_vertex(v);
    const double x = c.uv(v, 0), y = c.uv(v, 1);
    c.target_features.row(v) = features_at(x, y);
    c.truth.row(v) = warp(x, y, amplitude);
    // The source vertex at (x, y) shows the features of the target at its true position.
    c.source_features.row(v) = features_at(c.truth(v, 0), c.truth(v, 1));
  }
  return c;
}

double mean_error(const Eigen::MatrixX2d& h, const Eigen::MatrixX2d& truth) {
  return (h - truth).rowwise().norm().mean();
}

}  // namespace

TEST(AlignFeatures, RecoversAKnownInRegionWarp) {
  // The target is the source seen through a known smooth warp (identity on the boundary): the alignment must
  // move the source vertices most of the way to their true positions. Measured: the mean error drops 8.8×
  // with λ = 1 and 2.1× with the default, stiffer λ = 10 (chosen on generated brains, where the features are
  // only partly shared).
  const SquareCase c = square_case(40, 0.06);
  const double before = mean_error(c.uv, c.truth);
  EXPECT_GT(before, 0.02);  // the warp is about one grid cell on average
  AlignOptions soft;
  soft.smoothing = 1;
  const FeatureAlignment a = align_features(c.mesh, c.topo, c.fixed, c.uv, c.source_features, c.mesh, c.topo,
                                            c.uv, c.target_features, soft);
  const double after = mean_error(a.h, c.truth);
  EXPECT_LT(after, before / 6) << "before " << before << ", after " << after;
  EXPECT_LT(a.mismatch_after, a.mismatch_before / 20);
  EXPECT_EQ(a.flipped, 0);
  EXPECT_GT(a.steps, 0);
  const FeatureAlignment d = align_features(c.mesh, c.topo, c.fixed, c.uv, c.source_features, c.mesh, c.topo,
                                            c.uv, c.target_features);
  EXPECT_LT(mean_error(d.h, c.truth), before / 1.8);
  EXPECT_EQ(d.flipped, 0);
}

TEST(AlignFeatures, NothingToAlignMovesNothing) {
  // Source and target features equal at the identity: the identity is kept (to rounding).
  SquareCase c = square_case(24, 0.0);
  const FeatureAlignment a = align_features(c.mesh, c.topo, c.fixed, c.uv, c.target_features, c.mesh, c.topo,
                                            c.uv, c.target_features);
  EXPECT_LT(a.max_displacement, 1e-9);
}

TEST(AlignFeatures, RoughFeaturesNeverFoldAndFixedVerticesStay) {
  // Noise features pull every vertex its own way: each step must be cut so that no triangle flips or
  // collapses, and the fixed vertices (here the boundary and an interior line) must not move at all.
  SquareCase c = square_case(30, 0.0);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 1);
  for (int v = 0; v < c.source_features.rows(); ++v)
    for (int k = 0; k < 2; ++k) c.source_features(v, k) = noise(rng), c.target_features(v, k) = noise(rng);
  for (int v = 0; v < c.mesh.num_vertices(); ++v)
    if (std::abs(c.uv(v, 0) - 0.5) < 1e-12) c.fixed[v] = 1;  // an interior "graph edge"
  AlignOptions o;
  o.smoothing = 0;  // no regularisation: the hardest case for the step bound
  o.scales = {0.0};
  o.iterations = 30;
  o.max_step = 2.0;
  const FeatureAlignment a = align_features(c.mesh, c.topo, c.fixed, c.uv, c.source_features, c.mesh, c.topo,
                                            c.uv, c.target_features, o);
  EXPECT_EQ(a.flipped, 0);
  EXPECT_GT(a.max_displacement, 1e-3);  // it did move
  EXPECT_GT(a.cut_steps, 0);            // and the bound was needed
  double min_ratio = 1;
  for (int f = 0; f < c.mesh.num_faces(); ++f) {
    const double before = signed_area2(c.mesh, c.uv, f), after = signed_area2(c.mesh, a.h, f);
    ASSERT_GT(after, 0) << "face " << f;
    min_ratio = std::min(min_ratio, after / before);
  }
  EXPECT_GE(min_ratio, o.min_area_ratio * 0.999);
  for (int v = 0; v < c.mesh.num_vertices(); ++v)
    if (c.fixed[v]) {
      ASSERT_EQ(a.h(v, 0), c.uv(v, 0)) << "vertex " << v;
      ASSERT_EQ(a.h(v, 1), c.uv(v, 1)) << "vertex " << v;
    }
}

TEST(AlignFeatures, RejectsMismatchedOrNonFiniteFeatures) {
  SquareCase c = square_case(8, 0.0);
  EXPECT_THROW(align_features(c.mesh, c.topo, c.fixed, c.uv, c.source_features.leftCols(1), c.mesh, c.topo,
                              c.uv, c.target_features),
               InvalidInputError);
  c.source_features(5, 1) = std::nan("");
  const std::string e = error_of([&] {
    align_features(c.mesh, c.topo, c.fixed, c.uv, c.source_features, c.mesh, c.topo, c.uv, c.target_features);
  });
  EXPECT_NE(e.find("source feature 1 is not finite at vertex 5"), std::string::npos) << e;
  EXPECT_THROW(parse_feature_kinds("sulc,depth"), InvalidInputError);
  EXPECT_THROW(parse_feature_kinds("curv,curv"), InvalidInputError);
  EXPECT_EQ(parse_feature_kinds("curv,sulc"),
            (std::vector<FeatureKind>{FeatureKind::Curv, FeatureKind::Sulc}));
  EXPECT_TRUE(parse_feature_kinds("none").empty());
}

TEST(AlignFeatures, MeanCurvatureOfASphere) {
  // H = 1/r, positive on a convex surface; the computed depth of a sphere is about the same everywhere (no
  // sulci).
  SynthOptions so;
  so.vertices = 2000;
  const SynthSurface s = synth_hemisphere(so);
  const double r = 50;
  const Mesh m{r * s.sphere, s.mesh.F};  // the surface's own sphere: a closed sphere of radius r
  const Topology t(m);
  const Eigen::VectorXd h = mean_curvature(m, t);
  EXPECT_NEAR(h.mean() * r, 1.0, 0.02);
  // Uniform-weight smoothing shrinks an irregular mesh a little unevenly: measured 18% at most.
  const Eigen::VectorXd d = computed_sulcal_depth(m, t);
  EXPECT_LT(d.mean(), 0);  // the smoothed copy lies inside: negative everywhere on a convex surface
  EXPECT_LT((d.array() - d.mean()).abs().maxCoeff(), 0.25 * std::abs(d.mean()));
}

TEST(AlignFeatures, InRegisterPairKeepsGraphAndBoundaryAndFolds) {
  // The stage after the relaxation: on a generated pair, every graph and boundary vertex keeps its planar
  // position exactly, no source face folds, and the interior moves.
  SynthOptions b;
  b.vertices = 4000;
  SubjectOptions so;
  so.seed = 3;
  so.vertices = 3500;
  const SynthSurface base = synth_hemisphere(b);
  const SynthSubject sub = synth_subject(b, so);
  InputPairOptions o;
  o.pair.align = {FeatureKind::Sulc, FeatureKind::Curv};
  const InputPairRegistration p =
      register_inputs(sub.surface.mesh, sub.surface.labels, base.mesh, base.labels, o);
  ASSERT_TRUE(p.alignment.has_value());
  ASSERT_TRUE(p.unaligned.has_value());
  const Registration& r = p.registration;
  EXPECT_EQ(r.h_checks.flipped, 0);
  EXPECT_EQ(r.h_checks.degenerate, 0);
  EXPECT_EQ(p.alignment->flipped, 0);
  const Topology ts(r.source.surface.mesh);
  const std::vector<char>& on_graph = r.source.graph.graph.chains.on_graph;
  int fixed = 0, moved = 0;
  for (int v = 0; v < r.h.rows(); ++v) {
    const bool held = on_graph[v] || ts.is_boundary_vertex(v);
    const double d = (r.h.row(v) - p.unaligned->h.row(v)).norm();
    if (held) {
      ++fixed;
      ASSERT_EQ(d, 0.0) << "graph/boundary vertex " << v << " moved";
    } else if (d > 1e-6) {
      ++moved;
    }
  }
  EXPECT_GT(fixed, 0);
  EXPECT_GT(moved, r.h.rows() / 4);
  EXPECT_LT(p.alignment->mismatch_after, p.alignment->mismatch_before);
}

TEST(ReferenceDistance, MeanMedianAndPercentileOfKnownOffsets) {
  // Eleven vertices 0, 1, ..., 10 mm from their reference: mean 5, median 5, 90th percentile 9, max 10.
  LabeledSurface s;
  s.mesh = planar_grid(1);  // 4 vertices
  s.mesh.V.conservativeResize(11, 3);
  s.mesh.V.bottomRows(7).setZero();
  s.set_identity_origin();
  Eigen::MatrixX3d ref = Eigen::MatrixX3d::Zero(11, 3), ours = ref;
  for (int v = 0; v < 11; ++v) ours(v, 0) = v;
  const ReferenceDistance d = reference_distance(s, ours, ref);
  EXPECT_EQ(d.vertices, 11);
  EXPECT_DOUBLE_EQ(d.mean, 5.0);
  EXPECT_DOUBLE_EQ(d.median, 5.0);
  EXPECT_DOUBLE_EQ(d.p90, 9.0);
  EXPECT_DOUBLE_EQ(d.max, 10.0);
  EXPECT_THROW(reference_distance(s, ours.topRows(3), ref), InvalidInputError);
}
