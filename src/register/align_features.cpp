#include "gcmap/register/align_features.hpp"

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/planar_geometry.hpp"
#include "gcmap/mesh/point_locator.hpp"

namespace gcmap {

const char* feature_kind_name(FeatureKind k) {
  switch (k) {
    case FeatureKind::Sulc:
      return "sulc";
    case FeatureKind::Curv:
      return "curv";
  }
  return "?";
}

std::vector<FeatureKind> parse_feature_kinds(const std::string& list) {
  std::vector<FeatureKind> out;
  if (list.empty() || list == "none") return out;
  std::stringstream ss(list);
  std::string w;
  while (std::getline(ss, w, ',')) {
    FeatureKind k;
    if (w == "sulc")
      k = FeatureKind::Sulc;
    else if (w == "curv")
      k = FeatureKind::Curv;
    else
      throw InvalidInputError("unknown alignment feature '" + w + "' in '" + list +
                              "' (sulc, curv, or none)");
    if (std::find(out.begin(), out.end(), k) != out.end())
      throw InvalidInputError("alignment feature '" + w + "' given twice in '" + list + "'");
    out.push_back(k);
  }
  return out;
}

namespace {

// Rounds of lazy uniform averaging x ← (x + mean of the ring)/2 of every row not held (column-major walks, no
// allocation per vertex).
void smooth_rows(const Topology& tp, const std::vector<char>* held, Eigen::MatrixXd& x, int rounds) {
  if (rounds <= 0) return;
  const int n = static_cast<int>(x.rows());
  Eigen::MatrixXd y(x.rows(), x.cols());
  for (int r = 0; r < rounds; ++r) {
    for (int c = 0; c < x.cols(); ++c) {
      const double* xc = x.col(c).data();
      double* yc = y.col(c).data();
      for (int v = 0; v < n; ++v) {
        auto [b, e] = tp.ring(v);
        if ((held && (*held)[v]) || b == e) {
          yc[v] = xc[v];
          continue;
        }
        double s = 0;
        for (const int* p = b; p != e; ++p) s += xc[*p];
        yc[v] = 0.5 * xc[v] + 0.5 * s / double(e - b);
      }
    }
    x.swap(y);
  }
}

double mean_edge_length(const Mesh& m) {
  double s = 0;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) s += (m.V.row(m.F(f, k)) - m.V.row(m.F(f, (k + 1) % 3))).norm();
  return m.num_faces() ? s / (3.0 * m.num_faces()) : 0.0;
}

double total_area(const Mesh& m) {
  double s = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    s += 0.5 * (b - a).cross(c - a).norm();
  }
  return s;
}

// Rounds of lazy uniform smoothing whose spread is `sigma` (per direction) on a mesh of mean edge length
// `edge`: each round adds a variance of about edge²/4 per direction.
int rounds_for(double sigma, double edge) {
  if (sigma <= 0 || edge <= 0) return 0;
  return std::min(2000, static_cast<int>(std::lround(4.0 * (sigma / edge) * (sigma / edge))));
}

void zscore(Eigen::MatrixXd& x) {
  for (int k = 0; k < x.cols(); ++k) {
    const double mu = x.col(k).mean();
    x.col(k).array() -= mu;
    const double sd = std::sqrt(x.col(k).squaredNorm() / std::max<Eigen::Index>(1, x.rows()));
    if (sd > 0) x.col(k) /= sd;
  }
}

double area2(const Mesh& m, const Eigen::MatrixX2d& uv, int f) {
  return face_signed_area2(m.F, uv, f);
}

