// Preparation of labelled surfaces: on every shipped parcellation and on generated brains the result is a
// manifold disk, every label is one piece with one fan per vertex, and no chord joins two vertices of one
// graph chain.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/graph/graph_chains.hpp"
#include "gcmap/graph/split_chords.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/map/map_surface.hpp"
#include "gcmap/mesh/split_edges.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/prepare/face_labels.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/synth/synth_cortex.hpp"
#include "test_support.hpp"

using namespace gcmap;
namespace fs = std::filesystem;

namespace {

// Checks every guarantee of prepare_labeled_surface; returns a description of the first violation.
std::string check_prepared(const PreparedSurface& p, int input_vertices) {
  const LabeledSurface& s = p.surface;
  const Topology t(s.mesh);
  if (!t.is_disk())
    return "not a disk: chi=" + std::to_string(t.euler_characteristic()) +
           " loops=" + std::to_string(t.boundary_loops().size());
  const auto frag = fragmented_labels(s.mesh, s.face_labels);
  if (!frag.empty()) return "label " + std::to_string(frag[0]) + " in several pieces";
  for (int v = 0; v < s.mesh.num_vertices(); ++v) {
    auto [hb, he] = t.ring_halfedges(v);
    std::vector<int> ring;
    for (const int* h = hb; h != he; ++h)
      if (*h >= 0) ring.push_back(s.face_labels[Topology::face_of(*h)]);
    const int n = static_cast<int>(ring.size());
    int changes = 0;
    std::set<int> distinct(ring.begin(), ring.end());
    for (int i = 0; i + 1 < n; ++i) changes += ring[i] != ring[i + 1];
    if (!t.is_boundary_vertex(v)) changes += ring[n - 1] != ring[0];
    const int runs = t.is_boundary_vertex(v) ? changes + 1 : std::max(changes, 1);
    if (runs != static_cast<int>(distinct.size()))
      return "vertex " + std::to_string(v) + " has a label in two fans";
  }
  LabeledSurface copy = s;
  if (const int more = split_graph_chords(copy); more != 0) return std::to_string(more) + " chords remain";
  if (s.prolongation.rows() != s.mesh.num_vertices() || s.prolongation.cols() != input_vertices)
    return "prolongation shape";
  for (int v = 0; v < s.mesh.num_vertices(); ++v) {
    double sum = 0;
    for (Prolongation::InnerIterator it(s.prolongation, v); it; ++it) {
      if (it.value() <= 0) return "non-positive weight in row " + std::to_string(v);
      sum += it.value();
    }
    if (sum != 1.0) return "prolongation row " + std::to_string(v) + " sums to " + std::to_string(sum);
  }
  if (static_cast<int>(s.face_origin.size()) != s.mesh.num_faces()) return "face origin size";
  return "";
}

double relabelled_fraction(const PrepareReport& r) {
  for (const auto& f : r.findings)
    if (f.kind == "relabeled") return f.value("area_fraction");
  return -1;
}

// The same share computed here from the result: the area of prepared faces whose label differs from the one
// the input face they lie in got from its vertex labels, over the prepared area.
double changed_area_share(const Mesh& input, const Labels& labels, const PreparedSurface& p) {
  const Eigen::VectorXi initial = face_labels_from_vertices(input, labels.ids);
  const Eigen::VectorXd area = face_areas(p.surface.mesh);
  double changed = 0;
  for (int f = 0; f < p.surface.mesh.num_faces(); ++f)
    if (p.surface.face_labels[f] != initial[p.surface.face_origin[f]]) changed += area[f];
  return changed / area.sum();
}

}  // namespace

