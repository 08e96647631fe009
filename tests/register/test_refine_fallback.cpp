// Refinement that always reaches a common graph (issue 16) with bounded work (issue 17): label matching, the
// merge fallback on generated non-local differences with a known answer, the bounds, and the refusal that
// remains.
#include <gtest/gtest.h>

#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/register/match_labels.hpp"
#include "gcmap/register/refine_graphs.hpp"
#include "gcmap/register/register_surfaces.hpp"
#include "gcmap/synth/synth_differences.hpp"
#include "test_support.hpp"

using namespace gcmap;

TEST(MatchLabels, NormalisesHemisphereTokensAndCase) {
  EXPECT_EQ(normalize_label_name("L_V1_ROI"), "v1");
  EXPECT_EQ(normalize_label_name("lh.V1"), "v1");
  EXPECT_EQ(normalize_label_name("ctx-lh-superiorfrontal"), "superiorfrontal");
  EXPECT_EQ(normalize_label_name("7Networks_LH_Vis_1"), "7networks_vis_1");
  EXPECT_EQ(normalize_label_name("G_and_S_frontomargin"), "g_and_s_frontomargin");
  EXPECT_EQ(normalize_label_name("L"), "l");  // only dropped tokens: the name stays itself
}

namespace {
Labels labels_of(const std::vector<std::pair<int, std::string>>& entries) {
  Labels l;
  l.ids.resize(static_cast<int>(entries.size()));
  for (size_t i = 0; i < entries.size(); ++i) {
    l.ids[static_cast<int>(i)] = entries[i].first;
    l.table.entries.push_back(make_label_entry(entries[i].first, entries[i].second));
  }
  return l;
}
}  // namespace

TEST(MatchLabels, MapThenNamesThenNormalisedNames) {
  const Labels s = labels_of({{1, "V1"}, {2, "V2"}, {3, "MT"}, {4, "Default_Par_1"}, {5, "lonely"}});
  Labels t =
      labels_of({{10, "L_V1_ROI"}, {11, "V2"}, {12, "L_MST_ROI"}, {13, "Default_PCC_1"}, {14, "other"}});
  LabelMatchOptions o;
  o.map = {{"Default_Par_1", "Default_PCC_1"}};
  const LabelMatch m = match_labels(s, t, o);
  ASSERT_EQ(m.pairs.size(), 3u);
  std::set<std::string> how;
  for (const LabelPair& p : m.pairs) how.insert(p.source_name + ">" + p.target_name + ":" + p.how);
  EXPECT_TRUE(how.count("Default_Par_1>Default_PCC_1:map"));
  EXPECT_TRUE(how.count("V2>V2:name"));
  EXPECT_TRUE(how.count("V1>L_V1_ROI:normalised"));
  EXPECT_EQ(m.only_source, (std::vector<std::string>{"MT", "lonely"}));
  EXPECT_EQ(m.only_target, (std::vector<std::string>{"L_MST_ROI", "other"}));
  EXPECT_EQ(m.renamed(), 2);
  apply_label_match(m, t.table);
  EXPECT_EQ(t.table.name_of(10), "V1");
  EXPECT_EQ(t.table.name_of(13), "Default_Par_1");
  EXPECT_EQ(t.table.name_of(14), "other");
  const std::string table = label_match_table(m);
  EXPECT_NE(table.find("only in the source: MT\n"), std::string::npos) << table;
  EXPECT_NE(table.find("only in the target: other\n"), std::string::npos) << table;
  // A map entry naming a label that is not there is an error naming it.
  o.map = {{"nope", "V2"}};
  EXPECT_THROW(match_labels(s, t, o), InvalidInputError);
}

TEST(MatchLabels, ByKeyIgnoresNamesAndRenamesCollisions) {
  const Labels s = labels_of({{1, "A"}, {2, "B"}});
  Labels t = labels_of({{1, "A_v2"}, {2, "A"}, {3, "B"}});
  LabelMatchOptions o;
  o.mode = LabelMatchMode::Key;
  const LabelMatch m = match_labels(s, t, o);
  ASSERT_EQ(m.pairs.size(), 2u);
  apply_label_match(m, t.table);
  EXPECT_EQ(t.table.name_of(1), "A");
  EXPECT_EQ(t.table.name_of(2), "B");
  EXPECT_EQ(t.table.name_of(3), "B (target)");  // unmatched, would collide with the source's B
}

TEST(MatchLabels, ReadsCsvAndRejectsBadLines) {
  test::TempDir d;
  test::write_text(d / "map.csv", "source,target\n# comment\nV1, L_V1_ROI\n\"MT\",L_MT_ROI\n");
  const auto pairs = read_label_map(d / "map.csv");
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0], (std::pair<std::string, std::string>{"V1", "L_V1_ROI"}));
  EXPECT_EQ(pairs[1].first, "MT");
  test::write_text(d / "bad.csv", "a,b,c\n");
  try {
    read_label_map(d / "bad.csv");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:1"), std::string::npos) << e.what();
  }
}

