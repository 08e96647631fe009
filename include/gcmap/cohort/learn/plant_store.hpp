#pragma once
// A cohort store with planted regional effects on a real template (`gcmap cohort plant-store`), for measuring
// the learning stage on a store of known truth. It lives in the learning stage, not in synth/: what it makes
// is a CohortStore smoothed with the learning stage's smooth_on_mesh, and synth comes before learn in the
// layering.
#include <cstdint>
#include <string>

#include "gcmap/cohort/cohort_store.hpp"

namespace gcmap::learn {

struct PlantStoreOptions {
  std::string surface;  ///< template surface (e.g. fsa5_lh.gii)
  std::string labels;   ///< one Desikan-Killiany index 0..35 per template vertex and line (0: medial wall)
  std::string
      effects;  ///< ENIGMA case-control table: column 2 the structure (L_ rows used), column 3 Cohen's d
  int subjects = 100;      ///< 4 .. 100000; every second one (sub-002, ...) a patient
  double scale = 1.0;      ///< multiplies every d; finite, in -100 .. 100
  double noise_sd = 0.25;  ///< vertex noise sd (mm), in (0, 10]
  std::uint64_t seed = 1;

  /// Throws InvalidInputError naming the option out of range (--subjects, --scale, --noise).
  void validate() const;
};

struct PlantedStore {
  CohortStore cohort;  ///< attributes thickness and region, covariates age and sex, template "fsaverage5"
  std::string truth;   ///< region,cohen_d,planted: the 35 regions, planted when |d × scale| >= 0.2
};

/// Patients' thickness shifted per region by d × scale in units of the vertex noise (spatially smooth noise:
/// 3 one-ring rounds, rescaled to unit sd), with an age effect of −0.005 mm/year; the medial wall (index 0)
/// is NaN as in a cut template. Deterministic in the options. Throws InvalidInputError (validate()) and
/// IoError (the inputs: too few label lines, an index outside 0..35, a d that is not a number).
PlantedStore plant_store(const PlantStoreOptions& options);

}  // namespace gcmap::learn
