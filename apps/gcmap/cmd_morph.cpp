// gcmap morph: graph-constrained registration and morphing of two disk-like surfaces with landmarks (faces;
// dissertation §6.4.2, §6.5.2, Algorithm 5).
#include <Eigen/Eigenvalues>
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
#include "gcmap/map/map_surface.hpp"
#include "gcmap/render/render_map.hpp"

#if GCMAP_WITH_MORPH
#include "gcmap/morph/arap_interpolation.hpp"
#include "gcmap/morph/image_io.hpp"
#include "gcmap/morph/morph_surfaces.hpp"
#include "gcmap/morph/register_face_pair.hpp"
#include "gcmap/morph/self_intersections.hpp"
#include "gcmap/prepare/face_labels.hpp"
#include "gcmap/render/animation.hpp"
#include "gcmap/render/html_page.hpp"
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

// The texture of a surface with texture coordinates: the given file, else the OBJ's material (map_Kd), else
// an image with the surface's name. Empty when none is found.
std::string find_texture(const std::string& surface, const std::string& given) {
  if (!given.empty()) return given;
  const std::string stem = strip_ext(surface);
  std::error_code ec;
  for (const std::string& mtl : {surface + ".mtl", stem + ".mtl"}) {
    if (!fs::is_regular_file(mtl, ec)) continue;
    const std::string text = io::read_file_bytes(mtl);
    const size_t k = text.find("map_Kd");
    if (k == std::string::npos) continue;
    size_t b = text.find_first_not_of(" \t", k + 6), e = text.find_first_of("\r\n", b);
    const std::string name = text.substr(b, e == std::string::npos ? std::string::npos : e - b);
    const fs::path p = fs::path(surface).parent_path() / name;
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  for (const char* ext : {".jpg", ".png", ".jpeg"})
    if (fs::is_regular_file(stem + ext, ec)) return stem + ext;
  return "";
}

// Per-vertex colours of an input surface: its own colours, else its texture, else light grey. `how` says
// which.
Eigen::MatrixXd input_colors(const io::SurfaceFile& s, const std::string& surface,
                             const std::string& texture_opt, std::string& how) {
  const int n = s.mesh.num_vertices();
  if (s.colors.rows() == n && n > 0) {
    how = "vertex colours";
    return s.colors.leftCols<3>().cast<double>();
  }
  if (s.uv.rows() == n && n > 0) {
    const std::string tex = find_texture(surface, texture_opt);
    if (!tex.empty()) {
      const RgbImage img = morph::read_image(tex);
      how = "texture " + tex;
      return morph::texture_colors(s.uv, img.pixels.data(), img.width, img.height);
    }
  }
  if (!texture_opt.empty())
    throw InvalidInputError(surface + ": a texture was given but the surface has no texture coordinates");
  how = "none (grey)";
  return Eigen::MatrixXd::Constant(n, 3, 200.0);
}

int cmd_morph(const MorphOpts& o) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  if (o.frames < 2 || o.frames > 1000) throw InvalidInputError("--frames must be between 2 and 1000");
  if (o.size < 64 || o.size > 4000) throw InvalidInputError("--size must be between 64 and 4000");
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
  json report;
  std::string how_src, how_tgt;
  const Eigen::MatrixXd col_src = input_colors(src, o.src, o.texture_src, how_src);
  const Eigen::MatrixXd col_tgt = input_colors(tgt, o.tgt, o.texture_tgt, how_tgt);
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
  const morph::SurfaceGraphDesign& design = pair.design;
  const int L = pair.landmarks;
  const Registration& r = fr.registration;
  // Frames on the source's connectivity, fill faces left out; colours blended.
  const auto t3 = clock::now();
  const UnfilledMesh& u = pair.output_mesh;
  const Eigen::MatrixXd c0 = morph::prepared_colors(r.source.surface, col_src);
  Eigen::MatrixXd col_region(pair.region.vertex_of.size(), col_tgt.cols());  // the registered part's colours
  for (size_t v = 0; v < pair.region.vertex_of.size(); ++v)
    col_region.row(v) = col_tgt.row(pair.region.vertex_of[v]);
  const Eigen::MatrixXd c1 =
      r.correspondence.transfer_values(morph::prepared_colors(r.target.surface, col_region));
  const int nu = u.mesh.num_vertices();
  // Seen from the front: against the normal of the landmarks' best plane, turned to agree with the surface
  // normals.
  const Eigen::Vector3d mean_normal = vertex_normals(u.mesh).colwise().sum().transpose();
  const Eigen::MatrixX3d centred = ls.points.rowwise() - ls.points.colwise().mean();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(centred.transpose() * centred);
  Eigen::Vector3d plane_normal = pca.eigenvectors().col(0);
  if (plane_normal.dot(mean_normal) < 0) plane_normal = -plane_normal;
  Eigen::Vector3d view = -plane_normal.normalized();
  Eigen::Vector3d up(0, 1, 0);
  if (L == 68) up = (ls.points.row(27) - ls.points.row(8)).transpose();
  up = (up - up.dot(view) * view).normalized();
  std::vector<RgbImage> pictures;
  std::vector<io::SurfaceFile> frame_files;
  json frame_info = json::array();
  std::optional<morph::ArapInterpolator> arap;
  if (o.interpolation == "arap") arap.emplace(r.source.surface.mesh.V, r.deformed, r.source.surface.mesh.F);
  for (int i = 0; i < o.frames; ++i) {
    const double t = static_cast<double>(i) / (o.frames - 1);
    const Eigen::MatrixX3d P = arap ? arap->positions(t) : morph::morph_positions(r, t);
    io::SurfaceFile f;
    f.mesh.F = u.mesh.F;
    f.mesh.V.resize(nu, 3);
    for (int v = 0; v < nu; ++v) f.mesh.V.row(v) = P.row(u.vertex_of[v]);
    Eigen::MatrixXd c(nu, 3);
    for (int v = 0; v < nu; ++v) c.row(v) = (1 - t) * c0.row(u.vertex_of[v]) + t * c1.row(u.vertex_of[v]);
    f.colors.resize(nu, 4);
    for (int v = 0; v < nu; ++v) {
      for (int k = 0; k < 3; ++k)
        f.colors(v, k) = static_cast<std::uint8_t>(std::lround(std::clamp(c(v, k), 0.0, 255.0)));
      f.colors(v, 3) = 255;
    }
    pictures.push_back(morph::render_colored(f.mesh, c, view, up, o.size * 9 / 10, o.size));
    frame_info.push_back(
        {{"t", t},
         {"file", "frames/" + fs::path(frame_name(i)).filename().string()},
         {"self_intersections", morph::count_self_intersections(f.mesh.V, f.mesh.F).crossings}});
    frame_files.push_back(std::move(f));
  }
  const auto t4 = clock::now();
  // Planar maps of both surfaces with their straight-line graphs.
  const auto panel = [](const SurfaceMap& m, const Eigen::MatrixX2d& uv, const std::string& title) {
    return MapPanel{&m.surface.mesh, &uv, &m.surface.face_labels, &m.surface.table, &m.graph.graph, title};
  };
  FigureOptions fig;
  fig.panel_size = 480;
  const SurfaceMap& sm = fr.source_map;
  const std::string png_src = render_map_figure_png(
      {panel(sm, sm.map.uv,
             "source " + fs::path(o.src).filename().string() + ": " + map_method_name(sm.map.method)),
       panel(r.source, r.h, "source in the target's domain (h)")},
      fig);
  const std::string png_tgt = render_map_figure_png(
      {panel(r.target, r.target.map.uv,
             "target " + fs::path(o.tgt).filename().string() + ": " + map_method_name(r.target.map.method))},
      fig);
  const Correspondence& corr = pair.correspondence;
  report = pair.report;
  report["source"]["file"] = o.src, report["target"]["file"] = o.tgt;
  report["source"]["color_source"] = how_src, report["target"]["color_source"] = how_tgt;
  report["landmarks"]["source_file"] = o.landmarks_src, report["landmarks"]["target_file"] = o.landmarks_tgt;
  report["landmarks"]["source_reordered_to_ibug68"] = ls.reordered;
  report["landmarks"]["target_reordered_to_ibug68"] = lt.reordered;
  report["frames"] = frame_info;
  report["interpolation"] = {{"method", o.interpolation}};
  if (arap) {
    const morph::ArapInterpolationStats& st = arap->stats();
    report["interpolation"].update({{"degenerate_faces", st.degenerate_faces},
                                    {"unwrapped_faces", st.unwrapped_faces},
                                    {"linear_faces", st.linear_faces},
                                    {"global_angle_deg", st.global_angle * 180 / M_PI},
                                    {"max_relative_angle_deg", st.max_relative_angle * 180 / M_PI}});
  }
  report["seconds"]["frames_and_pictures"] = std::chrono::duration<double>(t4 - t3).count();
  // Write.
  for (int i = 0; i < o.frames; ++i) {
    fs::create_directories(fs::path(at[frame_name(i)]).parent_path());
    io::write_surface(at[frame_name(i)], frame_files[i]);
  }
  io::write_surface(at[o.out + "/deformed.ply"], frame_files.back());
  io::write_correspondence(at[o.out + "/correspondence.gcmcorr"], corr);
  write_png(at[o.out + "/contact_sheet.png"], contact_sheet(pictures, 5, 180));
  GifOptions gif;
  gif.delay_cs = o.gif_delay;
  gif.bounce = true;
  const std::vector<std::uint8_t> gif_bytes = encode_gif(pictures, gif);
  io::write_file_atomic(at[o.out + "/morph.gif"],
                        std::string_view(reinterpret_cast<const char*>(gif_bytes.data()), gif_bytes.size()));
  io::write_file_atomic(at[o.out + "/map_source.png"], png_src);
  io::write_file_atomic(at[o.out + "/map_target.png"], png_tgt);
  report["seconds"]["total"] = std::chrono::duration<double>(clock::now() - t0).count();
  write_json(at[o.out + "/report.json"], report);
  if (o.html) {
    // One page: the first and last frame in 3D with the graph's regions, the rendered frames with a slider
    // over t, both planar maps with region names on hover, and the report.
    const Labels regions_all{vertex_labels_from_faces(r.source.surface.mesh, r.source.surface.face_labels),
                             r.source.surface.table};
    Labels regions{Eigen::VectorXi(nu), r.source.surface.table};
    for (int v = 0; v < nu; ++v) regions.ids[v] = regions_all.ids[u.vertex_of[v]];
    HtmlPage page;
    page.title =
        "gcmap morph: " + fs::path(o.src).filename().string() + " → " + fs::path(o.tgt).filename().string();
    page.notes.push_back(std::to_string(L) + " landmarks, graph " + design.name + " of " +
                         std::to_string(fr.graphs.region_names.size()) + " regions on both surfaces; h has " +
                         std::to_string(r.h_checks.flipped) +
                         " flipped faces. Frame 0 is the source, the last frame lies on the target.");
    page.surfaces.push_back({"source (t = 0)", &frame_files.front().mesh, {{"graph regions", &regions}}, {}});
    page.surfaces.push_back(
        {"morphed (t = 1, on the target)", &frame_files.back().mesh, {{"graph regions", &regions}}, {}});
    HtmlFrames hf;
    hf.title = "frames over t";
    for (int i = 0; i < o.frames; ++i) {
      const std::vector<std::uint8_t> png = encode_png(pictures[i]);
      hf.images.emplace_back(png.begin(), png.end());
      char cap[32];
      std::snprintf(cap, sizeof cap, "t = %.3f", static_cast<double>(i) / (o.frames - 1));
      hf.captions.push_back(cap);
    }
    page.frames.push_back(std::move(hf));
    page.maps.push_back({"source map (" + std::string(map_method_name(sm.map.method)) + ")", &sm.map.uv,
                         &sm.graph.graph, &sm.surface.table});
    page.maps.push_back({"target map", &r.target.map.uv, &r.target.graph.graph, &r.target.surface.table});
    page.tables.push_back({"report", report});
    write_html_page(at[o.out + "/report.html"], page);
  }
  set.commit();
  if (!o.quiet)
    std::cout << "morph: " << L << " landmarks, graph " << fr.graphs.edges.size() << " edges / "
              << fr.graphs.region_names.size()
              << " regions (3-connected: " << (fr.graphs.three_connected ? "yes" : "no")
              << ", isomorphic: " << (fr.graphs.comparison.consistent() ? "yes" : "no") << "), h "
              << r.h_checks.flipped << " flips; " << o.frames << " frames of " << nu << " vertices in "
              << o.out << " (registration " << fr.seconds_register << " s, graph " << fr.seconds_graph
              << " s)"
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
