#include "gcmap/register/register_surfaces.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "gcmap/errors.hpp"
#include "gcmap/map/weights.hpp"
#include "gcmap/prepare/face_labels.hpp"
#include "../map/region_solve.hpp"

namespace gcmap {

const char* registration_method_name(RegistrationMethod m) {
  switch (m) {
    case RegistrationMethod::Intrinsic: return "intrinsic";
    case RegistrationMethod::Uniform: return "uniform";
    case RegistrationMethod::Disk: return "disk";
  }
  return "?";
}


namespace {

// Uniform grid over the target's planar triangles for point location.
class TriangleLocator {
 public:
  TriangleLocator(const Eigen::MatrixX3i& F, const Eigen::MatrixX2d& uv) : F_(F), uv_(uv) {
    lo_ = uv.colwise().minCoeff().transpose();
    hi_ = uv.colwise().maxCoeff().transpose();
    n_ = std::max(1, static_cast<int>(std::sqrt(F.rows() / 2.0)));
    cell_ = ((hi_ - lo_) / n_).cwiseMax(1e-300);
    std::vector<int> count(n_ * n_ + 1, 0);
    auto span = [&](int f, int& x0, int& x1, int& y0, int& y1) {
      Eigen::Vector2d a = uv.row(F(f, 0)), b = a;
      for (int k = 1; k < 3; ++k) a = a.cwiseMin(uv.row(F(f, k)).transpose()), b = b.cwiseMax(uv.row(F(f, k)).transpose());
      x0 = cell_x(a.x()), x1 = cell_x(b.x()), y0 = cell_y(a.y()), y1 = cell_y(b.y());
    };
    for (int f = 0; f < F.rows(); ++f) {
      int x0, x1, y0, y1;
      span(f, x0, x1, y0, y1);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) ++count[y * n_ + x + 1];
    }
    for (size_t i = 1; i < count.size(); ++i) count[i] += count[i - 1];
    offset_ = count;
    items_.resize(count.back());
    for (int f = 0; f < F.rows(); ++f) {
      int x0, x1, y0, y1;
      span(f, x0, x1, y0, y1);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) items_[count[y * n_ + x]++] = f;
    }
  }

  /// Face containing p and its barycentric coordinates; `exact` false when the nearest face had to be taken.
  /// `off`: how far outside (the most negative barycentric coordinate of the nearest face; 0 when inside).
  int locate(const Eigen::Vector2d& p, Eigen::Vector3d& bary, bool& exact, double& off) const {
    off = 0;
    const int cx = cell_x(p.x()), cy = cell_y(p.y());
    int best = -1;
    double best_min = -1e300;
    Eigen::Vector3d best_b;
    for (int ring = 0; ring <= 2 && (best < 0 || best_min < -1e-12); ++ring)
      for (int y = std::max(0, cy - ring); y <= std::min(n_ - 1, cy + ring); ++y)
        for (int x = std::max(0, cx - ring); x <= std::min(n_ - 1, cx + ring); ++x)
          for (int i = offset_[y * n_ + x]; i < offset_[y * n_ + x + 1]; ++i) {
            const int f = items_[i];
            const Eigen::Vector3d b = barycentric(f, p);
            const double m = b.minCoeff();
            if (m > best_min) best_min = m, best = f, best_b = b;
            if (m >= -1e-12) {
              bary = b.cwiseMax(0.0) / b.cwiseMax(0.0).sum();
              exact = true;
              return f;
            }
          }
    exact = false;
    if (best < 0) return -1;
    off = -best_min;
    bary = best_b.cwiseMax(0.0);
    bary /= bary.sum() > 0 ? bary.sum() : 1.0;
    return best;
  }