namespace {
// A generated base and a subject with planted non-local differences, both prepared.
struct Pair {
  LabeledSurface src, tgt;
  std::vector<PlantedDifference> planted;
  std::set<std::string> allowed;  // planted regions and their neighbours in the base
};

Pair make_pair(int vertices, int regions, const DifferenceOptions& d, std::uint64_t seed) {
  SynthOptions base;
  base.vertices = vertices;
  base.regions = regions;
  const SynthSurface b = synth_hemisphere(base);
  SubjectOptions so;
  so.seed = seed;
  so.vertices = vertices;
  SynthSubject s = synth_subject(base, so);
  Pair p;
  p.planted = plant_differences(s.surface.mesh, s.surface.sphere, s.surface.labels, d);
  p.src = prepare_labeled_surface(s.surface.mesh, s.surface.labels).surface;
  p.tgt = prepare_labeled_surface(b.mesh, b.labels).surface;
  const auto adj = region_adjacency(b.mesh, b.labels.ids);
  for (const PlantedDifference& x : p.planted)
    for (const std::string& n : x.regions) {
      p.allowed.insert(n);
      const LabelEntry* e = b.labels.table.find(n);
      if (!e) continue;
      for (auto [u, v] : adj)
        if (u == e->id || v == e->id) p.allowed.insert(b.labels.table.name_of(u == e->id ? v : u));
    }
  return p;
}
}  // namespace

TEST(RefineFallback, GeneratorPlantsWhatItSays) {
  DifferenceOptions d;
  d.long_contacts = 2, d.splits = 1, d.missing = 1;
  const Pair p = make_pair(6000, 40, d, 7);
  ASSERT_EQ(p.planted.size(), 4u);
  std::multiset<std::string> kinds;
  for (const auto& x : p.planted) kinds.insert(x.kind);
  EXPECT_EQ(kinds.count("long_contact"), 2u);
  EXPECT_EQ(kinds.count("split"), 1u);
  EXPECT_EQ(kinds.count("missing"), 1u);
  // The missing region is gone from the source, the split one has a second label there.
  for (const auto& x : p.planted) {
    if (x.kind == "missing") {
      EXPECT_EQ(p.src.table.find(x.regions[0]) != nullptr &&
                    (p.src.face_labels.array() == p.src.table.find(x.regions[0])->id).any(),
                false);
    }
    if (x.kind == "split") {
      ASSERT_NE(p.src.table.find(x.regions[1]), nullptr);
      EXPECT_TRUE((p.src.face_labels.array() == p.src.table.find(x.regions[1])->id).any());
    }
  }
}

TEST(RefineFallback, NonLocalDifferencesEndConsistentAndMergeOnlyPlantedRegions) {
  DifferenceOptions d;
  d.long_contacts = 1, d.splits = 1, d.missing = 1;
  Pair p = make_pair(6000, 40, d, 3);
  ASSERT_EQ(p.planted.size(), 3u);
  RefineOptions local;
  local.merge_fallback = false;
  LabeledSurface a = p.src, b = p.tgt;
  EXPECT_FALSE(refine_pair(a, b, local).consistent);  // region sets differ: local moves cannot help
  int progress_calls = 0;
  RefineOptions o;
  o.progress = [&](const RefineProgress& pr) {
    ++progress_calls;
    EXPECT_LE(pr.attempts, pr.max_attempts);
  };
  const RefineReport rr = refine_pair(p.src, p.tgt, o);
  ASSERT_TRUE(rr.consistent) << (rr.unmatched.empty() ? "" : rr.unmatched[0]);
  EXPECT_GT(progress_calls, 0);
  ASSERT_FALSE(rr.merged.empty());
  // The known answer: every merged region is made of planted regions and their neighbours, and the missing
  // and split regions are in a merge.
  std::set<std::string> merged;
  for (const MergedRegion& m : rr.merged)
    for (const std::string& n : m.members) {
      merged.insert(n);
      EXPECT_TRUE(p.allowed.count(n)) << n << " merged in " << m.name;
    }
  for (const auto& x : p.planted) {
    if (x.kind == "long_contact") continue;
    for (const std::string& n : x.regions) EXPECT_TRUE(merged.count(n)) << x.kind << " " << n;
  }
  EXPECT_LT(merged.size(), 20u);  // far from giving up the whole graph (40 regions)
  EXPECT_TRUE(compare_surfaces(p.src, p.tgt).consistent());
  // And it registers without a fold.
  const Registration r = register_surfaces(p.src, p.tgt);
  EXPECT_EQ(r.h_checks.flipped, 0);
}

TEST(RefineFallback, AttemptCapIsHonoured) {
  SynthOptions base;
  base.vertices = 6000;
  const SynthSurface b = synth_hemisphere(base);
  SubjectOptions so;
  so.flips = 6;
  const SynthSubject s = synth_subject(base, so);
  LabeledSurface a = prepare_labeled_surface(s.surface.mesh, s.surface.labels).surface;
  LabeledSurface t = prepare_labeled_surface(b.mesh, b.labels).surface;
  RefineOptions o;
  o.max_attempts = 1;
  o.merge_fallback = false;
  const RefineReport rr = refine_pair(a, t, o);
  EXPECT_LE(rr.attempts, 1);
  EXPECT_FALSE(rr.consistent);
  EXPECT_EQ(rr.limit, "attempts");
  // With the fallback the same bound still ends consistent.
  o.merge_fallback = true;
  LabeledSurface a2 = prepare_labeled_surface(s.surface.mesh, s.surface.labels).surface;
  LabeledSurface t2 = prepare_labeled_surface(b.mesh, b.labels).surface;
  const RefineReport r2 = refine_pair(a2, t2, o);
  EXPECT_TRUE(r2.consistent);
  EXPECT_LE(r2.attempts, 1);
}

TEST(RefineFallback, NoSharedRegionNamesIsStillARefusal) {
  SynthOptions o;
  o.vertices = 3000;
  o.regions = 12;
  const SynthSurface s = synth_hemisphere(o);
  LabeledSurface a = prepare_labeled_surface(s.mesh, s.labels).surface, b = a;
  for (LabelEntry& e : b.table.entries) e.name = "other_" + e.name;
  EXPECT_THROW(refine_pair(a, b), InvalidInputError);
}
