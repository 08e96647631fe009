// Planar maps: on every shipped parcellation and on generated brains, uniform and intrinsic maps are
// bijective with straight edges and convex regions; property tests for reproduction and invariance.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "gcmap/errors.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/map/map_surface.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/synth/synth_cortex.hpp"
#include "test_support.hpp"

using namespace gcmap;
namespace fs = std::filesystem;

namespace {

// Checks a constrained map without check_map (the checker under test), from the mesh, the planar positions
// and the constraint regions only. Returns a description of the first violation, or "".
//  - orientation: every face has positive signed area, and the face areas add up to the area enclosed by the
//  boundary
//    loop (so the faces cover the domain once: no overlap);
//  - straightness and convexity, from the angle a region occupies at each vertex (the sum of the corner
//  angles of its
//    faces there): at most π + tol at every vertex of its boundary (a simple polygon with no reflex corner is
//    convex), exactly π at a vertex inside a graph edge (two regions, not on the boundary: the edge goes
//    straight through), and 2π around every vertex inside a region; with `straight_boundary` (uniform: a
//    polygon) the boundary bends only at graph nodes and at the virtual boundary nodes the map reports.
std::string independent_map_violation(const SurfaceMap& m, bool straight_boundary, double tol = 1e-6) {
  const Mesh& mesh = m.surface.mesh;
  const Eigen::MatrixX2d& uv = m.map.uv;
  const Eigen::VectorXi& region = m.graph.face_regions;
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  if (uv.rows() != nv || region.size() != nf) return "sizes";
  auto p = [&](int v) { return Eigen::Vector2d(uv(v, 0), uv(v, 1)); };
  double area_sum = 0;
  // Per vertex: (region, angle) pairs; boundary vertices from the edge count.
  std::vector<std::vector<std::pair<int, double>>> angles(nv);
  std::map<std::pair<int, int>, int> edge_use;
  for (int f = 0; f < nf; ++f) {
    const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
    const Eigen::Vector2d e1 = p(b) - p(a), e2 = p(c) - p(a);
    const double signed_area = 0.5 * (e1.x() * e2.y() - e1.y() * e2.x());
    if (!(signed_area > 0))
      return "face " + std::to_string(f) + " has signed area " + std::to_string(signed_area);
    area_sum += signed_area;
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k), v1 = mesh.F(f, (k + 1) % 3), v2 = mesh.F(f, (k + 2) % 3);
      const Eigen::Vector2d x = p(v1) - p(v), y = p(v2) - p(v);
      const double ang = std::atan2(x.x() * y.y() - x.y() * y.x(), x.dot(y));
      auto& list = angles[v];
      auto it = std::find_if(list.begin(), list.end(), [&](const auto& q) { return q.first == region[f]; });
      if (it == list.end())
        list.push_back({region[f], ang});
      else
        it->second += ang;
      ++edge_use[{std::min(v, v1), std::max(v, v1)}];
    }
  }
  std::vector<char> on_boundary(nv, 0);
  std::map<int, int> next;  // boundary loop, in face orientation
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      if (edge_use[{std::min(a, b), std::max(a, b)}] == 1) on_boundary[a] = on_boundary[b] = 1, next[a] = b;
    }
  if (next.empty()) return "no boundary";
  double enclosed = 0;
  int start = next.begin()->first, v = start, steps = 0;
  do {
    const int w = next.at(v);
    enclosed += 0.5 * (uv(v, 0) * uv(w, 1) - uv(w, 0) * uv(v, 1));
    v = w;
  } while (v != start && ++steps <= nv);
  if (steps != static_cast<int>(next.size()) - 1) return "boundary is not one loop";
  if (std::abs(area_sum - enclosed) > 1e-9 * enclosed)
    return "faces cover " + std::to_string(area_sum) + " but the boundary encloses " +
           std::to_string(enclosed);
  int corners = 0;  // polygon corners inside one region's boundary edge (uniform: virtual boundary nodes)
  for (int u = 0; u < nv; ++u) {
    const auto& list = angles[u];
    const bool bnd = on_boundary[u];
    for (const auto& [r, ang] : list) {
      const bool alone = list.size() == 1;
      if (!bnd && alone && std::abs(ang - 2 * M_PI) > tol)
        return "vertex " + std::to_string(u) + " inside region " + std::to_string(r) + ": angles sum to " +
               std::to_string(ang);
      if ((bnd || !alone) && ang > M_PI + tol)
        return "region " + std::to_string(r) + " has a reflex corner (" + std::to_string(ang) +
               " rad) at vertex " + std::to_string(u);
      if (bnd && alone && straight_boundary && ang < M_PI - tol) ++corners;
      if (!bnd && list.size() == 2 && std::abs(ang - M_PI) > tol)
        return "edge bends at vertex " + std::to_string(u) + " (region " + std::to_string(r) + ": " +
               std::to_string(ang) + " rad, not π)";
    }
  }
  if (straight_boundary && corners > m.map.virtual_boundary_nodes)
    return std::to_string(corners) + " boundary edges bend, but only " +
           std::to_string(m.map.virtual_boundary_nodes) + " virtual boundary nodes were added";
  return "";
}

