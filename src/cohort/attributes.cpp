#include "gcmap/cohort/attributes.hpp"

#include <algorithm>
#include <limits>

#include "gcmap/errors.hpp"

namespace gcmap {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

const std::vector<std::string>& cohort_attribute_names() {
  static const std::vector<std::string> names = {"thickness",
                                                 "area",
                                                 "area_pial",
                                                 "area_mid",
                                                 "curv",
                                                 "sulc",
                                                 "volume",
                                                 "vertex_area",
                                                 "gaussian_curvature_white",
                                                 "gaussian_curvature_pial",
                                                 "k1",
                                                 "k2",
                                                 "mean_curvature",
                                                 "gaussian_curvature",
                                                 "curvedness",
                                                 "bending_energy",
                                                 "folding_index",
                                                 "sharpness",
                                                 "region"};
  return names;
}

Eigen::MatrixXd subject_attributes(const SubjectShape& s) {
  const int nv = s.white.num_vertices();
  const auto& names = cohort_attribute_names();
  Eigen::MatrixXd out = Eigen::MatrixXd::Constant(nv, static_cast<int>(names.size()) - 1, kNaN);
  auto col = [&](const char* name) {
    return static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  auto file = [&](const char* key) -> const Eigen::VectorXd* {
    auto it = s.files.find(key);
    if (it == s.files.end()) return nullptr;
    if (it->second.size() != nv)
      throw InvalidInputError(std::string("?h.") + key + " has " + std::to_string(it->second.size()) +
                              " values for a surface of " + std::to_string(nv) + " vertices");
    return &it->second;
  };
  for (const Mesh* m : {s.smoothwm ? &*s.smoothwm : nullptr, s.pial ? &*s.pial : nullptr})
    if (m && m->num_vertices() != nv)
      throw InvalidInputError("smoothwm/pial surface has " + std::to_string(m->num_vertices()) +
                              " vertices, white " + std::to_string(nv));
  const Eigen::VectorXd va = vertex_areas(s.white);
  out.col(col("vertex_area")) = va;
  out.col(col("area")) = file("area") ? *file("area") : va;
  if (file("thickness"))
    out.col(col("thickness")) = *file("thickness");
  else if (s.pial)
    out.col(col("thickness")) = (s.pial->V - s.white.V).rowwise().norm();
  if (file("area.pial"))
    out.col(col("area_pial")) = *file("area.pial");
  else if (s.pial)
    out.col(col("area_pial")) = vertex_areas(*s.pial);
  if (file("area.mid"))
    out.col(col("area_mid")) = *file("area.mid");
  else if (s.pial)
    out.col(col("area_mid")) = vertex_areas(Mesh{0.5 * (s.white.V + s.pial->V), s.white.F});
  out.col(col("curv")) = file("curv") ? *file("curv") : cotangent_mean_curvature(s.white);
  if (file("sulc")) out.col(col("sulc")) = *file("sulc");
  if (file("volume"))
    out.col(col("volume")) = *file("volume");
  else if (s.pial)
    out.col(col("volume")) = vertex_volumes(s.white, *s.pial);
  // The two-ring neighbourhoods are built once for the surfaces that share white's faces (FreeSurfer's do).
  const TwoRings rings = two_rings(s.white);  // checks the face indices
  auto curvatures = [&](const Mesh& m) {
    return m.F == s.white.F ? principal_curvatures(m, rings) : principal_curvatures(m);
  };
  const PrincipalCurvatures kw = curvatures(s.white);
  out.col(col("gaussian_curvature_white")) = (kw.k1.array() * kw.k2.array()).matrix();
  if (s.pial) {
    const PrincipalCurvatures kp = curvatures(*s.pial);
    out.col(col("gaussian_curvature_pial")) = (kp.k1.array() * kp.k2.array()).matrix();
  }
  const PrincipalCurvatures k = s.smoothwm ? curvatures(*s.smoothwm) : kw;
  const CurvatureMeasures cm = curvature_measures(k);
  out.col(col("k1")) = k.k1;
  out.col(col("k2")) = k.k2;
  out.col(col("mean_curvature")) = cm.mean;
  out.col(col("gaussian_curvature")) = cm.gaussian;
  out.col(col("curvedness")) = cm.curvedness;
  out.col(col("bending_energy")) = cm.bending_energy;
  out.col(col("folding_index")) = cm.folding_index;
  out.col(col("sharpness")) = cm.sharpness;
  return out;
}

}  // namespace gcmap
