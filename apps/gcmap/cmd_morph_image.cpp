// gcmap morph-image: graph-constrained registration and morphing of two images (dissertation §6.4.1, §6.5.1).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <tuple>

#include "common.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/bytes.hpp"
#include "gcmap/map/planar_map.hpp"

#if GCMAP_WITH_MORPH
#include "gcmap/morph/face_landmarks.hpp"
#include "gcmap/morph/feature_graph.hpp"
#include "gcmap/morph/image_io.hpp"
#include "gcmap/morph/label_graph.hpp"
#include "gcmap/morph/morph_images.hpp"
#include "gcmap/morph/morph_page.hpp"
#include "gcmap/morph/register_images.hpp"
#include "gcmap/morph/triangulate_image.hpp"
#include "gcmap/render/animation.hpp"
#endif

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

struct MorphImageOpts {
  std::string a, b, landmarks_a, landmarks_b, labels_a, labels_b, out;
  bool detect_faces = false, quiet = false, html = false;
  int frames = 20, border_points = 3, gif_delay = 8, edge_points = 3, island_sectors = 6;
  double max_edge = 0, boundary_tolerance = 1.5;
};

#if GCMAP_WITH_MORPH

void write_landmarks_csv(const std::string& path, const morph::Landmarks& l) {
  std::string s = "x,y\n";
  char buf[64];
  for (int i = 0; i < l.points.rows(); ++i) {
    std::snprintf(buf, sizeof buf, "%.2f,%.2f\n", l.points(i, 0), l.points(i, 1));
    s += buf;
  }
  io::write_file_atomic(path, s);
}

