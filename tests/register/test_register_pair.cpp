// The one-call pipeline (register_inputs / register_pair) and the typed scores of
// eval/score_registration.hpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/eval/score_registration.hpp"
#include "gcmap/register/register_pair.hpp"
#include "gcmap/register/registration_report.hpp"
#include "gcmap/synth/synth_cortex.hpp"

using namespace gcmap;

namespace {

struct Pair {
  SynthSurface base;
  SynthSubject subject;
};

const Pair& flipped_pair() {
  static const Pair p = [] {
    SynthOptions b;
    b.vertices = 8000;
    SubjectOptions so;
    so.flips = 1;
    so.seed = 2;
    so.vertices = 7000;
    return Pair{synth_hemisphere(b), synth_subject(b, so)};
  }();
  return p;
}

}  // namespace

TEST(RegisterPair, IsThePipelineWrittenOutStepByStep) {
  // register_inputs must be exactly: prepare both, refine, register with both maps relaxing their virtual
  // curves.
  const Pair& p = flipped_pair();
  const InputPairRegistration one =
      register_inputs(p.subject.surface.mesh, p.subject.surface.labels, p.base.mesh, p.base.labels);
  ASSERT_TRUE(one.refinement.has_value());
  EXPECT_GT(one.refinement->contracted_a + one.refinement->contracted_b, 0);
  EXPECT_EQ(one.label_match.renamed(), 0);

  LabeledSurface a = prepare_labeled_surface(p.subject.surface.mesh, p.subject.surface.labels).surface;
  LabeledSurface b = prepare_labeled_surface(p.base.mesh, p.base.labels).surface;
  const RefineReport rr = refine_pair(a, b);
  ASSERT_TRUE(rr.consistent);
  RegistrationOptions o;
  o.virtual_vertices = virtual_vertices(a.mesh, rr.virtual_faces_a);
  o.target_virtual_vertices = virtual_vertices(b.mesh, rr.virtual_faces_b);
  const Registration by_hand = register_surfaces(a, b, o);
  ASSERT_EQ(one.registration.deformed.rows(), by_hand.deformed.rows());
  EXPECT_EQ((one.registration.deformed - by_hand.deformed).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(one.registration.h_checks.flipped, 0);
  EXPECT_GT(one.registration.relaxed_vertices, 0);
  EXPECT_GT(one.registration.target_relaxed_vertices, 0);

  // Without relaxation nothing relaxes; the disk map never refines.
  InputPairOptions still;
  still.pair.relax_range = 0;
  EXPECT_EQ(
      register_inputs(p.subject.surface.mesh, p.subject.surface.labels, p.base.mesh, p.base.labels, still)
          .registration.relaxed_vertices,
      0);
  InputPairOptions disk;
  disk.pair.method = RegistrationMethod::Disk;
  EXPECT_FALSE(
      register_inputs(p.subject.surface.mesh, p.subject.surface.labels, p.base.mesh, p.base.labels, disk)
          .refinement.has_value());
}

TEST(RegisterPair, NoSharedRegionNamesBothLabelSets) {
  const Pair& p = flipped_pair();
  Labels renamed = p.base.labels;
  const std::vector<std::string> wall = PrepareOptions::default_cut_names();
  for (LabelEntry& e : renamed.table.entries)
    if (std::find(wall.begin(), wall.end(), e.name) == wall.end())
      e.name = "other_" + e.name;  // the wall is still cut
  InputPairOptions o;
  o.source_labels_name = "subject.annot";
  o.target_labels_name = "base.annot";
  try {
    register_inputs(p.subject.surface.mesh, p.subject.surface.labels, p.base.mesh, renamed, o);
    FAIL() << "expected InvalidInputError";
  } catch (const InvalidInputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("subject.annot and base.annot: no region matches"), std::string::npos) << m;
  }
  // By key the ids still match.
  o.labels.mode = LabelMatchMode::Key;
  EXPECT_NO_THROW(register_inputs(p.subject.surface.mesh, p.subject.surface.labels, p.base.mesh, renamed, o));
}

