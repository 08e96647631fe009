// A patch onto part of a larger surface (issue 22 §3, morph::restrict_target_region through
// morph::register_face_pair): a face morphed onto a "head" made by extending a face with a cap that wraps
// down and back, so the true face part and the true correspondence are known.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gcmap/morph/arap_interpolation.hpp"
#include "gcmap/morph/register_face_pair.hpp"
#include "gcmap/morph/self_intersections.hpp"
#include "test_support.hpp"

using namespace gcmap;

namespace {

constexpr double kTurn = 0.3;  // the target face is the source face swirled by this much at its middle

// The face: parameter p in the unit square ↦ a bump, turned about the centre by `turn` at the middle.
Eigen::Vector3d face_point(const Eigen::Vector2d& p, double turn) {
  const Eigen::Vector2d d = p - Eigen::Vector2d(0.5, 0.5);
  const double a = turn * std::exp(-d.squaredNorm() / 0.08);
  return {0.5 + std::cos(a) * d.x() - std::sin(a) * d.y(), 0.5 + std::sin(a) * d.x() + std::cos(a) * d.y(),
          0.3 * std::exp(-d.squaredNorm() / 0.05)};
}

Mesh face(int n, double turn) {
  Mesh m = test::planar_grid(n);
  for (int v = 0; v < m.num_vertices(); ++v)
    m.V.row(v) = face_point(Eigen::Vector2d(m.V(v, 0), m.V(v, 1)), turn).transpose();
  return m;
}

// The head: a grid over [-1, 2]² whose middle [0, 1]² is the face and whose surround wraps down and back
// round a radius of 0.35 (up to 164° at the grid's edge), like a skull round a face. `param` gets each
// vertex's grid parameter.
Mesh head(int n, Eigen::MatrixX2d* param) {
  Mesh m = test::planar_grid(n);
  param->resize(m.num_vertices(), 2);
  const double R = 0.35;
  for (int v = 0; v < m.num_vertices(); ++v) {
    const Eigen::Vector2d q(3 * m.V(v, 0) - 1, 3 * m.V(v, 1) - 1);
    param->row(v) = q.transpose();
    const Eigen::Vector2d c = q.cwiseMax(0.0).cwiseMin(1.0);
    const double s = (q - c).norm();
    Eigen::Vector3d x = face_point(c, kTurn);
    if (s > 0) {
      const Eigen::Vector2d dir = (q - c) / s;
      x += Eigen::Vector3d(dir.x(), dir.y(), 0) * R * std::sin(s / R) -
           Eigen::Vector3d(0, 0, R * (1 - std::cos(s / R)));
    }
    m.V.row(v) = x.transpose();
  }
  return m;
}

Eigen::MatrixX3d landmarks(double turn) {
  Eigen::MatrixX3d l(16, 3);
  for (int i = 0; i < 16; ++i)
    l.row(i) =
        face_point({0.2 + 0.2 * (i % 4) + 0.013 * (i / 4), 0.2 + 0.2 * (i / 4) + 0.007 * (i % 4)}, turn)
            .transpose();
  return l;
}

morph::FaceInput input(const Mesh& m, const Eigen::MatrixX3d& l, const std::string& name) {
  morph::FaceInput in;
  in.mesh = m, in.landmarks = l, in.name = name, in.landmarks_name = name + ".csv";
  return in;
}

struct Outcome {
  double mean_error = 0;  // to the true correspondence, over the source's input vertices
  int outside =
      0;  // source vertices landing off the face part and its band (nearest head vertex outside [-0.1, 1.1]²)
  std::vector<int> linear;  // crossings per frame
  std::vector<int> arap;
};

Outcome run(const morph::FacePairRegistration& r, const Mesh& src, const Mesh& hd,
            const Eigen::MatrixX2d& param, int frames) {
  Outcome o;
  const Registration& reg = r.faces.registration;
  int n = 0;
  for (int v = 0; v < reg.source.surface.mesh.num_vertices(); ++v) {
    const int in = reg.source.surface.original_vertex(v);
    if (in < 0) continue;
    const Eigen::RowVector3d x = reg.deformed.row(v);
    o.mean_error += (x.transpose() - face_point({src.V(in, 0), src.V(in, 1)}, kTurn)).norm();
    ++n;
    Eigen::Index k = 0;
    (hd.V.rowwise() - x).rowwise().squaredNorm().minCoeff(&k);
    const Eigen::Vector2d q = param.row(k).transpose();
    o.outside += q.minCoeff() < -0.1 || q.maxCoeff() > 1.1;
  }
  o.mean_error /= std::max(n, 1);
  const UnfilledMesh& u = r.output_mesh;
  const morph::ArapInterpolator arap(reg.source.surface.mesh.V, reg.deformed, reg.source.surface.mesh.F);
  for (int i = 0; i < frames; ++i) {
    const double t = static_cast<double>(i) / (frames - 1);
    o.linear.push_back(morph::count_self_intersections(morph::face_pair_frame(r, t), u.mesh.F).crossings);
    const Eigen::MatrixX3d P = arap.positions(t);
    Eigen::MatrixX3d f(u.mesh.num_vertices(), 3);
    for (int v = 0; v < u.mesh.num_vertices(); ++v) f.row(v) = P.row(u.vertex_of[v]);
    o.arap.push_back(morph::count_self_intersections(f, u.mesh.F).crossings);
  }
  return o;
}

std::string list(const std::vector<int>& c) {
  std::string s;
  for (int x : c) s += (s.empty() ? "" : " ") + std::to_string(x);
  return s;
}

}  // namespace

