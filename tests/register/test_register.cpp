// Registration through consistent atlas graphs: bijective, accurate on known pairs, honest on the real pair.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <tuple>

#include "gcmap/errors.hpp"
#include "gcmap/eval/dice.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/map/weights.hpp"
#include "gcmap/prepare/clean_regions.hpp"
#include "gcmap/prepare/face_labels.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/register/refine_graphs.hpp"
#include "gcmap/register/register_surfaces.hpp"
#include "gcmap/synth/synth_cortex.hpp"
#include "test_support.hpp"

using namespace gcmap;

namespace {
void expect_valid_correspondence(const Registration& r) {
  const int nt = r.target.surface.mesh.num_faces();
  ASSERT_EQ(r.correspondence.target_face.size(), r.source.surface.mesh.num_vertices());
  for (int v = 0; v < r.correspondence.target_face.size(); ++v) {
    ASSERT_GE(r.correspondence.target_face[v], 0);
    ASSERT_LT(r.correspondence.target_face[v], nt);
    EXPECT_GE(r.correspondence.weights.row(v).minCoeff(), 0.0);
    EXPECT_NEAR(r.correspondence.weights.row(v).sum(), 1.0, 1e-12);
  }
  // Transferring the target's coordinates gives the deformed source.
  const Eigen::MatrixXd moved = r.correspondence.transfer_values(r.target.surface.mesh.V);
  EXPECT_LT((moved - r.deformed).cwiseAbs().maxCoeff(), 1e-9);
}
}  // namespace

TEST(Register, SelfRegistrationIsTheIdentity) {
  SynthOptions o;
  o.vertices = 12000;
  o.regions = 20;
  const SynthSurface s = synth_hemisphere(o);
  const PreparedSurface p = prepare_labeled_surface(s.mesh, s.labels);
  const Registration r = register_surfaces(p.surface, p.surface);
  EXPECT_EQ(r.h_checks.flipped, 0);
  expect_valid_correspondence(r);
  EXPECT_LT((r.deformed - r.source.surface.mesh.V).rowwise().norm().maxCoeff(), 1e-6);
  const DiceResult d =
      dice_per_region(r.source.surface.mesh, r.source.surface.face_labels, pulled_back_face_labels(r));
  EXPECT_GT(d.overall, 0.999);
}

TEST(Register, RealPairFsaverage5OntoFsLR) {
  GCMAP_DATA_OR_SKIP(root);
  const auto a = io::read_surface(root + "/fsaverage5/surf/lh.white");
  const auto b = io::read_surface(root + "/fsLR-32k/surfaces/fsLR-32k.L.surf.gii");
  const PreparedSurface pa =
      prepare_labeled_surface(a.mesh, io::read_labels(root + "/fsaverage5/label/lh.aparc_mics.annot"));
  const PreparedSurface pb = prepare_labeled_surface(
      b.mesh, io::read_labels(root + "/fsLR-32k/parcellations/aparc-aseg_conte69_lh.label.gii"));
  RegistrationOptions o;
  const Registration r = register_surfaces(pa.surface, pb.surface, o);
  EXPECT_EQ(r.h_checks.flipped, 0);
  EXPECT_EQ(r.h_checks.degenerate, 0);
  EXPECT_EQ(r.h_checks.crooked_edges, 0);
  expect_valid_correspondence(r);
  const DiceResult d =
      dice_per_region(r.source.surface.mesh, r.source.surface.face_labels, pulled_back_face_labels(r));
  EXPECT_GT(
      d.overall,
      0.93);  // regression bound: this code measured 0.961 (the reference is SelfRegistrationIsTheIdentity)
  // The unconstrained disk baseline does far worse on the same pair.
  o.method = RegistrationMethod::Disk;
  const Registration disk = register_surfaces(pa.surface, pb.surface, o);
  const DiceResult dd = dice_per_region(disk.source.surface.mesh, disk.source.surface.face_labels,
                                        pulled_back_face_labels(disk));
  EXPECT_LT(dd.overall, d.overall - 0.2);
  // Case 2: both Desikan-Killiany graphs have the two-edged transversetemporal (between superiortemporal and
  // insula). Refinement splits it the same way in both, so nothing is released and the registration stays
  // one-to-one.
  LabeledSurface sa = pa.surface, sb = pb.surface;
  const RefineReport rr = refine_pair(sa, sb);
  EXPECT_TRUE(rr.consistent);
  EXPECT_EQ(rr.contracted_a + rr.contracted_b, 0);
  EXPECT_EQ(rr.split_regions, 1);
  EXPECT_TRUE(rr.two_edged_left.empty());
  EXPECT_LT(rr.relabeled_area_a, 0.002);
  const GraphComparison c = compare_surfaces(sa, sb);
  EXPECT_TRUE(c.consistent());
  EXPECT_EQ(c.two_edged_a + c.two_edged_b, 0);
  const Registration split = register_surfaces(sa, sb);
  EXPECT_TRUE(split.target.graph.merges.empty());
  EXPECT_EQ(split.h_checks.flipped, 0);
  expect_valid_correspondence(split);
}

