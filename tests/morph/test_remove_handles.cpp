// Topological noise in scans (issue 22 §3): handles cut open along their shortest non-contractible cycles
// (morph::cut_handles, the ScanOptions::cut_handles hook of prepare_scan) and the cut loops filled. The scans
// with handles are made here: two nearby triangles of a surface are removed and bridged by a small tube
// arched off it.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <queue>

#include "gcmap/io/io.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/mesh/validate.hpp"
#include "gcmap/morph/remove_handles.hpp"
#include "gcmap/prepare/prepare_scan.hpp"
#include "test_support.hpp"

using namespace gcmap;

namespace {

// A bump over the unit square (n×n cells): a disk.
Mesh bump_disk(int n) {
  Mesh m = test::planar_grid(n);
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double x = m.V(v, 0) - 0.5, y = m.V(v, 1) - 0.5;
    m.V(v, 2) = 0.3 * std::exp(-(x * x + y * y) / 0.05);
  }
  return m;
}

// `m` with `k` handles: per handle two triangles `rings` vertex rings apart (in the largest component, away
// from the boundary and from the other handles) removed and their loops joined by a tube of 4 segments arched
// off the surface along the first triangle's normal.
Mesh with_handles(const Mesh& m, int k, int rings = 3) {
  const Topology t(m);
  std::vector<int> size(t.num_components(), 0);
  for (int c : t.face_component()) ++size[c];
  const int big = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
  // Vertex graph distances (in edges) from the boundary, to keep handles off it.
  const int nv = m.num_vertices();
  std::vector<std::vector<int>> adj(nv);
  for (int f = 0; f < m.num_faces(); ++f)
    for (int j = 0; j < 3; ++j)
      adj[m.F(f, j)].push_back(m.F(f, (j + 1) % 3)), adj[m.F(f, (j + 1) % 3)].push_back(m.F(f, j));
  const auto bfs = [&](const std::vector<int>& from) {
    std::vector<int> d(nv, 1 << 29);
    std::queue<int> q;
    for (int v : from) d[v] = 0, q.push(v);
    while (!q.empty()) {
      const int v = q.front();
      q.pop();
      for (int w : adj[v])
        if (d[w] > d[v] + 1) d[w] = d[v] + 1, q.push(w);
    }
    return d;
  };
  std::vector<int> bverts;
  for (int v = 0; v < nv; ++v)
    if (t.is_boundary_vertex(v)) bverts.push_back(v);
  const std::vector<int> from_boundary = bfs(bverts);
  std::vector<char> used(nv, 0), face_gone(m.num_faces(), 0);
  std::vector<std::array<int, 2>> pairs;
  // Seeds spread over the surface: faces taken in a fixed stride order.
  const int stride = std::max(1, m.num_faces() / (7 * k + 1));
  for (int start = 0; start < stride && static_cast<int>(pairs.size()) < k; start += std::max(1, stride / 5))
    for (int a = start; a < m.num_faces() && static_cast<int>(pairs.size()) < k; a += stride) {
      if (t.face_component()[a] != big) continue;
      bool ok = true;
      for (int j = 0; j < 3; ++j) ok = ok && from_boundary[m.F(a, j)] > rings + 4 && !used[m.F(a, j)];
      if (!ok) continue;
      const std::vector<int> d = bfs({m.F(a, 0), m.F(a, 1), m.F(a, 2)});
      int b = -1;
      for (int f = 0; f < m.num_faces() && b < 0; ++f)
        if (std::min({d[m.F(f, 0)], d[m.F(f, 1)], d[m.F(f, 2)]}) == rings &&
            std::max({d[m.F(f, 0)], d[m.F(f, 1)], d[m.F(f, 2)]}) == rings + 1 && t.face_component()[f] == big)
          b = f;
      if (b < 0) continue;
      for (int j = 0; j < 3; ++j) ok = ok && !used[m.F(b, j)];
      if (!ok) continue;
      for (int v = 0; v < nv; ++v)
        if (d[v] <= 2 * rings + 2) used[v] = 1;
      pairs.push_back({a, b});
      face_gone[a] = face_gone[b] = 1;
    }
  EXPECT_EQ(static_cast<int>(pairs.size()), k) << "could not place the handles";
  Mesh out;
  std::vector<Eigen::RowVector3d> V(m.V.rows());
  for (int v = 0; v < nv; ++v) V[v] = m.V.row(v);
  std::vector<std::array<int, 3>> F;
  for (int f = 0; f < m.num_faces(); ++f)
    if (!face_gone[f]) F.push_back({m.F(f, 0), m.F(f, 1), m.F(f, 2)});
  const int segments = 4;
  for (const auto& [a, b] : pairs) {
    const std::array<int, 3> ra = {m.F(a, 0), m.F(a, 1), m.F(a, 2)};
    // The tube's faces run a_i -> a_{i+1} at its start and must run b_j -> b_{j+1} at its end: the end ring
    // is b in reverse order.
    const std::array<int, 3> rb = {m.F(b, 0), m.F(b, 2), m.F(b, 1)};
    const Eigen::RowVector3d ca = (m.V.row(ra[0]) + m.V.row(ra[1]) + m.V.row(ra[2])) / 3,
                             cb = (m.V.row(rb[0]) + m.V.row(rb[1]) + m.V.row(rb[2])) / 3;
    const Eigen::RowVector3d n =
        (m.V.row(ra[1]) - m.V.row(ra[0])).cross(m.V.row(ra[2]) - m.V.row(ra[0])).normalized();
    const double lift = 1.0 * (cb - ca).norm();
    std::array<int, 3> prev = ra;
    for (int s = 1; s <= segments; ++s) {
      std::array<int, 3> cur;
      if (s == segments) {
        cur = rb;
      } else {
        const double u = static_cast<double>(s) / segments;
        for (int i = 0; i < 3; ++i) {
          cur[i] = static_cast<int>(V.size());
          V.push_back((1 - u) * m.V.row(ra[i]) + u * m.V.row(rb[i]) + lift * std::sin(M_PI * u) * n);
        }
      }
      for (int i = 0; i < 3; ++i) {
        const int j = (i + 1) % 3;
        F.push_back({prev[i], prev[j], cur[j]});
        F.push_back({prev[i], cur[j], cur[i]});
      }
      prev = cur;
    }
  }
  out.V.resize(static_cast<int>(V.size()), 3);
  for (size_t i = 0; i < V.size(); ++i) out.V.row(static_cast<int>(i)) = V[i];
  out.F.resize(static_cast<int>(F.size()), 3);
  for (size_t i = 0; i < F.size(); ++i) out.F.row(static_cast<int>(i)) << F[i][0], F[i][1], F[i][2];
  return out;
}