 private:
  int cell_x(double x) const { return std::clamp(static_cast<int>((x - lo_.x()) / cell_.x()), 0, n_ - 1); }
  int cell_y(double y) const { return std::clamp(static_cast<int>((y - lo_.y()) / cell_.y()), 0, n_ - 1); }
  Eigen::Vector3d barycentric(int f, const Eigen::Vector2d& p) const {
    const Eigen::Vector2d a = uv_.row(F_(f, 0)), b = uv_.row(F_(f, 1)), c = uv_.row(F_(f, 2));
    const double d = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (d == 0) return Eigen::Vector3d(-1, -1, -1);
    const double w1 = ((p - a).x() * (c - a).y() - (p - a).y() * (c - a).x()) / d;
    const double w2 = ((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x()) / d;
    return {1 - w1 - w2, w1, w2};
  }
  const Eigen::MatrixX3i& F_;
  const Eigen::MatrixX2d& uv_;
  Eigen::Vector2d lo_, hi_, cell_;
  int n_ = 1;
  std::vector<int> offset_, items_;
};

std::string unmatched_list(const GraphComparison& c, const AtlasGraph& a, const LabelTable& ta) {
  std::string s;
  int shown = 0;
  for (size_t e = 0; e < a.edges.size() && shown < 6; ++e)
    if (c.edge_match_a[e] < 0) {
      auto nm = [&](int l) { return l == kOutsideRegion ? std::string("outside") : ta.name_of(l); };
      s += (s.empty() ? "" : ", ") + nm(a.edges[e].left) + "|" + nm(a.edges[e].right);
      ++shown;
    }
  return s;
}

}  // namespace