void expect_good_map(const SurfaceMap& m, const std::string& what) {
  // Our own check first, then the checker's verdict.
  EXPECT_EQ(independent_map_violation(m, m.map.method == MapMethod::Uniform), "") << what;
  const MapChecks& c = m.map.checks;
  EXPECT_EQ(c.flipped, 0) << what;
  // Zero-area faces never; faces of positive area below the area floor (kFaceAreaFloorOfMedian) only where
  // the uniform and intrinsic maps crowd (fs_LR Destrieux and von Economo): the area map has none.
  EXPECT_EQ(c.degenerate - c.below_area_floor, 0) << what;
  if (m.map.method == MapMethod::Area) {
    EXPECT_EQ(c.below_area_floor, 0) << what << " smallest/median " << c.min_face_area_ratio;
  }
  EXPECT_EQ(c.crooked_edges, 0) << what << " max deviation " << c.max_edge_deviation;
  EXPECT_LT(c.max_edge_deviation, 1e-9) << what;
  EXPECT_EQ(c.nonconvex_regions, 0) << what;
  // Boundary on the domain: the unit circle (intrinsic) or inside it (uniform polygon, corners on the
  // circle).
  const Topology t(m.surface.mesh);
  for (int v : t.boundary_loops()[0]) {
    const double r = m.map.uv.row(v).norm();
    if (m.map.method == MapMethod::Intrinsic)
      EXPECT_NEAR(r, 1.0, 1e-12) << what;
    else
      EXPECT_LE(r, 1.0 + 1e-12) << what;
  }
}

}  // namespace

TEST(Maps, EveryShippedParcellationBothMethods) {
  GCMAP_DATA_OR_SKIP(root);
  std::vector<std::pair<std::string, std::string>> cases;
  for (const auto& e : fs::directory_iterator(root + "/fsaverage5/label"))
    if (e.path().extension() == ".annot")
      cases.push_back({root + "/fsaverage5/surf/lh.white", e.path().string()});
  for (const auto& e : fs::directory_iterator(root + "/fsLR-32k/parcellations"))
    if (e.path().string().ends_with(".label.gii"))
      cases.push_back({root + "/fsLR-32k/surfaces/fsLR-32k.L.surf.gii", e.path().string()});
  ASSERT_EQ(cases.size(), 14u);
  for (const auto& [surf, lab] : cases) {
    const auto s = io::read_surface(surf);
    const Labels l = io::read_labels(lab, s.mesh.num_vertices());
    PrepareOptions o;
    if (lab.find("vosdewael") != std::string::npos) o.cut = {"0"};
    const PreparedSurface p = prepare_labeled_surface(s.mesh, l, o);
    for (MapMethod m : {MapMethod::Uniform, MapMethod::Intrinsic, MapMethod::Area}) {
      const SurfaceMap sm = map_labeled_surface(p.surface, m);
      expect_good_map(sm, lab + " " + map_method_name(m));
    }
  }
}