// Genus of the largest component with its holes closed.
int closed_genus(const Mesh& m) {
  const Topology t(m);
  return (2 - t.euler_characteristic() - static_cast<int>(t.boundary_loops().size())) / 2;
}

}  // namespace

TEST(RemoveHandles, PlantedHandlesAreHandlesAndTheOldPreparationRefusesThem) {
  const Mesh d = bump_disk(60);
  EXPECT_EQ(closed_genus(d), 0);
  for (int k : {1, 4}) {
    const Mesh h = with_handles(d, k);
    EXPECT_EQ(closed_genus(h), k);
    const std::string e = test::error_of([&] { prepare_scan(h); });
    EXPECT_NE(e.find("genus > 0, cannot be repaired"), std::string::npos) << e;
  }
}

TEST(RemoveHandles, GeneratedDiskWithOneHandleIsRepairedToADisk) {
  const Mesh d = bump_disk(60);
  for (int k : {1}) {
    const Mesh h = with_handles(d, k);
    ASSERT_EQ(closed_genus(h), k);
    const PreparedScan p = prepare_scan(h, morph::scan_options_with_handle_repair());
    const Topology t(p.surface.mesh);
    EXPECT_TRUE(t.is_disk()) << k;
    EXPECT_EQ(t.euler_characteristic(), 1);
    EXPECT_EQ(t.boundary_loops().size(), 1u);
    EXPECT_EQ(p.handles_cut, k);
    EXPECT_EQ(p.filled_loops, 2 * k);  // the disk had no holes: every filled loop is a cut's
    EXPECT_GT(p.handle_fill_faces, 0);
    EXPECT_EQ(p.handle_faces_removed, 0);
    // Each cut runs around a tube (three edges of about 1/60 each), not across the surface.
    for (double l : p.handle_cycle_lengths) EXPECT_LT(l, 0.1) << k;
    // Provenance: every vertex of the disk is an exact combination of input vertices.
    EXPECT_EQ(p.surface.prolongation.cols(), h.num_vertices());
    const Eigen::MatrixXd back = p.surface.prolongation * h.V;
    EXPECT_LT((back - p.surface.mesh.V).cwiseAbs().maxCoeff(), 1e-9);
    const nlohmann::json j = p.to_json();
    EXPECT_EQ(j["handles"]["cut"].get<int>(), k);
    bool found = false;
    for (const auto& f : p.findings) found = found || (f.kind == "handles_cut" && f.count == k);
    EXPECT_TRUE(found);
  }
}

