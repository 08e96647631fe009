// gcmap synth
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "common.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/file_names.hpp"
#include "gcmap/io/output_set.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/render/render_surface.hpp"
#include "gcmap/synth/synth_cohort.hpp"
#include "gcmap/synth/synth_cortex.hpp"
#include "gcmap/synth/synth_differences.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {}  // namespace
// In cmd_synth_cohort.cpp.
int cmd_synth_cohort(const std::string& out, const SynthOptions& base, const SubjectOptions& so, int cohort,
                     double effect, SynthCohortOptions co, const std::string& effects,
                     const std::string& format_name, bool effect_given);
namespace {

int cmd_synth(const std::string& out, SynthOptions base, int subjects, SubjectOptions so, int cohort,
              double effect, const std::string& render, const std::string& format_name,
              const SynthCohortOptions& cohort_options, const std::string& effects,
              const DifferenceOptions& diff, bool effect_given) {
  if (!cohort_options.base_surface.empty() && !(cohort > 0 && format_name == "freesurfer"))
    throw InvalidInputError("synth: --base needs --cohort N (and the FreeSurfer format)");
  if (cohort > 0 && format_name == "freesurfer")
    return cmd_synth_cohort(out, base, so, cohort, effect, cohort_options, effects, format_name,
                            effect_given);
  const SynthFormat format = format_name == "gifti" ? SynthFormat::Gifti
                             : format_name == "ply" ? SynthFormat::Ply
                                                    : SynthFormat::FreeSurfer;
  const auto t0 = std::chrono::steady_clock::now();
  // Every option is checked before anything is written.
  if (subjects < 0) throw InvalidInputError("synth: --subjects " + std::to_string(subjects) + " is negative");
  check_synth_options(base);
  check_subject_options(so);
  {
    CohortOptions co;
    co.subjects = cohort;
    co.effect = effect;
    co.subject = so;
    check_cohort_options(co);
  }
  if (!render.empty() && !io::ends_with(io::base_name_lower(render), ".png"))
    throw IoError(render + ": the preview is written as .png");
  // Everything is staged and appears at the end, together (io::OutputSet): a failed or stopped run leaves
  // nothing.
  io::OutputSet staged;
  const std::string dir = staged.folder(out);
  const std::string render_staged = render.empty() ? std::string() : staged.file(render);
  auto final_path = [&](const std::string& p) {
    return p.rfind(dir, 0) == 0 ? out + p.substr(dir.size()) : p;
  };
  const SynthSurface b = synth_hemisphere(base);
  const std::string base_dir = out + "/base";
  const auto written = write_synth_subject(dir + "/base", b, nullptr, format);
  json manifest;
  manifest["base"] = {{"dir", base_dir},
                      {"surface", final_path(written[0])},
                      {"labels", final_path(written[1])},
                      {"vertices", b.mesh.num_vertices()},
                      {"faces", b.mesh.num_faces()},
                      {"regions", base.regions},
                      {"seed", base.seed}};
  const int n = cohort > 0 ? cohort : subjects;
  CohortOptions co;
  co.subjects = n;
  co.effect = effect;
  std::string cohort_csv = "subject,group,surface,labels,thickness,flips_measured\n";
  json subj = json::array();
  for (int i = 0; i < n; ++i) {
    SubjectOptions o = so;
    o.seed = so.seed + 1000 * static_cast<std::uint64_t>(i + 1);
    SynthSubject s = synth_subject(base, o);
    // Non-local differences (long contacts, splits, missing regions) planted into the subject's parcellation.
    json planted = json::array();
    if (diff.long_contacts + diff.splits + diff.missing > 0) {
      DifferenceOptions d = diff;
      d.seed = o.seed;
      for (const PlantedDifference& p :
           plant_differences(s.surface.mesh, s.surface.sphere, s.surface.labels, d))
        planted.push_back({{"kind", p.kind}, {"regions", p.regions}});
    }
    char name[32];
    std::snprintf(name, sizeof name, "sub-%03d", i + 1);
    const std::string sub_dir = out + "/" + name;
    const auto files = write_synth_subject(dir + "/" + name, s.surface, &s, format);
    json e = {{"name", name},
              {"dir", sub_dir},
              {"vertices", s.surface.mesh.num_vertices()},
              {"flips_requested", s.flips_requested},
              {"flips_measured", s.flips_measured}};
    if (!planted.empty()) {
      e["differences"] = planted;
      write_json(dir + "/" + name + "/differences.json", planted);
    }
    if (cohort > 0) {
      const int group = i < n / 2 ? 0 : 1;
      const Eigen::VectorXd th = synth_thickness(base, s, group, co, o.seed);
      const std::string thickness = sub_dir + (format == SynthFormat::Gifti ? "/surf/lh.thickness.shape.gii"
                                               : format == SynthFormat::Ply ? "/surf/lh.thickness.csv"
                                                                            : "/surf/lh.thickness");
      io::write_values(dir + thickness.substr(out.size()), th, "thickness");
      e["group"] = group;
      cohort_csv += std::string(name) + "," + std::to_string(group) + "," + final_path(files[0]) + "," +
                    final_path(files[1]) + "," + thickness + "," + std::to_string(s.flips_measured) + "\n";
    }
    subj.push_back(e);
  }
  manifest["subjects"] = subj;
  if (cohort > 0) {
    io::write_file_atomic(dir + "/cohort.csv", cohort_csv);
    json eff = json::array();
    for (int r : co.effect_regions) eff.push_back({{"id", r}, {"name", b.labels.table.name_of(r)}});
    manifest["cohort"] = {
        {"groups", {{"0", "control"}, {"1", "patient"}}}, {"effect_mm", effect}, {"effect_regions", eff}};
  }
  if (!render.empty()) {
    RenderOptions ro;
    ro.title = "gcmap synthetic hemisphere: " + std::to_string(b.mesh.num_vertices()) + " vertices, " +
               std::to_string(base.regions) + " regions";
    render_surface_png(render_staged, b.mesh, label_colors(b.labels), ro);
  }
  manifest["seconds"] = {
      {"total", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
  write_json(dir + "/synth.json", manifest);
  staged.commit();
  std::cout << "wrote base hemisphere (" << b.mesh.num_vertices() << " vertices) to " << base_dir;
  if (n) std::cout << " and " << n << " subjects";
  std::cout << " in " << out << " (" << manifest["seconds"]["total"].get<double>() << " s)\n";
  return 0;
}

}  // namespace

Command add_synth_command(CLI::App& app) {
  struct Opts {
    std::string out, render, format = "freesurfer";
    SynthOptions so;
    SubjectOptions subj;
    int subjects = 0, cohort = 0;
    double effect = 0.4;
    SynthCohortOptions co;
    std::string effects;
    DifferenceOptions diff;
  };
  auto o = std::make_shared<Opts>();
  auto* c =
      app.add_subcommand("synth", "Generate synthetic hemispheres, subjects with ground truth, and cohorts");
  c->add_option("-o,--output", o->out, "output folder")->required();
  c->add_option("--vertices", o->so.vertices, "vertices of the base (1k .. 1M+)")
      ->check(CLI::Range(8, 20000000));
  c->add_option("--regions", o->so.regions, "number of parcels")->check(CLI::Range(2, 2000));
  c->add_option("--seed", o->so.seed, "random seed of the base");
  c->add_option(
       "--thin-strips", o->so.thin_strips,
       "long thin strip regions (strip_NN) along parcel boundaries, for testing maps that must not crowd")
      ->check(CLI::Range(0, 1000));
  c->add_option("--protrusions", o->so.protrusions,
                "finger-like protrusions inside parcels (their tips crowd maps)")
      ->check(CLI::Range(0, 2000));
  c->add_option("--fold-depth", o->so.fold_depth, "folding depth relative to the radius");
  c->add_option("--subjects", o->subjects, "number of subjects made from the base");
  c->add_option("--subject-vertices", o->subj.vertices, "vertices of each subject (default: as the base)");
  c->add_option("--warp", o->subj.warp, "amplitude of the smooth warp");
  c->add_option("--flips", o->subj.flips, "requested atlas-graph flips per subject");
  c->add_option("--long-contacts", o->diff.long_contacts,
                "per subject: regions laid along another pair's whole boundary")
      ->check(CLI::Range(0, 1000));
  c->add_option("--splits", o->diff.splits, "per subject: regions cut in two labels (NAME_b)")
      ->check(CLI::Range(0, 1000));
  c->add_option("--missing", o->diff.missing, "per subject: regions absent (grown over by their neighbours)")
      ->check(CLI::Range(0, 1000));
  c->add_option("--seed-jitter", o->subj.seed_jitter, "random jitter of the parcel seeds (radians)");
  c->add_option("--sphere-reg-error", o->subj.sphere_reg_error,
                "error of the written lh.sphere.reg (radians)");
  c->add_option("--cohort", o->cohort, "write a cohort of N subjects in two groups with lh.thickness");
  c->add_option("--effect", o->effect, "thickness effect (mm) in the patient group");
  c->add_option(
      "--effects", o->effects,
      "Cohen's d table per DK region for --cohort: a CSV, or 'ad' (compiled in: Alzheimer's thickness, "
      "data/effects/ad_thickness_dk.csv); default: ENIGMA epilepsy thickness");
  c->add_option("--base", o->co.base_surface,
                "with --cohort: grow the subjects from this surface (e.g. fsaverage5 lh.white)");
  c->add_option("--base-labels", o->co.base_labels, "the parcellation of --base (annot, .label.gii or CSV)");
  c->add_option("--base-sphere", o->co.base_sphere,
                "the spherical parameter of --base (default: its lh.sphere)");
  c->add_option("--effect-scale", o->co.effect_scale, "multiply every Cohen's d of --effects");
  c->add_option("--min-d", o->co.min_abs_d, "plant only regions with |d| at least this");
  c->add_option("--patients", o->co.patient_fraction, "fraction of patients in --cohort");
  c->add_option("--thickness-sd", o->co.thickness_sd, "between-subject SD of thickness (mm); the unit of d");
  c->add_option("--render", o->render, "also write a PNG preview of the base");
  c->add_option("--format", o->format,
                "freesurfer (lh.white + lh.aparc.annot), gifti (.surf.gii + .label.gii) or ply")
      ->check(CLI::IsMember({"freesurfer", "gifti", "ply"}));
  c->footer("Example: gcmap synth -o synth --vertices 150000 --subjects 2 --flips 3");
  return {c, [o, c] {
            return cmd_synth(o->out, o->so, o->subjects, o->subj, o->cohort, o->effect, o->render, o->format,
                             o->co, o->effects, o->diff, c->count("--effect") > 0);
          }};
}

}  // namespace gcmap::cli