TEST(Maps, GeneratedBrainsAcrossResolutions) {
  for (int n : {1000, 20000, 150000}) {
    SynthOptions o;
    o.vertices = n;
    o.regions = n < 5000 ? 12 : 34;
    const SynthSurface s = synth_hemisphere(o);
    const PreparedSurface p = prepare_labeled_surface(s.mesh, s.labels);
    for (MapMethod m : {MapMethod::Uniform, MapMethod::Intrinsic, MapMethod::Area})
      expect_good_map(map_labeled_surface(p.surface, m), std::to_string(n) + " " + map_method_name(m));
  }
}

TEST(Maps, PreparedTopologyIsReusedUnchanged) {
  // PrepareOptions::keep_topology hands the prepared surface's connectivity to the map instead of a second
  // Topology build (issue 27): it is the prepared mesh's, and the maps are the same as with a fresh one.
  SynthOptions o;
  o.vertices = 20000;
  const SynthSurface s = synth_hemisphere(o);
  EXPECT_FALSE(prepare_labeled_surface(s.mesh, s.labels).topology);
  PrepareOptions po;
  po.keep_topology = true;
  const PreparedSurface p = prepare_labeled_surface(s.mesh, s.labels, po);
  ASSERT_TRUE(p.topology);
  const Topology fresh(p.surface.mesh);
  const Topology& kept = *p.topology;
  ASSERT_EQ(kept.num_vertices(), fresh.num_vertices());
  ASSERT_EQ(kept.num_faces(), fresh.num_faces());
  EXPECT_EQ(kept.num_edges(), fresh.num_edges());
  EXPECT_EQ(kept.boundary_loops(), fresh.boundary_loops());
  for (int h = 0; h < 3 * fresh.num_faces(); ++h) ASSERT_EQ(kept.twin(h), fresh.twin(h)) << "half-edge " << h;
  for (int v = 0; v < fresh.num_vertices(); ++v) {
    auto [a, ae] = kept.ring(v);
    auto [b, be] = fresh.ring(v);
    ASSERT_EQ(std::vector<int>(a, ae), std::vector<int>(b, be)) << "vertex " << v;
  }
  for (MapMethod m : {MapMethod::Uniform, MapMethod::Intrinsic, MapMethod::Area}) {
    const SurfaceMap a = map_labeled_surface(p.surface, m),
                     b = map_labeled_surface(p.surface, m, {}, {}, p.topology);
    EXPECT_EQ(a.map.uv, b.map.uv) << map_method_name(m);
    EXPECT_EQ(a.surface.mesh.F, b.surface.mesh.F) << map_method_name(m);
  }
}

TEST(Maps, DiskMapBaselineIsBijective) {
  SynthOptions o;
  o.vertices = 20000;
  const SynthSurface s = synth_hemisphere(o);
  const PreparedSurface p = prepare_labeled_surface(s.mesh, s.labels);
  SurfaceMap d = map_labeled_surface(p.surface, MapMethod::Disk);
  EXPECT_TRUE(d.map.checks.bijective());
  // Constraints cost distortion: the intrinsic map distorts angles more than the free disk map.
  SurfaceMap i = map_labeled_surface(p.surface, MapMethod::Intrinsic);
  measure_distortion(d.surface.mesh, d.map.uv, d.map.checks);
  measure_distortion(i.surface.mesh, i.map.uv, i.map.checks);
  EXPECT_GT(i.map.checks.mean_angle_distortion, d.map.checks.mean_angle_distortion);
  EXPECT_GT(d.map.checks.mean_angle_distortion, 0.0);
}

