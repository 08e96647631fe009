#include "gcmap/register/register_surfaces.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>

#include "gcmap/errors.hpp"
#include "gcmap/map/region_solve.hpp"
#include "gcmap/map/weights.hpp"
#include "gcmap/mesh/label_space.hpp"
#include "gcmap/prepare/face_labels.hpp"

namespace gcmap {

const char* registration_method_name(RegistrationMethod m) {
  switch (m) {
    case RegistrationMethod::Intrinsic:
      return "intrinsic";
    case RegistrationMethod::Uniform:
      return "uniform";
    case RegistrationMethod::Disk:
      return "disk";
    case RegistrationMethod::Area:
      return "area";
  }
  return "?";
}

RegistrationMethod parse_registration_method(const std::string& name) {
  for (RegistrationMethod m : {RegistrationMethod::Intrinsic, RegistrationMethod::Uniform,
                               RegistrationMethod::Disk, RegistrationMethod::Area})
    if (name == registration_method_name(m)) return m;
  throw InvalidInputError("unknown registration method '" + name + "' (intrinsic, uniform, disk or area)");
}

namespace {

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

struct RelaxStats {
  int relaxed_vertices = 0, relax_iterations = 0, relax_rejected = 0;
};

// Relaxation of one planar map `h` of mesh `m` (§4.4.4): the vertices of virtual curves `virt` (and the
// region interior around them) move the fraction λ of the way to the harmonic positions with everything else
// held.
void relax_map(const Mesh& m, const Topology& tp, const AtlasGraph& graph, const std::vector<char>& virt,
               const RegistrationOptions& o, Eigen::MatrixX2d& h, RelaxStats& st) {
  const int nv = m.num_vertices();
  const GraphChains& ch = graph.chains;
  std::vector<double> lambda(nv, 0.0);
  for (const auto& e : graph.edges) {
    if (e.on_boundary() || e.from < 0) continue;
    const int len = static_cast<int>(e.vertices.size()) - 1;
    for (int k = 1; k < len; ++k) {
      const int v = e.vertices[k];
      if (v >= static_cast<int>(virt.size()) || !virt[v]) continue;
      lambda[v] = std::min(1.0, double(std::min(k, len - k)) / std::max(1, o.relax_range));
    }
  }
  // Interior vertices near the virtual curves (and the vertices of relabelled faces) follow them.
  std::vector<int> ring_dist(nv, -1), queue;
  for (int v = 0; v < nv; ++v)
    if (lambda[v] > 0 || (v < static_cast<int>(virt.size()) && virt[v] && !ch.on_graph[v]))
      ring_dist[v] = 0, queue.push_back(v), lambda[v] = lambda[v] > 0 ? lambda[v] : 1.0;
  for (size_t q = 0; q < queue.size(); ++q) {
    const int v = queue[q];
    if (ring_dist[v] >= o.relax_extent) continue;
    auto [rb, re] = tp.ring(v);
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
  st.relaxed_vertices = static_cast<int>(movable.size());
  if (!movable.empty()) {
    std::vector<int> faces;  // faces touching a movable vertex: the only ones that can fold
    {
      std::vector<char> seen(m.num_faces(), 0);
      for (int v : movable) {
        auto [hb, he] = tp.ring_halfedges(v);
        for (const int* h = hb; h != he; ++h)
          if (*h >= 0 && !seen[Topology::face_of(*h)])
            seen[Topology::face_of(*h)] = 1, faces.push_back(Topology::face_of(*h));
      }
    }
    auto area2 = [&](const Eigen::MatrixX2d& uv, int f) {
      const Eigen::Vector2d a = uv.row(m.F(f, 0)), b = uv.row(m.F(f, 1)), c = uv.row(m.F(f, 2));
      return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    };
    // Where a move would fold a triangle, its vertices are held where h put them and η* is solved again: the
    // rest relaxes around them. Ends when nothing folds (at worst with everything held: η = h).
    Eigen::MatrixX2d trial = h;
    for (int round = 0; round < 32; ++round) {
      ++st.relax_iterations;
      Eigen::MatrixX2d target = h;
      detail::solve_free_vertices(m, tp, fixed, group, 1, detail::InteriorWeights::MeanValue, 1, target);
      for (int v : movable)
        trial.row(v) = fixed[v] ? Eigen::RowVector2d(h.row(v))
                                : Eigen::RowVector2d(h.row(v) + lambda[v] * (target.row(v) - h.row(v)));
      int folded = 0;
      for (int f : faces)
        if (area2(trial, f) <= 0) {
          ++folded;
          for (int k = 0; k < 3; ++k) {
            const int v = m.F(f, k);
            fixed[v] = 1;
            if (round < 3) continue;
            // After a few rounds, hold the one-rings as well, so that cascades of folds end quickly.
            auto [rb, re] = tp.ring(v);
            for (const int* p = rb; p != re; ++p) fixed[*p] = 1;
          }
        }
      if (folded == 0) break;
      st.relax_rejected += folded;
      if (round == 31) std::fill(fixed.begin(), fixed.end(), 1), trial = h;  // give up: η = h
    }
    for (int v : movable) {
      if (fixed[v]) --st.relaxed_vertices;
      h.row(v) = trial.row(v);
    }
  }
}

}  // namespace

RegistrationTarget::RegistrationTarget(const LabeledSurface& target, RegistrationMethod method,
                                       const MapOptions& map)
    : method_(method) {
  const MapMethod mm = method == RegistrationMethod::Intrinsic ? MapMethod::Intrinsic
                       : method == RegistrationMethod::Uniform ? MapMethod::Uniform
                       : method == RegistrationMethod::Area    ? MapMethod::Area
                                                               : MapMethod::Disk;
  // The area method registers through the area layout with mean-value region interiors: the in-region area
  // rounds cost held-out Dice (fsaverage5 -> fs_LR, Destrieux: 0.886 with one round, 0.896 without;
  // docs/area.md).
  MapOptions mo = map;
  mo.region_area_iterations = std::max(0, mo.region_area_iterations);
  // φ2 is not spread: h fills the source's regions by the same mean-value solves, and a surface registered
  // onto itself must stay the identity (spreading both sides independently amplifies their 1e-10 differences:
  // 0.07 mm on fsaverage5 DK). h is repaired where it folds (register_source).
  mo.spread = MapSpread::Off;
  map_ = map_labeled_surface(target, mm, mo);
  topology_ = std::make_shared<const Topology>(map_.surface.mesh);
  locator_ = PointLocator(map_.surface.mesh.F, map_.map.uv);
  for (const auto& m : map_.graph.merges)
    merges_.push_back({map_.surface.table.name_of(m.label), map_.surface.table.name_of(m.into)});
}

Registration register_surfaces(const LabeledSurface& source, const LabeledSurface& target,
                               const RegistrationOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const RegistrationTarget tgt(target, o.method, o.map);
  Registration r = tgt.register_source(source, o);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

Registration RegistrationTarget::register_source(const LabeledSurface& source,
                                                 const RegistrationOptions& o) const {
  const auto t0 = std::chrono::steady_clock::now();
  if (o.method != method_)
    throw InvalidInputError(std::string("register_source: the options ask for the ") +
                            registration_method_name(o.method) + " method, but the target was built for " +
                            registration_method_name(method_));
  Registration r;
  r.target = map_;
  const std::vector<std::pair<std::string, std::string>>& merges = merges_;
  ConstrainedSurface src = constrain_surface(source, merges);
  const Mesh& ms = src.surface.mesh;
  const Topology& ts = *src.topology;
  const ConstraintGraph& cgs = src.graph;
  const ConstraintGraph& cgt = r.target.graph;
  const Eigen::MatrixX2d& uvt = r.target.map.uv;
  r.constraints = compare_graphs(cgs.graph, src.surface.table, cgt.graph, r.target.surface.table);
  const int nv = ms.num_vertices();
  r.h = Eigen::MatrixX2d::Zero(nv, 2);
  const Topology& tt = *topology_;
  if (o.method == RegistrationMethod::Disk) {
    // Boundary-only baseline: the source's own disk map, rotated so its boundary nodes best meet the
    // target's.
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
    const Eigen::Matrix2d R =
        (Eigen::Matrix2d() << std::cos(rot), -std::sin(rot), std::sin(rot), std::cos(rot)).finished();
    r.h = d.uv * R.transpose();
  } else {
    if (!r.constraints.consistent())
      throw TopologyError("the two atlas graphs are not consistent (" +
                          std::to_string(r.constraints.edge_match_a.size() - r.constraints.matched_edges()) +
                          " source edges without a partner, e.g. " +
                          unmatched_list(r.constraints, cgs.graph, src.surface.table) +
                          "); refine them first");
    // Nodes at the target's node positions.
    for (size_t n = 0; n < cgs.graph.nodes.size(); ++n) {
      const int v = cgs.graph.nodes[n].vertex;
      r.h.row(v) = uvt.row(cgt.graph.nodes[r.constraints.node_match_a[n]].vertex);
    }
    // Boundary: between consecutive boundary nodes, onto the target's boundary polyline, matching the
    // fraction of 3D arc length on both sides (so a surface registered onto itself lands exactly on its own
    // vertices).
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
      const int ta =
          pos_t[cgt.graph.nodes[r.constraints.node_match_a[cgs.graph.node_of_vertex[loop_s[a]]]].vertex];
      const int tb =
          pos_t[cgt.graph.nodes[r.constraints.node_match_a[cgs.graph.node_of_vertex[loop_s[b]]]].vertex];
      if (ta < 0 || tb < 0)
        throw TopologyError("a source boundary node matches a target node off the boundary");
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
    // Regions as the target's map fills its own (RegistrationTarget: mean-value weights unless the options
    // ask for in-region area rounds).
    MapOptions interior = o.map;
    interior.region_area_iterations = std::max(0, interior.region_area_iterations);
    solve_region_interiors(ms, ts, cgs, interior, r.h);
  }
  // Relaxation η (§4.4.4). Iterating η ← η − λΔη (mean-value Laplacian) converges, wherever λ > 0, to the
  // harmonic positions with everything else held: λ = 0 on nodes, the boundary and curves present in both
  // graphs, λ = 1 on virtual curves and the region interiors around them, ramping as d/r over `relax_range`
  // rings from a virtual curve's ends. So the fixed point η* is solved for directly and each vertex moves the
  // fraction λ of the way to it; vertices of triangles that would fold are held back (below). The target's
  // virtual curves relax the same way in its own map φ2 (with the target's mesh and graph): both maps are
  // freed from the artificial straightness alike. So a surface registered onto itself (the same refinement in
  // both) is relaxed identically on both sides and the registration stays the identity (to rounding).
  std::optional<Eigen::MatrixX2d> unrelaxed_h;
  const bool relax = o.method != RegistrationMethod::Disk &&
                     (!o.virtual_vertices.empty() || !o.target_virtual_vertices.empty());
  std::optional<Eigen::MatrixX2d> uvt_relaxed;
  if (relax) {
    if (o.keep_unrelaxed) unrelaxed_h = r.h;
    RelaxStats st;
    if (!o.virtual_vertices.empty()) relax_map(ms, ts, cgs.graph, o.virtual_vertices, o, r.h, st);
    r.relaxed_vertices = st.relaxed_vertices, r.relax_iterations = st.relax_iterations,
    r.relax_rejected = st.relax_rejected;
    if (!o.target_virtual_vertices.empty()) {
      uvt_relaxed = uvt;
      RelaxStats tst;
      relax_map(r.target.surface.mesh, tt, cgt.graph, o.target_virtual_vertices, o, *uvt_relaxed, tst);
      r.target_relaxed_vertices = tst.relaxed_vertices;
    }
  }
  // Repair where h folds or degenerates (relaxation moved curves, or crowding beyond rounding): each such
  // source region is re-solved from its boundary by Tutte weights and spread; a region that cannot be is
  // reported.
  if (o.method != RegistrationMethod::Disk && o.map.spread != MapSpread::Off) {
    // Folded and crowded regions alike: either fails the checks below, so re-solving the region only turns a
    // refusal into a registration (a surface onto itself, h = φ2, passes the checks and is never touched).
    std::vector<RegionFault> faults = region_faults(ms, r.h, cgs);
    if (!faults.empty()) {
      std::map<int, int> bad;
      for (const RegionFault& f : faults) bad.emplace(f.label, static_cast<int>(bad.size()));
      Eigen::VectorXi group(ms.num_faces());
      std::vector<int> label_of(bad.size());
      for (const auto& [l, g] : bad) label_of[g] = l;
      for (int f = 0; f < ms.num_faces(); ++f) {
        const auto it = bad.find(cgs.face_regions[f]);
        group[f] = it == bad.end() ? -1 : it->second;
      }
      std::vector<char> fixed(nv, 0);
      for (int v = 0; v < nv; ++v) fixed[v] = cgs.graph.chains.on_graph[v] || ts.is_boundary_vertex(v);
      InjectiveSpreadOptions so;
      so.threads = o.map.threads;
      const InjectiveSpreadResult res = injective_spread(ms.V, ms.F, r.h, fixed, group, so);
      r.h = res.uv;
      for (const GroupSpread& g : res.groups) {
        const RegionSpreadReport rr = region_spread_report(g, label_of[g.group]);
        if (g.valid) r.h_repaired_vertices += g.free_vertices, r.h_repaired_faces += g.faces;
        r.h_repairs.push_back(rr);
      }
    }
  }
  if (!o.pulls.empty()) {
    const Eigen::MatrixX2d& uv2 = uvt_relaxed ? *uvt_relaxed : uvt;
    std::vector<char> fixed(nv, 0);
    for (int v = 0; v < nv; ++v) fixed[v] = ts.is_boundary_vertex(v) || cgs.graph.chains.is_node[v];
    std::vector<PointTarget> goals;
    for (const auto& [vs, vt] : o.pulls) {
      if (vs < 0 || vs >= nv || vt < 0 || vt >= uv2.rows())
        throw InvalidInputError("a pull joins source vertex " + std::to_string(vs) + " and target vertex " +
                                std::to_string(vt) + ": out of range");
      goals.push_back({vs, uv2.row(vt).transpose()});
    }
    r.h_pull = pull_points(ms.F, r.h, fixed, goals);
  }
  // φ2⁻¹: locate every h(v) in the target's planar triangulation.
  const Mesh& mt = r.target.surface.mesh;
  const PointLocator& loc_unrelaxed = locator_;
  std::optional<PointLocator> loc_relaxed;
  if (uvt_relaxed) loc_relaxed.emplace(mt.F, *uvt_relaxed);
  auto compose = [&](const Eigen::MatrixX2d& h, const PointLocator& loc, RegistrationStage& out) {
    out.h_checks = check_map(ms, h, o.method == RegistrationMethod::Disk ? nullptr : &cgs);
    out.correspondence =
        Correspondence::unmapped(nv, mt.num_vertices(), mt.num_faces(), IndexSpace::Prepared);
    out.deformed.resize(nv, 3);
    out.located_by_nearest = 0;
    for (int v = 0; v < nv; ++v) {
      const PointLocation pl = loc.locate(h.row(v).transpose());
      const Eigen::Vector3d& b = pl.bary;
      const bool exact = pl.exact;
      const double off = pl.outside;
      const int f = pl.face;
      // Only the disk baseline puts points on the circle, a little outside the target's boundary polygon;
      // elsewhere a point outside the target triangulation means a wrong map, never to be rounded into a
      // correspondence.
      if (f < 0 || (off > 1e-6 && o.method != RegistrationMethod::Disk)) {
        // The usual cause: zero-area faces, whose mean-value weights are undefined, so the maps fold around
        // them.
        auto zero_area = [](const Mesh& m) {
          const Eigen::VectorXd a = face_areas(m);
          return static_cast<long>((a.array() <= 1e-14 * std::max(1e-300, a.maxCoeff())).count());
        };
        const long zs = zero_area(ms), zt = zero_area(mt);
        throw SolverError(
            "source vertex " + std::to_string(v) + " (input vertex " +
            std::to_string(src.surface.input_vertex(v)) + ") maps to (" + std::to_string(h(v, 0)) + ", " +
            std::to_string(h(v, 1)) + "), outside the target domain" +
            (f < 0 ? std::string()
                   : " (barycentric " + std::to_string(-off) + " in target face " + std::to_string(f) + ")") +
            (zs + zt > 0
                 ? "; cause: the source has " + std::to_string(zs) + " and the target " + std::to_string(zt) +
                       " zero-area faces, on which the maps are undefined (gcmap info lists them; "
                       "remove or repair them)"
                 : std::string()));
      }
      if (!exact) ++out.located_by_nearest;
      out.correspondence.set(v, f, mt.F, b);
      out.deformed.row(v) =
          b[0] * mt.V.row(mt.F(f, 0)) + b[1] * mt.V.row(mt.F(f, 1)) + b[2] * mt.V.row(mt.F(f, 2));
    }
  };
  if (unrelaxed_h) {
    r.unrelaxed.emplace();
    r.unrelaxed->h = std::move(*unrelaxed_h);
    compose(r.unrelaxed->h, loc_unrelaxed, *r.unrelaxed);
  }
  RegistrationStage final_stage;
  compose(r.h, loc_relaxed ? *loc_relaxed : loc_unrelaxed, final_stage);
  if (uvt_relaxed) r.target.map.uv = *uvt_relaxed;  // φ2 as relaxed
  r.h_checks = final_stage.h_checks;
  r.correspondence = std::move(final_stage.correspondence);
  r.deformed = std::move(final_stage.deformed);
  r.located_by_nearest = final_stage.located_by_nearest;
  r.source.surface = std::move(src.surface);
  r.source.graph = cgs;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::vector<RegionFault> h_faults(const Registration& r) {
  return region_faults(r.source.surface.mesh, r.h, r.source.graph);
}

Eigen::VectorXi pulled_back_face_labels(const Registration& r) {
  const Eigen::VectorXi tvl = vertex_labels_from_faces(r.target.surface.mesh, r.target.surface.face_labels);
  const LabelSpace space({&r.target.surface.table, &r.source.surface.table});
  return face_labels_from_vertices(r.source.surface.mesh,
                                   space.translate(0, 1, r.correspondence.transfer_labels(tvl)));
}

Correspondence input_correspondence(const Registration& r, const Correspondence& c,
                                    const Eigen::MatrixX3d& deformed, int source_input_vertices,
                                    const Mesh& target_input) {
  const LabeledSurface &s = r.source.surface, &tg = r.target.surface;
  Correspondence out =
      Correspondence::unmapped(source_input_vertices, target_input.num_vertices(), target_input.num_faces());
  for (int v = 0; v < s.mesh.num_vertices(); ++v) {
    const int in = s.original_vertex(v);
    if (in < 0) continue;  // inserted by an edge split: not an input vertex
    if (in >= source_input_vertices)
      throw InvalidInputError("input_correspondence: source vertex " + std::to_string(v) +
                              " has input index " + std::to_string(in) + " outside the " +
                              std::to_string(source_input_vertices) + " input vertices");
    const int fo = tg.face_origin[c.target_face[v]];
    const Eigen::Vector3d w = clamped_barycentric(target_input, fo, deformed.row(v).transpose());
    out.target_face[in] = fo;
    out.corners.row(in) = target_input.F.row(fo);
    out.weights.row(in) = w.transpose();
  }
  return out;
}

}  // namespace gcmap