Registration register_surfaces(const LabeledSurface& source, const LabeledSurface& target, const RegistrationOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  Registration r;
  const MapMethod mm = o.method == RegistrationMethod::Intrinsic ? MapMethod::Intrinsic
                       : o.method == RegistrationMethod::Uniform ? MapMethod::Uniform
                                                                 : MapMethod::Disk;
  r.target = map_labeled_surface(target, mm, o.map);
  std::vector<std::pair<std::string, std::string>> merges;
  for (const auto& m : r.target.graph.merges) merges.push_back({target.table.name_of(m.label), target.table.name_of(m.into)});
  ConstrainedSurface src = constrain_surface(source, merges);
  const Mesh& ms = src.surface.mesh;
  const Topology& ts = src.topology;
  const ConstraintGraph& cgs = src.graph;
  const ConstraintGraph& cgt = r.target.graph;
  const Eigen::MatrixX2d& uvt = r.target.map.uv;
  r.constraints = compare_graphs(cgs.graph, src.surface.table, cgt.graph, r.target.surface.table);
  const int nv = ms.num_vertices();
  r.h = Eigen::MatrixX2d::Zero(nv, 2);
  const Topology tt(r.target.surface.mesh);
  if (o.method == RegistrationMethod::Disk) {
    // Boundary-only baseline: the source's own disk map, rotated so its boundary nodes best meet the target's.
    const PlanarMap d = disk_map(ms, ts, MapMethod::Disk, o.map);
    double sx = 0, sy = 0;
    for (size_t n = 0; n < cgs.graph.nodes.size(); ++n) {
      const int m = r.constraints.node_match_a[n];
      if (m < 0 || !cgs.graph.nodes[n].boundary) continue;
      const double as = std::atan2(d.uv(cgs.graph.nodes[n].vertex, 1), d.uv(cgs.graph.nodes[n].vertex, 0));
      const double at = std::atan2(uvt(cgt.graph.nodes[m].vertex, 1), uvt(cgt.graph.nodes[m].vertex, 0));
      sx += std::cos(at - as), sy += std::sin(at - as);
    }
    const double rot = std::atan2(sy, sx);
    const Eigen::Matrix2d R = (Eigen::Matrix2d() << std::cos(rot), -std::sin(rot), std::sin(rot), std::cos(rot)).finished();
    r.h = d.uv * R.transpose();
  } else {
    if (!r.constraints.consistent())
      throw TopologyError("the two atlas graphs are not consistent (" +
                          std::to_string(r.constraints.edge_match_a.size() - r.constraints.matched_edges()) +
                          " source edges without a partner, e.g. " + unmatched_list(r.constraints, cgs.graph, src.surface.table) +
                          "); refine them first");
    // Nodes at the target's node positions.
    for (size_t n = 0; n < cgs.graph.nodes.size(); ++n) {
      const int v = cgs.graph.nodes[n].vertex;
      r.h.row(v) = uvt.row(cgt.graph.nodes[r.constraints.node_match_a[n]].vertex);
    }
    // Boundary: between consecutive boundary nodes, onto the target's boundary polyline, matching the fraction of 3D
    // arc length on both sides (so a surface registered onto itself lands exactly on its own vertices).
    const Eigen::MatrixX3d& mt3 = r.target.surface.mesh.V;
    const auto& loop_s = ts.boundary_loops()[0];
    const auto& loop_t = tt.boundary_loops()[0];
    std::vector<int> pos_t(r.target.surface.mesh.num_vertices(), -1);
    for (size_t i = 0; i < loop_t.size(); ++i) pos_t[loop_t[i]] = static_cast<int>(i);
    std::vector<int> bn;  // positions of boundary nodes in the source loop
    for (size_t i = 0; i < loop_s.size(); ++i)
      if (cgs.graph.node_of_vertex[loop_s[i]] >= 0) bn.push_back(static_cast<int>(i));
    if (bn.empty()) throw TopologyError("the source boundary carries no node to anchor the registration");
    const int ns = static_cast<int>(loop_s.size()), ntl = static_cast<int>(loop_t.size());
    for (size_t k = 0; k < bn.size(); ++k) {
      const int a = bn[k], b = bn[(k + 1) % bn.size()];
      const int len_s = ((b - a) % ns + ns) % ns == 0 ? ns : ((b - a) % ns + ns) % ns;
      std::vector<double> ss(len_s + 1, 0.0);
      for (int i = 0; i < len_s; ++i)
        ss[i + 1] = ss[i] + (ms.V.row(loop_s[(a + i + 1) % ns]) - ms.V.row(loop_s[(a + i) % ns])).norm();
      const int ta = pos_t[cgt.graph.nodes[r.constraints.node_match_a[cgs.graph.node_of_vertex[loop_s[a]]]].vertex];
      const int tb = pos_t[cgt.graph.nodes[r.constraints.node_match_a[cgs.graph.node_of_vertex[loop_s[b]]]].vertex];
      if (ta < 0 || tb < 0) throw TopologyError("a source boundary node matches a target node off the boundary");
      const int len_t = ((tb - ta) % ntl + ntl) % ntl == 0 ? ntl : ((tb - ta) % ntl + ntl) % ntl;
      std::vector<double> st(len_t + 1, 0.0);
      for (int i = 0; i < len_t; ++i)
        st[i + 1] = st[i] + (mt3.row(loop_t[(ta + i + 1) % ntl]) - mt3.row(loop_t[(ta + i) % ntl])).norm();
      int j = 0;
      for (int i = 1; i < len_s; ++i) {
        const double target_len = ss[i] / ss[len_s] * st[len_t];
        while (j + 1 < len_t && st[j + 1] < target_len) ++j;
        const double seg = st[j + 1] - st[j], f = seg > 0 ? (target_len - st[j]) / seg : 0.0;
        const int v = loop_s[(a + i) % ns];
        r.h.row(v) = (1 - f) * uvt.row(loop_t[(ta + j) % ntl]) + f * uvt.row(loop_t[(ta + j + 1) % ntl]);
      }
    }
    // Interior edges: straight segments between their (target) nodes, by source arc length.
    for (const auto& e : cgs.graph.edges) {
      if (e.on_boundary() || e.from < 0) continue;
      const Eigen::RowVector2d pa = r.h.row(e.vertices.front()), pb = r.h.row(e.vertices.back());
      double acc = 0;
      for (size_t k = 1; k + 1 < e.vertices.size(); ++k) {
        acc += (ms.V.row(e.vertices[k]) - ms.V.row(e.vertices[k - 1])).norm();
        const double f = e.length > 0 ? acc / e.length : double(k) / (e.vertices.size() - 1);
        r.h.row(e.vertices[k]) = (1 - f) * pa + f * pb;
      }
    }
    detail::solve_constraint_regions(ms, ts, cgs, o.map.threads, r.h);
  }
  // Relaxation η (§4.4.4). Iterating η ← η − λΔη (mean-value Laplacian) converges, wherever λ > 0, to the harmonic
  // positions with everything else held: λ = 0 on nodes, the boundary and curves present in both graphs, λ = 1 on
  // virtual curves and the region interiors around them, ramping as d/r over `relax_range` rings from a virtual
  // curve's ends. So the fixed point η* is solved for directly and each vertex moves the fraction λ of the way to
  // it; vertices of triangles that would fold are held back (below).
  std::optional<Eigen::MatrixX2d> unrelaxed_h;
  if (!o.virtual_vertices.empty() && o.method != RegistrationMethod::Disk) {
    if (o.keep_unrelaxed) unrelaxed_h = r.h;
    const GraphChains& ch = cgs.graph.chains;
    std::vector<double> lambda(nv, 0.0);
    for (const auto& e : cgs.graph.edges) {
      if (e.on_boundary() || e.from < 0) continue;
      const int len = static_cast<int>(e.vertices.size()) - 1;
      for (int k = 1; k < len; ++k) {
        const int v = e.vertices[k];
        if (v >= static_cast<int>(o.virtual_vertices.size()) || !o.virtual_vertices[v]) continue;
        lambda[v] = std::min(1.0, double(std::min(k, len - k)) / std::max(1, o.relax_range));
      }
    }
    // Interior vertices near the virtual curves (and the vertices of relabelled faces) follow them.
    std::vector<int> ring_dist(nv, -1), queue;
    for (int v = 0; v < nv; ++v)
      if (lambda[v] > 0 || (v < static_cast<int>(o.virtual_vertices.size()) && o.virtual_vertices[v] && !ch.on_graph[v]))
        ring_dist[v] = 0, queue.push_back(v), lambda[v] = lambda[v] > 0 ? lambda[v] : 1.0;
    for (size_t q = 0; q < queue.size(); ++q) {
      const int v = queue[q];
      if (ring_dist[v] >= o.relax_extent) continue;
      auto [rb, re] = ts.ring(v);
      for (const int* p = rb; p != re; ++p)
        if (ring_dist[*p] < 0 && !ch.on_graph[*p]) {
          ring_dist[*p] = ring_dist[v] + 1;
          lambda[*p] = 1.0;
          queue.push_back(*p);
        }
    }
    std::vector<char> fixed(nv, 1);
    std::vector<int> group(nv, -1);
    std::vector<int> movable;
    for (int v = 0; v < nv; ++v)
      if (lambda[v] > 0) fixed[v] = 0, group[v] = 0, movable.push_back(v);
    r.relaxed_vertices = static_cast<int>(movable.size());
    if (!movable.empty()) {
      std::vector<int> faces;  // faces touching a movable vertex: the only ones that can fold
      {
        std::vector<char> seen(ms.num_faces(), 0);
        for (int v : movable) {
          auto [hb, he] = ts.ring_halfedges(v);
          for (const int* h = hb; h != he; ++h)
            if (*h >= 0 && !seen[Topology::face_of(*h)]) seen[Topology::face_of(*h)] = 1, faces.push_back(Topology::face_of(*h));
        }
      }
      auto area2 = [&](const Eigen::MatrixX2d& uv, int f) {
        const Eigen::Vector2d a = uv.row(ms.F(f, 0)), b = uv.row(ms.F(f, 1)), c = uv.row(ms.F(f, 2));
        return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
      };
      // Where a move would fold a triangle, its vertices are held where h put them and η* is solved again: the
      // rest relaxes around them. Ends when nothing folds (at worst with everything held: η = h).
      Eigen::MatrixX2d trial = r.h;
      for (int round = 0; round < 32; ++round) {
        ++r.relax_iterations;
        Eigen::MatrixX2d target = r.h;
        detail::solve_free_vertices(ms, ts, fixed, group, 1, detail::InteriorWeights::MeanValue, 1, target);
        for (int v : movable)
          trial.row(v) = fixed[v] ? Eigen::RowVector2d(r.h.row(v)) : Eigen::RowVector2d(r.h.row(v) + lambda[v] * (target.row(v) - r.h.row(v)));
        int folded = 0;
        for (int f : faces)
          if (area2(trial, f) <= 0) {
            ++folded;
            for (int k = 0; k < 3; ++k) {
              const int v = ms.F(f, k);
              fixed[v] = 1;
              if (round < 3) continue;
              // After a few rounds, hold the one-rings as well, so that cascades of folds end quickly.
              auto [rb, re] = ts.ring(v);
              for (const int* p = rb; p != re; ++p) fixed[*p] = 1;
            }
          }
        if (folded == 0) break;
        r.relax_rejected += folded;
        if (round == 31) std::fill(fixed.begin(), fixed.end(), 1), trial = r.h;  // give up: η = h
      }
      for (int v : movable) {
        if (fixed[v]) --r.relaxed_vertices;
        r.h.row(v) = trial.row(v);
      }
    }
  }
  // φ2⁻¹: locate every h(v) in the target's planar triangulation.
  const Mesh& mt = r.target.surface.mesh;
  const TriangleLocator loc(mt.F, uvt);
  auto compose = [&](const Eigen::MatrixX2d& h, RegistrationStage& out) {
    out.h_checks = check_map(ms, h, o.method == RegistrationMethod::Disk ? nullptr : &cgs);
    out.correspondence.face.resize(nv);
    out.correspondence.bary.resize(nv, 3);
    out.deformed.resize(nv, 3);
    out.located_by_nearest = 0;
    for (int v = 0; v < nv; ++v) {
      Eigen::Vector3d b;
      bool exact = true;
      double off = 0;
      const int f = loc.locate(h.row(v).transpose(), b, exact, off);
      // Only the disk baseline puts points on the circle, a little outside the target's boundary polygon; elsewhere
      // a point outside the target triangulation means a wrong map, never to be rounded into a correspondence.
      if (f < 0 || (off > 1e-6 && o.method != RegistrationMethod::Disk))
        throw SolverError("source vertex " + std::to_string(v) + " (input vertex " +
                          std::to_string(src.surface.input_vertex(v)) + ") maps to (" + std::to_string(h(v, 0)) + ", " +
                          std::to_string(h(v, 1)) + "), outside the target domain" +
                          (f < 0 ? std::string() : " (barycentric " + std::to_string(-off) + " in target face " + std::to_string(f) + ")"));
      if (!exact) ++out.located_by_nearest;
      out.correspondence.face[v] = f;
      out.correspondence.bary.row(v) = b.transpose();
      out.deformed.row(v) = b[0] * mt.V.row(mt.F(f, 0)) + b[1] * mt.V.row(mt.F(f, 1)) + b[2] * mt.V.row(mt.F(f, 2));
    }
  };
  if (unrelaxed_h) {
    r.unrelaxed.emplace();
    r.unrelaxed->h = std::move(*unrelaxed_h);
    compose(r.unrelaxed->h, *r.unrelaxed);
  }
  RegistrationStage final_stage;
  compose(r.h, final_stage);
  r.h_checks = final_stage.h_checks;
  r.correspondence = std::move(final_stage.correspondence);
  r.deformed = std::move(final_stage.deformed);
  r.located_by_nearest = final_stage.located_by_nearest;
  r.source.surface = std::move(src.surface);
  r.source.graph = cgs;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

Eigen::VectorXi transfer_labels(const Registration& r, const Eigen::VectorXi& target_vertex_labels) {
  const Mesh& mt = r.target.surface.mesh;
  Eigen::VectorXi out(r.correspondence.face.size());
  for (int v = 0; v < out.size(); ++v) {
    int k;
    r.correspondence.bary.row(v).maxCoeff(&k);
    out[v] = target_vertex_labels[mt.F(r.correspondence.face[v], k)];
  }
  return out;
}

Eigen::VectorXi pulled_back_face_labels(const Registration& r) {
  const Eigen::VectorXi tvl = vertex_labels_from_faces(r.target.surface.mesh, r.target.surface.face_labels);
  Eigen::VectorXi vl = transfer_labels(r, tvl);
  for (int v = 0; v < vl.size(); ++v) {
    const LabelEntry* e = r.source.surface.table.find(r.target.surface.table.name_of(vl[v]));
    vl[v] = e ? e->id : kUnlabeled;
  }
  return face_labels_from_vertices(r.source.surface.mesh, vl);
}

Eigen::MatrixXd transfer_values(const Registration& r, const Eigen::MatrixXd& values) {
  const Mesh& mt = r.target.surface.mesh;
  Eigen::MatrixXd out(r.correspondence.face.size(), values.cols());
  for (int v = 0; v < out.rows(); ++v) {
    const int f = r.correspondence.face[v];
    const Eigen::RowVector3d b = r.correspondence.bary.row(v);
    out.row(v) = b[0] * values.row(mt.F(f, 0)) + b[1] * values.row(mt.F(f, 1)) + b[2] * values.row(mt.F(f, 2));
  }
  return out;
}

SurfaceCorrespondence input_correspondence(const Registration& r, const Correspondence& c,
                                           const Eigen::MatrixX3d& deformed, int source_input_vertices,
                                           const Mesh& target_input) {
  const LabeledSurface &s = r.source.surface, &tg = r.target.surface;
  SurfaceCorrespondence out =
      SurfaceCorrespondence::unmapped(source_input_vertices, target_input.num_vertices(), target_input.num_faces());
  for (int v = 0; v < s.mesh.num_vertices(); ++v) {
    if (s.origin_weight[v] != 1.0) continue;
    const int in = s.origin(v, 0);
    if (in < 0 || in >= source_input_vertices)
      throw InvalidInputError("input_correspondence: source vertex " + std::to_string(v) + " has input index " +
                              std::to_string(in) + " outside the " + std::to_string(source_input_vertices) + " input vertices");
    const int fo = tg.face_origin[c.face[v]];
    const Eigen::Vector3d p = deformed.row(v).transpose();
    const Eigen::Vector3d A = target_input.V.row(target_input.F(fo, 0)), B = target_input.V.row(target_input.F(fo, 1)),
                          C = target_input.V.row(target_input.F(fo, 2));
    const Eigen::Vector3d e0 = B - A, e1 = C - A, d = p - A;
    const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1), det = d00 * d11 - d01 * d01;
    Eigen::Vector3d w(1, 0, 0);
    if (det > 0) {
      const double wb = (d11 * e0.dot(d) - d01 * e1.dot(d)) / det, wc = (d00 * e1.dot(d) - d01 * e0.dot(d)) / det;
      w = Eigen::Vector3d(1 - wb - wc, wb, wc).cwiseMax(0.0);
      w /= w.sum();
    }
    out.target_face[in] = fo;
    out.corners.row(in) = target_input.F.row(fo);
    out.weights.row(in) = w.transpose();
  }
  return out;
}

}  // namespace gcmap