TEST(Maps, PlanarConvexInputIsReproduced) {
  // A planar polar disk: boundary vertices evenly spaced on the unit circle (arc-length placement puts them
  // back), four sector regions whose edges are straight radial lines, a centre node. Mean-value weights have
  // linear precision, so the intrinsic and the disk maps must reproduce the input, up to a rotation of the
  // circle.
  const int rings = 8, around = 32;
  LabeledSurface s;
  Mesh& m = s.mesh;
  m.V.resize(1 + rings * around, 3);
  m.V.row(0).setZero();
  for (int r = 1; r <= rings; ++r)
    for (int k = 0; k < around; ++k) {
      const double rad = std::pow(double(r) / rings, 0.8), ang = 2 * M_PI * k / around;
      m.V.row(1 + (r - 1) * around + k) << rad * std::cos(ang), rad * std::sin(ang), 0;
    }
  std::vector<Eigen::RowVector3i> faces;
  std::vector<int> sector;
  for (int k = 0; k < around; ++k) faces.push_back({0, 1 + k, 1 + (k + 1) % around}), sector.push_back(k / 8);
  for (int r = 1; r < rings; ++r)
    for (int k = 0; k < around; ++k) {
      const int a = 1 + (r - 1) * around + k, b = 1 + (r - 1) * around + (k + 1) % around;
      const int c = 1 + r * around + k, d = 1 + r * around + (k + 1) % around;
      faces.push_back({a, c, d});
      faces.push_back({a, d, b});
      sector.push_back(k / 8);
      sector.push_back(k / 8);
    }
  m.F.resize(static_cast<int>(faces.size()), 3);
  s.face_labels.resize(m.F.rows());
  for (size_t f = 0; f < faces.size(); ++f) m.F.row(f) = faces[f], s.face_labels[f] = 1 + sector[f];
  s.table.entries = {make_label_entry(1, "a"), make_label_entry(2, "b"), make_label_entry(3, "c"),
                     make_label_entry(4, "d")};
  s.set_identity_origin();
  for (MapMethod method : {MapMethod::Disk, MapMethod::Intrinsic}) {
    const SurfaceMap sm = map_labeled_surface(s, method);
    ASSERT_EQ(sm.surface.mesh.num_vertices(), m.num_vertices()) << "no chord should need splitting";
    const int v0 = Topology(m).boundary_loops()[0][0];
    const double rot = std::atan2(m.V(v0, 1), m.V(v0, 0)) - std::atan2(sm.map.uv(v0, 1), sm.map.uv(v0, 0));
    double worst = 0;
    for (int v = 0; v < m.num_vertices(); ++v) {
      const Eigen::Vector2d q(std::cos(rot) * sm.map.uv(v, 0) - std::sin(rot) * sm.map.uv(v, 1),
                              std::sin(rot) * sm.map.uv(v, 0) + std::cos(rot) * sm.map.uv(v, 1));
      worst = std::max(worst, (q - Eigen::Vector2d(m.V(v, 0), m.V(v, 1))).norm());
    }
    EXPECT_LT(worst, 1e-9) << map_method_name(method);
  }
}

TEST(Maps, MillionVertexBrain) {
  SynthOptions o;
  o.vertices = 1000000;
  const SynthSurface s = synth_hemisphere(o);
  const PreparedSurface p = prepare_labeled_surface(s.mesh, s.labels);
  for (MapMethod m : {MapMethod::Uniform, MapMethod::Intrinsic})
    expect_good_map(map_labeled_surface(p.surface, m), std::string("1M ") + map_method_name(m));
}

TEST(Maps, InvariantUnderRigidMotionAndScaling) {
  SynthOptions o;
  o.vertices = 8000;
  const SynthSurface s = synth_hemisphere(o);
  const PreparedSurface p = prepare_labeled_surface(s.mesh, s.labels);
  LabeledSurface moved = p.surface;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  moved.mesh.V = ((2.5 * moved.mesh.V * R.transpose()).rowwise() + Eigen::RowVector3d(10, -4, 7)).eval();
  for (MapMethod m : {MapMethod::Uniform, MapMethod::Intrinsic, MapMethod::Disk, MapMethod::Area}) {
    const SurfaceMap a = map_labeled_surface(p.surface, m), b = map_labeled_surface(moved, m);
    ASSERT_EQ(a.map.uv.rows(), b.map.uv.rows());
    EXPECT_LT((a.map.uv - b.map.uv).cwiseAbs().maxCoeff(), 1e-9) << map_method_name(m);
  }
}

TEST(Maps, SmallPlanarGridWithFourRegions) {
  const LabeledSurface s = test::planar_labelled_grid(12);
  for (MapMethod m : {MapMethod::Uniform, MapMethod::Intrinsic, MapMethod::Area})
    expect_good_map(map_labeled_surface(s, m), map_method_name(m));
}