int cmd_morph_image(const MorphImageOpts& o) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const bool by_landmarks = !o.landmarks_a.empty() || !o.landmarks_b.empty();
  const bool by_labels = !o.labels_a.empty() || !o.labels_b.empty();
  if (int(by_landmarks) + int(o.detect_faces) + int(by_labels) != 1)
    throw InvalidInputError("give one of: --landmarks-a and --landmarks-b, --detect-faces, or --labels-a and --labels-b");
  if (by_landmarks && (o.landmarks_a.empty() || o.landmarks_b.empty()))
    throw InvalidInputError("--landmarks-a and --landmarks-b go together");
  if (by_labels && (o.labels_a.empty() || o.labels_b.empty()))
    throw InvalidInputError("--labels-a and --labels-b go together");
  if (o.edge_points < 0 || o.edge_points > 100) throw InvalidInputError("--edge-points must be between 0 and 100");
  if (o.frames < 2 || o.frames > 1000) throw InvalidInputError("--frames must be between 2 and 1000");
  if (o.border_points < 0 || o.border_points > 100) throw InvalidInputError("--border-points must be between 0 and 100");
  if (!(o.max_edge >= 0)) throw InvalidInputError("--max-edge must be ≥ 0");
  morph::Landmarks la, lb;
  if (by_landmarks) {  // before the images: the cheaper checks first
    la = morph::read_landmarks(o.landmarks_a);
    lb = morph::read_landmarks(o.landmarks_b);
    if (la.points.rows() != lb.points.rows())
      throw InvalidInputError(o.landmarks_a + " has " + std::to_string(la.points.rows()) + " landmarks, " +
                              o.landmarks_b + " has " + std::to_string(lb.points.rows()));
  }
  morph::LabelImage sa, sb;
  if (by_labels) {  // the label images first, and their pair checks (size, label set) inside label_graph_pair
    sa = morph::read_label_image(o.labels_a);
    sb = morph::read_label_image(o.labels_b);
  }
  const RgbImage ia = morph::read_image(o.a), ib = morph::read_image(o.b);
  if (by_labels)
    for (const auto& [l, im, ln, in] : {std::tuple{&sa, &ia, o.labels_a, o.a}, std::tuple{&sb, &ib, o.labels_b, o.b}})
      if (l->width != im->width || l->height != im->height)
        throw InvalidInputError(ln + " is " + std::to_string(l->width) + "×" + std::to_string(l->height) + ", its image " +
                                in + " " + std::to_string(im->width) + "×" + std::to_string(im->height));
  json report;
  report["a"] = {{"file", o.a}, {"width", ia.width}, {"height", ia.height}};
  report["b"] = {{"file", o.b}, {"width", ib.width}, {"height", ib.height}};
  morph::PairGraphOptions gopt;
  gopt.border_points_per_side = o.border_points;
  if (o.detect_faces) {
    const morph::FaceDetection da = morph::detect_face_landmarks(ia, o.a), db = morph::detect_face_landmarks(ib, o.b);
    la = da.landmarks, lb = db.landmarks;
    report["a"]["faces_found"] = da.faces_found, report["b"]["faces_found"] = db.faces_found;
    report["a"]["face_box"] = da.box, report["b"]["face_box"] = db.box;
    gopt.required_edges = morph::ibug68_curves();
  }
  morph::ImageMeshOptions mopt;
  mopt.max_edge = o.max_edge;
  morph::FeatureGraphPair g;  // landmarks: the pair's graphs; label images: their nodes (the piecewise-affine baseline)
  morph::ImageMesh mesh_a, mesh_b;
  std::optional<LabelTable> label_names;
  int graph_edges = 0;
  const auto t1 = clock::now();
  if (by_labels) {
    morph::LabelGraphOptions lo;
    lo.edge_points = o.edge_points;
    lo.tolerance = o.boundary_tolerance;
    lo.island_sectors = o.island_sectors;
    morph::LabelGraphPair lp = morph::label_graph_pair(std::move(sa), std::move(sb), o.labels_a, o.labels_b, mopt, lo);
    auto cleanup = [](const morph::LabelCleanup& c) {
      return json{{"pieces_merged", c.pieces_merged}, {"pixels_changed", c.pixels_changed},
                  {"diagonal_contacts", c.diagonal_contacts}, {"islands_split", c.islands_split}};
    };
    json names = json::array();
    for (const LabelEntry& e : lp.table.entries) names.push_back(e.name);
    report["labels"] = {{"a", o.labels_a}, {"b", o.labels_b}, {"labels", names}, {"junctions", lp.junctions},
                        {"edge_points_per_edge", o.edge_points}, {"simplification_tolerance", lp.tolerance},
                        {"cleanup_a", cleanup(lp.cleanup_a)}, {"cleanup_b", cleanup(lp.cleanup_b)}};
    graph_edges = lp.edges;
    mesh_a = std::move(lp.a), mesh_b = std::move(lp.b);
    g.a = std::move(lp.nodes_a), g.b = std::move(lp.nodes_b);
    label_names = std::move(lp.table);
  } else {
    g = morph::pair_landmark_graph(la, ia.width, ia.height, lb, ib.width, ib.height, gopt);
    graph_edges = static_cast<int>(g.a.edges.size());
    mesh_a = morph::triangulate_image(g.a, mopt);
    mesh_b = morph::triangulate_image(g.b, mopt);
  }
  const morph::ImageRegistration r = morph::register_images(std::move(mesh_a), std::move(mesh_b));
  const auto t2 = clock::now();
  if (!r.h_checks.ok(true) || r.warped_flips > 0)
    throw SolverError("the registration is not one-to-one (" + std::to_string(r.h_checks.flipped) + " flipped, " +
                      std::to_string(r.warped_flips) + " folded after composition)");
  std::vector<RgbImage> frames;
  json frame_stats = json::array();
  for (int i = 0; i < o.frames; ++i) {
    morph::WarpStats st;
    frames.push_back(morph::morph_frame(r, ia, ib, double(i) / (o.frames - 1), &st));
    frame_stats.push_back({{"t", double(i) / (o.frames - 1)}, {"folded", st.folded}, {"uncovered_pixels", st.uncovered}});
  }
  const auto t3 = clock::now();
  const int folds = morph::folds_between(r.a.image.mesh.F, r.a.image.mesh.V.leftCols<2>(), morph::inbetween_positions(r, 1.0));
  const morph::ClassicMorph classic = morph::classic_morph(g.a, g.b);
  const RgbImage map_a = morph::draw_image_map(r.a, ia), map_b = morph::draw_image_map(r.b, ib);
  const RgbImage sheet = contact_sheet(frames, 5, 200);
  GifOptions gif;
  gif.delay_cs = o.gif_delay;
  gif.bounce = true;
  const std::vector<std::uint8_t> gif_bytes = encode_gif(frames, gif);
  if (!by_labels) report["landmarks"] = la.points.rows();
  report["graph"] = {{"points", g.a.points.rows()}, {"edges", graph_edges}, {"dropped_crossing_edges", g.dropped_edges},
                     {"regions", r.a.image.regions}, {"nodes", r.a.graph.graph.nodes.size()}};
  report["mesh"] = {{"a_vertices", r.a.image.mesh.num_vertices()}, {"a_faces", r.a.image.mesh.num_faces()},
                    {"b_vertices", r.b.image.mesh.num_vertices()}, {"b_faces", r.b.image.mesh.num_faces()}};
  report["map_a"] = map_checks_to_json(r.a.map.checks);
  report["map_b"] = map_checks_to_json(r.b.map.checks);
  report["h"] = map_checks_to_json(r.h_checks);
  report["composed_folded_triangles"] = r.warped_flips;
  report["inbetween_folds_any_t"] = folds;
  report["classic_piecewise_affine"] = {{"triangles", classic.triangles.rows()}, {"folded_any_t", classic.folded}};
  report["frames"] = frame_stats;
  report["seconds"] = {{"registration", std::chrono::duration<double>(t2 - t1).count()},
                       {"frames", std::chrono::duration<double>(t3 - t2).count()}};
  // Everything is computed: now write.
  std::vector<std::string> outputs;
  const int digits = std::max(3, static_cast<int>(std::to_string(o.frames - 1).size()));
  auto frame_name = [&](int i) {
    std::string n = std::to_string(i);
    return o.out + "/frame_" + std::string(digits - n.size(), '0') + n + ".png";
  };
  for (int i = 0; i < o.frames; ++i) outputs.push_back(frame_name(i));
  for (const char* n : {"/contact_sheet.png", "/morph.gif", "/map_a.png", "/map_b.png", "/report.json",
                        "/landmarks_a.csv", "/landmarks_b.csv", "/report.html"})
    outputs.push_back(o.out + n);
  guard_outputs({o.a, o.b, o.landmarks_a, o.landmarks_b, o.labels_a, o.labels_b}, outputs);
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) throw IoError(o.out + ": cannot create the output folder (" + ec.message() + ")");
  for (int i = 0; i < o.frames; ++i) write_png(frame_name(i), frames[i]);
  write_png(o.out + "/contact_sheet.png", sheet);
  io::write_file_atomic(o.out + "/morph.gif", std::string_view(reinterpret_cast<const char*>(gif_bytes.data()), gif_bytes.size()));
  write_png(o.out + "/map_a.png", map_a);
  write_png(o.out + "/map_b.png", map_b);
  if (o.detect_faces) {
    write_landmarks_csv(o.out + "/landmarks_a.csv", la);
    write_landmarks_csv(o.out + "/landmarks_b.csv", lb);
  }
  report["seconds"]["total"] = std::chrono::duration<double>(clock::now() - t0).count();
  write_json(o.out + "/report.json", report);
  if (o.html)
    write_morph_image_page(o.out + "/report.html", fs::path(o.a).filename().string() + " → " + fs::path(o.b).filename().string(),
                           r, frames, map_a, map_b, morph::region_table(r, label_names ? &*label_names : nullptr), report);
  if (!o.quiet)
    std::cout << "morph-image: "
              << (by_labels ? std::to_string(r.a.image.regions) + " labels, " + std::to_string(g.a.points.rows()) + " graph nodes"
                            : std::to_string(la.points.rows()) + " landmarks")
              << ", " << r.a.image.regions << " regions ("
              << g.dropped_edges << " crossing edges dropped), meshes " << r.a.image.mesh.num_vertices() << " / "
              << r.b.image.mesh.num_vertices() << " vertices; registration " << r.h_checks.flipped << " flips, "
              << folds << " folds over t in [0,1] (piecewise-affine: " << classic.folded << "); " << o.frames
              << " frames in " << o.out << " (" << report["seconds"]["registration"].get<double>() << " s + "
              << report["seconds"]["frames"].get<double>() << " s)\n";
  return 0;
}

