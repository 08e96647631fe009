// The image pair registration of `gcmap morph-image`: features → matched graphs and meshes → register_images,
// checked.
#include "gcmap/morph/register_image_pair.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <tuple>

#include "gcmap/errors.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/morph/face_landmarks.hpp"
#include "gcmap/morph/triangulate_image.hpp"

namespace gcmap::morph {

namespace {

std::string size_text(int w, int h) {
  return std::to_string(w) + "×" + std::to_string(h);
}

nlohmann::json cleanup_json(const LabelCleanup& c) {
  return {{"pieces_merged", c.pieces_merged},
          {"pixels_changed", c.pixels_changed},
          {"diagonal_contacts", c.diagonal_contacts},
          {"islands_split", c.islands_split}};
}

// B padded (black bars) or cropped centrally to A's aspect ratio, its landmarks moved alike. Returns an empty
// image when nothing was to be done.
RgbImage fit_aspect(const RgbImage& a, const RgbImage& b, AspectFit fit, io::ImageLandmarks& lb,
                    nlohmann::json& report) {
  const double ra = double(a.width) / a.height, rb = double(b.width) / b.height;
  if (fit == AspectFit::Stretch || std::abs(ra / rb - 1) < 1e-3) return {};
  const bool pad = fit == AspectFit::Pad;
  int w = b.width, h = b.height;
  if ((rb < ra) == pad)
    w = std::max(2, static_cast<int>(std::lround(b.height * ra)));
  else
    h = std::max(2, static_cast<int>(std::lround(b.width / ra)));
  // Offset of B's pixel (0, 0) in the new image (pad) or of the new image's (0, 0) in B (crop).
  const int ox = std::abs(w - b.width) / 2, oy = std::abs(h - b.height) / 2;
  RgbImage out(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int bx = pad ? x - ox : x + ox, by = pad ? y - oy : y + oy;
      if (bx < 0 || by < 0 || bx >= b.width || by >= b.height) continue;
      std::copy_n(b.at(bx, by), 3, out.at(x, y));
    }
  const double s = pad ? 1 : -1;
  for (int i = 0; i < lb.points.rows(); ++i) {
    lb.points(i, 0) += s * ox, lb.points(i, 1) += s * oy;
    const double x = lb.points(i, 0), y = lb.points(i, 1);
    if (!pad && (x < 0.5 || y < 0.5 || x > w - 1.5 || y > h - 1.5))
      throw InvalidInputError(lb.describe(i) + " lies outside image B cut down to A's aspect ratio (" +
                              size_text(w, h) + " from (" + std::to_string(ox) + ", " + std::to_string(oy) +
                              ")): use --fit pad (the default) or --fit stretch");
  }
  report["b"]["fit"] = {
      {"mode", pad ? "pad" : "crop"}, {"width", w}, {"height", h}, {"offset_x", ox}, {"offset_y", oy}};
  return out;
}

}  // namespace

ImagePairRegistration register_image_pair(const RgbImage& a, const RgbImage& b, ImagePairFeatures f,
                                          const ImagePairOptions& o) {
  using clock = std::chrono::steady_clock;
  using Kind = ImagePairFeatures::Kind;
  if (o.edge_points < 0 || o.edge_points > 100)
    throw InvalidInputError("edge points must be between 0 and 100");
  if (o.border_points < 0 || o.border_points > 100)
    throw InvalidInputError("border points must be between 0 and 100");
  if (!(o.max_edge >= 0) || !std::isfinite(o.max_edge))
    throw InvalidInputError(
        "the longest mesh edge (--max-edge) must be a finite number ≥ 0 (0: the default)");
  if (!(o.boundary_tolerance >= 0) || !std::isfinite(o.boundary_tolerance))
    throw InvalidInputError(
        "the boundary tolerance (--boundary-tolerance) must be a finite number of pixels ≥ 0");
  if (o.max_mesh_vertices < 1)
    throw InvalidInputError("the largest image mesh (--max-mesh-vertices) must be ≥ 1");
  if (a.empty() || b.empty())
    throw InvalidInputError(std::string(a.empty() ? f.name_a : f.name_b) + ": empty image");
  // The meshes' size before any is made: a Delaunay refinement with edges up to e has about 2·w·h / (√3·e²)
  // vertices (equilateral triangles of side e).
  for (const auto& [im, name] : {std::pair{&a, f.name_a}, std::pair{&b, f.name_b}}) {
    const double e = o.max_edge > 0 ? o.max_edge : (im->width + im->height) / 80.0;
    const double estimate = 2.0 * im->width * im->height / (std::sqrt(3.0) * e * e);
    if (estimate > o.max_mesh_vertices) {
      char buf[320];
      std::snprintf(
          buf, sizeof buf,
          "%s: a longest mesh edge of %.3g px makes a mesh of about %.0f vertices on this %d×%d image, more "
          "than the limit of %d; give a larger --max-edge (at least %.2g px) or raise --max-mesh-vertices",
          name.c_str(), e, estimate, im->width, im->height, o.max_mesh_vertices,
          std::sqrt(2.0 * im->width * im->height / (std::sqrt(3.0) * o.max_mesh_vertices)));
      throw InvalidInputError(buf);
    }
  }
  if (f.kind == Kind::Landmarks && f.landmarks_a.points.rows() != f.landmarks_b.points.rows())
    throw InvalidInputError(f.landmarks_name_a + " has " + std::to_string(f.landmarks_a.points.rows()) +
                            " landmarks, " + f.landmarks_name_b + " has " +
                            std::to_string(f.landmarks_b.points.rows()));
  if (f.kind == Kind::Labels)
    for (const auto& [l, im, ln, in] : {std::tuple{&f.labels_a, &a, f.labels_name_a, f.name_a},
                                        std::tuple{&f.labels_b, &b, f.labels_name_b, f.name_b}})
      if (l->width != im->width || l->height != im->height)
        throw InvalidInputError(ln + " is " + size_text(l->width, l->height) + ", its image " + in + " " +
                                size_text(im->width, im->height));
  ImagePairRegistration out;
  nlohmann::json& report = out.report;
  report["a"] = {{"width", a.width}, {"height", a.height}};
  report["b"] = {{"width", b.width}, {"height", b.height}};
  PairGraphOptions gopt;
  gopt.border_points_per_side = o.border_points;
  gopt.name_a = f.name_a, gopt.name_b = f.name_b;
  gopt.landmarks_name_a = f.landmarks_name_a, gopt.landmarks_name_b = f.landmarks_name_b;
  if (f.kind == Kind::DetectFaces) {
    const FaceDetection da = detect_face_landmarks(a, f.name_a), db = detect_face_landmarks(b, f.name_b);
    f.landmarks_a = da.landmarks, f.landmarks_b = db.landmarks;
    report["a"]["faces_found"] = da.faces_found, report["b"]["faces_found"] = db.faces_found;
    report["a"]["face_box"] = da.box, report["b"]["face_box"] = db.box;
    gopt.required_edges = ibug68_curves();
  }
  if (f.kind != Kind::Labels) out.b_image = fit_aspect(a, b, o.fit, f.landmarks_b, report);
  const RgbImage& bb = out.b_image.empty() ? b : out.b_image;
  ImageMeshOptions mopt;
  mopt.max_edge = o.max_edge;
  ImageMesh mesh_a, mesh_b;
  int graph_edges = 0;
  const auto t1 = clock::now();
  if (f.kind == Kind::Labels) {
    LabelGraphOptions lo;
    lo.edge_points = o.edge_points;
    lo.tolerance = o.boundary_tolerance;
    lo.island_sectors = o.island_sectors;
    LabelGraphPair lp = label_graph_pair(std::move(f.labels_a), std::move(f.labels_b), f.labels_name_a,
                                         f.labels_name_b, mopt, lo);
    nlohmann::json names = nlohmann::json::array();
    for (const LabelEntry& e : lp.table.entries) names.push_back(e.name);
    report["labels"] = {{"a", f.labels_name_a},
                        {"b", f.labels_name_b},
                        {"labels", names},
                        {"junctions", lp.junctions},
                        {"edge_points_per_edge", o.edge_points},
                        {"simplification_tolerance", lp.tolerance},
                        {"cleanup_a", cleanup_json(lp.cleanup_a)},
                        {"cleanup_b", cleanup_json(lp.cleanup_b)}};
    graph_edges = lp.edges;
    mesh_a = std::move(lp.a), mesh_b = std::move(lp.b);
    out.graphs.a = std::move(lp.nodes_a), out.graphs.b = std::move(lp.nodes_b);
    out.label_names = std::move(lp.table);
  } else {
    if (f.landmarks_a.file.empty()) f.landmarks_a.file = f.landmarks_name_a;
    if (f.landmarks_b.file.empty()) f.landmarks_b.file = f.landmarks_name_b;
    out.graphs =
        pair_landmark_graph(f.landmarks_a, a.width, a.height, f.landmarks_b, bb.width, bb.height, gopt);
    graph_edges = static_cast<int>(out.graphs.a.edges.size());
    mesh_a = triangulate_image(out.graphs.a, mopt);
    mesh_b = triangulate_image(out.graphs.b, mopt);
    mesh_a.landmarks = out.graphs.a.landmarks, mesh_b.landmarks = out.graphs.b.landmarks;
    out.landmarks_a = std::move(f.landmarks_a), out.landmarks_b = std::move(f.landmarks_b);
  }
  mesh_a.name = f.name_a, mesh_b.name = f.name_b;
  out.registration = register_images(std::move(mesh_a), std::move(mesh_b));
  // f is sampled at A's vertices: where a merged region has a reflex corner in one image and not in the
  // other, one triangle of A at that corner can span more than half a turn in B and fold. Such pairs are
  // re-meshed with a fan of vertices round every landmark, splitting each corner.
  bool fanned = false;
  if (f.kind != Kind::Labels && out.registration.warped_flips > 0 && out.graphs.flipped_triangles > 0) {
    mopt.landmark_fan = 12;
    out.registration =
        register_images(triangulate_image(out.graphs.a, mopt), triangulate_image(out.graphs.b, mopt));
    fanned = true;
  }
  report["landmark_fans"] = fanned;
  const auto t2 = clock::now();
  const ImageRegistration& r = out.registration;
  if (!r.h_checks.ok(true) || r.warped_flips > 0)
    throw SolverError("the registration is not one-to-one (" + std::to_string(r.h_checks.flipped) +
                      " flipped, " + std::to_string(r.warped_flips) + " folded after composition)");
  out.folds = folds_between(r.a.image.mesh.F, r.a.image.mesh.V.leftCols<2>(), inbetween_positions(r, 1.0));
  out.classic = classic_morph(out.graphs.a, out.graphs.b);
  if (f.kind != Kind::Labels) report["landmarks"] = out.landmarks_a.points.rows();
  report["graph"] = {{"points", out.graphs.a.points.rows()},
                     {"edges", graph_edges},
                     {"dropped_crossing_edges", out.graphs.dropped_edges},
                     {"flipped_triangles", out.graphs.flipped_triangles},
                     {"regions", r.a.image.regions},
                     {"nodes", r.a.graph.graph.nodes.size()}};
  report["mesh"] = {{"a_vertices", r.a.image.mesh.num_vertices()},
                    {"a_faces", r.a.image.mesh.num_faces()},
                    {"b_vertices", r.b.image.mesh.num_vertices()},
                    {"b_faces", r.b.image.mesh.num_faces()}};
  report["map_a"] = map_checks_to_json(r.a.map.checks);
  report["map_b"] = map_checks_to_json(r.b.map.checks);
  report["h"] = map_checks_to_json(r.h_checks);
  report["composed_folded_triangles"] = r.warped_flips;
  report["inbetween_folds_any_t"] = out.folds;
  report["classic_piecewise_affine"] = {{"triangles", out.classic.triangles.rows()},
                                        {"folded_any_t", out.classic.folded}};
  report["seconds"] = {{"registration", std::chrono::duration<double>(t2 - t1).count()}};
  return out;
}

RgbImage image_pair_frame(const ImagePairRegistration& r, const RgbImage& a, const RgbImage& b, double t,
                          nlohmann::json* frame_report) {
  WarpStats st;
  RgbImage frame = morph_frame(r.registration, a, r.b_image.empty() ? b : r.b_image, t, &st);
  if (frame_report) *frame_report = {{"t", t}, {"folded", st.folded}, {"uncovered_pixels", st.uncovered}};
  return frame;
}

}  // namespace gcmap::morph
