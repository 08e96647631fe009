#pragma once
// Synthetic cohorts (issue 9): subjects with their own anatomy grown from one base hemisphere, a pial
// surface, FreeSurfer-style per-vertex files (thickness, curv, sulc, area) with spatial smoothness and
// between-subject variance, and patients carrying a planted thickness effect in named Desikan–Killiany
// regions sized by a Cohen's d table. The truth (regions, planted vertices, correspondence) is written next
// to the subjects.
#include <cstdint>
#include <string>
#include <vector>

#include "gcmap/synth/synth_cortex.hpp"

namespace gcmap {

/// The 34 Desikan–Killiany cortical regions in aparc order (bankssts .. insula).
const std::vector<std::string>& desikan_killiany_names();

struct EffectSize {
  std::string region;  ///< DK name without hemisphere prefix
  double d = 0;        ///< Cohen's d, patients − controls
};

/// Parses a Cohen's d table of the ENIGMA shape: a "Structure" (or "region") column (names like L_bankssts /
/// R_..., or plain) and a "d_icv" (or "cohen_d", "d") column; other columns are ignored. Lines starting with
/// '#' are comments (a compiled table's citation header). Only rows of the hemisphere prefix (e.g. "L_";
/// plain names always) are kept. `name` is the file named in errors. Throws IoError naming it and the missing
/// column or the line of a bad cell.
std::vector<EffectSize> parse_effect_table(const std::string& csv, const std::string& name,
                                           const std::string& hemi_prefix = "L_");
/// parse_effect_table of a file, or of a compiled-in table when `path` is one of builtin_effect_table_names()
/// (a file of that name: ./ad).
std::vector<EffectSize> read_effect_table(const std::string& path, const std::string& hemi_prefix = "L_");

/// Names of the tables compiled into the library (`gcmap synth --effects NAME`): "ad", mild Alzheimer's
/// disease against older controls, cortical thickness per Desikan–Killiany region (its CSV's header cites
/// the source and says which values are approximate or assumed).
const std::vector<std::string>& builtin_effect_table_names();
/// The CSV text of a compiled-in table ("" for another name).
std::string builtin_effect_table(const std::string& name);
/// Where a compiled-in table's CSV is in the source tree ("data/effects/ad_thickness_dk.csv"; "" otherwise).
std::string builtin_effect_table_source(const std::string& name);

struct SynthCohortOptions {
  int subjects = 20;
  double patient_fraction = 0.5;    ///< the last round(N·fraction) subjects are patients
  std::vector<EffectSize> effects;  ///< Cohen's d per region; regions not listed carry none
  double min_abs_d = 0.2;           ///< regions with |d| below this are not planted (truth: planted 0)
  double effect_scale = 1.0;        ///< multiplies every d (small cohorts need larger effects to be seen)
  double thickness_sd = 0.3;        ///< between-subject SD of thickness (mm) at a vertex; d is in these units
  double noise = 0.05;              ///< per-vertex measurement noise (mm)
  double age_slope = -0.005;        ///< thickness change per year of age (mm), around age 60
  SubjectOptions subject;           ///< warp, flips, jitter of every subject (its seed is varied per subject)
  std::uint64_t seed = 7;           ///< seed of the fields, ages and sexes
  /// Where the folder will be seen, for the paths written into cohort.csv, when it is written into a staging
  /// folder first (the CLI's io::OutputSet); "" : the folder written.
  std::string named_dir;
  /// A given base instead of the generated hemisphere (`gcmap synth --base`, e.g. fsaverage5): its white
  /// surface, its parcellation (annot, GIfTI label or CSV) and its spherical parameter (default: HEMI.sphere
  /// next to the surface, the surface's name with "white" replaced by "sphere"). Subjects are grown by
  /// synth_subject_from.
  std::string base_surface, base_labels, base_sphere;
};

/// Whether an effect is planted (its region still has to exist in the base): |d| ≥ min_abs_d and d ·
/// effect_scale ≠ 0, so that --effect-scale 0 makes a null cohort with no region flagged.
bool synth_effect_planted(const EffectSize& e, const SynthCohortOptions& o);

/// Writes a cohort study folder `dir` (FreeSurfer layout): base/ (the template, population-mean fields),
/// sub-NNN/{surf/lh.{white,pial,sphere,sphere.reg,thickness,curv,sulc,area},label/lh.{aparc,heldout}.annot,truth.csv},
/// participants.tsv (participant_id, group, age, sex), cohort.csv (the older summary), truth/effects.csv
/// (region, cohen_d, planted, effect_mm) and truth/sub-NNN.planted.csv (0/1 per subject vertex). Region names
/// are the DK names when the base has 34 regions (a given base keeps its own names). Returns the participant
/// ids. Throws InvalidInputError on bad options.
std::vector<std::string> write_synth_cohort(const std::string& dir, const SynthOptions& base,
                                            const SynthCohortOptions& options);

}  // namespace gcmap
