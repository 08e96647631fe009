// gcmap synth --cohort N: a synthetic cohort study (src/synth/synth_cohort.cpp).
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "common.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/output_set.hpp"
#include "gcmap/io/text_table.hpp"
#include "gcmap/synth/synth_cohort.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {

/// The ENIGMA case-control thickness table in $GCMAP_DATA or the shared data next to the source tree ("" if
/// absent).
std::string default_effect_table() {
  std::vector<std::string> roots;
  if (const char* d = std::getenv("GCMAP_DATA")) roots.push_back(d);
#ifdef GCMAP_DEFAULT_DATA
  roots.push_back(GCMAP_DEFAULT_DATA);
#endif
  for (const auto& r : roots) {
    const std::string p = r + "/enigma_toolbox/summary_statistics/allepi_case-controls_CortThick.csv";
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p;
  }
  return "";
}

int cmd_synth_cohort(const std::string& out, const SynthOptions& base, const SubjectOptions& so, int cohort,
                     double effect, SynthCohortOptions co, const std::string& effects, const std::string&,
                     bool effect_given) {
  const auto t0 = std::chrono::steady_clock::now();
  {
    CohortOptions legacy;  // the older options are still checked (and --effect scales the fallback table)
    legacy.subjects = cohort;
    legacy.effect = effect;
    legacy.subject = so;
    check_cohort_options(legacy);
  }
  co.subjects = cohort;
  co.subject = so;
  // --seed reseeds everything random: the base, the fields, ages and sexes (co.seed) and every subject's
  // warp. The offsets keep the default seed's cohort as it was (base seed 1: fields 7, subjects 2).
  co.seed = base.seed + 6;
  co.subject.seed = so.seed + 7919 * (base.seed - 1);
  std::string table = effects.empty() ? default_effect_table() : effects;
  if (!table.empty()) {
    if (effect_given && effect != 0)
      throw InvalidInputError("synth: --effect " + std::to_string(effect) +
                              " (mm in three built-in regions) does not apply with the effect table " +
                              table +
                              ": scale its Cohen's d with --effect-scale (0: a null cohort), or give "
                              "--effect 0 for a null cohort");
    if (effect_given) co.effect_scale = 0;        // --effect 0: a null cohort
    co.effects = read_effect_table(table, "L_");  // a file, or a built-in table's name ("ad")
    if (!builtin_effect_table(table).empty())
      table += " (compiled-in table from " + builtin_effect_table_source(table) + ")";
  } else {
    // No table available: three regions thinner by --effect mm (d = effect / thickness_sd).
    table = "(built in: --effect mm in superiortemporal, precuneus, precentral)";
    for (const char* r : {"superiortemporal", "precuneus", "precentral"})
      co.effects.push_back({r, -effect / co.thickness_sd});
  }
  // The whole study is staged and appears at the end, together (io::OutputSet): a refused or stopped run
  // leaves nothing, never a study without its participants.tsv that would register as a smaller cohort.
  io::OutputSet set;
  set.protect_inputs({co.base_surface, co.base_labels, co.base_sphere,
                      builtin_effect_table(effects).empty() ? effects : std::string()});
  const std::string staged = set.folder(out);
  co.named_dir = out;
  const auto ids = write_synth_cohort(staged, base, co);
  int planted = 0;  // as the truth says (a region of the table the base lacks is not planted)
  {
    const io::TextTable truth = io::read_text_table(staged + "/truth/effects.csv");
    const int col = truth.column("planted");
    for (const auto& row : truth.rows) planted += col >= 0 && row[static_cast<size_t>(col)] == "1";
  }
  json manifest = {
      {"base",
       {{"dir", out + "/base"}, {"vertices", base.vertices}, {"regions", base.regions}, {"seed", base.seed}}},
      {"template", "base"},
      {"subjects", ids},
      {"cohort",
       {{"effects_table", table},
        {"effect_scale", co.effect_scale},
        {"min_abs_d", co.min_abs_d},
        {"thickness_sd_mm", co.thickness_sd},
        {"patient_fraction", co.patient_fraction},
        {"age_slope_mm_per_year", co.age_slope},
        {"planted_regions", planted},
        {"warp", so.warp},
        {"flips", so.flips}}}};
  manifest["seconds"] = {
      {"total", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
  if (!co.base_surface.empty())
    manifest["base"] = {
        {"dir", out + "/base"},
        {"surface", co.base_surface},
        {"labels", co.base_labels},
        {"sphere", co.base_sphere.empty() ? std::string("(next to the surface)") : co.base_sphere}};
  write_json(staged + "/synth.json", manifest);
  set.commit();
  std::cout << "wrote a cohort of " << ids.size() << " subjects (" << planted
            << " regions with a planted effect, from " << table << ") and the template base/ to " << out
            << " (" << manifest["seconds"]["total"].get<double>() << " s)\n";
  return 0;
}

}  // namespace gcmap::cli
