// gcmap morph: graph-constrained registration and morphing of two disk-like surfaces with landmarks (faces;
// dissertation §6.4.2, §6.5.2, Algorithm 5).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "common.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/correspondence.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/io/landmarks.hpp"
#include "gcmap/io/output_set.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/io/write_file.hpp"

#if GCMAP_WITH_MORPH
#include "gcmap/morph/face_morph_output.hpp"
#include "gcmap/morph/morph_surfaces.hpp"
#include "gcmap/morph/register_face_pair.hpp"
#include "gcmap/render/animation.hpp"
#endif

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

struct MorphOpts {
  std::string src, tgt, landmarks_src, landmarks_tgt, graph, out, texture_src, texture_tgt,
      method = "intrinsic";
  std::string interpolation = "linear";
  std::string target_region = "auto";
  double target_margin = 0.1;
  int frames = 20, gif_delay = 8, size = 400;
  double max_distance = 0;
  int max_handles = 16;  // morph::HandleOptions' defaults
  double max_handle_cycle = 0.15;
  bool no_align = false, quiet = false, html = false;
};

#if GCMAP_WITH_MORPH

int cmd_morph(const MorphOpts& o) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  morph::FaceFrameOptions frame_options;
  frame_options.frames = o.frames, frame_options.interpolation = o.interpolation,
  frame_options.picture_height = o.size;
  frame_options.validate();
  morph::FacePairOptions fo;
  fo.graph = o.graph;
  fo.method = parse_registration_method(o.method);
  fo.max_distance = o.max_distance;
  fo.align = !o.no_align;
  fo.target_region.margin = o.target_margin;
  if (o.target_region == "auto")
    fo.target_region.mode = morph::TargetRegionOptions::Mode::Automatic;
  else if (o.target_region == "none")
    fo.target_region.mode = morph::TargetRegionOptions::Mode::None;
  else if (o.target_region == "always")
    fo.target_region.mode = morph::TargetRegionOptions::Mode::Always;
  else
    fo.target_region.mode = morph::TargetRegionOptions::Mode::Given;
  fo.handles.max_handles = o.max_handles;
  fo.handles.max_cycle_fraction = o.max_handle_cycle;
  fo.handles.validate();
  if (!(o.max_distance >= 0) || !std::isfinite(o.max_distance))
    throw InvalidInputError("--max-distance must be a finite number ≥ 0");
  // The cheap checks first: the landmark files (counts and the graph are checked by register_face_pair).
  const io::Landmarks3d ls = io::read_landmarks_3d(o.landmarks_src),
                        lt = io::read_landmarks_3d(o.landmarks_tgt);
  // Every output, checked before any work; written at the end, together.
  const int digits = std::max(3, static_cast<int>(std::to_string(o.frames - 1).size()));
  auto frame_name = [&](int i) {
    std::string n = std::to_string(i);
    return o.out + "/frames/frame_" + std::string(digits - n.size(), '0') + n + ".ply";
  };
  std::vector<std::string> outputs;
  for (int i = 0; i < o.frames; ++i) outputs.push_back(frame_name(i));
  for (const char* n : {"/report.json", "/correspondence.gcmcorr", "/deformed.ply", "/contact_sheet.png",
                        "/morph.gif", "/map_source.png", "/map_target.png"})
    outputs.push_back(o.out + n);
  if (o.html) outputs.push_back(o.out + "/report.html");
  const std::string region_file =
      fo.target_region.mode == morph::TargetRegionOptions::Mode::Given ? o.target_region : "";
  guard_outputs(
      {o.src, o.tgt, o.landmarks_src, o.landmarks_tgt, o.graph, o.texture_src, o.texture_tgt, region_file},
      outputs);
  io::OutputSet set;
  set.protect_inputs(
      {o.src, o.tgt, o.landmarks_src, o.landmarks_tgt, o.graph, o.texture_src, o.texture_tgt, region_file});
  std::map<std::string, std::string> at;
  for (const auto& p : outputs) at[p] = set.file(p);
  set.sweep(o.out + "/frames", "frame_",
            ".ply");  // frames of an older or concurrent run never stay among these

  const io::SurfaceFile src = io::read_surface(o.src), tgt = io::read_surface(o.tgt);
  if (!region_file.empty()) {  // per target vertex, non-zero: the region the source maps onto
    const Eigen::VectorXd mask = io::read_values(region_file, tgt.mesh.num_vertices());
    fo.target_region.mask.resize(mask.size());
    for (Eigen::Index v = 0; v < mask.size(); ++v) fo.target_region.mask[v] = mask[v] != 0;
    fo.target_region.mask_name = region_file;
  }
  std::string how_src, how_tgt;
  const Eigen::MatrixXd col_src = morph::surface_colors(src, o.src, o.texture_src, how_src);
  const Eigen::MatrixXd col_tgt = morph::surface_colors(tgt, o.tgt, o.texture_tgt, how_tgt);
  const auto side = [](const io::SurfaceFile& s, const io::Landmarks3d& l, const std::string& file,
                       const std::string& lfile) {
    morph::FaceInput in;
    in.mesh = s.mesh, in.landmarks = l.points, in.name = file, in.landmarks_name = lfile;
    for (int i = 0; i < l.points.rows(); ++i) in.landmark_labels.push_back(io::landmark_label(l, i, lfile));
    return in;
  };
  const morph::FacePairRegistration pair = morph::register_face_pair(
      side(src, ls, o.src, o.landmarks_src), side(tgt, lt, o.tgt, o.landmarks_tgt), fo);
  const morph::FaceRegistration& fr = pair.faces;
  const morph::FaceFrames frames = morph::face_morph_frames(pair, col_src, col_tgt, ls.points, frame_options);
  const std::string name_s = fs::path(o.src).filename().string(),
                    name_t = fs::path(o.tgt).filename().string();
  const auto [png_src, png_tgt] = morph::face_map_figures_png(pair, name_s, name_t);
  const Correspondence& corr = pair.correspondence;
  json report = pair.report;
  report["source"]["file"] = o.src, report["target"]["file"] = o.tgt;
  report["source"]["color_source"] = how_src, report["target"]["color_source"] = how_tgt;
  report["landmarks"]["source_file"] = o.landmarks_src, report["landmarks"]["target_file"] = o.landmarks_tgt;
  report["landmarks"]["source_reordered_to_ibug68"] = ls.reordered;
  report["landmarks"]["target_reordered_to_ibug68"] = lt.reordered;
  report["frames"] = frames.frames;
  for (int i = 0; i < o.frames; ++i)
    report["frames"][i]["file"] = "frames/" + fs::path(frame_name(i)).filename().string();
  report["interpolation"] = frames.interpolation;
  report["seconds"]["frames_and_pictures"] = frames.seconds;
  // Write.
  for (int i = 0; i < o.frames; ++i) {
    fs::create_directories(fs::path(at[frame_name(i)]).parent_path());
    io::write_surface(at[frame_name(i)], frames.surfaces[i]);
  }
  io::write_surface(at[o.out + "/deformed.ply"], frames.surfaces.back());
  io::write_correspondence(at[o.out + "/correspondence.gcmcorr"], corr);
  write_png(at[o.out + "/contact_sheet.png"], contact_sheet(frames.pictures, 5, 180));
  GifOptions gif;
  gif.delay_cs = o.gif_delay;
  gif.bounce = true;
  const std::vector<std::uint8_t> gif_bytes = encode_gif(frames.pictures, gif);
  io::write_file_atomic(at[o.out + "/morph.gif"],
                        std::string_view(reinterpret_cast<const char*>(gif_bytes.data()), gif_bytes.size()));
  io::write_file_atomic(at[o.out + "/map_source.png"], png_src);
  io::write_file_atomic(at[o.out + "/map_target.png"], png_tgt);
  report["seconds"]["total"] = std::chrono::duration<double>(clock::now() - t0).count();
  write_json(at[o.out + "/report.json"], report);
  if (o.html)
    morph::write_face_morph_page(at[o.out + "/report.html"], "gcmap morph: " + name_s + " → " + name_t, pair,
                                 frames, report);
  set.commit();
  for (const auto& u : report["landmarks"]["unpinned"])
    std::cerr << "gcmap: warning: " << u["name"].get<std::string>()
              << " could not be drawn in both disk maps with 3 edges and was left out of the graph; the "
                 "registration carries it "
              << u["distance"].get<double>() << " (source units) from its partner\n";
  if (!o.quiet)
    std::cout << "morph: " << pair.landmarks << " landmarks, graph " << fr.graphs.edges.size() << " edges / "
              << fr.graphs.region_names.size()
              << " regions (3-connected: " << (fr.graphs.three_connected ? "yes" : "no")
              << ", isomorphic: " << (fr.graphs.comparison.consistent() ? "yes" : "no") << "), h "
              << fr.registration.h_checks.flipped << " flips; " << o.frames << " frames of "
              << pair.output_mesh.mesh.num_vertices() << " vertices in " << o.out << " (registration "
              << fr.seconds_register << " s, graph " << fr.seconds_graph << " s)"
              << (pair.region.restricted
                      ? "; target region " + pair.region.mode + ": " +
                            std::to_string(pair.region.mesh.num_vertices()) + " of " +
                            std::to_string(pair.target_aligned.num_vertices()) + " vertices"
                      : std::string())
              << "\n";
  return 0;
}

