// The measurements of docs/morph.md: Table 6.2 (Gaussian-curvature accuracy of ours, the uniform
// graph-constrained and the unconstrained disk-map registration), held-out landmarks against a
// thin-plate-spline + closest-point baseline, and the nose warped by a known thin-plate spline (mean/max
// error against the exact correspondence). Usage: gcmap_face_report DATA_FOLDER
#include <Eigen/LU>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>

#include "gcmap/eval/curvature.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/io/landmarks.hpp"
#include "gcmap/mesh/validate.hpp"
#include "gcmap/morph/feature_graph.hpp"
#include "gcmap/morph/known_warp.hpp"
#include "gcmap/morph/morph_surfaces.hpp"
#include "gcmap/register/register_pair.hpp"

using namespace gcmap;
using namespace gcmap::morph;

namespace {

using Tps = ThinPlateSpline3;

Eigen::Vector3d closest_on_mesh(const Eigen::Vector3d& p, const Mesh& m) {
  double best = INFINITY;
  Eigen::Vector3d q = p;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    const Eigen::Vector3d w = closest_point_barycentric(p, a, b, c), x = w[0] * a + w[1] * b + w[2] * c;
    if ((x - p).squaredNorm() < best) best = (x - p).squaredNorm(), q = x;
  }
  return q;
}

// Gaussian curvature per input vertex, computed on the repaired mesh (largest component, bow-ties split);
// vertices removed by the repair get 0 (left out like boundary vertices).
Eigen::VectorXd input_curvature(const Mesh& input) {
  Mesh m = input;
  const ValidationReport vr = validate_and_repair(m);
  const Eigen::VectorXd k = gaussian_curvature(m, *vr.topology);
  Eigen::VectorXd out = Eigen::VectorXd::Zero(input.num_vertices());
  for (int v = 0; v < m.num_vertices(); ++v) out[vr.vertex_map[v]] = k[v];
  return out;
}

// Curvature accuracy of a registration: K on the input meshes (target in the source frame), compared at the
// source's original vertices through the input correspondence (vertices on a boundary or landing in a fill
// left out).
double curvature_d(const FaceRegistration& fr, const Mesh& src, const Mesh& tgt) {
  const Eigen::VectorXd ks = input_curvature(src), kt = input_curvature(tgt);
  int on_fill = 0;
  const Correspondence c = face_input_correspondence(fr, src.num_vertices(), tgt, &on_fill);
  const Eigen::MatrixXd carried = c.transfer_values(kt);
  std::vector<double> a, b;
  for (int v = 0; v < src.num_vertices(); ++v)
    if (std::isfinite(carried(v, 0))) a.push_back(ks[v]), b.push_back(carried(v, 0));
  return curvature_accuracy(Eigen::Map<Eigen::VectorXd>(a.data(), a.size()),
                            Eigen::Map<Eigen::VectorXd>(b.data(), b.size()));
}

struct Pair {
  std::string name;
  Mesh src, tgt;  // tgt already in the source frame
  Eigen::MatrixX3d ls, lt;
};