TEST(Prepare, FaceLabelRule) {
  Mesh m;
  m.V.resize(3, 3);
  m.V << 0, 0, 0, 4, 0, 0, 0, 1, 0;  // largest angle at vertex 0 (right angle)
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  Eigen::VectorXi vl(3);
  vl << 5, 6, 6;
  EXPECT_EQ(face_labels_from_vertices(m, vl)[0], 6);
  vl << 5, 6, 7;
  EXPECT_EQ(face_labels_from_vertices(m, vl)[0], 5);
  vl << 5, 6;
  EXPECT_THROW(face_labels_from_vertices(m, vl.head(2)), InvalidInputError);
}

TEST(Prepare, EveryShippedParcellation) {
  GCMAP_DATA_OR_SKIP(root);
  struct Case {
    std::string surf, labels, cut;
  };
  std::vector<Case> cases;
  for (const auto& e : fs::directory_iterator(root + "/fsaverage5/label"))
    if (e.path().extension() == ".annot")
      cases.push_back({root + "/fsaverage5/surf/lh.white", e.path().string(),
                       // vosdewael-100 names its medial wall "1" (id 0): the user must say so.
                       e.path().filename().string().find("vosdewael") != std::string::npos ? "0" : ""});
  for (const auto& e : fs::directory_iterator(root + "/fsLR-32k/parcellations"))
    if (e.path().string().ends_with(".label.gii"))
      cases.push_back({root + "/fsLR-32k/surfaces/fsLR-32k.L.surf.gii", e.path().string(), ""});
  ASSERT_EQ(cases.size(), 14u);
  for (const auto& c : cases) {
    SCOPED_TRACE(c.labels);
    const auto s = io::read_surface(c.surf);
    const Labels l = io::read_labels(c.labels, s.mesh.num_vertices());
    PrepareOptions o;
    if (!c.cut.empty()) o.cut = {c.cut};
    const PreparedSurface p = prepare_labeled_surface(s.mesh, l, o);
    EXPECT_EQ(check_prepared(p, s.mesh.num_vertices()), "");
    // Used labels minus the cut ones survive as regions.
    std::set<int> used(l.ids.data(), l.ids.data() + l.ids.size());
    int expected = 0;
    for (int id : used) expected += !p.report.cut_labels.count(id);
    EXPECT_EQ(p.report.regions, expected);
    const double rel = relabelled_fraction(p.report);
    // Faces the clean-up touched and then gave their first label back count in the share but not in the
    // recomputed one: the share is at least the recomputed one and within 1% of it (measured at most 0.2%
    // above).
    const double recomputed = changed_area_share(s.mesh, l, p);
    EXPECT_GE(rel, recomputed - 1e-12);
    EXPECT_LE(rel, 1.01 * recomputed + 1e-9);
    EXPECT_LT(rel, 0.05);  // regression bound: this code measured at most 3.1% (fsaverage5 Glasser)
  }
}

TEST(Prepare, DesikanKillianyKeepsItsRegions) {
  GCMAP_DATA_OR_SKIP(root);
  const auto s = io::read_surface(root + "/fsaverage5/surf/lh.white");
  const Labels l = io::read_labels(root + "/fsaverage5/label/lh.aparc_mics.annot", 10242);
  const PreparedSurface p = prepare_labeled_surface(s.mesh, l);
  EXPECT_EQ(p.report.regions, 34);
  EXPECT_TRUE(p.report.cut_labels.count(l.table.find("unknown")->id));
  EXPECT_TRUE(p.report.cut_labels.count(l.table.find("corpuscallosum")->id));
  const nlohmann::json j = p.report.to_json(l.table);
  EXPECT_EQ(j["regions"], 34);
  EXPECT_EQ(j["input"]["vertices"], 10242);
}

TEST(Prepare, GeneratedBrains) {
  for (int n : {1000, 12000, 60000}) {
    SynthOptions o;
    o.vertices = n;
    o.regions = n < 5000 ? 12 : 34;
    const SynthSurface s = synth_hemisphere(o);
    const PreparedSurface p = prepare_labeled_surface(s.mesh, s.labels);
    EXPECT_EQ(check_prepared(p, s.mesh.num_vertices()), "") << n;
    EXPECT_EQ(p.report.regions, o.regions) << n;
  }
}