TEST(RemoveHandles, BeyondTheLimitsIsRefusedNamingTheCountAndTheOption) {
  const Mesh h = with_handles(bump_disk(40), 3);
  morph::HandleOptions o;
  o.max_handles = 2;
  std::string e = test::error_of([&] { prepare_scan(h, morph::scan_options_with_handle_repair(o)); });
  EXPECT_NE(e.find("3 handles"), std::string::npos) << e;
  EXPECT_NE(e.find("--max-handles"), std::string::npos) << e;
  o = {};
  o.max_cycle_fraction = 1e-4;
  e = test::error_of([&] { prepare_scan(h, morph::scan_options_with_handle_repair(o)); });
  EXPECT_NE(e.find("--max-handle-cycle"), std::string::npos) << e;
  o = {};
  o.max_handles = -1;
  e = test::error_of([&] { morph::scan_options_with_handle_repair(o); });
  EXPECT_NE(e.find("--max-handles"), std::string::npos) << e;
}

// Issue 22 §3: 2 to 10 handles. After the first cut the shortest non-contractible loops from the base points
// are lassos whose two legs differ, so each loop is split into its simple cycles and the shortest usable one
// is cut.
TEST(RemoveHandles, GeneratedDiskWithTwoToTenHandlesIsRepairedToADisk) {
  const Mesh d = bump_disk(60);
  for (int k : {2, 5, 10}) {
    const Mesh h = with_handles(d, k);
    const PreparedScan p = prepare_scan(h, morph::scan_options_with_handle_repair());
    EXPECT_TRUE(Topology(p.surface.mesh).is_disk()) << k;
    EXPECT_EQ(p.handles_cut, k);
  }
}

TEST(RemoveHandles, RealScanWithHandlesIsRepairedToADisk) {
  GCMAP_DATA_OR_SKIP(root);
  const io::SurfaceFile james = io::read_surface(root + "/faces_menpo3d/james.obj");
  const PreparedScan clean = prepare_scan(james.mesh);
  // The scan as read has a bow-tie vertex, which the planting helper's topology refuses: handles are planted
  // on the scan with only that repaired (its holes and the rest of it as scanned).
  Mesh raw = james.mesh;
  validate_and_repair(raw);
  for (int k : {1, 10}) {
    const Mesh h = with_handles(raw, k);
    const PreparedScan p = prepare_scan(h, morph::scan_options_with_handle_repair());
    const Topology t(p.surface.mesh);
    EXPECT_TRUE(t.is_disk()) << k;
    EXPECT_EQ(p.handles_cut, k);
    EXPECT_EQ(p.filled_loops, clean.filled_loops + 2 * k);
  }
}

TEST(MorphCli, ScanWithAHandleMorphsOntoTheTemplate) {
  GCMAP_DATA_OR_SKIP(root);
  test::TempDir d;
  const std::string f = root + "/faces_menpo3d/";
  Mesh raw = io::read_surface(f + "james.obj").mesh;
  validate_and_repair(raw);  // the bow-tie vertex only (see above)
  io::write_surface(d / "handle.ply", with_handles(raw, 1));
  const std::string args = "morph " + d / "handle.ply" + " " + f + "template.ply --landmarks-src " + f +
                           "james.ljson --landmarks-tgt " + f + "template.ljson --frames 2 -q -o ";
  const auto refused = test::run_cli(args + d / "none" + " --max-handles 0");
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_NE(refused.output.find("--max-handles"), std::string::npos) << refused.output;
  // This run was not deterministic (session 8: about 1 in 30–80 ended "not one-to-one", every run under
  // valgrind): the graph's completion edges were read in CGAL's address order. Now one run, and the same
  // output twice.
  const auto r = test::run_cli(args + d / "m0");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto again = test::run_cli(args + d / "m1_with_a_longer_path");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(test::read_text(d / "m0/deformed.ply"),
            test::read_text(d / "m1_with_a_longer_path/deformed.ply"));
  const auto j = nlohmann::json::parse(test::read_text(d / "m0/report.json"));
  EXPECT_EQ(j["source"]["handles"]["cut"].get<int>(), 1);
  EXPECT_EQ(j["target"]["handles"]["cut"].get<int>(), 0);
  EXPECT_EQ(j["h"]["flipped_faces"].get<int>(), 0);
}