Pair load(const std::string& name, const std::string& s, const std::string& t, const std::string& lsf,
          const std::string& ltf) {
  Pair p;
  p.name = name;
  p.src = io::read_surface(s).mesh;
  p.tgt = io::read_surface(t).mesh;
  p.ls = io::read_landmarks_3d(lsf).points;
  p.lt = io::read_landmarks_3d(ltf).points;
  const Similarity sim = fit_similarity(p.lt, p.ls);
  p.tgt.V = sim.apply(p.tgt.V);
  p.lt = sim.apply(p.lt);
  return p;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

// Boundary placement of every design (argv[2]: "rays", the default, or "arc_length").
BoundaryPlacement placement = BoundaryPlacement::Rays;
SurfaceGraphDesign placed(SurfaceGraphDesign d) {
  d.boundary_placement = placement;
  return d;
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: gcmap_face_report DATA_FOLDER [rays|arc_length]\n";
    return 2;
  }
  if (argc > 2 && std::string(argv[2]) == "arc_length") placement = BoundaryPlacement::ArcLength;
  std::printf("(boundary nodes placed by %s)\n\n",
              placement == BoundaryPlacement::Rays ? "rays" : "arc length");
  const std::string d = argv[1];
  const std::string f = d + "/faces_menpo3d/";
  std::vector<Pair> pairs;
  pairs.push_back(
      load("james → template", f + "james.obj", f + "template.ply", f + "james.ljson", f + "template.ljson"));
  pairs.push_back(
      load("template → james", f + "template.ply", f + "james.obj", f + "template.ljson", f + "james.ljson"));
  // A third face pair: james onto james warped by a thin-plate spline that moves its landmarks onto the
  // template's (aligned) landmark positions, a smooth shape change with a known correspondence.
  {
    Pair p = pairs[0];
    p.name = "james → james TPS-warped to the template's landmarks";
    const Tps w(p.ls, p.lt);
    p.tgt = p.src;
    p.tgt.V = w(p.src.V);
    p.lt = w(p.ls);
    pairs.push_back(p);
  }
  std::printf("## Table 6.2: Gaussian-curvature accuracy d = mean (K(v) - K(f(v)))^2 (source units^-4)\n\n");
  std::printf(
      "| pair | ours (intrinsic) | uniform graph-constrained | unconstrained disk map "
      "|\n|---|---|---|---|\n");
  for (const Pair& p : pairs) {
    double dv[3];
    int i = 0;
    for (RegistrationMethod m :
         {RegistrationMethod::Intrinsic, RegistrationMethod::Uniform, RegistrationMethod::Disk}) {
      const FaceRegistration fr =
          register_faces(prepare_face(p.src, p.ls, "source"), prepare_face(p.tgt, p.lt, "target"),
                         placed(ibug68_design()), m, false);
      dv[i++] = curvature_d(fr, p.src, p.tgt);
    }
    std::printf("| %s | %.4g | %.4g | %.4g |\n", p.name.c_str(), dv[0], dv[1], dv[2]);
    std::fflush(stdout);
  }
  // Held-out landmarks: constrain with the 51 inner points (17..67), carry the 17 jaw points.
  std::printf("\n## Held-out jaw landmarks (0..16), constrained by the 51 inner landmarks (17..67)\n\n");
  std::printf(
      "| pair | ours mean / max | TPS + closest point mean / max | disk map mean / max "
      "| ours + curv alignment | ours + sulc,curv alignment |\n|---|---|---|---|---|---|\n");
  for (const Pair& p : pairs) {
    SurfaceGraphDesign des = automatic_design(68, 12);
    des.name = "inner51";
    des.nodes.clear();
    for (int i = 17; i < 68; ++i) des.nodes.push_back(i);
    des.reference = 27;
    for (auto e : ibug68_curves())
      if (e[0] >= 17 && e[1] >= 17) des.edges.push_back(e);
    double mean[5] = {0, 0, 0, 0, 0}, mx[5] = {0, 0, 0, 0, 0};
    int i = 0;
    for (RegistrationMethod m : {RegistrationMethod::Intrinsic, RegistrationMethod::Disk}) {
      PreparedFace ps = prepare_face(p.src, p.ls, "source"), pt = prepare_face(p.tgt, p.lt, "target");
      const std::vector<int> jaw(ps.landmarks.vertex.begin(), ps.landmarks.vertex.begin() + 17);
      const FaceRegistration fr = register_faces(ps, pt, placed(des), m, false);
      const auto score = [&](int slot, const Registration& r) {
        for (int k = 0; k < 17; ++k) {
          const double e = (r.deformed.row(jaw[k]) - p.lt.row(k)).norm();
          mean[slot] += e / 17, mx[slot] = std::max(mx[slot], e);
        }
      };
      score(i, fr.registration);
      if (m == RegistrationMethod::Intrinsic) {
        // The in-region alignment of gcmap register (align_features.hpp) on the face registration.
        for (auto [slot, kinds] :
             {std::pair{3, std::vector<FeatureKind>{FeatureKind::Curv}},
              std::pair{4, std::vector<FeatureKind>{FeatureKind::Sulc, FeatureKind::Curv}}}) {
          Registration aligned = fr.registration;
          PairOptions po;
          po.align = kinds;
          std::optional<RegistrationStage> unaligned;
          std::optional<FeatureAlignment> al;
          align_registration(po, aligned, unaligned, al);
          score(slot, aligned);
          std::fprintf(stderr, "%s alignment %zu features: moved %d, mismatch %.3f -> %.3f, flips %d\n",
                       p.name.c_str(), kinds.size(), al->moved_vertices, al->mismatch_before,
                       al->mismatch_after, al->flipped);
        }
      }
      i = 2;
    }
    const Tps w(p.ls.bottomRows(51), p.lt.bottomRows(51));
    const Eigen::MatrixX3d moved = w(p.ls.topRows(17));
    for (int k = 0; k < 17; ++k) {
      const double e = (closest_on_mesh(moved.row(k).transpose(), p.tgt).transpose() - p.lt.row(k)).norm();
      mean[1] += e / 17, mx[1] = std::max(mx[1], e);
    }
    std::printf("| %s | %.2f / %.2f | %.2f / %.2f | %.2f / %.2f | %.2f / %.2f | %.2f / %.2f |\n",
                p.name.c_str(), mean[0], mx[0], mean[1], mx[1], mean[2], mx[2], mean[3], mx[3], mean[4],
                mx[4]);
    std::fflush(stdout);
  }
  // The nose: shortnose warped by the TPS shortnose.lm -> longnose.lm; truth: vertex v onto warped vertex v.
  {
    const std::string n = d + "/nose_morpho/converted/";
    const Mesh src = io::read_surface(n + "shortnose.mesh.ply").mesh;
    const Eigen::MatrixX3d ls = io::read_landmarks_3d(n + "shortnose.lm.csv").points,
                           ll = io::read_landmarks_3d(n + "longnose.lm.csv").points;
    const Tps w(ls, ll);
    Mesh tgt = src;
    tgt.V = w(src.V);
    std::printf("\n## Nose with known truth (shortnose warped by the TPS shortnose.lm -> longnose.lm)\n\n");
    std::printf(
        "| landmarks used | method | mean error | max error | seconds (graph + registration) "
        "|\n|---|---|---|---|---|\n");
    for (int step : {10, 4}) {
      // Landmarks off the boundary only (a landmark on the rim cannot be an inner node).
      PreparedFace ps = prepare_face(src, ls, "shortnose"), pt = prepare_face(tgt, ll, "longnose");
      const Topology ts(ps.scan.surface.mesh), tt(pt.scan.surface.mesh);
      SurfaceGraphDesign des = automatic_design(static_cast<int>(ls.rows()), 12);
      des.nodes.clear();
      for (int i = 0; i < ls.rows(); i += step)
        if (!ts.is_boundary_vertex(ps.landmarks.vertex[i]) && !tt.is_boundary_vertex(pt.landmarks.vertex[i]))
          des.nodes.push_back(i);
      des.reference = des.nodes[0];
      for (RegistrationMethod m : {RegistrationMethod::Intrinsic, RegistrationMethod::Disk}) {
        const auto t0 = std::chrono::steady_clock::now();
        const FaceRegistration fr = register_faces(ps, pt, placed(des), m, false);
        const double secs = seconds_since(t0);
        const Registration& r = fr.registration;
        double mean = 0, mx = 0;
        int cnt = 0;
        for (int v = 0; v < r.source.surface.mesh.num_vertices(); ++v) {
          const int in = r.source.surface.original_vertex(v);
          if (in < 0) continue;
          const double e = (r.deformed.row(v) - tgt.V.row(in)).norm();
          mean += e, mx = std::max(mx, e), ++cnt;
        }
        std::printf("| %zu of 623 | %s | %.3f | %.3f | %.2f |\n", des.nodes.size(),
                    registration_method_name(m), mean / cnt, mx, secs);
        std::fflush(stdout);
      }
    }
    const double diag = (src.V.colwise().maxCoeff() - src.V.colwise().minCoeff()).norm();
    std::printf("\n(nose bounding-box diagonal %.1f; mean TPS displacement %.2f)\n", diag,
                (tgt.V - src.V).rowwise().norm().mean());
  }
  return 0;
}