TEST(Prepare, ClosedSurfaceWithoutCutLabelIsAnError) {
  SynthOptions o;
  o.vertices = 2000;
  SynthSurface s = synth_hemisphere(o);
  s.labels.ids = (s.labels.ids.array() == 0).select(1, s.labels.ids);  // no medial wall
  try {
    prepare_labeled_surface(s.mesh, s.labels);
    FAIL();
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("--cut"), std::string::npos) << e.what();
  }
  PrepareOptions bad;
  bad.cut = {"no_such_label"};
  EXPECT_THROW(prepare_labeled_surface(s.mesh, s.labels, bad), InvalidInputError);
  Labels short_labels = s.labels;
  short_labels.ids.conservativeResize(10);
  EXPECT_THROW(prepare_labeled_surface(s.mesh, short_labels), InvalidInputError);
}

TEST(Prepare, DiskInputIsUsedAsIs) {
  SynthOptions o;
  o.vertices = 4000;
  const SynthSurface s = synth_hemisphere(o);
  const PreparedSurface first = prepare_labeled_surface(s.mesh, s.labels);
  Labels l{vertex_labels_from_faces(first.surface.mesh, first.surface.face_labels), s.labels.table};
  const PreparedSurface again = prepare_labeled_surface(first.surface.mesh, l);
  EXPECT_EQ(check_prepared(again, first.surface.mesh.num_vertices()), "");
  EXPECT_EQ(again.report.findings[0].kind, "cut");
  EXPECT_EQ(again.report.findings[0].count, 0);
  EXPECT_EQ(again.report.regions, first.report.regions);
}

TEST(Prepare, IslandsAreRelabelledAndReported) {
  SynthOptions o;
  o.vertices = 6000;
  o.regions = 10;
  SynthSurface s = synth_hemisphere(o);
  // Plant a one-ring island of region 3 deep inside another region.
  const Topology t(s.mesh);
  int planted = -1;
  for (int v = 0; v < s.mesh.num_vertices() && planted < 0; ++v) {
    if (s.labels.ids[v] != 5) continue;
    auto [b, e] = t.ring(v);
    bool inner = true;
    for (const int* p = b; p != e; ++p) {
      auto [b2, e2] = t.ring(*p);
      for (const int* q = b2; q != e2; ++q) inner &= s.labels.ids[*q] == 5;
    }
    if (inner) planted = v;
  }
  ASSERT_GE(planted, 0);
  s.labels.ids[planted] = 3;
  for (const int* q = t.ring(planted).first; q != t.ring(planted).second; ++q) s.labels.ids[*q] = 3;
  const PreparedSurface p = prepare_labeled_surface(s.mesh, s.labels);
  EXPECT_EQ(check_prepared(p, s.mesh.num_vertices()), "");
  bool reported = false;
  for (const auto& f : p.report.findings) reported |= f.kind == "islands" && f.count >= 1;
  EXPECT_TRUE(reported);
}