// Per target vertex, the planar gradient of each feature column (area-weighted mean of its faces' gradients):
// #V × 2k, columns (∂x, ∂y) per feature.
Eigen::MatrixXd vertex_gradients(const Mesh& m, const Eigen::MatrixX2d& uv, const Eigen::MatrixXd& f) {
  const int k = static_cast<int>(f.cols());
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(m.num_vertices(), 2 * k);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(m.num_vertices());
  for (int t = 0; t < m.num_faces(); ++t) {
    const int i = m.F(t, 0), j = m.F(t, 1), l = m.F(t, 2);
    const Eigen::Vector2d e1 = uv.row(j) - uv.row(i), e2 = uv.row(l) - uv.row(i);
    const double d = cross2(e1, e2);
    if (!(d > 0)) continue;
    const double a = 0.5 * d;
    for (int c = 0; c < k; ++c) {
      const double df1 = f(j, c) - f(i, c), df2 = f(l, c) - f(i, c);
      // Solve [e1ᵀ; e2ᵀ] ∇ = (df1, df2).
      const double gx = (df1 * e2.y() - df2 * e1.y()) / d, gy = (df2 * e1.x() - df1 * e2.x()) / d;
      for (int v : {i, j, l}) g(v, 2 * c) += a * gx, g(v, 2 * c + 1) += a * gy;
    }
    for (int v : {i, j, l}) w[v] += a;
  }
  for (int v = 0; v < m.num_vertices(); ++v)
    if (w[v] > 0) g.row(v) /= w[v];
  return g;
}

// Largest t in (0, 1] such that face f keeps 2·area(uv + t·d) ≥ floor2[f] (0 when it is at its floor
// already): the smallest positive root of a quadratic in t.
double fold_free_step(const Mesh& m, const Eigen::MatrixX2d& uv, const Eigen::MatrixX2d& d, int f,
                      const Eigen::VectorXd& floor2) {
  double t = 1.0;
  {
    const int i = m.F(f, 0), j = m.F(f, 1), l = m.F(f, 2);
    const Eigen::Vector2d e1 = uv.row(j) - uv.row(i), e2 = uv.row(l) - uv.row(i);
    const Eigen::Vector2d f1 = d.row(j) - d.row(i), f2 = d.row(l) - d.row(i);
    const double c0 = cross2(e1, e2) - floor2[f], c1 = cross2(e1, f2) + cross2(f1, e2), c2 = cross2(f1, f2);
    if (c0 <= 0) return 0.0;
    // Smallest positive root of c0 + c1 t + c2 t² (c0 > 0), if below the current t.
    double root = std::numeric_limits<double>::infinity();
    if (std::abs(c2) < 1e-300) {
      if (c1 < 0) root = -c0 / c1;
    } else {
      const double disc = c1 * c1 - 4 * c2 * c0;
      if (disc >= 0) {
        const double sq = std::sqrt(disc);
        // Numerically stable pair of roots.
        const double q = -0.5 * (c1 + (c1 >= 0 ? sq : -sq));
        for (double r : {q / c2, q != 0 ? c0 / q : std::numeric_limits<double>::infinity()})
          if (r > 0) root = std::min(root, r);
      }
    }
    t = std::min(t, root);
  }
  return t;
}

void check_features(const Eigen::MatrixXd& x, int rows, const char* side) {
  if (x.rows() != rows)
    throw InvalidInputError(std::string("align_features: the ") + side + " features have " +
                            std::to_string(x.rows()) + " rows for " + std::to_string(rows) + " vertices");
  for (int v = 0; v < x.rows(); ++v)
    for (int c = 0; c < x.cols(); ++c)
      if (!std::isfinite(x(v, c)))
        throw InvalidInputError(std::string("align_features: the ") + side + " feature " + std::to_string(c) +
                                " is not finite at vertex " + std::to_string(v));
}

}  // namespace

Eigen::VectorXd computed_sulcal_depth(const Mesh& mesh, const Topology& topo, int smoothing_iterations) {
  const int nv = mesh.num_vertices();
  std::vector<char> held(nv, 0);
  for (int v = 0; v < nv; ++v) held[v] = topo.is_boundary_vertex(v);
  Eigen::MatrixXd s = mesh.V;
  smooth_rows(topo, &held, s, smoothing_iterations);
  const Mesh sm{s, mesh.F};
  const Eigen::MatrixX3d n = vertex_normals(sm);
  Eigen::VectorXd depth(nv);
  for (int v = 0; v < nv; ++v) depth[v] = (s.row(v) - mesh.V.row(v)).dot(n.row(v));
  return depth;
}

