// Graph consistency: keys by label name, ties by adjacency.
#include <gtest/gtest.h>

#include "gcmap/errors.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/register/compare_graphs.hpp"
#include "gcmap/synth/synth_cortex.hpp"
#include "test_support.hpp"

using namespace gcmap;

namespace {
struct Graphed {
  PreparedSurface p;
  AtlasGraph g;
};
Graphed graphed(const Mesh& m, const Labels& l) {
  Graphed out{prepare_labeled_surface(m, l), {}};
  const Topology t(out.p.surface.mesh);
  out.g = extract_atlas_graph(out.p.surface.mesh, t, out.p.surface.face_labels);
  return out;
}
}  // namespace

TEST(Compare, IdenticalGraphsAreConsistent) {
  SynthOptions o;
  o.vertices = 10000;
  const SynthSurface s = synth_hemisphere(o);
  const Graphed a = graphed(s.mesh, s.labels);
  const GraphComparison c = compare_graphs(a.g, a.p.surface.table, a.g, a.p.surface.table);
  EXPECT_TRUE(c.consistent());
  EXPECT_EQ(c.matched_nodes(), static_cast<int>(a.g.nodes.size()));
  for (size_t n = 0; n < a.g.nodes.size(); ++n) EXPECT_EQ(c.node_match_a[n], static_cast<int>(n));
}

TEST(Compare, WarpWithoutFlipsKeepsTheGraphAndFlipsBreakIt) {
  SynthOptions base;
  base.vertices = 20000;
  const SynthSurface b = synth_hemisphere(base);
  const Graphed gb = graphed(b.mesh, b.labels);
  SubjectOptions so;
  so.vertices = 20000;
  const SynthSubject same = synth_subject(base, so);
  const Graphed gs = graphed(same.surface.mesh, same.surface.labels);
  const GraphComparison c0 = compare_graphs(gb.g, gb.p.surface.table, gs.g, gs.p.surface.table);
  // The generator's own count of adjacency differences (synth) and the graph matching (compare) are separate
  // code: on this pair both must say "no change".
  EXPECT_EQ(same.flips_measured, 0);
  EXPECT_TRUE(c0.consistent());
  so.flips = 2;
  const SynthSubject flipped = synth_subject(base, so);
  const Graphed gf = graphed(flipped.surface.mesh, flipped.surface.labels);
  const GraphComparison c = compare_graphs(gb.g, gb.p.surface.table, gf.g, gf.p.surface.table);
  EXPECT_FALSE(c.consistent());
  // Each flip leaves its own edge and the four edges around it without a partner in the other graph.
  EXPECT_GE(static_cast<int>(c.unmatched_edge_length_a.size()), flipped.flips_measured);
  EXPECT_LT(c.matched_edges(), static_cast<int>(gb.g.edges.size()));
  EXPECT_GT(c.matched_edges(), static_cast<int>(gb.g.edges.size()) / 3);
  for (double l : c.unmatched_edge_length_a) EXPECT_GT(l, 0.0);
}

TEST(Compare, RealPairFsaverage5AndFsLR) {
  GCMAP_DATA_OR_SKIP(root);
  const auto a = io::read_surface(root + "/fsaverage5/surf/lh.white");
  const auto b = io::read_surface(root + "/fsLR-32k/surfaces/fsLR-32k.L.surf.gii");
  const Graphed ga =
      graphed(a.mesh, io::read_labels(root + "/fsaverage5/label/lh.aparc_mics.annot", a.mesh.num_vertices()));
  const Graphed gb =
      graphed(b.mesh, io::read_labels(root + "/fsLR-32k/parcellations/aparc-aseg_conte69_lh.label.gii",
                                      b.mesh.num_vertices()));
  const GraphComparison c = compare_graphs(ga.g, ga.p.surface.table, gb.g, gb.p.surface.table);
  EXPECT_EQ(c.shared_labels.size(), 34u);
  // The label ids differ (annot structure ids vs GIfTI keys) but the names agree, and so does the whole graph
  // (this code measured 66 nodes and 99 edges on both; not asserted here).
  EXPECT_TRUE(c.consistent());
  EXPECT_EQ(c.matched_nodes(), static_cast<int>(ga.g.nodes.size()));
}

TEST(Compare, LabelTablesWithoutSharedNamesAreAnError) {
  SynthOptions o;
  o.vertices = 3000;
  o.regions = 8;
  const SynthSurface s = synth_hemisphere(o);
  const Graphed a = graphed(s.mesh, s.labels);
  LabelTable other = a.p.surface.table;
  for (auto& e : other.entries) e.name = "other_" + e.name;
  try {
    compare_graphs(a.g, a.p.surface.table, a.g, other);
    FAIL();
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("share no region"), std::string::npos);
  }
}
