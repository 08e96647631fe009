#include "gcmap/cohort/cohort_page.hpp"

#include <cmath>
#include <filesystem>

#include "gcmap/cohort/attributes.hpp"
#include "gcmap/cohort/cohort_store.hpp"
#include "gcmap/cohort/register_cohort.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/render/html_page.hpp"

namespace gcmap {

void write_cohort_page(const std::string& path, const Study& study, const std::string& out,
                       const std::string& method) {
  const StudySubject& ts = study.template_subject;
  auto file = [&](const char* key) {
    const auto it = ts.files.find(key);
    if (it == ts.files.end()) throw IoError("template " + ts.id + ": no " + key + " file");
    return it->second;
  };
  const io::SurfaceFile surface = io::read_surface(file("white"));
  const Labels labels = io::read_labels(file("labels"), surface.mesh.num_vertices());
  const int nv = surface.mesh.num_vertices();
  const std::vector<std::string>& names = cohort_attribute_names();
  const std::vector<std::string>& diag = cohort_diagnostic_names();
  // NaN-aware sums per attribute over the subjects with a result, one subject in memory at a time.
  const int na = static_cast<int>(names.size());
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(nv, na), count = sum;
  nlohmann::json rows = nlohmann::json::array();
  int registered = 0;
  for (const StudySubject& s : study.subjects) {
    nlohmann::json row = {{"subject", s.id}, {"group", s.group}};
    const std::string p = subject_result_path(out, s.id);
    std::error_code ec;
    if (!std::filesystem::exists(p, ec)) {
      row["status"] = "missing";
      rows.push_back(row);
      continue;
    }
    const SubjectResult r = read_subject_result(p);
    if (r.data.rows() != nv || r.data.cols() != na)
      throw IoError(p + ": " + std::to_string(r.data.rows()) + " × " + std::to_string(r.data.cols()) +
                    " values, the template has " + std::to_string(nv) + " vertices and " +
                    std::to_string(na) + " attributes");
    ++registered;
    row["status"] = "registered";
    for (size_t k = 0; k < diag.size() && k < r.diagnostics.size(); ++k)
      row[diag[k]] = std::isfinite(r.diagnostics[k]) ? nlohmann::json(r.diagnostics[k]) : nlohmann::json("-");
    rows.push_back(row);
    for (int v = 0; v < nv; ++v)
      for (int a = 0; a < na; ++a)
        if (const double x = r.data(v, a); std::isfinite(x)) sum(v, a) += x, count(v, a) += 1;
  }
  HtmlPage page;
  page.title = "Cohort: template " + ts.id + ", " + std::to_string(registered) + " of " +
               std::to_string(study.subjects.size()) + " subjects registered (" + method + ")";
  page.notes.push_back(
      "The template in its atlas colours; the overlays are the mean, over the registered subjects, of "
      "each attribute carried onto the template's vertices (NaN where no subject has a value).");
  HtmlSurface hs{"template", &surface.mesh, {{"atlas", &labels}}, {}};
  // A few attributes, so that the page stays small (each overlay is 4 bytes per vertex before compression).
  for (const char* want : {"thickness", "curv", "sulc", "area", "mean_curvature", "curvedness"})
    for (int a = 0; a < na; ++a) {
      if (names[a] != want || count.col(a).maxCoeff() == 0) continue;
      Eigen::VectorXd mean(nv);
      for (int v = 0; v < nv; ++v) mean[v] = count(v, a) > 0 ? sum(v, a) / count(v, a) : std::nan("");
      hs.overlays.push_back({"mean " + names[a], mean});
    }
  page.surfaces.push_back(std::move(hs));
  page.tables.push_back({"Cohort",
                         {{"template", ts.id},
                          {"method", method},
                          {"subjects", study.subjects.size()},
                          {"registered", registered},
                          {"store", out + "/cohort.h5"}}});
  page.tables.push_back({"Subjects", {{"diagnostics", rows}}});
  write_html_page(path, page);
}

}  // namespace gcmap
