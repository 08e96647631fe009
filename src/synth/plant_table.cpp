#include "gcmap/synth/plant_table.hpp"

#include <cmath>
#include <cstdio>
#include <random>

#include "gcmap/errors.hpp"
#include "gcmap/util/number_format.hpp"

namespace gcmap {

void PlantTableOptions::validate() const {
  if (subjects < 4 || subjects > 1000000 || features < 1 || features > 1000000 || planted < 0 ||
      planted > features)
    throw InvalidInputError(
        "cohort plant: needs 4 .. 1000000 subjects, 1 .. 1000000 features and 0 <= planted <= features");
  if (!std::isfinite(effect) || std::abs(effect) > 100)
    throw InvalidInputError("cohort plant: --effect " + std::to_string(effect) +
                            " is not a finite Cohen's d in -100 .. 100");
}

PlantedTable plant_table(const PlantTableOptions& a) {
  a.validate();
  PlantedTable t;
  std::mt19937_64 rng(a.seed);
  std::normal_distribution<double> N(0, 1);
  std::string& csv = t.csv;
  csv = "id,Dx";
  for (int j = 0; j < a.features; ++j) csv.append(",f").append(std::to_string(j));
  csv += "\n";
  for (int i = 0; i < a.subjects; ++i) {
    const int g = i % 2;
    char id[32];
    std::snprintf(id, sizeof id, "sub-%03d", i + 1);
    csv += std::string(id) + "," + std::to_string(g);
    double block = 0;
    for (int j = 0; j < a.features; ++j) {
      // 0.6² + 0.8² = 1: unit variance, so that `effect` is a Cohen's d; the shared block term correlates
      // the 5.
      if (j % 5 == 0) block = N(rng);
      const double x = 0.6 * block + 0.8 * N(rng) + (j < a.planted && g ? a.effect : 0.0);
      csv.append(",").append(util::format_double(x));
    }
    csv += "\n";
  }
  t.truth = "feature,planted,cohen_d\n";
  for (int j = 0; j < a.features; ++j) {
    t.truth.append("f").append(std::to_string(j));
    if (j < a.planted && a.effect != 0)
      t.truth.append(",1,").append(util::format_double(a.effect)).append("\n");
    else
      t.truth.append(",0,0\n");
  }
  return t;
}

}  // namespace gcmap
