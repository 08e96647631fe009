// The face-pair pipeline of `gcmap morph` and gcmap.morph_faces (one copy for both front-ends).
#include "gcmap/morph/register_face_pair.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>

#include "gcmap/errors.hpp"
#include "gcmap/map/planar_map.hpp"

namespace gcmap::morph {
namespace {

// Faces of `uv` over `mesh` that are flipped or degenerate (as check_map counts them), per region, in words:
// "3 flipped and 12 degenerate faces (12 below the area floor: crowded, not folded) in regions nose_5 (10),
// ...".
std::string describe_bad_faces(const LabeledSurface& s, const Eigen::MatrixX2d& uv, const MapChecks& c) {
  const Mesh& m = s.mesh;
  std::vector<double> area(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector2d a = uv.row(m.F(f, 0)), b = uv.row(m.F(f, 1)), d = uv.row(m.F(f, 2));
    area[f] = 0.5 * ((b - a).x() * (d - a).y() - (b - a).y() * (d - a).x());
  }
  std::vector<double> pos;
  double total = 0;
  for (double a : area)
    if (a > 0) pos.push_back(a), total += a;
  double median = 0;
  if (!pos.empty()) {
    std::nth_element(pos.begin(), pos.begin() + pos.size() / 2, pos.end());
    median = pos[pos.size() / 2];
  }
  const double floor = std::max(kFaceAreaFloorOfMedian * median, kFaceAreaFloorOfDomain * total);
  std::map<int, int> per_region;
  for (int f = 0; f < m.num_faces(); ++f)
    if (area[f] <= floor) ++per_region[s.face_labels.size() > f ? s.face_labels[f] : -1];
  std::vector<std::pair<int, int>> worst(per_region.begin(), per_region.end());
  std::sort(worst.begin(), worst.end(), [](auto x, auto y) { return x.second > y.second; });
  std::string where;
  for (size_t i = 0; i < worst.size() && i < 5; ++i) {
    const int id = worst[i].first;
    const LabelEntry* e = s.table.find(id);
    where += std::string(i ? ", " : "") + (e ? e->name : "region " + std::to_string(id)) + " (" +
             std::to_string(worst[i].second) + ")";
  }
  if (worst.size() > 5) where += " and " + std::to_string(worst.size() - 5) + " more regions";
  std::string out =
      std::to_string(c.flipped) + " flipped and " + std::to_string(c.degenerate) + " degenerate faces";
  if (c.below_area_floor > 0)
    out += " (" + std::to_string(c.below_area_floor) +
           " of positive area below the floor of 1e-8 of the median: crowded, not folded)";
  if (!where.empty()) out += " in " + where;
  return out;
}

}  // namespace

void FacePairOptions::validate() const {
  if (!(max_distance >= 0) || !std::isfinite(max_distance))
    throw InvalidInputError("max_distance must be a finite number ≥ 0 (0: 5% of the surface's size)");
  target_region.validate();
}

FacePairRegistration register_face_pair(const FaceInput& source, const FaceInput& target,
                                        const FacePairOptions& o) {
  using clock = std::chrono::steady_clock;
  o.validate();
  FacePairRegistration out;
  const Eigen::Index L = source.landmarks.rows();
  if (L != target.landmarks.rows())
    throw InvalidInputError(source.landmarks_name + " has " + std::to_string(L) + " landmarks, " +
                            target.landmarks_name + " has " + std::to_string(target.landmarks.rows()) +
                            "; they must correspond");
  if (L < 3)
    throw InvalidInputError(source.landmarks_name + ": " + std::to_string(L) +
                            " landmarks; a feature graph needs at least 3");
  out.landmarks = static_cast<int>(L);
  bool automatic = false;  // the automatic design, whose boundary node count may be lowered (below)
  if (o.graph == "ibug68" || (o.graph.empty() && L == 68)) {
    if (L != 68)
      throw InvalidInputError("graph ibug68 needs 68 landmarks, the files have " + std::to_string(L));
    out.design = ibug68_design();
  } else if (o.graph.empty() || o.graph == "auto") {
    out.design = automatic_design(static_cast<int>(L));
    automatic = true;
  } else {
    out.design = read_graph_design(o.graph, static_cast<int>(L));
  }
  out.design.landmark_labels = source.landmark_labels;
  if (out.design.landmark_labels.empty()) out.design.landmark_labels = target.landmark_labels;
  Mesh tgt = target.mesh;
  Eigen::MatrixX3d lt = target.landmarks;
  if (o.align) {
    out.alignment = fit_similarity(target.landmarks, source.landmarks);
    tgt.V = out.alignment.apply(tgt.V);
    lt = out.alignment.apply(target.landmarks);
  }
  InsertOptions ins;
  ins.max_distance = o.max_distance;
  const auto t0 = clock::now();
  ins.labels = source.landmark_labels;
  const ScanOptions scan = scan_options_with_handle_repair(o.handles);
  PreparedFace ps = prepare_face(source.mesh, source.landmarks, source.name, ins, scan);
  ins.labels = target.landmark_labels;
  // A patch onto part of a larger surface: only the region the landmarks span is registered.
  out.region = restrict_target_region(source.mesh, source.landmarks, tgt, lt, target.name, o.target_region);
  PreparedFace pt = prepare_face(out.region.mesh, lt, target.name, ins, scan);
  // Orientation: the two disks must be wound alike for their disk maps to agree (a scan saved with its
  // triangles the other way round mirrors its map). Compared in the source's frame: the area-weighted mean
  // normals of the prepared disks (a face scan's normals agree over most of it); the target's faces are
  // turned when they disagree.
  const auto orient = [&](PreparedFace& pt) {
    const Eigen::Matrix3d R =
        o.align ? Eigen::Matrix3d::Identity() : fit_similarity(target.landmarks, source.landmarks).R;
    const Eigen::MatrixX3d ns = face_normals(ps.scan.surface.mesh), nt = face_normals(pt.scan.surface.mesh);
    const Eigen::VectorXd as = face_areas(ps.scan.surface.mesh), at = face_areas(pt.scan.surface.mesh);
    const Eigen::Vector3d ms = (ns.transpose() * as).eval();
    const Eigen::Vector3d mt = R * (nt.transpose() * at).eval();
    out.orientation_agreement = ms.dot(mt) / std::max(ms.norm() * mt.norm(), 1e-300);
    if (out.orientation_agreement < 0) {
      pt.scan.surface.mesh.F.col(1).swap(pt.scan.surface.mesh.F.col(2));
      out.target_turned = true;
    }
  };
  orient(pt);
  const auto t1 = clock::now();
  // The automatic design's boundary nodes (8) are placed on each rim by its own arc length; two scans of very
  // different extent can then admit no straight-line graph planar in both disk maps with an edge at every
  // node (james.obj onto template.ply with 5 landmarks: boundary node 0 kept no edge). Fewer boundary nodes
  // are tried; then the graph is drawn in a common domain (both disk maps pulled one-to-one until the
  // landmarks agree), which two disk maps that order landmarks differently need (that pair with 12 to 40
  // landmarks): onto the 3D shape's layout (elastic, then plastic), last onto the mean of the two drawings
  // (plastic_mean: template.ply onto james.obj with 17 landmarks). A given graph (a file, ibug68) is used as
  // it is.
  const auto register_with_design = [&](PreparedFace a, PreparedFace b) {
    using CD = CommonDomain;
    std::vector<std::pair<int, CD>> tries{
        {out.design.boundary_nodes, out.design.common_domain}};  // a file may ask for one
    if (automatic)
      for (auto t : {std::pair{6, CD::Off},
                     {4, CD::Off},
                     {3, CD::Off},
                     {out.design.boundary_nodes, CD::Elastic},
                     {out.design.boundary_nodes, CD::Plastic},
                     {out.design.boundary_nodes, CD::PlasticMean}})
        tries.push_back(t);
    // A drawing that pins every landmark wins; failing that, the one-to-one registration whose landmarks
    // land nearest their partners on average (the automatic design only: a landmark whose edges cross in one
    // drawing is left unpinned instead of refusing the graph), the earliest of equals.
    std::optional<std::pair<FaceRegistration, SurfaceGraphDesign>> nearest, not_one_to_one;
    double best_mean = INFINITY;
    const auto unpinned = [](const FaceRegistration& r) { return r.graphs.unpinned_landmarks.size(); };
    for (size_t i = 0;; ++i) {
      SurfaceGraphDesign design = out.design;
      design.boundary_nodes = tries[i].first;
      design.common_domain = tries[i].second;
      design.unpin_short_landmarks = automatic;
      const bool last = i + 1 == tries.size();
      nlohmann::json& record =
          out.tries.emplace_back(nlohmann::json{{"boundary_nodes", design.boundary_nodes},
                                                {"common_domain", common_domain_name(design.common_domain)}});
      try {
        FaceRegistration r = register_faces(a, b, design, o.method, o.source_map, source.name, target.name);
        const bool bijective = r.registration.h_checks.bijective();
        record["one_to_one"] = bijective;
        record["unpinned_landmarks"] = r.graphs.unpinned_landmarks;
        record["seconds"] = {{"graph", r.seconds_graph}, {"registration", r.seconds_register}};
        if (unpinned(r) > 0) {
          const Eigen::VectorXd res = landmark_residuals(r);
          record["landmark_distance_max"] = res.maxCoeff();
          record["landmark_distance_mean"] = res.mean();
          if (bijective && res.mean() < best_mean)
            best_mean = res.mean(), nearest.emplace(std::move(r), design);
          if (!last) continue;
          if (!nearest && !not_one_to_one) not_one_to_one.emplace(std::move(r), design);
          break;
        }
        // A drawing whose registration is not one-to-one gives way to the next; the first of them is refused
        // (below) when nothing else registers.
        if (!bijective) {
          if (!not_one_to_one) not_one_to_one.emplace(std::move(r), design);
          if (!last) continue;
          break;
        }
        out.design = design;
        return r;
      } catch (const InvalidInputError& e) {
        // With the automatic design every refusal of a drawing gives way to the next (once landmarks may be
        // unpinned, a drawing can get as far as the cut: "graph edges … pass through one surface vertex").
        const bool graph_refused =
            automatic || std::string(e.what()).find("the feature graph") != std::string::npos;
        if (!graph_refused) throw;
        record["refused"] = e.what();
        if (last && (nearest || not_one_to_one)) break;
        if (last) {
          if (!automatic) throw;
          std::string tried;  // from the list itself, so the message cannot drift from what was tried
          for (const auto& [n, cd] : tries)
            tried +=
                (tried.empty() ? "" : ", ") + std::to_string(n) + " boundary nodes" +
                (cd == CD::Off ? "" : std::string(" in a common domain (") + common_domain_name(cd) + ")");
          throw InvalidInputError(
              std::string(e.what()) + " (tried " + tried +
              "; fewer or farther-apart landmarks, or a graph file given with --graph, may "
              "register: docs/morph.md)");
        }
      }
    }
    auto& chosen = nearest ? nearest : not_one_to_one;  // the latter refused below
    out.design = chosen->second;
    return std::move(chosen->first);
  };
  // An automatic region the registration refuses (a landmark left on the region's boundary) falls back to
  // the whole target, as without the restriction; the reason says so.
  if (out.region.restricted && o.target_region.mode == TargetRegionOptions::Mode::Automatic) {
    PreparedFace ps_again = ps;
    try {
      out.faces = register_with_design(std::move(ps), std::move(pt));
    } catch (const InvalidInputError& e) {
      TargetRegionOptions whole = o.target_region;
      whole.mode = TargetRegionOptions::Mode::None;
      const std::string why = out.region.reason;
      out.region = restrict_target_region(source.mesh, source.landmarks, tgt, lt, target.name, whole);
      out.region.mode = "automatic";
      out.region.reason = why + "; the region was refused (" + e.what() + "), the whole target used";
      out.target_turned = false;
      PreparedFace whole_target = prepare_face(out.region.mesh, lt, target.name, ins, scan);
      orient(whole_target);
      out.faces = register_with_design(std::move(ps_again), std::move(whole_target));
    }
  } else {
    out.faces = register_with_design(std::move(ps), std::move(pt));
  }
  out.faces.seconds_prepare = std::chrono::duration<double>(t1 - t0).count();
  const Registration& r = out.faces.registration;
  if (!r.h_checks.bijective())
    throw SolverError("the registration of " + source.name + " onto " + target.name +
                      " is not one-to-one: h (the source in the target's map) has " +
                      describe_bad_faces(r.source.surface, r.h, r.h_checks) +
                      "; try --method uniform, or fewer or farther-apart landmarks");
  out.output_mesh = drop_filled(r.source.surface);
  out.correspondence =
      face_input_correspondence(out.faces, source.mesh.num_vertices(), out.region.mesh, &out.on_target_fill);
  if (out.region.restricted) {  // region indices → the target input's
    Correspondence& c = out.correspondence;
    c.target_vertices = tgt.num_vertices(), c.target_faces = tgt.num_faces();
    for (Eigen::Index v = 0; v < c.target_face.size(); ++v) {
      if (c.target_face[v] < 0) continue;
      c.target_face[v] = out.region.face_of[c.target_face[v]];
      for (int k = 0; k < 3; ++k) c.corners(v, k) = out.region.vertex_of[c.corners(v, k)];
    }
  }
  out.target_aligned = std::move(tgt);
  nlohmann::json& j = out.report;
  j = face_registration_to_json(out.faces);
  j["graph"]["design"] = out.design.name;
  j["graph"]["boundary_nodes"] = out.design.boundary_nodes;
  j["graph"]["common_domain"] = common_domain_name(out.design.common_domain);
  j["graph"]["tries"] = out.tries;
  j["landmarks"] = {{"count", L}};
  {
    // Pinned landmarks land on their partners; an unpinned one is carried: its error says what was given up.
    const Eigen::VectorXd res = landmark_residuals(out.faces);
    const std::vector<int>& unpinned = out.faces.graphs.unpinned_landmarks;
    double pinned_max = 0;
    for (int k : out.design.nodes)
      if (std::find(unpinned.begin(), unpinned.end(), k) == unpinned.end())
        pinned_max = std::max(pinned_max, res[k]);
    nlohmann::json u = nlohmann::json::array();
    for (int k : unpinned)
      u.push_back({{"index", k}, {"name", node_name(out.design, k)}, {"distance", res[k]}});
    j["landmarks"]["pinned"] = static_cast<int>(out.design.nodes.size() - unpinned.size());
    j["landmarks"]["pinned_distance_max"] = pinned_max;
    j["landmarks"]["unpinned"] = u;
  }
  const Similarity& sim = out.alignment;
  j["alignment"] = {{"applied", o.align},
                    {"scale", sim.scale},
                    {"rotation", {sim.R.row(0), sim.R.row(1), sim.R.row(2)}},
                    {"translation", sim.t}};
  j["registration_method"] = registration_method_name(o.method);
  j["orientation"] = {{"target_turned", out.target_turned},
                      {"mean_normal_agreement", out.orientation_agreement}};
  j["correspondence"] = {{"mapped_source_vertices", out.correspondence.mapped_count()},
                         {"source_vertices", out.correspondence.source_vertices},
                         {"on_target_fill", out.on_target_fill}};
  j["output_mesh"] = {{"vertices", out.output_mesh.mesh.num_vertices()},
                      {"faces", out.output_mesh.mesh.num_faces()}};
  const TargetRegion& tr = out.region;
  j["target_region"] = {{"mode", tr.mode},
                        {"restricted", tr.restricted},
                        {"reason", tr.reason},
                        {"vertices_kept", tr.mesh.num_vertices()},
                        {"faces_kept", tr.mesh.num_faces()},
                        {"target_vertices", out.target_aligned.num_vertices()},
                        {"target_faces", out.target_aligned.num_faces()},
                        {"margin", o.target_region.margin},
                        {"landmark_spread", tr.spread},
                        {"source_boundary_distance", tr.source_boundary_distance},
                        {"target_boundary_distance", tr.target_boundary_distance}};
  j["seconds"]["prepare"] = out.faces.seconds_prepare;
  return out;
}

Eigen::MatrixX3d face_pair_frame(const FacePairRegistration& r, double t) {
  if (!(t >= 0 && t <= 1)) throw InvalidInputError("t must be between 0 and 1");
  const Eigen::MatrixX3d P = morph_positions(r.faces.registration, t);
  const int n = r.output_mesh.mesh.num_vertices();
  Eigen::MatrixX3d f(n, 3);
  for (int v = 0; v < n; ++v) f.row(v) = P.row(r.output_mesh.vertex_of[static_cast<size_t>(v)]);
  return f;
}

}  // namespace gcmap::morph
