// The graph stage (graph/): the atlas graph of a labelled disk counted by hand, and on real parcellations
// Euler's formula, a two-edged region recognised and released by the constraint graph.
#include <gtest/gtest.h>

#include "gcmap/graph/atlas_graph.hpp"
#include "gcmap/graph/constraint_graph.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "test_support.hpp"

using namespace gcmap;

TEST(Graph, HandCountedGraphOfTheFourRegionGrid) {
  // Independent reference for the graph stage: the grid's regions (left stripe 1, middle 2 below / 3 above,
  // right stripe 4) counted by hand. Nodes: where 1, 2, 3 meet and where 2, 3, 4 meet, and the four points
  // where the stripe borders reach the outer boundary: 6. Edges: 1|2, 1|3, 2|3, 2|4, 3|4 inside and one
  // boundary edge per region: 9.
  const LabeledSurface s = test::planar_labelled_grid(12);
  const Topology t(s.mesh);
  const AtlasGraph g = extract_atlas_graph(s.mesh, t, s.face_labels);
  EXPECT_EQ(g.nodes.size(), 6u);
  EXPECT_EQ(g.edges.size(), 9u);
  EXPECT_EQ(g.regions.size(), 4u);
  int boundary_edges = 0;
  for (const GraphEdge& e : g.edges) boundary_edges += e.on_boundary();
  EXPECT_EQ(boundary_edges, 4);
  for (const GraphRegion& r : g.regions) EXPECT_EQ(r.kind, RegionKind::Good) << r.label;
}

TEST(Graph, DesikanKillianyGraphFigures) {
  GCMAP_DATA_OR_SKIP(root);
  const auto s = io::read_surface(root + "/fsaverage5/surf/lh.white");
  const PreparedSurface p =
      prepare_labeled_surface(s.mesh, io::read_labels(root + "/fsaverage5/label/lh.aparc_mics.annot"));
  const Topology t(p.surface.mesh);
  const ConnectivityStats st =
      connectivity_stats(extract_atlas_graph(p.surface.mesh, t, p.surface.face_labels));
  EXPECT_EQ(st.regions, 34);
  // Regression bound, not a reference: this code measured 66 nodes (and 99 edges). The reference is Euler's
  // formula for the planar graph with the outside as one more face: nodes − edges + (regions + 1) = 2.
  EXPECT_GE(st.nodes, 60);
  EXPECT_LE(st.nodes, 80);
  EXPECT_EQ(st.nodes - st.edges + st.regions + 1, 2) << st.nodes << " nodes, " << st.edges << " edges";
  // Destrieux: S_orbital-H_Shaped is a two-edged region; it must be handled.
  const PreparedSurface d =
      prepare_labeled_surface(s.mesh, io::read_labels(root + "/fsaverage5/label/lh.aparc-a2009s_mics.annot"));
  const Topology td(d.surface.mesh);
  const AtlasGraph gd = extract_atlas_graph(d.surface.mesh, td, d.surface.face_labels);
  const int h = gd.region_index(d.surface.table.find("S_orbital-H_Shaped")->id);
  ASSERT_GE(h, 0);
  EXPECT_EQ(gd.regions[h].kind, RegionKind::TwoNodes);
  const ConstraintGraph cg =
      build_constraint_graph(d.surface.mesh, td, d.surface.face_labels, d.surface.table);
  EXPECT_TRUE(connectivity_stats(cg.graph).three_connected());
  bool released = false;
  for (const auto& m : cg.merges) released |= m.label == gd.regions[h].label;
  EXPECT_TRUE(released);
}
