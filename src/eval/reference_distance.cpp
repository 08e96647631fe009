#include "gcmap/eval/reference_distance.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <vector>

#include "gcmap/errors.hpp"

namespace gcmap {

ReferenceDistance reference_distance(const LabeledSurface& source, const Eigen::MatrixX3d& ours,
                                     const Eigen::MatrixX3d& reference) {
  const int nv = source.mesh.num_vertices();
  if (ours.rows() != nv || reference.rows() != nv)
    throw InvalidInputError("reference_distance: " + std::to_string(ours.rows()) + " and " +
                            std::to_string(reference.rows()) + " positions for " + std::to_string(nv) +
                            " source vertices");
  std::vector<double> d;
  d.reserve(nv);
  for (int v = 0; v < nv; ++v)
    if (source.original_vertex(v) >= 0) d.push_back((ours.row(v) - reference.row(v)).norm());
  ReferenceDistance out;
  out.vertices = static_cast<int>(d.size());
  if (d.empty()) return out;
  double s = 0;
  for (double x : d) s += x;
  out.mean = s / d.size();
  std::sort(d.begin(), d.end());
  auto at = [&](double q) {  // linear interpolation between order statistics
    const double pos = q * (d.size() - 1);
    const size_t i = static_cast<size_t>(pos);
    return i + 1 < d.size() ? d[i] + (pos - i) * (d[i + 1] - d[i]) : d.back();
  };
  out.median = at(0.5), out.p90 = at(0.9), out.max = d.back();
  return out;
}

nlohmann::json reference_distance_to_json(const ReferenceDistance& d) {
  return {{"mean", d.mean}, {"median", d.median}, {"p90", d.p90}, {"max", d.max}, {"vertices", d.vertices}};
}

}  // namespace gcmap
