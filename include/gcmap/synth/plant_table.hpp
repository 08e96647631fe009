#pragma once
// A subject table with planted effects (`gcmap cohort plant`): for measuring classifiers and selectors
// against a known truth, without a surface.
#include <cstdint>
#include <string>

namespace gcmap {

struct PlantTableOptions {
  int subjects = 100;   ///< 4 .. 1000000; every second subject (sub-002, sub-004, ...) is a patient
  int features = 595;   ///< 1 .. 1000000
  int planted = 20;     ///< the first `planted` features carry the effect (0 .. features)
  double effect = 0.8;  ///< Cohen's d of the planted features, finite, in -100 .. 100
  std::uint64_t seed = 1;

  /// Throws InvalidInputError naming the option out of range.
  void validate() const;
};

/// The table and its truth as CSV text.
struct PlantedTable {
  std::string csv;    ///< id,Dx,f0,f1,...: one row per subject, Dx 0 control / 1 patient
  std::string truth;  ///< feature,planted,cohen_d: one row per feature
};

/// Features of unit variance, correlated in blocks of 5 (r = 0.36, as neighbouring regional features are),
/// the planted ones shifted by `effect` standard deviations in patients. Deterministic in the options (the
/// seed). Throws InvalidInputError (validate()).
PlantedTable plant_table(const PlantTableOptions& options);

}  // namespace gcmap
