// gcmap morph-image: graph-constrained registration and morphing of two images (dissertation §6.4.1, §6.5.1).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <tuple>

#include "common.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/output_set.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/map/planar_map.hpp"

#if GCMAP_WITH_MORPH
#include "gcmap/morph/image_io.hpp"
#include "gcmap/morph/morph_page.hpp"
#include "gcmap/morph/register_image_pair.hpp"
#include "gcmap/render/animation.hpp"
#endif

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

struct MorphImageOpts {
  std::string a, b, landmarks_a, landmarks_b, labels_a, labels_b, out, fit = "pad";
  bool detect_faces = false, quiet = false, html = false;
  int frames = 20, border_points = 3, gif_delay = 8, edge_points = 3, island_sectors = 6;
  int max_mesh_vertices = 250000;
  double max_edge = 0, boundary_tolerance = 1.5;
};

#if GCMAP_WITH_MORPH

void write_landmarks_csv(const std::string& path, const io::ImageLandmarks& l) {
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
    throw InvalidInputError(
        "give one of: --landmarks-a and --landmarks-b, --detect-faces, or --labels-a and --labels-b");
  if (by_landmarks && (o.landmarks_a.empty() || o.landmarks_b.empty()))
    throw InvalidInputError("--landmarks-a and --landmarks-b go together");
  if (by_labels && (o.labels_a.empty() || o.labels_b.empty()))
    throw InvalidInputError("--labels-a and --labels-b go together");
  if (o.frames < 2 || o.frames > 1000) throw InvalidInputError("--frames must be between 2 and 1000");
  if (!(o.max_edge >= 0) || !std::isfinite(o.max_edge))
    throw InvalidInputError("--max-edge must be a finite number of pixels ≥ 0 (0: the default)");
  if (!(o.boundary_tolerance >= 0) || !std::isfinite(o.boundary_tolerance))
    throw InvalidInputError("--boundary-tolerance must be a finite number of pixels ≥ 0");
  if (o.border_points < 0 || o.border_points > 100)
    throw InvalidInputError("--border-points must be between 0 and 100");
  if (o.edge_points < 0 || o.edge_points > 100)
    throw InvalidInputError("--edge-points must be between 0 and 100");
  if (o.island_sectors < 3 || o.island_sectors > 64)
    throw InvalidInputError("--island-sectors must be between 3 and 64");
  if (o.max_mesh_vertices < 1) throw InvalidInputError("--max-mesh-vertices must be ≥ 1");
  // Every output, checked before any work (a folder, FIFO or device, or one of the inputs, is refused).
  const int digits = std::max(3, static_cast<int>(std::to_string(o.frames - 1).size()));
  auto frame_name = [&](int i) {
    std::string n = std::to_string(i);
    return o.out + "/frame_" + std::string(digits - n.size(), '0') + n + ".png";
  };
  std::vector<std::string> outputs;
  for (int i = 0; i < o.frames; ++i) outputs.push_back(frame_name(i));
  for (const char* n : {"/contact_sheet.png", "/morph.gif", "/map_a.png", "/map_b.png", "/report.json"})
    outputs.push_back(o.out + n);
  if (o.detect_faces)
    for (const char* n : {"/landmarks_a.csv", "/landmarks_b.csv"}) outputs.push_back(o.out + n);
  if (o.html) outputs.push_back(o.out + "/report.html");
  io::OutputSet set;
  set.protect_inputs({o.a, o.b, o.landmarks_a, o.landmarks_b, o.labels_a, o.labels_b});
  std::map<std::string, std::string> at;
  for (const auto& p : outputs) at[p] = set.file(p);
  set.sweep(o.out, "frame_", ".png");
  morph::ImagePairFeatures features;
  features.name_a = o.a, features.name_b = o.b;
  if (by_landmarks) {  // the files before the images: the cheaper checks first
    features.kind = morph::ImagePairFeatures::Kind::Landmarks;
    features.landmarks_a = io::read_image_landmarks(o.landmarks_a);
    features.landmarks_b = io::read_image_landmarks(o.landmarks_b);
    features.landmarks_name_a = o.landmarks_a, features.landmarks_name_b = o.landmarks_b;
  } else if (by_labels) {  // the label images first, and their pair checks (size, label set) inside
                           // label_graph_pair
    features.kind = morph::ImagePairFeatures::Kind::Labels;
    features.labels_a = morph::read_label_image(o.labels_a);
    features.labels_b = morph::read_label_image(o.labels_b);
    features.labels_name_a = o.labels_a, features.labels_name_b = o.labels_b;
  } else {
    features.kind = morph::ImagePairFeatures::Kind::DetectFaces;
  }
  const RgbImage ia = morph::read_image(o.a), ib = morph::read_image(o.b);
  morph::ImagePairOptions po;
  po.border_points = o.border_points, po.max_edge = o.max_edge, po.edge_points = o.edge_points;
  po.island_sectors = o.island_sectors, po.boundary_tolerance = o.boundary_tolerance;
  po.fit = o.fit == "crop"      ? morph::AspectFit::Crop
           : o.fit == "stretch" ? morph::AspectFit::Stretch
                                : morph::AspectFit::Pad;
  po.max_mesh_vertices = o.max_mesh_vertices;
  const morph::ImagePairRegistration pair = morph::register_image_pair(ia, ib, std::move(features), po);
  const morph::ImageRegistration& r = pair.registration;
  const morph::FeatureGraphPair& g = pair.graphs;
  const io::ImageLandmarks &la = pair.landmarks_a, &lb = pair.landmarks_b;
  const std::optional<LabelTable>& label_names = pair.label_names;
  json report = pair.report;
  report["a"]["file"] = o.a, report["b"]["file"] = o.b;
  std::vector<RgbImage> frames;
  json frame_stats = json::array();
  const auto t_frames = clock::now();
  for (int i = 0; i < o.frames; ++i)
    frames.push_back(
        morph::image_pair_frame(pair, ia, ib, double(i) / (o.frames - 1), &frame_stats.emplace_back()));
  const auto t3 = clock::now();
  const int folds = pair.folds;
  const morph::ClassicMorph& classic = pair.classic;
  const RgbImage map_a = morph::draw_image_map(r.a, ia),
                 map_b = morph::draw_image_map(r.b, pair.b_image.empty() ? ib : pair.b_image);
  const RgbImage sheet = contact_sheet(frames, 5, 200);
  GifOptions gif;
  gif.delay_cs = o.gif_delay;
  gif.bounce = true;
  const std::vector<std::uint8_t> gif_bytes = encode_gif(frames, gif);
  report["frames"] = frame_stats;
  report["seconds"]["frames"] = std::chrono::duration<double>(t3 - t_frames).count();
  // Everything is computed: now write, through one OutputSet: every frame and file appears at the end,
  // together; a failed or stopped run leaves nothing, and frames of an older or concurrent run into the same
  // folder go.
  report["seconds"]["total"] = std::chrono::duration<double>(clock::now() - t0).count();
  for (int i = 0; i < o.frames; ++i) write_png(at[frame_name(i)], frames[i]);
  write_png(at[o.out + "/contact_sheet.png"], sheet);
  io::write_file_atomic(at[o.out + "/morph.gif"],
                        std::string_view(reinterpret_cast<const char*>(gif_bytes.data()), gif_bytes.size()));
  write_png(at[o.out + "/map_a.png"], map_a);
  write_png(at[o.out + "/map_b.png"], map_b);
  if (o.detect_faces) {
    write_landmarks_csv(at[o.out + "/landmarks_a.csv"], la);
    write_landmarks_csv(at[o.out + "/landmarks_b.csv"], lb);
  }
  write_json(at[o.out + "/report.json"], report);
  if (o.html)
    write_morph_image_page(at[o.out + "/report.html"],
                           fs::path(o.a).filename().string() + " → " + fs::path(o.b).filename().string(), r,
                           frames, map_a, map_b,
                           morph::region_table(r, label_names ? &*label_names : nullptr), report);
  set.commit();
  if (!o.quiet)
    std::cout << "morph-image: "
              << (by_labels ? std::to_string(r.a.image.regions) + " labels, " +
                                  std::to_string(g.a.points.rows()) + " graph nodes"
                            : std::to_string(la.points.rows()) + " landmarks")
              << ", " << r.a.image.regions << " regions (" << g.dropped_edges
              << " crossing edges dropped), meshes " << r.a.image.mesh.num_vertices() << " / "
              << r.b.image.mesh.num_vertices() << " vertices; registration " << r.h_checks.flipped
              << " flips, " << folds << " folds over t in [0,1] (piecewise-affine: " << classic.folded
              << "); " << o.frames << " frames in " << o.out << " ("
              << report["seconds"]["registration"].get<double>() << " s + "
              << report["seconds"]["frames"].get<double>() << " s)\n";
  return 0;
}

