#include "gcmap/morph/morph_surfaces.hpp"

#include <cairo.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "gcmap/errors.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/render/render_surface.hpp"

namespace gcmap::morph {
namespace {

template <typename E>
E with_prefix(const std::string& what, const E& e) {
  return E(what + ": " + e.what());
}

}  // namespace

PreparedFace prepare_face(const Mesh& mesh, const Eigen::MatrixX3d& landmarks, const std::string& what,
                          const InsertOptions& insert, const ScanOptions& scan) {
  PreparedFace p;
  try {
    p.scan = prepare_scan(mesh, scan);
    p.landmarks = insert_points(p.scan.surface, landmarks, insert);
  } catch (const InvalidInputError& e) {
    throw with_prefix(what, e);
  } catch (const TopologyError& e) {
    throw with_prefix(what, e);
  }
  return p;
}

FaceRegistration register_faces(PreparedFace source, PreparedFace target, const SurfaceGraphDesign& design,
                                RegistrationMethod method, bool source_map, const std::string& source_name,
                                const std::string& target_name) {
  using clock = std::chrono::steady_clock;
  FaceRegistration r;
  const auto t0 = clock::now();
  if (source.landmarks.vertex.size() != target.landmarks.vertex.size())
    throw InvalidInputError("the source has " + std::to_string(source.landmarks.vertex.size()) +
                            " landmarks and the target " + std::to_string(target.landmarks.vertex.size()) +
                            "; they must correspond one to one");
  r.graphs = build_surface_graphs(source.scan.surface, source.landmarks.vertex, target.scan.surface,
                                  target.landmarks.vertex, design, source_name, target_name);
  const auto t1 = clock::now();
  RegistrationOptions ro;
  ro.method = method;
  // A landmark left out of the graph is still brought onto its partner (h pulled one-to-one); the graph
  // surfaces keep the prepared surfaces' vertex numbers (the insertion appends).
  for (int k : r.graphs.unpinned_landmarks)
    ro.pulls.push_back(
        {source.landmarks.vertex[static_cast<size_t>(k)], target.landmarks.vertex[static_cast<size_t>(k)]});
  r.registration = register_surfaces(r.graphs.a.surface, r.graphs.b.surface, ro);
  const auto t2 = clock::now();
  if (source_map)
    r.source_map = map_labeled_surface(r.registration.source.surface,
                                       method == RegistrationMethod::Uniform ? MapMethod::Uniform
                                       : method == RegistrationMethod::Disk  ? MapMethod::Disk
                                                                             : MapMethod::Intrinsic);
  r.source = std::move(source);
  r.target = std::move(target);
  r.seconds_graph = std::chrono::duration<double>(t1 - t0).count();
  r.seconds_register = std::chrono::duration<double>(t2 - t1).count();
  return r;
}

Eigen::VectorXd landmark_residuals(const FaceRegistration& r) {
  const LabeledSurface& s = r.registration.source.surface;
  const Mesh& ps = r.source.scan.surface.mesh;
  const Mesh& pt = r.target.scan.surface.mesh;
  const size_t L = r.source.landmarks.vertex.size();
  Eigen::VectorXd d(static_cast<Eigen::Index>(L));
  for (size_t k = 0; k < L; ++k) {
    // The graph insertion appends vertices, so the prepared surface's landmark vertex keeps its index in
    // the registered surface (register_faces' pulls rely on it too).
    const int v = r.source.landmarks.vertex[k];
    if (v >= s.mesh.num_vertices() || s.mesh.V.row(v) != ps.V.row(v))
      throw TopologyError("landmark " + std::to_string(k) +
                          "'s vertex moved between preparation and registration (a bug)");
    d[static_cast<Eigen::Index>(k)] =
        (r.registration.deformed.row(v) - pt.V.row(r.target.landmarks.vertex[k])).norm();
  }
  return d;
}

Eigen::MatrixX3d morph_positions(const Registration& r, double t) {
  return (1 - t) * r.source.surface.mesh.V + t * r.deformed;
}

Eigen::MatrixXd prepared_colors(const LabeledSurface& s, const Eigen::MatrixXd& input_colors) {
  return s.prolong(input_colors);
}

Eigen::MatrixXd texture_colors(const Eigen::MatrixX2d& uv, const unsigned char* rgb, int width, int height) {
  Eigen::MatrixXd c(uv.rows(), 3);
  for (int v = 0; v < uv.rows(); ++v) {
    const double x = std::clamp(uv(v, 0), 0.0, 1.0) * (width - 1),
                 y = (1 - std::clamp(uv(v, 1), 0.0, 1.0)) * (height - 1);
    const int x0 = std::min(static_cast<int>(x), width - 2 < 0 ? 0 : width - 2),
              y0 = std::min(static_cast<int>(y), height - 2 < 0 ? 0 : height - 2);
    const int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
    const double fx = x - x0, fy = y - y0;
    for (int k = 0; k < 3; ++k) {
      const auto p = [&](int xx, int yy) {
        return static_cast<double>(rgb[(static_cast<size_t>(yy) * width + xx) * 3 + k]);
      };
      c(v, k) =
          (1 - fy) * ((1 - fx) * p(x0, y0) + fx * p(x1, y0)) + fy * ((1 - fx) * p(x0, y1) + fx * p(x1, y1));
    }
  }
  return c;
}

Correspondence face_input_correspondence(const FaceRegistration& fr, int source_input_vertices,
                                         const Mesh& target_input, int* on_fill) {
  const Registration& r = fr.registration;
  const LabeledSurface &s = r.source.surface, &tg = r.target.surface;
  Correspondence out =
      Correspondence::unmapped(source_input_vertices, target_input.num_vertices(), target_input.num_faces());
  int fill = 0;
  for (int v = 0; v < s.mesh.num_vertices(); ++v) {
    const int in = s.original_vertex(v);
    if (in < 0 || in >= source_input_vertices) continue;
    const int fo = tg.face_origin[r.correspondence.target_face[v]];
    if (fo < 0) {
      ++fill;
      continue;
    }
    const Eigen::Vector3d w = clamped_barycentric(target_input, fo, r.deformed.row(v).transpose());
    out.target_face[in] = fo;
    out.corners.row(in) = target_input.F.row(fo);
    out.weights.row(in) = w.transpose();
  }
  if (on_fill) *on_fill = fill;
  return out;
}

Eigen::MatrixX3d Similarity::apply(const Eigen::MatrixX3d& p) const {
  return ((scale * (p * R.transpose())).rowwise() + t.transpose());
}

Similarity fit_similarity(const Eigen::MatrixX3d& from, const Eigen::MatrixX3d& to) {
  if (from.rows() != to.rows() || from.rows() < 3)
    throw InvalidInputError("a similarity needs two sets of at least 3 corresponding points (got " +
                            std::to_string(from.rows()) + " and " + std::to_string(to.rows()) + ")");
  const Eigen::RowVector3d mf = from.colwise().mean(), mt = to.colwise().mean();
  const Eigen::MatrixX3d a = from.rowwise() - mf, b = to.rowwise() - mt;
  const double va = a.squaredNorm();
  const Eigen::Matrix3d cov = b.transpose() * a;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (va <= 0 || svd.singularValues()[1] <= 1e-12 * svd.singularValues()[0])
    throw InvalidInputError("the landmarks are (nearly) collinear: no similarity fits them");
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;
  Similarity s;
  s.R = svd.matrixU() * D * svd.matrixV().transpose();
  s.scale = (svd.singularValues().asDiagonal() * D).trace() / va;
  s.t = mt.transpose() - s.scale * s.R * mf.transpose();
  return s;
}

RgbImage render_colored(const Mesh& mesh, const Eigen::MatrixXd& colors, const Eigen::Vector3d& view,
                        const Eigen::Vector3d& up, int width, int height) {
  Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> c(colors.rows(), 3);
  for (int v = 0; v < colors.rows(); ++v)
    for (int k = 0; k < 3; ++k)
      c(v, k) = static_cast<unsigned char>(std::lround(std::clamp(colors(v, k), 0.0, 255.0)));
  RenderOptions o;
  o.width = width, o.height = height;
  o.views = {view};
  o.view_titles = {""};
  o.up = up;
  o.draw_boundaries = false;
  cairo_surface_t* surf = render_surface_image(mesh, c, o);
  cairo_surface_flush(surf);
  const int w = cairo_image_surface_get_width(surf), h = cairo_image_surface_get_height(surf);
  const int stride = cairo_image_surface_get_stride(surf);
  const unsigned char* data = cairo_image_surface_get_data(surf);
  RgbImage img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::uint32_t px = *reinterpret_cast<const std::uint32_t*>(data + y * stride + 4 * x);
      std::uint8_t* q = img.at(x, y);
      q[0] = (px >> 16) & 255, q[1] = (px >> 8) & 255, q[2] = px & 255;
    }
  cairo_surface_destroy(surf);
  return img;
}