Eigen::VectorXd mean_curvature(const Mesh& mesh, const Topology& topo) {
  const int nv = mesh.num_vertices();
  Eigen::MatrixX3d lap = Eigen::MatrixX3d::Zero(nv, 3);
  Eigen::VectorXd area = Eigen::VectorXd::Zero(nv);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const int idx[3] = {mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)};
    const Eigen::Vector3d p[3] = {mesh.V.row(idx[0]), mesh.V.row(idx[1]), mesh.V.row(idx[2])};
    const double a = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
    for (int k = 0; k < 3; ++k) {
      area[idx[k]] += a / 3;
      // The angle at corner k weighs the opposite edge (i, j).
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      const Eigen::Vector3d u = p[i] - p[k], w = p[j] - p[k];
      const double cr = u.cross(w).norm();
      const double cot = cr > 0 ? u.dot(w) / cr : 0.0;
      lap.row(idx[i]) += 0.5 * cot * (p[j] - p[i]).transpose();
      lap.row(idx[j]) += 0.5 * cot * (p[i] - p[j]).transpose();
    }
  }
  const Eigen::MatrixX3d n = vertex_normals(mesh);
  Eigen::VectorXd h = Eigen::VectorXd::Zero(nv);
  for (int v = 0; v < nv; ++v)
    if (area[v] > 0 && !topo.is_boundary_vertex(v)) {
      // Δx = −2H n (outward normal, H > 0 on a convex crown): lap here is Σ cot·(x_j − x_i), pointing inward
      // there.
      h[v] = -lap.row(v).dot(n.row(v)) / (2 * area[v]);
    }
  for (int v = 0; v < nv; ++v)
    if (topo.is_boundary_vertex(v)) {
      auto [b, e] = topo.ring(v);
      double s = 0;
      int c = 0;
      for (const int* p = b; p != e; ++p)
        if (!topo.is_boundary_vertex(*p)) s += h[*p], ++c;
      h[v] = c ? s / c : 0.0;
    }
  return h;
}

Eigen::MatrixXd surface_features(const Mesh& mesh, const Topology& topo,
                                 const std::vector<FeatureKind>& kinds) {
  Eigen::MatrixXd out(mesh.num_vertices(), kinds.size());
  for (size_t c = 0; c < kinds.size(); ++c)
    out.col(c) =
        kinds[c] == FeatureKind::Sulc ? computed_sulcal_depth(mesh, topo) : mean_curvature(mesh, topo);
  return out;
}

