#include "gcmap/render/register_page.hpp"

#include <cmath>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/planar_geometry.hpp"
#include "gcmap/render/html_page.hpp"

namespace gcmap {

Eigen::VectorXd registration_log_area_ratio(const Registration& r) {
  const Mesh& src = r.source.surface.mesh;
  const Eigen::VectorXd a = face_areas(src), b = face_areas(Mesh{r.deformed, src.F});
  const double sa = a.sum(), sb = b.sum();
  Eigen::VectorXd lr(src.num_faces());
  for (int f = 0; f < src.num_faces(); ++f)
    lr[f] = a[f] > 0 && b[f] > 0 ? std::log((b[f] / sb) / (a[f] / sa)) : std::nan("");
  // NaN faces (degenerate) would poison their vertices' means: leave them out.
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(src.num_vertices()), count = sum;
  for (int f = 0; f < src.num_faces(); ++f)
    if (std::isfinite(lr[f]))
      for (int k = 0; k < 3; ++k) sum[src.F(f, k)] += lr[f], count[src.F(f, k)] += 1;
  for (int v = 0; v < src.num_vertices(); ++v) sum[v] = count[v] > 0 ? sum[v] / count[v] : std::nan("");
  return sum;
}

Eigen::VectorXd registration_flipped_vertices(const Registration& r) {
  const Eigen::MatrixX3i& F = r.source.surface.mesh.F;
  Eigen::VectorXd signed_area(F.rows());
  for (int f = 0; f < F.rows(); ++f) signed_area[f] = face_signed_area2(F, r.h, f);
  const int sign = signed_area.sum() >= 0 ? 1 : -1;  // the map's overall orientation
  Eigen::VectorXd flipped = Eigen::VectorXd::Zero(r.source.surface.mesh.num_vertices());
  for (int f = 0; f < F.rows(); ++f)
    if (face_flipped(F, r.h, f, sign))
      for (int k = 0; k < 3; ++k) flipped[F(f, k)] = 1;
  return flipped;
}

void write_register_page(const std::string& path, const std::string& title, const Registration& r,
                         const Mesh& source, const Labels& source_labels, const Mesh& target,
                         const Labels& target_labels, const nlohmann::json& report) {
  const LabeledSurface& s = r.source.surface;
  if (s.input_vertices() != source.num_vertices())
    throw InvalidInputError("register page: the registration's source has " +
                            std::to_string(s.input_vertices()) + " input vertices, the surface " +
                            std::to_string(source.num_vertices()));
  // The target's input labels carried onto the source's input vertices (unmapped ones unlabelled).
  const Correspondence corr = input_correspondence(r, source.num_vertices(), target);
  const Labels transferred{corr.transfer_labels(target_labels.ids, kUnlabeled), target_labels.table};
  auto to_input = [&](const Eigen::VectorXd& prepared) {
    return Eigen::VectorXd(s.restrict_to_input(prepared).col(0));
  };
  HtmlPage page;
  page.title = title;
  page.notes.push_back(
      "Source and target as given, in their atlas colours; on the source, the target's labels carried back "
      "through "
      "the registration, the log ratio of each vertex's area share on the target to its share on the source "
      "(0: no change), and the vertices of faces that h flips (1). Vertices cut away before mapping have no "
      "value.");
  page.surfaces.push_back({"source",
                           &source,
                           {{"atlas", &source_labels}, {"target labels carried back", &transferred}},
                           {{"log area ratio (target / source)", to_input(registration_log_area_ratio(r))},
                            {"flipped in h", to_input(registration_flipped_vertices(r))}}});
  page.surfaces.push_back({"target", &target, {{"atlas", &target_labels}}, {}});
  // φ1 itself is not kept in a Registration (only h, the source in φ2's domain); drawn when it is there.
  if (r.source.map.uv.rows() == s.mesh.num_vertices())
    page.maps.push_back({"source map φ1", &r.source.map.uv, &r.source.graph.graph, &s.table});
  page.maps.push_back({"source in the target's domain (h)", &r.h, &r.source.graph.graph, &s.table});
  page.maps.push_back({"target map φ2", &r.target.map.uv, &r.target.graph.graph, &r.target.surface.table});
  if (report.contains("comparison"))
    page.tables.push_back({"Comparison", {{"methods", report["comparison"]}}});
  page.tables.push_back({"Report", report});
  write_html_page(path, page);
}

}  // namespace gcmap