TEST(Register, AreaMethodIsTheIdentityOnItselfAndMatchesIntrinsicOnTheRealPair) {
  // Self-registration through the area layout: the source lands on its own vertices.
  SynthOptions so;
  so.vertices = 12000;
  so.regions = 20;
  const SynthSurface s = synth_hemisphere(so);
  const PreparedSurface p = prepare_labeled_surface(s.mesh, s.labels);
  RegistrationOptions area;
  area.method = RegistrationMethod::Area;
  const Registration self = register_surfaces(p.surface, p.surface, area);
  EXPECT_EQ(self.h_checks.flipped, 0);
  EXPECT_EQ(self.h_checks.degenerate, 0);
  expect_valid_correspondence(self);
  EXPECT_LT((self.deformed - self.source.surface.mesh.V).rowwise().norm().maxCoeff(), 1e-6);
  // fsaverage5 -> fs_LR (DK): bijective, straight, and Dice within 0.01 of the intrinsic method's.
  GCMAP_DATA_OR_SKIP(root);
  const auto a = io::read_surface(root + "/fsaverage5/surf/lh.white");
  const auto b = io::read_surface(root + "/fsLR-32k/surfaces/fsLR-32k.L.surf.gii");
  const PreparedSurface pa =
      prepare_labeled_surface(a.mesh, io::read_labels(root + "/fsaverage5/label/lh.aparc_mics.annot"));
  const PreparedSurface pb = prepare_labeled_surface(
      b.mesh, io::read_labels(root + "/fsLR-32k/parcellations/aparc-aseg_conte69_lh.label.gii"));
  const Registration ra = register_surfaces(pa.surface, pb.surface, area);
  const Registration ri = register_surfaces(pa.surface, pb.surface, RegistrationOptions{});
  EXPECT_EQ(ra.target.map.method, MapMethod::Area);
  EXPECT_EQ(ra.h_checks.flipped, 0);
  EXPECT_EQ(ra.h_checks.degenerate, 0);
  EXPECT_EQ(ra.h_checks.crooked_edges, 0);
  EXPECT_EQ(ra.h_checks.nonconvex_regions, 0);
  expect_valid_correspondence(ra);
  auto dice = [](const Registration& r) {
    return dice_per_region(r.source.surface.mesh, r.source.surface.face_labels, pulled_back_face_labels(r))
        .overall;
  };
  EXPECT_NEAR(dice(ra), dice(ri), 0.01);
  EXPECT_EQ(parse_registration_method("area"), RegistrationMethod::Area);
}

