#include "gcmap/morph/face_morph_output.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "gcmap/errors.hpp"
#include "gcmap/io/file_names.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/map/map_surface.hpp"
#include "gcmap/morph/arap_interpolation.hpp"
#include "gcmap/morph/image_io.hpp"
#include "gcmap/morph/morph_surfaces.hpp"
#include "gcmap/morph/self_intersections.hpp"
#include "gcmap/prepare/face_labels.hpp"
#include "gcmap/render/animation.hpp"
#include "gcmap/render/html_page.hpp"
#include "gcmap/render/render_map.hpp"

namespace fs = std::filesystem;

namespace gcmap::morph {
namespace {

// The texture of a surface with texture coordinates: the given file, else the OBJ's material (map_Kd), else
// an image with the surface's name. Empty when none is found.
std::string find_texture(const std::string& surface, const std::string& given) {
  if (!given.empty()) return given;
  const std::string stem = io::strip_surface_extension(surface);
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

// Seen from the front: against the normal of the landmarks' best plane, turned to agree with the surface
// normals; the nose bridge up for iBUG-68 landmarks.
void front_view(const Mesh& mesh, const Eigen::MatrixX3d& landmarks, Eigen::Vector3d& view,
                Eigen::Vector3d& up) {
  const Eigen::Vector3d mean_normal = vertex_normals(mesh).colwise().sum().transpose();
  const Eigen::MatrixX3d centred = landmarks.rowwise() - landmarks.colwise().mean();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(centred.transpose() * centred);
  Eigen::Vector3d plane_normal = pca.eigenvectors().col(0);
  if (plane_normal.dot(mean_normal) < 0) plane_normal = -plane_normal;
  view = -plane_normal.normalized();
  up = Eigen::Vector3d(0, 1, 0);
  if (landmarks.rows() == 68) up = (landmarks.row(27) - landmarks.row(8)).transpose();
  up = (up - up.dot(view) * view).normalized();
}

}  // namespace

Eigen::MatrixXd surface_colors(const io::SurfaceFile& s, const std::string& path, const std::string& texture,
                               std::string& how) {
  const int n = s.mesh.num_vertices();
  if (s.colors.rows() == n && n > 0) {
    how = "vertex colours";
    return s.colors.leftCols<3>().cast<double>();
  }
  if (s.uv.rows() == n && n > 0) {
    const std::string tex = find_texture(path, texture);
    if (!tex.empty()) {
      const RgbImage img = read_image(tex);
      how = "texture " + tex;
      return texture_colors(s.uv, img.pixels.data(), img.width, img.height);
    }
  }
  if (!texture.empty())
    throw InvalidInputError(path + ": a texture was given but the surface has no texture coordinates");
  how = "none (grey)";
  return Eigen::MatrixXd::Constant(n, 3, 200.0);
}

void FaceFrameOptions::validate() const {
  if (frames < 2 || frames > 1000) throw InvalidInputError("frames (--frames): must be between 2 and 1000");
  if (picture_height < 64 || picture_height > 4000)
    throw InvalidInputError("picture height (--size): must be between 64 and 4000");
  if (interpolation != "linear" && interpolation != "arap")
    throw InvalidInputError("interpolation (--interpolation): linear or arap, not '" + interpolation + "'");
}

std::vector<Eigen::MatrixX3d> face_frame_positions(const FacePairRegistration& pair, int frames,
                                                   const std::string& interpolation, nlohmann::json* report) {
  FaceFrameOptions o;
  o.frames = frames, o.interpolation = interpolation;
  o.validate();
  const Registration& r = pair.faces.registration;
  const UnfilledMesh& u = pair.output_mesh;
  const int nu = u.mesh.num_vertices();
  std::optional<ArapInterpolator> arap;
  if (interpolation == "arap") arap.emplace(r.source.surface.mesh.V, r.deformed, r.source.surface.mesh.F);
  std::vector<Eigen::MatrixX3d> out;
  for (int i = 0; i < frames; ++i) {
    const double t = static_cast<double>(i) / (frames - 1);
    const Eigen::MatrixX3d P = arap ? arap->positions(t) : morph_positions(r, t);
    Eigen::MatrixX3d V(nu, 3);
    for (int v = 0; v < nu; ++v) V.row(v) = P.row(u.vertex_of[v]);
    out.push_back(std::move(V));
  }
  if (report) {
    *report = {{"method", interpolation}};
    if (arap) {
      const ArapInterpolationStats& st = arap->stats();
      report->update({{"degenerate_faces", st.degenerate_faces},
                      {"unwrapped_faces", st.unwrapped_faces},
                      {"linear_faces", st.linear_faces},
                      {"global_angle_deg", st.global_angle * 180 / M_PI},
                      {"max_relative_angle_deg", st.max_relative_angle * 180 / M_PI}});
    }
  }
  return out;
}

FaceFrames face_morph_frames(const FacePairRegistration& pair, const Eigen::MatrixXd& source_colors,
                             const Eigen::MatrixXd& target_colors, const Eigen::MatrixX3d& source_landmarks,
                             const FaceFrameOptions& o) {
  o.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const Registration& r = pair.faces.registration;
  // Frames on the source's connectivity, fill faces left out; colours blended.
  const UnfilledMesh& u = pair.output_mesh;
  const Eigen::MatrixXd c0 = prepared_colors(r.source.surface, source_colors);
  Eigen::MatrixXd col_region(pair.region.vertex_of.size(), target_colors.cols());  // the registered part's
  for (size_t v = 0; v < pair.region.vertex_of.size(); ++v)
    col_region.row(v) = target_colors.row(pair.region.vertex_of[v]);
  const Eigen::MatrixXd c1 = r.correspondence.transfer_values(prepared_colors(r.target.surface, col_region));
  const int nu = u.mesh.num_vertices();
  Eigen::Vector3d view, up;
  front_view(u.mesh, source_landmarks, view, up);
  FaceFrames out;
  out.frames = nlohmann::json::array();
  std::vector<Eigen::MatrixX3d> positions =
      face_frame_positions(pair, o.frames, o.interpolation, &out.interpolation);
  for (int i = 0; i < o.frames; ++i) {
    const double t = static_cast<double>(i) / (o.frames - 1);
    io::SurfaceFile f;
    f.mesh.F = u.mesh.F;
    f.mesh.V = std::move(positions[i]);
    Eigen::MatrixXd c(nu, 3);
    for (int v = 0; v < nu; ++v) c.row(v) = (1 - t) * c0.row(u.vertex_of[v]) + t * c1.row(u.vertex_of[v]);
    f.colors.resize(nu, 4);
    for (int v = 0; v < nu; ++v) {
      for (int k = 0; k < 3; ++k)
        f.colors(v, k) = static_cast<std::uint8_t>(std::lround(std::clamp(c(v, k), 0.0, 255.0)));
      f.colors(v, 3) = 255;
    }
    out.pictures.push_back(render_colored(f.mesh, c, view, up, o.picture_height * 9 / 10, o.picture_height));
    out.frames.push_back(
        {{"t", t}, {"self_intersections", count_self_intersections(f.mesh.V, f.mesh.F).crossings}});
    out.surfaces.push_back(std::move(f));
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::pair<std::string, std::string> face_map_figures_png(const FacePairRegistration& pair,
                                                         const std::string& source_name,
                                                         const std::string& target_name) {
  const auto panel = [](const SurfaceMap& m, const Eigen::MatrixX2d& uv, const std::string& title) {
    return MapPanel{&m.surface.mesh, &uv, &m.surface.face_labels, &m.surface.table, &m.graph.graph, title};
  };
  FigureOptions fig;
  fig.panel_size = 480;
  const SurfaceMap& sm = pair.faces.source_map;
  const Registration& r = pair.faces.registration;
  return {
      render_map_figure_png(
          {panel(sm, sm.map.uv, "source " + source_name + ": " + map_method_name(sm.map.method)),
           panel(r.source, r.h, "source in the target's domain (h)")},
          fig),
      render_map_figure_png({panel(r.target, r.target.map.uv,
                                   "target " + target_name + ": " + map_method_name(r.target.map.method))},
                            fig)};
}

void write_face_morph_page(const std::string& path, const std::string& title,
                           const FacePairRegistration& pair, const FaceFrames& frames,
                           const nlohmann::json& report) {
  const FaceRegistration& fr = pair.faces;
  const Registration& r = fr.registration;
  const UnfilledMesh& u = pair.output_mesh;
  const int nu = u.mesh.num_vertices();
  const Labels regions_all{vertex_labels_from_faces(r.source.surface.mesh, r.source.surface.face_labels),
                           r.source.surface.table};
  Labels regions{Eigen::VectorXi(nu), r.source.surface.table};
  for (int v = 0; v < nu; ++v) regions.ids[v] = regions_all.ids[u.vertex_of[v]];
  HtmlPage page;
  page.title = title;
  page.notes.push_back(std::to_string(pair.landmarks) + " landmarks, graph " + pair.design.name + " of " +
                       std::to_string(fr.graphs.region_names.size()) + " regions on both surfaces; h has " +
                       std::to_string(r.h_checks.flipped) +
                       " flipped faces. Frame 0 is the source, the last frame lies on the target.");
  page.surfaces.push_back(
      {"source (t = 0)", &frames.surfaces.front().mesh, {{"graph regions", &regions}}, {}});
  page.surfaces.push_back(
      {"morphed (t = 1, on the target)", &frames.surfaces.back().mesh, {{"graph regions", &regions}}, {}});
  HtmlFrames hf;
  hf.title = "frames over t";
  const int n = static_cast<int>(frames.pictures.size());
  for (int i = 0; i < n; ++i) {
    const std::vector<std::uint8_t> png = encode_png(frames.pictures[i]);
    hf.images.emplace_back(png.begin(), png.end());
    char cap[32];
    std::snprintf(cap, sizeof cap, "t = %.3f", static_cast<double>(i) / (n - 1));
    hf.captions.push_back(cap);
  }
  page.frames.push_back(std::move(hf));
  const SurfaceMap& sm = fr.source_map;
  page.maps.push_back({"source map (" + std::string(map_method_name(sm.map.method)) + ")", &sm.map.uv,
                       &sm.graph.graph, &sm.surface.table});
  page.maps.push_back({"target map", &r.target.map.uv, &r.target.graph.graph, &r.target.surface.table});
  page.tables.push_back({"report", report});
  write_html_page(path, page);
}

}  // namespace gcmap::morph