FeatureAlignment align_features(const Mesh& source, const Topology& ts, const std::vector<char>& fixed,
                                const Eigen::MatrixX2d& h0, const Eigen::MatrixXd& source_features,
                                const Mesh& target, const Topology& tt, const Eigen::MatrixX2d& target_uv,
                                const Eigen::MatrixXd& target_features, const AlignOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const int nv = source.num_vertices();
  if (h0.rows() != nv || static_cast<int>(fixed.size()) != nv)
    throw InvalidInputError("align_features: h has " + std::to_string(h0.rows()) + " rows and fixed " +
                            std::to_string(fixed.size()) + " for " + std::to_string(nv) + " source vertices");
  if (target_uv.rows() != target.num_vertices())
    throw InvalidInputError("align_features: the target map has " + std::to_string(target_uv.rows()) +
                            " rows for " + std::to_string(target.num_vertices()) + " target vertices");
  check_features(source_features, nv, "source");
  check_features(target_features, target.num_vertices(), "target");
  if (source_features.cols() != target_features.cols())
    throw InvalidInputError("align_features: " + std::to_string(source_features.cols()) +
                            " source features but " + std::to_string(target_features.cols()) +
                            " target features");
  FeatureAlignment out;
  out.h = h0;
  std::vector<int> free_v;
  for (int v = 0; v < nv; ++v)
    if (!fixed[v]) free_v.push_back(v);
  out.moved_vertices = static_cast<int>(free_v.size());
  if (free_v.empty() || source_features.cols() == 0) return out;
  std::vector<int> faces;  // faces with a free vertex: the only ones whose area can change
  Eigen::VectorXd floor2 = Eigen::VectorXd::Zero(source.num_faces());
  for (int f = 0; f < source.num_faces(); ++f) {
    if (fixed[source.F(f, 0)] && fixed[source.F(f, 1)] && fixed[source.F(f, 2)]) continue;
    faces.push_back(f);
    floor2[f] = o.min_area_ratio * std::max(0.0, area2(source, h0, f));
  }
  const PointLocator loc(target.F, target_uv);
  const double edge_s = mean_edge_length(source), edge_t = mean_edge_length(target);
  const double size_s = std::sqrt(total_area(source)), size_t_ = std::sqrt(total_area(target));
  const int k = static_cast<int>(source_features.cols());

  const std::vector<double> scales = o.scales.empty() ? std::vector<double>{0.0} : o.scales;
  // Every level's smoothed features, computed fine to coarse so that each level continues the smoothing of
  // the finer one (lazy averaging rounds add up), then z-scored on each surface.
  std::vector<Eigen::MatrixXd> S_level(scales.size()), T_level(scales.size());
  {
    std::vector<size_t> order(scales.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scales[a] < scales[b]; });
    Eigen::MatrixXd s_acc = source_features, t_acc = target_features;
    int done_s = 0, done_t = 0;
    for (size_t i : order) {
      const int rs = rounds_for(scales[i] * size_s, edge_s), rt = rounds_for(scales[i] * size_t_, edge_t);
      smooth_rows(ts, nullptr, s_acc, rs - done_s);
      smooth_rows(tt, nullptr, t_acc, rt - done_t);
      done_s = std::max(done_s, rs), done_t = std::max(done_t, rt);
      S_level[i] = s_acc, T_level[i] = t_acc;
      zscore(S_level[i]), zscore(T_level[i]);
    }
  }
  Eigen::MatrixXd S, T, G;  // the current level's features (z-scored) and the target's planar gradients
  auto set_level = [&](size_t level) {
    S = S_level[level], T = T_level[level];
    G = vertex_gradients(target, target_uv, T);
  };
  auto mismatch = [&](const Eigen::MatrixX2d& h, const Eigen::MatrixXd& S, const Eigen::MatrixXd& T) {
    double s = 0;
    for (int v : free_v) {
      const PointLocation pl = loc.locate(h.row(v).transpose());
      if (pl.face < 0) continue;
      for (int c = 0; c < k; ++c) {
        double tv = 0;
        for (int q = 0; q < 3; ++q) tv += pl.bary[q] * T(target.F(pl.face, q), c);
        s += (S(v, c) - tv) * (S(v, c) - tv);
      }
    }
    return s / free_v.size();
  };
  // The regulariser: after every step the total displacement D' solves (I + λL) D' = D + u over the free
  // vertices, L the graph Laplacian of the source mesh with D' = 0 on the fixed vertices (diffusion-like
  // demons with a membrane smoother, λ = options.smoothing in squared edge lengths: it reaches about sqrt(λ)
  // rings, and it pulls the warp back towards h each step, so the force must keep paying for it). Factored
  // once.
  std::vector<int> slot(nv, -1);
  for (size_t i = 0; i < free_v.size(); ++i) slot[free_v[i]] = static_cast<int>(i);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> prior;
  {
    std::vector<Eigen::Triplet<double>> trip;
    const double lam = std::max(0.0, o.smoothing);
    for (int v : free_v) {
      auto [b, e] = ts.ring(v);
      trip.emplace_back(slot[v], slot[v], 1.0 + lam * double(e - b));
      for (const int* p = b; p != e; ++p)
        if (slot[*p] >= 0) trip.emplace_back(slot[v], slot[*p], -lam);
    }
    Eigen::SparseMatrix<double> A(free_v.size(), free_v.size());
    A.setFromTriplets(trip.begin(), trip.end());
    prior.compute(A);
    if (prior.info() != Eigen::Success)
      throw SolverError("align_features: the regulariser could not be factored");
  }
  Eigen::MatrixXd rhs(free_v.size(), 2);
  Eigen::MatrixXd disp = Eigen::MatrixXd::Zero(nv, 2);  // h − h0
  Eigen::MatrixX2d u(nv, 2);
  for (size_t level = 0; level < scales.size(); ++level) {
    set_level(level);
    for (int it = 0; it < o.iterations; ++it) {
      // Demons force per free vertex: d ∇T / (|∇T|² + d²/ℓ²), d = S − T∘h, ℓ the vertex's mean planar edge
      // length.
      u.setZero();
      for (int v : free_v) {
        const Eigen::Vector2d p = out.h.row(v).transpose();
        const PointLocation pl = loc.locate(p);
        if (pl.face < 0) continue;
        auto [rb, re] = ts.ring(v);
        double ell = 0;
        for (const int* q = rb; q != re; ++q) ell += (out.h.row(*q) - out.h.row(v)).norm();
        ell /= std::max<long>(1, re - rb);
        Eigen::Vector2d num = Eigen::Vector2d::Zero();
        double g2 = 0, d2 = 0;
        for (int c = 0; c < k; ++c) {
          double tv = 0;
          Eigen::Vector2d g = Eigen::Vector2d::Zero();
          for (int q = 0; q < 3; ++q) {
            const int w = target.F(pl.face, q);
            tv += pl.bary[q] * T(w, c);
            g += pl.bary[q] * Eigen::Vector2d(G(w, 2 * c), G(w, 2 * c + 1));
          }
          const double d = S(v, c) - tv;
          num += d * g, g2 += g.squaredNorm(), d2 += d * d;
        }
        const double den = g2 + d2 / (ell * ell);
        if (!(den > 0)) continue;
        Eigen::Vector2d step = num / den;
        const double cap = o.max_step * ell;
        if (step.norm() > cap) step *= cap / step.norm();
        u.row(v) = step.transpose();
      }
      // Regularise: the total displacement, smoothed over the source mesh with the graph and boundary held at
      // 0.
      Eigen::MatrixXd cand = Eigen::MatrixXd::Zero(nv, 2);
      for (size_t i = 0; i < free_v.size(); ++i) rhs.row(i) = disp.row(free_v[i]) + u.row(free_v[i]);
      const Eigen::MatrixXd sol = prior.solve(rhs);
      for (size_t i = 0; i < free_v.size(); ++i) cand.row(free_v[i]) = sol.row(i);
      const Eigen::MatrixX2d dir = cand - disp;
      // Fold-free step, per vertex: each face's maximal step (Smith & Schaefer) bounds the fraction its
      // vertices move; faces that still end below their floor (neighbours cut differently) hold their
      // vertices, until none.
      Eigen::VectorXd frac = Eigen::VectorXd::Ones(nv);
      for (int f : faces) {
        const double tf = fold_free_step(source, out.h, dir, f, floor2);
        if (tf < 1.0)
          for (int q = 0; q < 3; ++q) frac[source.F(f, q)] = std::min(frac[source.F(f, q)], 0.9 * tf);
      }
      bool cut = (frac.array() < 1.0).any();
      Eigen::MatrixX2d next = out.h;
      for (int round = 0; round < 50; ++round) {
        for (int v : free_v) next.row(v) = out.h.row(v) + frac[v] * dir.row(v);
        int bad = 0;
        for (int f : faces)
          if (area2(source, next, f) < floor2[f]) {
            ++bad;
            for (int q = 0; q < 3; ++q) frac[source.F(f, q)] = 0;
          }
        if (bad == 0) break;
        cut = true;
        if (round == 49) next = out.h;
      }
      if (cut) ++out.cut_steps;
      for (int v = 0; v < nv; ++v)
        if (fixed[v]) next.row(v) = h0.row(v);  // exactly unchanged
      out.h = next;
      disp = out.h - h0;
      ++out.steps;
    }
  }
  // Measured on the finest level's features (the last level set).
  out.mismatch_before = mismatch(h0, S, T);
  out.mismatch_after = mismatch(out.h, S, T);
  for (int f = 0; f < source.num_faces(); ++f)
    if (face_flipped(source.F, out.h, f) && !face_flipped(source.F, h0, f)) ++out.flipped;
  double sum = 0;
  for (int v : free_v) {
    const double d = (out.h.row(v) - h0.row(v)).norm();
    sum += d, out.max_displacement = std::max(out.max_displacement, d);
  }
  out.mean_displacement = sum / free_v.size();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace gcmap