TEST(Register, RealParcellationPairsRefineToConsistentGraphs) {
  // fsaverage5 -> fs_LR 32k with finer atlases whose graphs differ between the two meshes (Destrieux: flips,
  // a busy boundary node, three two-edged regions; von Economo: nodes where five and six regions meet).
  // Refinement must make them consistent, relabelling little, and the registration must stay one-to-one.
  GCMAP_DATA_OR_SKIP(root);
  const auto a = io::read_surface(root + "/fsaverage5/surf/lh.white");
  const auto b = io::read_surface(root + "/fsLR-32k/surfaces/fsLR-32k.L.surf.gii");
  // The fs_LR Destrieux label.gii names one label; its values are 1000 + the Destrieux colour-table index,
  // which the fsaverage5 annotation carries.
  const Labels dx5 = io::read_labels(root + "/fsaverage5/label/lh.aparc-a2009s_mics.annot");
  Labels dxlr{Eigen::VectorXi::Constant(b.mesh.num_vertices(), kUnlabeled), dx5.table};
  {
    std::ifstream in(root + "/fsLR-32k/parcellations/aparc-a2009s_conte69_lh.csv");
    int value = 0;
    for (int v = 0; v < b.mesh.num_vertices() && in >> value; ++v)
      dxlr.ids[v] = value >= 1000 ? value - 1000 : kUnlabeled;
  }
  const std::vector<std::tuple<std::string, Labels, Labels>> pairs = {
      {"destrieux", dx5, dxlr},
      {"economo", io::read_labels(root + "/fsaverage5/label/lh.economo_mics.annot"),
       io::read_labels(root + "/fsLR-32k/parcellations/economo_conte69_lh.label.gii")}};
  for (const auto& [name, la, lb] : pairs) {
    SCOPED_TRACE(name);
    LabeledSurface sa = prepare_labeled_surface(a.mesh, la).surface,
                   sb = prepare_labeled_surface(b.mesh, lb).surface;
    const RefineReport rr = refine_pair(sa, sb);
    ASSERT_TRUE(rr.consistent) << (rr.unmatched.empty() ? "" : rr.unmatched[0]);
    EXPECT_GT(rr.contracted_a + rr.contracted_b, 0);
    EXPECT_LT(rr.relabeled_area_a, 0.01);
    EXPECT_LT(rr.relabeled_area_b, 0.01);
    EXPECT_TRUE(rr.two_edged_left.empty());
    const Registration r = register_surfaces(sa, sb);
    EXPECT_EQ(r.h_checks.flipped, 0);
    // Nothing is released for having two edges (von Economo's FDdelta, enclosed by FD, is mapped inside it).
    for (const RegionMerge& m : r.target.graph.merges)
      EXPECT_EQ(m.why.find("two-edged"), std::string::npos) << m.why;
    expect_valid_correspondence(r);
  }
}

TEST(Register, ManySurfacesSplitTwoEdgedRegionsAlike) {
  // fsaverage5, fs_LR 32k and a second copy of fsaverage5, all Desikan-Killiany, have the
  // two-edged transversetemporal: the set splits it the same way in every surface, so all stay consistent.
  GCMAP_DATA_OR_SKIP(root);
  const auto a = io::read_surface(root + "/fsaverage5/surf/lh.white");
  const auto b = io::read_surface(root + "/fsLR-32k/surfaces/fsLR-32k.L.surf.gii");
  const LabeledSurface sa =
      prepare_labeled_surface(a.mesh, io::read_labels(root + "/fsaverage5/label/lh.aparc_mics.annot"))
          .surface;
  const LabeledSurface sb =
      prepare_labeled_surface(
          b.mesh, io::read_labels(root + "/fsLR-32k/parcellations/aparc-aseg_conte69_lh.label.gii"))
          .surface;
  std::vector<LabeledSurface> set{sa, sb, sa};
  const SetRefineReport rep = refine_set(set);
  ASSERT_TRUE(rep.consistent);
  EXPECT_EQ(rep.split_regions, 1);
  EXPECT_TRUE(rep.two_edged_left.empty());
  for (size_t i = 0; i < set.size(); ++i) {
    const GraphComparison c = compare_surfaces(set[0], set[i]);
    EXPECT_TRUE(c.consistent()) << i;
    EXPECT_EQ(c.two_edged_b, 0) << i;
  }
}

TEST(Register, DifferentRegionSetsCannotBeRefined) {
  SynthOptions o;
  o.vertices = 6000;
  const SynthSurface s = synth_hemisphere(o);
  LabeledSurface a = prepare_labeled_surface(s.mesh, s.labels).surface, b = a;
  // Rename one region of b: the two surfaces no longer have the same regions.
  b.table.entries[3].name = "renamed";
  RefineOptions local;
  local.merge_fallback =
      false;  // (the fallback would merge the two unmatched regions: test_refine_fallback.cpp)
  const RefineReport rr = refine_pair(a, b, local);
  EXPECT_FALSE(rr.consistent);
  EXPECT_EQ(rr.contracted_a + rr.contracted_b, 0);
  ASSERT_EQ(rr.unmatched.size(), 2u);
  EXPECT_EQ(rr.unmatched[1], "region only in B: renamed");
}