TEST(RegisterPair, ARelaxRangeOutsideZeroToThreeIsRefusedNotClamped) {
  const Pair& p = flipped_pair();
  for (int bad : {-1, 4}) {
    InputPairOptions o;
    o.pair.relax_range = bad;
    try {
      register_inputs(p.subject.surface.mesh, p.subject.surface.labels, p.base.mesh, p.base.labels, o);
      FAIL() << "relax_range " << bad << " was accepted";
    } catch (const InvalidInputError& e) {
      EXPECT_NE(std::string(e.what()).find("relax_range must be 0"), std::string::npos) << e.what();
    }
  }
}

TEST(RegistrationReport, ScoresEveryStageTheSameWayAndNamesWhatItScored) {
  // The report both front-ends write: the comparison's last row is the registration itself, the stage
  // without relaxation is scored beside it, a held-out parcellation equal to the constraint labels scores
  // what the constraint scores, and the truth is measured on every source input vertex.
  const Pair& p = flipped_pair();
  InputPairOptions o;
  o.pair.keep_unrelaxed = true;
  o.pair.source_name = "subject", o.pair.target_name = "base";
  const InputPairRegistration r =
      register_inputs(p.subject.surface.mesh, p.subject.surface.labels, p.base.mesh, p.base.labels, o);
  RegistrationScoring sc;
  sc.held_source = p.subject.surface.labels, sc.held_target = p.base.labels;
  sc.held_names = {"a.annot", "b.annot"};
  sc.truth = p.subject.truth_points;
  const nlohmann::json rep = registration_report(r, o, p.subject.surface.labels, p.base.mesh, sc);
  EXPECT_EQ(rep["source"], "subject");
  EXPECT_EQ(rep["flipped_faces"], 0);
  const nlohmann::json& rows = rep["comparison"];
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["method"], "intrinsic (no relaxation)");
  EXPECT_EQ(rows[1]["method"], "intrinsic + relaxation");
  EXPECT_EQ(rows[1]["dice"], rep["dice"]["overall"]);
  EXPECT_EQ(rows[0]["dice"], rep["without_relaxation"]["dice"]["overall"]);
  EXPECT_DOUBLE_EQ(rep["held_out_dice"]["overall"].get<double>(), rep["dice"]["overall"].get<double>());
  EXPECT_EQ(rep["held_out_dice"]["labels"], nlohmann::json({"a.annot", "b.annot"}));
  // every input vertex the preparation kept (the medial wall is cut away), and no split vertex
  std::set<int> kept;
  const LabeledSurface& prepared = r.registration.source.surface;
  for (int v = 0; v < prepared.mesh.num_vertices(); ++v)
    if (prepared.original_vertex(v) >= 0) kept.insert(prepared.original_vertex(v));
  EXPECT_EQ(rep["truth_error"]["vertices"].get<int>(), static_cast<int>(kept.size()));
  EXPECT_EQ(rows[1]["truth_error_mean"], rep["truth_error"]["mean"]);
  EXPECT_GT(rep["relaxation"]["relaxed_vertices"].get<int>(), 0);
  EXPECT_TRUE(registration_fold_error(r, o.pair.method, "subject").empty());
  EXPECT_NE(registration_summary(rep).find("intrinsic registration of subject onto base"), std::string::npos);
  // A truth of the wrong size is refused before anything is scored.
  sc.truth.conservativeResize(10, 3);
  EXPECT_THROW(registration_report(r, o, p.subject.surface.labels, p.base.mesh, sc), InvalidInputError);
}

// The source registered onto itself by the identity: every prepared vertex lands on its own input vertex.
static std::vector<int> identity_landing(const LabeledSurface& ls) {
  std::vector<int> self(ls.mesh.num_vertices());
  for (int v = 0; v < ls.mesh.num_vertices(); ++v) self[v] = ls.input_vertex(v);
  return self;
}