nlohmann::json face_registration_to_json(const FaceRegistration& r) {
  nlohmann::json j;
  const auto side = [&](const PreparedFace& p, const EmbeddedGraph& g, const SurfaceMap& m) {
    nlohmann::json s = p.scan.to_json();
    s["landmarks"] = {{"count", p.landmarks.vertex.size()},
                      {"faces_split", p.landmarks.faces_split},
                      {"edges_split", p.landmarks.edges_split},
                      {"on_vertices", p.landmarks.on_vertices},
                      {"projection_distance_max", p.landmarks.max_distance},
                      {"projection_distance_mean", p.landmarks.mean_distance},
                      {"projection_distance", p.landmarks.distance}};
    s["graph"] = {{"vertices_inserted", g.crossing_vertices},
                  {"disk_map_spread_vertices", g.disk_map_spread_vertices},
                  {"common_domain_distance", g.common_domain_distance},
                  {"common_domain_warp", g.common_domain_warp},
                  {"statistics", stats_to_json(g.stats)}};
    s["map"] = map_checks_to_json(m.map.checks);
    s["map"]["node_fallbacks"] = m.map.node_fallbacks;
    s["registered_surface"] = {{"vertices", m.surface.mesh.num_vertices()},
                               {"faces", m.surface.mesh.num_faces()}};
    return s;
  };
  const Registration& g = r.registration;
  j["source"] = side(r.source, r.graphs.a, r.source_map);
  j["target"] = side(r.target, r.graphs.b, g.target);
  j["graph"] = {{"edges", r.graphs.edges.size()},
                {"regions", r.graphs.region_names.size()},
                {"dropped_crossing_edges", r.graphs.dropped_edges},
                {"three_connected", r.graphs.three_connected},
                {"isomorphic", r.graphs.comparison.consistent()},
                {"matched_nodes", r.graphs.comparison.matched_nodes()},
                {"matched_edges", r.graphs.comparison.matched_edges()},
                {"region_names", r.graphs.region_names}};
  j["h"] = map_checks_to_json(g.h_checks);
  j["h"]["pull"] = {{"free_vertices", g.h_pull.free_vertices},
                    {"distance_max_before", g.h_pull.max_distance_before},
                    {"distance_max_after", g.h_pull.max_distance_after},
                    {"iterations", g.h_pull.iterations},
                    {"folded_start", g.h_pull.folded_start},
                    {"stages", g.h_pull.stages},
                    {"weakened", g.h_pull.weakened},
                    {"seconds", {{"total", g.h_pull.seconds}}}};
  j["located_by_nearest"] = g.located_by_nearest;
  j["seconds"] = {{"graph", r.seconds_graph}, {"registration", r.seconds_register}};
  return j;
}

}  // namespace gcmap::morph