#else

int cmd_morph(const MorphOpts&) {
  throw InvalidInputError("this gcmap was built without morphing (configure with -DGCMAP_BUILD_MORPH=ON)");
}

#endif

}  // namespace

Command add_morph_command(CLI::App& app) {
  auto o = std::make_shared<MorphOpts>();
  auto* c = app.add_subcommand(
      "morph", "Register two disk-like surfaces (faces) through a landmark graph and morph them");
  c->add_option("SRC", o->src, "source surface (OBJ with texture, PLY with colours, ...): frame 0")
      ->required();
  c->add_option("TGT", o->tgt, "target surface: the last frame")->required();
  c->add_option("--landmarks-src", o->landmarks_src,
                "source landmarks (.ljson, .csv x,y,z per row, MeshLab .pp)")
      ->required();
  c->add_option("--landmarks-tgt", o->landmarks_tgt, "target landmarks, same count and order")->required();
  c->add_option("--graph", o->graph,
                "feature graph: a JSON file, 'ibug68' (default for 68 landmarks) or 'auto'");
  c->add_option("-o,--output", o->out, "output folder")->required();
  c->add_option("--frames", o->frames, "frames including both ends (default 20)");
  c->add_option("--method", o->method, "registration: intrinsic (default), uniform or disk");
  c->add_option(
       "--interpolation", o->interpolation,
       "frames: linear (default) or arap (as-rigid-as-possible: rotations and stretches interpolated; "
       "see docs/morph.md for when it helps)")
      ->check(CLI::IsMember({"linear", "arap"}));
  c->add_option("--texture-src", o->texture_src,
                "texture image of SRC (default: its .mtl map_Kd or SRC.jpg/.png)");
  c->add_option("--texture-tgt", o->texture_tgt, "texture image of TGT");
  c->add_option(
      "--target-region", o->target_region,
      "where on TGT the source maps: auto (default: the part the landmarks span when TGT's boundary lies "
      "much farther from its landmarks than SRC's, e.g. a face onto a head), always, none, or a per-vertex "
      "value file of TGT (non-zero: inside)");
  c->add_option(
      "--target-margin", o->target_margin,
      "reach of the target region beyond the source's, as a fraction of the landmark spread (default 0.1)");
  c->add_option("--max-distance", o->max_distance,
                "largest landmark distance from its surface (default 5% of its size)");
  c->add_option("--max-handles", o->max_handles,
                "topological noise: cut at most this many handles of a scan open (default 16, 0: none)");
  c->add_option("--max-handle-cycle", o->max_handle_cycle,
                "longest cycle a handle is cut along, as a fraction of the scan's bounding-box diagonal "
                "(default 0.15)");
  c->add_option("--size", o->size, "picture height in pixels (default 400)");
  c->add_option("--gif-delay", o->gif_delay, "GIF time per frame in 1/100 s (1-65535, default 8)")
      ->check(CLI::Range(1, 65535));
  c->add_flag("--no-align", o->no_align,
              "keep the target in its own frame (default: moved onto the source by the "
              "landmark similarity)");
  c->add_flag("-q,--quiet", o->quiet, "no summary line");
  c->add_flag("--html", o->html,
              "also write DIR/report.html: both surfaces in 3D, the frames with a slider over t, both maps");
  c->footer(
      "Example: gcmap morph james.obj template.ply --landmarks-src james.ljson --landmarks-tgt "
      "template.ljson -o morph");
  return {c, [o] { return cmd_morph(*o); }};
}

}  // namespace gcmap::cli