TEST(Maps, OneRegionOrNoGraphIsAClearError) {
  LabeledSurface s = test::planar_labelled_grid(8);
  s.face_labels.setConstant(2);
  try {
    map_labeled_surface(s, MapMethod::Intrinsic);
    FAIL();
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("single region"), std::string::npos) << e.what();
  }
  // Two regions split by a line from boundary to boundary: two-edged regions, nothing left after release.
  LabeledSurface two = test::planar_labelled_grid(8);
  for (int f = 0; f < two.mesh.num_faces(); ++f) {
    const double x = (two.mesh.V(two.mesh.F(f, 0), 0) + two.mesh.V(two.mesh.F(f, 1), 0) +
                      two.mesh.V(two.mesh.F(f, 2), 0)) /
                     3;
    two.face_labels[f] = x < 0.5 ? 1 : 4;
  }
  try {
    map_labeled_surface(two, MapMethod::Intrinsic);
    FAIL();
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("graph"), std::string::npos) << e.what();
  }
}

TEST(Maps, CrowdedFacesBelowTheAreaFloorCountAsDegenerate) {
  // A planar grid "mapped" by x -> x^p: every face keeps its orientation, but towards x = 0 the faces shrink
  // as h^p. With p = 2 the smallest face is ~1/20 of the median (fine); with p = 12 it is far below 1e-8 of
  // it.
  const Mesh g = test::planar_grid(20);
  auto warped = [&](double power) {
    Eigen::MatrixX2d uv(g.num_vertices(), 2);
    for (int v = 0; v < g.num_vertices(); ++v) uv.row(v) << std::pow(g.V(v, 0), power), g.V(v, 1);
    return uv;
  };
  // Independent count: areas from the triangle's coordinates, the floor from the sorted areas.
  auto count_below = [&](const Eigen::MatrixX2d& uv, double& ratio) {
    std::vector<double> a(g.num_faces());
    for (int f = 0; f < g.num_faces(); ++f) {
      const Eigen::Vector2d p = uv.row(g.F(f, 0)), q = uv.row(g.F(f, 1)), r = uv.row(g.F(f, 2));
      a[f] = 0.5 * ((q - p).x() * (r - p).y() - (q - p).y() * (r - p).x());
    }
    std::vector<double> sorted = a;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    ratio = sorted.front() / median;
    double total = 0;
    for (double x : a) total += std::abs(x);
    int n = 0;
    for (double x : a) n += x > 0 && x < std::max(1e-8 * median, 1e-14 * total);
    return n;
  };
  double ratio = 0;
  const MapChecks mild = check_map(g, warped(2), nullptr);
  EXPECT_EQ(count_below(warped(2), ratio), 0);
  EXPECT_EQ(mild.flipped, 0);
  EXPECT_EQ(mild.degenerate, 0);
  EXPECT_EQ(mild.below_area_floor, 0);
  EXPECT_NEAR(mild.min_face_area_ratio, ratio, 1e-12 * ratio);
  const Eigen::MatrixX2d crowded = warped(12);
  const int expected = count_below(crowded, ratio);
  ASSERT_GT(expected, 0);
  const MapChecks c = check_map(g, crowded, nullptr);
  EXPECT_EQ(c.flipped, 0);
  // Every face below the floor is degenerate; the thinnest of them already by their own shape (height below
  // 1e-12 of their longest edge), the others only by the floor.
  EXPECT_EQ(c.degenerate, expected);
  EXPECT_GT(c.below_area_floor, 0);
  EXPECT_LE(c.below_area_floor, expected);
  EXPECT_FALSE(c.bijective());
  EXPECT_LT(c.min_face_area_ratio, 1e-8);
  const nlohmann::json j = map_checks_to_json(c);
  EXPECT_EQ(j.at("faces_below_area_floor").get<int>(), c.below_area_floor);
  EXPECT_EQ(j.at("degenerate_faces").get<int>(), c.degenerate);
  EXPECT_LT(j.at("min_face_area_over_median").get<double>(), 1e-8);
}