TEST(Register, InconsistentGraphsAreAClearError) {
  SynthOptions base;
  base.vertices = 15000;
  const SynthSurface b = synth_hemisphere(base);
  SubjectOptions so;
  so.flips = 3;
  const SynthSubject s = synth_subject(base, so);
  const PreparedSurface pb = prepare_labeled_surface(b.mesh, b.labels);
  const PreparedSurface ps = prepare_labeled_surface(s.surface.mesh, s.surface.labels);
  try {
    register_surfaces(ps.surface, pb.surface);
    FAIL() << "expected an inconsistency error";
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("not consistent"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("region_"), std::string::npos) << e.what();
  }
}

TEST(Register, RefinementMakesAFlippedPairConsistentAndGroundTruthHolds) {
  // One planted flip (3 adjacency differences in all), then registration through the refined graphs.
  SynthOptions base;
  base.vertices = 20000;
  const SynthSurface b = synth_hemisphere(base);
  SubjectOptions so;
  so.flips = 1;
  so.seed = 2;
  so.vertices = 16000;
  const SynthSubject s = synth_subject(base, so);
  LabeledSurface src = prepare_labeled_surface(s.surface.mesh, s.surface.labels).surface;
  LabeledSurface tgt = prepare_labeled_surface(b.mesh, b.labels).surface;
  const RefineReport rr = refine_pair(src, tgt);
  ASSERT_TRUE(rr.consistent);
  EXPECT_GT(rr.contracted_a + rr.contracted_b, 0);
  EXPECT_LT(rr.relabeled_area_a, 0.01);
  const Registration r = register_surfaces(src, tgt);
  EXPECT_EQ(r.h_checks.flipped, 0);
  expect_valid_correspondence(r);
  // Ground truth: distance between f(v) and the true corresponding point of the base.
  double sum = 0;
  int n = 0;
  for (int v = 0; v < r.source.surface.mesh.num_vertices(); ++v) {
    const int i = r.source.surface.original_vertex(v);
    if (i < 0) continue;
    sum += (r.deformed.row(v) - s.truth_points.row(i)).norm();
    ++n;
  }
  // Regression bound: this code measured 1.39 mm on a hemisphere about 130 mm long. The reference is the
  // generator's true correspondence itself (truth_points), which no part of the registration sees.
  EXPECT_LT(sum / n, 2.5);
  // Relaxation η of the virtual curves: stays one-to-one and moves only vertices near them.
  RegistrationOptions o;
  o.virtual_vertices = virtual_vertices(src.mesh, rr.virtual_faces_a);
  o.keep_unrelaxed = true;
  const Registration relaxed = register_surfaces(src, tgt, o);
  EXPECT_GT(relaxed.relaxed_vertices, 0);
  EXPECT_EQ(relaxed.h_checks.flipped, 0);
  EXPECT_EQ(relaxed.h_checks.degenerate, 0);
  int moved = 0;
  for (int v = 0; v < r.h.rows(); ++v) moved += (relaxed.h.row(v) - r.h.row(v)).norm() > 1e-12;
  EXPECT_GT(moved, 0);
  EXPECT_LE(moved, relaxed.relaxed_vertices);
  // The stage before relaxation, kept for comparison, is the plain registration.
  ASSERT_TRUE(relaxed.unrelaxed.has_value());
  EXPECT_LT((relaxed.unrelaxed->h - r.h).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((relaxed.unrelaxed->deformed - r.deformed).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_FALSE(r.unrelaxed.has_value());
  // Relaxation lowers the harmonic energy it minimizes: the mean-value residual at the vertices it freed.
  auto residual = [&](const Eigen::MatrixX2d& uv) {
    const Topology t(src.mesh);
    double total = 0;
    std::vector<double> w(64);
    for (int v = 0; v < uv.rows(); ++v) {
      if (!o.virtual_vertices[v] || t.is_boundary_vertex(v)) continue;
      auto [rb, re] = t.ring(v);
      const int deg = static_cast<int>(re - rb);
      w.resize(std::max<size_t>(w.size(), deg));
      if (!mean_value_weights(src.mesh, v, rb, deg, true, w.data())) continue;
      Eigen::RowVector2d avg = Eigen::RowVector2d::Zero();
      for (int j = 0; j < deg; ++j) avg += w[j] * uv.row(rb[j]);
      total += (avg - uv.row(v)).squaredNorm();
    }
    return total;
  };
  EXPECT_LT(residual(relaxed.h), residual(r.h));
  // Provenance stays exact through preparation's and refinement's splits: every prepared vertex is the
  // prolongation of the input positions (rows summing to 1), and the refined surface did gain split vertices.
  int split = 0;
  for (int v = 0; v < src.mesh.num_vertices(); ++v) {
    split += src.original_vertex(v) < 0;
    EXPECT_NEAR(Eigen::RowVectorXd(src.prolongation.row(v)).sum(), 1.0, 1e-15) << "row " << v;
  }
  EXPECT_GT(split, 0);
  EXPECT_LT((src.prolong(s.surface.mesh.V) - src.mesh.V).cwiseAbs().maxCoeff(), 1e-9);
  // One RegistrationTarget serves several sources with the results of register_surfaces.
  const RegistrationTarget target(tgt);
  const Registration again = target.register_source(src), again_relaxed = target.register_source(src, o);
  EXPECT_EQ((again.h - r.h).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((again_relaxed.h - relaxed.h).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(again.correspondence.target_face, r.correspondence.target_face);
  RegistrationOptions uniform;
  uniform.method = RegistrationMethod::Uniform;
  EXPECT_THROW(target.register_source(src, uniform), InvalidInputError);
}

TEST(Register, RefinementConvergesOnMultiFlipPairs) {
  // A family of generated pairs with planted flips: every pair becomes consistent, both surfaces stay clean
  // disks, no region disappears and little area is relabelled.
  SynthOptions base;
  base.vertices = 10000;
  const SynthSurface b = synth_hemisphere(base);
  const LabeledSurface tgt0 = prepare_labeled_surface(b.mesh, b.labels).surface;
  for (unsigned seed : {2u, 3u, 4u})
    for (int flips : {2, 4}) {
      SCOPED_TRACE("seed " + std::to_string(seed) + ", flips " + std::to_string(flips));
      SubjectOptions so;
      so.flips = flips;
      so.seed = seed;
      so.vertices = 8000;
      const SynthSubject sub = synth_subject(base, so);
      LabeledSurface src = prepare_labeled_surface(sub.surface.mesh, sub.surface.labels).surface, tgt = tgt0;
      auto regions = [](const LabeledSurface& s) {
        std::set<int> r(s.face_labels.data(), s.face_labels.data() + s.face_labels.size());
        return r;
      };
      const std::set<int> rs = regions(src), rt = regions(tgt);
      const RefineReport rr = refine_pair(src, tgt);
      ASSERT_TRUE(rr.consistent);
      EXPECT_GT(rr.contracted_a + rr.contracted_b, 0);
      EXPECT_EQ(regions(src), rs);
      EXPECT_EQ(regions(tgt), rt);
      EXPECT_LT(rr.relabeled_area_a, 0.01);
      EXPECT_LT(rr.relabeled_area_b, 0.01);
      for (const LabeledSurface* s : {&src, &tgt}) {
        const Topology t(s->mesh);
        EXPECT_TRUE(t.is_disk());
        EXPECT_TRUE(fragmented_labels(s->mesh, s->face_labels).empty());
      }
      EXPECT_TRUE(compare_surfaces(src, tgt).consistent());
      const Registration r = register_surfaces(src, tgt);
      EXPECT_EQ(r.h_checks.flipped, 0);
    }
}

TEST(Register, ManySurfacesRefineToOneCommonGraph) {
  // Experiment II: a base and three subjects with different planted flips share one graph afterwards, so
  // every two of them are consistent (not only each with the reference).
  SynthOptions base;
  base.vertices = 8000;
  const SynthSurface b = synth_hemisphere(base);
  std::vector<LabeledSurface> set{prepare_labeled_surface(b.mesh, b.labels).surface};
  for (unsigned seed : {2u, 3u, 4u}) {
    SubjectOptions so;
    so.flips = 2;
    so.seed = seed;
    so.vertices = 7000;
    const SynthSubject sub = synth_subject(base, so);
    set.push_back(prepare_labeled_surface(sub.surface.mesh, sub.surface.labels).surface);
  }
  const SetRefineReport rep = refine_set(set);
  ASSERT_TRUE(rep.consistent);
  int total = 0;
  for (size_t i = 0; i < set.size(); ++i) {
    total += rep.contracted[i];
    EXPECT_LT(rep.relabeled_area[i], 0.02);
    EXPECT_EQ(rep.virtual_faces[i].size(), static_cast<size_t>(set[i].mesh.num_faces()));
  }
  EXPECT_GT(total, 0);
  for (size_t i = 0; i < set.size(); ++i)
    for (size_t j = i + 1; j < set.size(); ++j)
      EXPECT_TRUE(compare_surfaces(set[i], set[j]).consistent()) << i << " vs " << j;
}

// Issue 15, item 3: fsaverage5 registered onto itself with Desikan-Killiany, as `gcmap register` does it
// (refinement of the pair, relaxation of the virtual curves), is exactly the identity, with and without
// relaxation. Before the fix the relaxation moved 138 vertices by up to 5 mm.
TEST(Register, RealSelfRegistrationIsExactlyTheIdentityWithRelaxation) {
  GCMAP_DATA_OR_SKIP(root);
  const auto surf = io::read_surface(root + "/fsaverage5/surf/lh.white");
  const Labels labels =
      io::read_labels(root + "/fsaverage5/label/lh.aparc_mics.annot", surf.mesh.num_vertices());
  PreparedSurface a = prepare_labeled_surface(surf.mesh, labels),
                  b = prepare_labeled_surface(surf.mesh, labels);
  const GraphComparison c = compare_surfaces(a.surface, b.surface);
  RegistrationOptions o;
  if (!c.consistent() || c.two_edged_a + c.two_edged_b > 0) {
    const RefineReport rr = refine_pair(a.surface, b.surface);
    ASSERT_TRUE(rr.consistent);
    o.virtual_vertices = virtual_vertices(a.surface.mesh, rr.virtual_faces_a);
    o.target_virtual_vertices = virtual_vertices(b.surface.mesh, rr.virtual_faces_b);
  }
  const bool has_virtual = std::count(o.virtual_vertices.begin(), o.virtual_vertices.end(), 1) > 0;
  EXPECT_TRUE(has_virtual)
      << "DK on fsaverage5 needs refinement; without it this test does not test relaxation";
  o.keep_unrelaxed = true;
  const Registration r = register_surfaces(a.surface, b.surface, o);
  ASSERT_EQ(r.source.surface.mesh.num_vertices(), r.target.surface.mesh.num_vertices());
  const Eigen::MatrixX3d& V = r.target.surface.mesh.V;
  ASSERT_TRUE(r.unrelaxed.has_value());
  // Identity to rounding: every vertex lands on itself within 1e-9 mm (the stages compute the same positions
  // along different paths; measured 4e-10 mm before relaxation, 1.4e-11 mm after), and labels carry over
  // unchanged.
  EXPECT_LT((r.unrelaxed->deformed - V).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(r.relaxed_vertices, 0);
  int moved = 0, relabelled = 0;
  double worst = 0;
  const Eigen::VectorXi carried = r.correspondence.transfer_labels(
      vertex_labels_from_faces(r.target.surface.mesh, r.target.surface.face_labels));
  const Eigen::VectorXi own = vertex_labels_from_faces(r.source.surface.mesh, r.source.surface.face_labels);
  for (int v = 0; v < V.rows(); ++v) {
    const double d = (r.deformed.row(v) - V.row(v)).norm();
    moved += d > 1e-9;
    worst = std::max(worst, d);
    relabelled += carried[v] != own[v];
  }
  EXPECT_EQ(moved, 0) << "up to " << worst << " mm";
  EXPECT_EQ(relabelled, 0);
}
