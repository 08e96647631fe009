#include "gcmap/eval/dice.hpp"

#include <algorithm>

#include "gcmap/errors.hpp"

namespace gcmap {

DiceResult dice_per_region(const Mesh& mesh, const Eigen::VectorXi& a, const Eigen::VectorXi& b,
                           const std::vector<int>& ignore) {
  if (a.size() != mesh.num_faces() || b.size() != mesh.num_faces())
    throw InvalidInputError("Dice needs one label per face in both labellings");
  const Eigen::VectorXd area = face_areas(mesh);
  std::map<int, double> inter, size_a, size_b;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    size_a[a[f]] += area[f];
    size_b[b[f]] += area[f];
    if (a[f] == b[f]) inter[a[f]] += area[f];
  }
  DiceResult r;
  double num = 0, den = 0;
  for (const auto& [l, sa] : size_a) {
    if (std::find(ignore.begin(), ignore.end(), l) != ignore.end()) continue;
    const double sb = size_b.count(l) ? size_b[l] : 0.0, i = inter.count(l) ? inter[l] : 0.0;
    r.per_region[l] = 2 * i / (sa + sb);
    num += 2 * i;
    den += sa + sb;
  }
  for (const auto& [l, sb] : size_b)
    if (!size_a.count(l) && std::find(ignore.begin(), ignore.end(), l) == ignore.end())
      r.per_region[l] = 0, den += sb;
  r.overall = den > 0 ? num / den : 0;
  double s = 0;
  for (const auto& [l, d] : r.per_region) s += d;
  r.mean = r.per_region.empty() ? 0 : s / r.per_region.size();
  return r;
}

}  // namespace gcmap