namespace {
// Mean |log(planar share / surface share)| over the constraint regions, weighted by surface area, from the
// faces.
double region_area_error(const SurfaceMap& m) {
  std::map<int, std::pair<double, double>> area;  // label -> (planar, 3D)
  double t2 = 0, t3 = 0;
  const Mesh& mesh = m.surface.mesh;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector2d p = m.map.uv.row(mesh.F(f, 0)), q = m.map.uv.row(mesh.F(f, 1)),
                          r = m.map.uv.row(mesh.F(f, 2));
    const double a2 = 0.5 * ((q - p).x() * (r - p).y() - (q - p).y() * (r - p).x());
    const Eigen::Vector3d x = mesh.V.row(mesh.F(f, 0)), y = mesh.V.row(mesh.F(f, 1)),
                          z = mesh.V.row(mesh.F(f, 2));
    const double a3 = 0.5 * (y - x).cross(z - x).norm();
    auto& e = area[m.graph.face_regions[f]];
    e.first += a2, e.second += a3, t2 += a2, t3 += a3;
  }
  double err = 0;
  for (const auto& [label, a] : area)
    err += a.second / t3 * std::abs(std::log((a.first / t2) / (a.second / t3)));
  return err;
}
}  // namespace

TEST(Maps, AreaMapKeepsAreasOnRealParcellations) {
  // The area map against the intrinsic map on fsaverage5: every check of a constrained map, no face below the
  // area floor, and less area distortion, per face and per region (measured by this test from the faces).
  GCMAP_DATA_OR_SKIP(root);
  const auto s = io::read_surface(root + "/fsaverage5/surf/lh.white");
  for (const char* atlas : {"lh.aparc-a2009s_mics.annot", "lh.glasser-360_mics.annot"}) {
    const PreparedSurface p =
        prepare_labeled_surface(s.mesh, io::read_labels(root + "/fsaverage5/label/" + atlas));
    SurfaceMap a = map_labeled_surface(p.surface, MapMethod::Area);
    SurfaceMap i = map_labeled_surface(p.surface, MapMethod::Intrinsic);
    expect_good_map(a, atlas);
    EXPECT_EQ(a.map.checks.below_area_floor, 0) << atlas;
    EXPECT_GT(a.map.checks.min_face_area_ratio, 1e-8) << atlas;
    measure_distortion(a.surface.mesh, a.map.uv, a.map.checks);
    measure_distortion(i.surface.mesh, i.map.uv, i.map.checks);
    EXPECT_LT(a.map.checks.mean_log_area_distortion, 0.8 * i.map.checks.mean_log_area_distortion) << atlas;
    EXPECT_LT(region_area_error(a), 0.5 * region_area_error(i)) << atlas;
  }
}

TEST(Maps, AreaMapOnARectangleKeepsItsCorners) {
  // Rectangle domain with the four boundary nodes of the grid as its corners: corners where the intrinsic map
  // puts them, every side straight, the regions convex, less area distortion.
  const LabeledSurface s = test::planar_labelled_grid(16);
  const ConstrainedSurface c = constrain_surface(s);
  MapOptions o;
  o.domain = MapDomain::Rectangle;
  int k = 0;
  for (int v : c.topology->boundary_loops()[0])
    if (c.graph.graph.node_of_vertex[v] >= 0 && k < 4) o.corners[k++] = v;
  ASSERT_EQ(k, 4);
  SurfaceMap a = map_labeled_surface(s, MapMethod::Area, o);
  SurfaceMap i = map_labeled_surface(s, MapMethod::Intrinsic, o);
  EXPECT_TRUE(i.map.checks.ok(true));
  EXPECT_TRUE(a.map.checks.ok(true)) << a.map.checks.crooked_edges << " crooked, "
                                     << a.map.checks.nonconvex_regions;
  EXPECT_EQ(a.map.corners, i.map.corners);
  for (int j = 0; j < 4; ++j)
    EXPECT_LT((a.map.uv.row(a.map.corners[j]) - i.map.uv.row(i.map.corners[j])).norm(), 1e-12);
  EXPECT_EQ(independent_map_violation(a, false), "");
  EXPECT_LT(region_area_error(a), region_area_error(i));
}