TEST(Prepare, SplitEdgesKeepsAreaOrientationAndManifold) {
  // Split a mixed set on a grid: faces with one, two and three split edges all occur.
  LabeledSurface s;
  s.mesh = test::planar_grid(6);
  s.face_labels = Eigen::VectorXi::Zero(s.mesh.num_faces());
  for (int f = 0; f < s.mesh.num_faces(); ++f) s.face_labels[f] = f % 3;
  s.set_identity_origin();
  const LabeledSurface before = s;
  const Topology t0(s.mesh);
  std::vector<std::array<int, 2>> edges;
  for (int w : std::vector<int>(t0.ring(24).first, t0.ring(24).second))
    edges.push_back({24, w});  // all of one vertex
  edges.push_back({0, 1});     // a boundary edge
  edges.push_back({1, 0});     // a duplicate
  const int nv = s.mesh.num_vertices(), nf = s.mesh.num_faces();
  const EdgeSplit sp = split_edges(s, edges);
  EXPECT_EQ(s.mesh.num_vertices(), nv + static_cast<int>(t0.ring_size(24)) + 1);
  EXPECT_EQ(sp.midpoint[edges.size() - 1], sp.midpoint[edges.size() - 2]);
  EXPECT_EQ(s.mesh.num_faces(), nf + static_cast<int>(sp.face_parent.size()));
  const Topology t(s.mesh);
  EXPECT_TRUE(t.is_disk());
  EXPECT_EQ(t.ring_size(24), t0.ring_size(24));  // an old vertex keeps its valence
  // Every piece is counter-clockwise, lies in its parent, and the pieces of a face tile it.
  const Eigen::VectorXd a0 = face_areas(before.mesh), a1 = face_areas(s.mesh);
  std::vector<double> covered(nf, 0);
  for (int f = 0; f < s.mesh.num_faces(); ++f) {
    const int parent = f < nf ? f : sp.face_parent[f - nf];
    const Eigen::RowVector3d p = s.mesh.V.row(s.mesh.F(f, 0)), q = s.mesh.V.row(s.mesh.F(f, 1)),
                             r = s.mesh.V.row(s.mesh.F(f, 2));
    EXPECT_GT((q - p).cross(r - p).z(), 0) << "face " << f;
    EXPECT_EQ(s.face_labels[f], before.face_labels[parent]);
    EXPECT_EQ(s.face_origin[f], parent);
    covered[parent] += a1[f];
  }
  for (int f = 0; f < nf; ++f) EXPECT_NEAR(covered[f], a0[f], 1e-14);
  for (int v = 0; v < nv; ++v) EXPECT_EQ(s.original_vertex(v), v);
  for (int v = nv; v < s.mesh.num_vertices(); ++v) {
    EXPECT_EQ(s.original_vertex(v), -1);
    EXPECT_EQ(s.prolongation.row(v).nonZeros(), 2);
  }
  // Exact provenance: every vertex is the prolongation of the input positions (midpoints of midpoints
  // included).
  EXPECT_LE((s.prolong(before.mesh.V) - s.mesh.V).cwiseAbs().maxCoeff(), 1e-12);
  // A pair that is not an edge is rejected before anything changes.
  const LabeledSurface copy = s;
  EXPECT_THROW(split_edges(s, {{0, 40}}), InvalidInputError);
  EXPECT_EQ(s.mesh.num_faces(), copy.mesh.num_faces());
  EXPECT_EQ(s.mesh.num_vertices(), copy.mesh.num_vertices());
}