#else

int cmd_morph_image(const MorphImageOpts&) {
  throw InvalidInputError("this gcmap was built without image morphing (configure with -DGCMAP_BUILD_MORPH=ON)");
}

#endif

}  // namespace

Command add_morph_image_command(CLI::App& app) {
  auto o = std::make_shared<MorphImageOpts>();
  auto* c = app.add_subcommand("morph-image", "Register two images through a landmark graph on the rectangle and morph them");
  c->add_option("A", o->a, "first image (PNG, JPEG, ...): frame 0")->required();
  c->add_option("B", o->b, "second image: the last frame")->required();
  c->add_option("--landmarks-a", o->landmarks_a, "landmarks of A (CSV x,y per line, or JSON [[x, y], ...])");
  c->add_option("--landmarks-b", o->landmarks_b, "landmarks of B, same count and order");
  c->add_flag("--detect-faces", o->detect_faces, "find the 68 iBUG face landmarks in both with dlib");
  c->add_option("--labels-a", o->labels_a, "label image of A (PNG, one flat colour per label): graph from its boundaries");
  c->add_option("--labels-b", o->labels_b, "label image of B, the same label set and size");
  c->add_option("--edge-points", o->edge_points, "with label images: extra nodes on each boundary edge (default 3)");
  c->add_option("--island-sectors", o->island_sectors,
                "with label images: sectors of the label around an enclosed label (3-64, default 6)");
  c->add_option("--boundary-tolerance", o->boundary_tolerance,
                "with label images: simplification of the pixel boundaries in pixels (Douglas-Peucker; default 1.5)");
  c->add_option("-o,--output", o->out, "output folder")->required();
  c->add_option("--frames", o->frames, "frames including both ends (default 20)");
  c->add_option("--border-points", o->border_points, "extra graph nodes on each image side (default 3)");
  c->add_option("--max-edge", o->max_edge, "longest mesh edge in pixels (default (width + height) / 80)");
  c->add_option("--gif-delay", o->gif_delay, "GIF time per frame in 1/100 s (default 8)");
  c->add_flag("--html", o->html, "also write DIR/report.html: the frames with a slider over t, both maps, the report");
  c->add_flag("-q,--quiet", o->quiet, "no summary line");
  c->footer("Example: gcmap morph-image astronaut.png chelsea.png --landmarks-a astronaut.csv --landmarks-b chelsea.csv -o morph");
  return {c, [o] { return cmd_morph_image(*o); }};
}

}  // namespace gcmap::cli