TEST(ScoreRegistration, HandComputedTruthAndDice) {
  // A source registered onto itself by the identity: every vertex lands on its own input vertex. Dice is 1
  // for every region; a truth displaced by a fixed vector d gives mean = max = |d| over the original
  // vertices.
  const Pair& p = flipped_pair();
  const PreparedSurface s = prepare_labeled_surface(p.base.mesh, p.base.labels);
  const LabeledSurface& ls = s.surface;
  const int n = ls.mesh.num_vertices();
  const std::vector<int> self = identity_landing(ls);
  Eigen::MatrixX3d truth = p.base.mesh.V;
  truth.rowwise() += Eigen::RowVector3d(3, 4, 0);  // |d| = 5
  ScoreReference ref;
  ref.source = &ls;
  ref.source_labels = &p.base.labels;
  ref.target_labels = &p.base.labels;
  ref.truth = &truth;
  const CorrespondenceScore sc = score_correspondence(ref, self, ls.mesh.V);
  EXPECT_NEAR(sc.dice.overall, 1.0, 1e-12);
  for (const auto& [id, d] : sc.dice.per_region) EXPECT_NEAR(d, 1.0, 1e-12) << id;
  ASSERT_TRUE(sc.truth.has_value());
  EXPECT_NEAR(sc.truth->mean, 5.0, 1e-9);
  EXPECT_NEAR(sc.truth->max, 5.0, 1e-9);
  int originals = 0;
  for (int v = 0; v < n; ++v) originals += ls.original_vertex(v) >= 0;
  EXPECT_EQ(sc.truth->vertices, originals);
  EXPECT_FALSE(sc.truth_virtual.has_value());
  EXPECT_FALSE(sc.held_out.has_value());

  // Every vertex sent to one target vertex: only that vertex's region can overlap at all.
  const std::vector<int> one(n, self[0]);
  const CorrespondenceScore collapsed = score_correspondence(ref, one, ls.mesh.V);
  const int kept = p.base.labels.ids[self[0]];
  for (const auto& [id, d] : collapsed.dice.per_region) {
    if (id != kept) {
      EXPECT_EQ(d, 0.0) << id;
    }
  }
  EXPECT_LT(collapsed.dice.overall, 0.5);

  // The JSON writer's keys.
  const nlohmann::json j = score_to_json(sc, p.base.labels.table);
  EXPECT_TRUE(j.contains("dice") && j["dice"].contains("per_region"));
  EXPECT_EQ(j["truth_error"]["vertices"], originals);
  EXPECT_FALSE(j.contains("flipped_faces"));

  // Sizes that disagree are refused.
  EXPECT_THROW(score_correspondence(ref, std::vector<int>(n - 1, 0), ls.mesh.V), InvalidInputError);
}

TEST(ScoreRegistration, MedialWallLabelsAreNotScoredAndLandingOnThemIsAMiss) {
  // Held-out labels with one region renamed "unknown" (a medial-wall name): the identity scores 1 on the
  // other regions and "unknown" is not among them; where the target's labels carried back are "unknown" but
  // the source's are a region, that region loses overlap. Without the rule (ignore_names empty) "unknown" is
  // scored as a region.
  const Pair& p = flipped_pair();
  const PreparedSurface s = prepare_labeled_surface(p.base.mesh, p.base.labels);
  const LabeledSurface& ls = s.surface;
  const int n = ls.mesh.num_vertices();
  const std::vector<int> self = identity_landing(ls);
  Labels held = p.base.labels;
  const int wall = held.ids[self[0]];
  for (auto& e : held.table.entries)
    if (e.id == wall) e.name = "unknown";
  ScoreReference ref;
  ref.source = &ls;
  ref.source_labels = &p.base.labels;
  ref.target_labels = &p.base.labels;
  ref.held_source = &held;
  ref.held_target = &held;
  const CorrespondenceScore sc = score_correspondence(ref, self, ls.mesh.V);
  ASSERT_TRUE(sc.held_out.has_value());
  EXPECT_FALSE(sc.held_out->per_region.count(wall));
  EXPECT_GT(sc.held_out->per_region.size(), 3u);
  EXPECT_NEAR(sc.held_out->overall, 1.0, 1e-12);
  // The target side relabelled: region `other` carried onto "unknown" everywhere.
  Labels held_target = held;
  const int other = held.ids[self[n / 2]];
  ASSERT_NE(other, wall);
  for (int i = 0; i < held_target.ids.size(); ++i)
    if (held_target.ids[i] == other) held_target.ids[i] = wall;
  ref.held_target = &held_target;
  const CorrespondenceScore missed = score_correspondence(ref, self, ls.mesh.V);
  EXPECT_EQ(missed.held_out->per_region.at(other), 0.0);
  EXPECT_LT(missed.held_out->overall, 1.0);
  EXPECT_FALSE(missed.held_out->per_region.count(wall));
  ref.held_target = &held;
  ref.ignore_names.clear();
  EXPECT_TRUE(score_correspondence(ref, self, ls.mesh.V).held_out->per_region.count(wall));
}