// Issue 15, item 2: fsaverage5 lh.white with one face removed, inside the medial wall or inside precentral.
// Before the fix prepare said "already a disk; nothing cut" and relabelled the whole medial wall into cortex.
// Now the hole is closed (and reported) and the preparation is that of the intact surface; a map of it
// succeeds.
TEST(Prepare, OneTriangleHoleIsClosedAndTheMedialWallCut) {
  GCMAP_DATA_OR_SKIP(root);
  const auto surf = io::read_surface(root + "/fsaverage5/surf/lh.white");
  const Labels labels =
      io::read_labels(root + "/fsaverage5/label/lh.aparc_mics.annot", surf.mesh.num_vertices());
  const PreparedSurface intact = prepare_labeled_surface(surf.mesh, labels);
  const std::set<int> cut = resolve_cut_labels(labels.table, PrepareOptions{});
  int precentral = -1;
  for (const auto& e : labels.table.entries)
    if (e.name == "precentral") precentral = e.id;
  ASSERT_GE(precentral, 0);
  auto face_inside = [&](auto pred) {
    for (int f = surf.mesh.num_faces() / 2; f < surf.mesh.num_faces(); ++f) {
      bool all = true;
      for (int k = 0; k < 3; ++k) {
        all = all && pred(labels.ids[surf.mesh.F(f, k)]);
      }
      if (all) return f;
    }
    return -1;
  };
  const int in_wall = face_inside([&](int l) { return cut.count(l) > 0; });
  const int in_precentral = face_inside([&](int l) { return l == precentral; });
  ASSERT_GE(in_wall, 0);
  ASSERT_GE(in_precentral, 0);
  for (int removed : {in_wall, in_precentral}) {
    Mesh holed = surf.mesh;
    holed.F.row(removed) = holed.F.row(holed.num_faces() - 1);
    holed.F.conservativeResize(holed.num_faces() - 1, 3);
    const PreparedSurface p = prepare_labeled_surface(holed, labels);
    bool reported = false, cut_wall = false;
    for (const auto& f : p.report.findings) {
      reported = reported || (f.kind == "holes_closed" && f.count == 1);
      cut_wall = cut_wall || (f.kind == "cut" && f.count > 0);
    }
    EXPECT_TRUE(reported) << removed;
    EXPECT_TRUE(cut_wall) << removed;
    EXPECT_EQ(p.surface.mesh.num_vertices(), intact.surface.mesh.num_vertices()) << removed;
    EXPECT_EQ(p.surface.mesh.num_faces(), intact.surface.mesh.num_faces()) << removed;
    EXPECT_EQ(p.report.regions, intact.report.regions) << removed;
    EXPECT_NEAR(face_areas(p.surface.mesh).sum(), face_areas(intact.surface.mesh).sum(),
                1e-6 * face_areas(surf.mesh).sum());
    EXPECT_NO_THROW((void)map_labeled_surface(p.surface, MapMethod::Intrinsic)) << removed;
  }
}

// A disk whose medial wall does not reach its boundary (a large hole elsewhere) is an error naming the hole,
// never a silent relabelling of the wall.
TEST(Prepare, LargeHoleAwayFromTheWallIsAnError) {
  GCMAP_DATA_OR_SKIP(root);
  const auto surf = io::read_surface(root + "/fsaverage5/surf/lh.white");
  const Labels labels =
      io::read_labels(root + "/fsaverage5/label/lh.aparc_mics.annot", surf.mesh.num_vertices());
  int precentral = -1;
  for (const auto& e : labels.table.entries)
    if (e.name == "precentral") precentral = e.id;
  // Remove every face touching the 3-ring of a precentral vertex far from other regions: a hole of about 24
  // edges.
  const Topology t(surf.mesh);
  std::set<int> star;
  for (int v = 0; v < surf.mesh.num_vertices() && star.empty(); ++v) {
    if (labels.ids[v] != precentral) continue;
    std::set<int> s2{v}, s3;
    for (int r = 0; r < 4; ++r) {
      s3 = s2;
      for (int u : s2) {
        auto [rb, re] = t.ring(u);
        s3.insert(rb, re);
      }
      if (r == 2) star = s3;  // the 3-ring: the hole's boundary is the 4-ring, over 16 edges
      s2 = s3;
    }
    bool inside = true;
    for (int u : s3) inside = inside && labels.ids[u] == precentral;
    if (!inside) star.clear();
  }
  ASSERT_FALSE(star.empty());
  Mesh holed = surf.mesh;
  std::vector<int> keep;
  for (int f = 0; f < surf.mesh.num_faces(); ++f) {
    bool touches = false;
    for (int k = 0; k < 3; ++k) touches = touches || star.count(surf.mesh.F(f, k));
    if (!touches) keep.push_back(f);
  }
  holed.F.resize(static_cast<int>(keep.size()), 3);
  for (size_t i = 0; i < keep.size(); ++i) holed.F.row(i) = surf.mesh.F.row(keep[i]);
  try {
    (void)prepare_labeled_surface(holed, labels);
    ADD_FAILURE() << "no error";
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("hole"), std::string::npos) << e.what();
  } catch (const Error& e) {
    ADD_FAILURE() << "other error: " << e.what();
  }
}