TEST(TargetRegion, AFaceOntoAHeadLandsOnTheFace) {
  const Mesh src = face(22, 0.0);
  Eigen::MatrixX2d param;
  const Mesh hd = head(72, &param);  // 24 cells across the face part, as the source's 22
  morph::FacePairOptions o;
  o.align = false;
  const morph::FacePairRegistration r =
      morph::register_face_pair(input(src, landmarks(0.0), "face"), input(hd, landmarks(kTurn), "head"), o);
  EXPECT_TRUE(r.region.restricted);
  EXPECT_EQ(r.report["target_region"]["mode"], "automatic");
  EXPECT_LT(r.region.mesh.num_vertices(), hd.num_vertices() / 4);
  EXPECT_EQ(r.correspondence.target_vertices, hd.num_vertices());
  EXPECT_EQ(r.target_aligned.num_vertices(), hd.num_vertices());  // the target's full surface stays whole
  // The kept part is the face and a thin band round it.
  int off_face = 0;
  for (int v : r.region.vertex_of)
    off_face += param.row(v).minCoeff() < -0.1 || param.row(v).maxCoeff() > 1.1;
  EXPECT_EQ(off_face, 0);
  // Correspondence corners index the head itself.
  for (Eigen::Index v = 0; v < r.correspondence.corners.rows(); ++v)
    if (r.correspondence.is_mapped(static_cast<int>(v)))
      for (int k = 0; k < 3; ++k) ASSERT_LT(r.correspondence.corners(v, k), hd.num_vertices());
  const int frames = 11;
  const Outcome with = run(r, src, hd, param, frames);
  morph::FacePairOptions none = o;
  none.target_region.mode = morph::TargetRegionOptions::Mode::None;
  const morph::FacePairRegistration rn = morph::register_face_pair(input(src, landmarks(0.0), "face"),
                                                                   input(hd, landmarks(kTurn), "head"), none);
  EXPECT_FALSE(rn.region.restricted);
  const Outcome without = run(rn, src, hd, param, frames);
  std::printf("target region kept %d of %d head vertices\n", r.region.mesh.num_vertices(), hd.num_vertices());
  std::printf(
      "restricted:   mean error %.4f, %d source vertices off the face; crossings linear [%s] arap [%s]\n",
      with.mean_error, with.outside, list(with.linear).c_str(), list(with.arap).c_str());
  std::printf(
      "unrestricted: mean error %.4f, %d source vertices off the face; crossings linear [%s] arap [%s]\n",
      without.mean_error, without.outside, list(without.linear).c_str(), list(without.arap).c_str());
  EXPECT_EQ(with.outside, 0);
  EXPECT_LT(with.mean_error, 0.03);
  EXPECT_GT(without.outside, 50);  // the failure restricted away: the face's rim goes down the skull
  for (const std::vector<int>* c : {&with.linear, &with.arap}) {
    const int ends = std::max(c->front(), c->back());
    for (int i = 0; i < frames; ++i) EXPECT_LE((*c)[i], ends) << "frame " << i;
  }
}

TEST(TargetRegion, AGivenMaskAndAPairAlikeAreKeptAsTheyAre) {
  const Mesh src = face(20, 0.0);
  Eigen::MatrixX2d param;
  const Mesh hd = head(60, &param);
  morph::FacePairOptions o;
  o.align = false;
  o.target_region.mode = morph::TargetRegionOptions::Mode::Given;
  o.target_region.mask.assign(hd.num_vertices(), 0);
  for (int v = 0; v < hd.num_vertices(); ++v)
    o.target_region.mask[v] = param.row(v).minCoeff() >= -1e-9 && param.row(v).maxCoeff() <= 1 + 1e-9;
  const morph::FacePairRegistration r =
      morph::register_face_pair(input(src, landmarks(0.0), "face"), input(hd, landmarks(kTurn), "head"), o);
  EXPECT_EQ(r.report["target_region"]["mode"], "given");
  EXPECT_EQ(r.region.mesh.num_vertices(), 21 * 21);  // exactly the masked face part
  // A mask of the wrong length names itself.
  o.target_region.mask.resize(10);
  o.target_region.mask_name = "mask.txt";
  const std::string e = test::error_of([&] {
    morph::register_face_pair(input(src, landmarks(0.0), "face"), input(hd, landmarks(kTurn), "head"), o);
  });
  EXPECT_NE(e.find("mask.txt has 10 values, head has"), std::string::npos) << e;
  // Two faces alike: automatic leaves the target whole.
  const morph::FacePairRegistration same =
      morph::register_face_pair(input(src, landmarks(0.0), "a"),
                                input(face(24, kTurn), landmarks(kTurn), "b"), morph::FacePairOptions{});
  EXPECT_FALSE(same.region.restricted);
  EXPECT_EQ(same.report["target_region"]["restricted"], false);
}