#else

int cmd_morph_image(const MorphImageOpts&) {
  throw InvalidInputError(
      "this gcmap was built without image morphing (configure with -DGCMAP_BUILD_MORPH=ON)");
}

#endif

}  // namespace

Command add_morph_image_command(CLI::App& app) {
  auto o = std::make_shared<MorphImageOpts>();
  auto* c = app.add_subcommand(
      "morph-image", "Register two images through a landmark graph on the rectangle and morph them");
  c->add_option("A", o->a, "first image (PNG, JPEG, ...): frame 0")->required();
  c->add_option("B", o->b, "second image: the last frame")->required();
  c->add_option("--landmarks-a", o->landmarks_a, "landmarks of A (CSV x,y per line, or JSON [[x, y], ...])");
  c->add_option("--landmarks-b", o->landmarks_b, "landmarks of B, same count and order");
  c->add_flag("--detect-faces", o->detect_faces, "find the 68 iBUG face landmarks in both with dlib");
  c->add_option("--labels-a", o->labels_a,
                "label image of A (PNG, one flat colour per label): graph from its boundaries");
  c->add_option("--labels-b", o->labels_b, "label image of B, the same label set and size");
  c->add_option("--edge-points", o->edge_points,
                "with label images: extra nodes on each boundary edge (default 3)");
  c->add_option("--island-sectors", o->island_sectors,
                "with label images: sectors of the label around an enclosed label (3-64, default 6)");
  c->add_option(
      "--boundary-tolerance", o->boundary_tolerance,
      "with label images: simplification of the pixel boundaries in pixels (Douglas-Peucker; default 1.5)");
  c->add_option("-o,--output", o->out, "output folder")->required();
  c->add_option("--frames", o->frames, "frames including both ends (default 20)");
  c->add_option(
       "--fit", o->fit,
       "images of different aspect ratios: pad B with black bars to A's (default), crop it, or stretch it")
      ->check(CLI::IsMember({"pad", "crop", "stretch"}));
  c->add_option("--border-points", o->border_points, "extra graph nodes on each image side (default 3)");
  c->add_option("--max-edge", o->max_edge, "longest mesh edge in pixels (default (width + height) / 80)");
  c->add_option("--gif-delay", o->gif_delay, "GIF time per frame in 1/100 s (1-65535, default 8)")
      ->check(CLI::Range(1, 65535));
  c->add_option(
      "--max-mesh-vertices", o->max_mesh_vertices,
      "largest image mesh, estimated from the image size and --max-edge before meshing (default 250000)");
  c->add_flag("--html", o->html,
              "also write DIR/report.html: the frames with a slider over t, both maps, the report");
  c->add_flag("-q,--quiet", o->quiet, "no summary line");
  c->footer(
      "Example: gcmap morph-image astronaut.png chelsea.png --landmarks-a astronaut.csv --landmarks-b "
      "chelsea.csv -o morph");
  return {c, [o] { return cmd_morph_image(*o); }};
}

}  // namespace gcmap::cli
