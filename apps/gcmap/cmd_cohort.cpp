// gcmap cohort register | register-one | gather
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "common.hpp"
#include "gcmap/cohort/cohort_page.hpp"
#include "gcmap/cohort/register_cohort.hpp"
#include "gcmap/errors.hpp"

namespace fs = std::filesystem;

namespace gcmap::cli {
namespace {

struct CohortOpts {
  std::string study, out, template_id, hemi = "lh", labels = "aparc", method = "intrinsic", subjects_dir,
                                       subject;
  std::vector<std::string> subject_list, cut;
  int threads = 1, relax_range = 2;
  std::string align = "none";
  bool as_json = false, no_gifti = false, html = false;
};

Study open_study(const CohortOpts& o, CohortRegisterOptions& ro) {
  StudyOptions so;
  so.template_id = o.template_id;
  so.hemi = o.hemi;
  so.labels = o.labels;
  so.subjects_dir = o.subjects_dir;
  so.subject_list = o.subject_list;
  ro.method = parse_cohort_method(o.method);
  ro.cut = o.cut;
  ro.relax_range = o.relax_range;
  ro.align = parse_feature_kinds(o.align);
  ro.gifti = !o.no_gifti;
  return load_study(o.study, so);
}

int cmd_register_cohort(const CohortOpts& o) {
  CohortRegisterOptions ro;
  const Study study = open_study(o, ro);
  const bool tty = isatty(STDERR_FILENO) && !o.as_json;
  const auto t0 = std::chrono::steady_clock::now();
  auto progress = [&](int done, int total, const std::string& failure) {
    if (!failure.empty()) std::cerr << (tty ? "\r\033[K" : "") << "gcmap: error: " << failure << "\n";
    if (!tty) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int width = 30, fill = total ? done * width / total : width;
    std::fprintf(stderr, "\r[%s%s] %d/%d  %.0f s, ETA %.0f s", std::string(fill, '#').c_str(),
                 std::string(width - fill, '.').c_str(), done, total, el,
                 done ? el / done * (total - done) : 0.0);
    if (done == total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  };
  const CohortRunReport r = register_cohort(study, ro, o.out, o.threads, progress);
  if (o.html) write_cohort_page(o.out + "/cohort.html", study, o.out, o.method);
  if (o.as_json) {
    std::cout << cohort_run_report_to_json(r, ro.method).dump(2) << "\n";
  } else {
    std::cout << "cohort of " << r.subjects << " subjects (template " << study.template_subject.id << ", "
              << o.method << "): " << r.done << " registered, " << r.skipped << " already done, " << r.failed
              << " failed, in " << r.seconds << " s; wrote " << r.store << "\n";
    for (const auto& [id, why] : r.failures) std::cout << "  failed: " << id << ": " << why << "\n";
  }
  return r.failed ? 1 : 0;
}

int cmd_register_one(const CohortOpts& o) {
  CohortRegisterOptions ro;
  const Study study = open_study(o, ro);
  const StudySubject* s = nullptr;
  for (const auto& x : study.subjects)
    if (x.id == o.subject) s = &x;
  if (!s) throw InvalidInputError(o.study + ": no subject '" + o.subject + "' in the study");
  const CohortTemplate t = load_template(study.template_subject, ro);
  const std::string p = subject_result_path(o.out, s->id);
  if (subject_result_hash(p) == subject_hash(t, *s, ro)) {
    std::cout << s->id << ": already done (" << p << ")\n";
    return 0;
  }
  try {
    const SubjectResult r = register_subject(t, *s, ro, o.out);
    std::cout << s->id << ": registered in " << r.diagnostics[3] << " s (Dice " << r.diagnostics[1]
              << "); wrote " << p << "\n";
  } catch (...) {
    std::error_code ec;
    fs::remove(p, ec);
    throw;
  }
  return 0;
}

int cmd_gather(const CohortOpts& o) {
  CohortRegisterOptions ro;
  const Study study = open_study(o, ro);
  const CohortTemplate t = load_template(study.template_subject, ro);
  const int filled = gather_cohort(study, t, ro, o.out, true);
  const int missing = static_cast<int>(study.subjects.size()) - filled;
  std::cout << "wrote " << o.out << "/cohort.h5: " << filled << " of " << study.subjects.size()
            << " subjects";
  if (missing) std::cout << " (" << missing << " without an up-to-date result: status 0)";
  std::cout << "\n";
  return missing ? 1 : 0;
}

void common_options(CLI::App* c, CohortOpts& o) {
  c->add_option("STUDY", o.study,
                "participants table (.tsv/.csv), a folder with participants.tsv (e.g. from synth --cohort), "
                "or a SUBJECTS_DIR")
      ->required();
  c->add_option("-o,--output", o.out, "output folder (cohort.h5, subjects/<id>/)")->required();
  c->add_option("--template", o.template_id,
                "template subject (default: base/ of a synth folder, else the first)");
  c->add_option("--hemi", o.hemi, "hemisphere prefix of the files (lh, rh)");
  c->add_option("--labels", o.labels, "constraint parcellation label/HEMI.NAME.annot")->default_str("aparc");
  c->add_option("--method", o.method,
                "intrinsic (refinement, intrinsic maps, relaxation) | sphere (?h.sphere.reg) | disk")
      ->check(CLI::IsMember({"intrinsic", "sphere", "disk"}));
  c->add_option("--subjects-dir", o.subjects_dir,
                "folder of the subject folders (default: the study's folder)");
  c->add_option("--subjects", o.subject_list, "subjects of a SUBJECTS_DIR (default: every folder with surf/)")
      ->delimiter(',');
  c->add_option("--cut", o.cut, "medial-wall labels (as for prepare)")->delimiter(',');
  c->add_option("--relax-range", o.relax_range, "relaxation of virtual curves (0: off)")
      ->check(CLI::Range(0, 3));
  c->add_option("--align", o.align,
                "in-region alignment of folding features: sulc, curv, sulc,curv or none (as register)");
  c->add_flag("--no-gifti", o.no_gifti, "do not write the per-subject .shape.gii files");
}

}  // namespace

Command add_cohort_command(CLI::App& app) {
  auto o = std::make_shared<CohortOpts>();
  auto* c = app.add_subcommand(
      "cohort", "Register one template onto every subject of a study and build the HDF5 cohort store");
  c->require_subcommand(1);
  auto* reg = c->add_subcommand("register", "Every subject (parallel, resumable), then OUT/cohort.h5");
  common_options(reg, *o);
  reg->add_option("-j,--jobs", o->threads, "subjects registered at the same time")->check(CLI::Range(1, 256));
  reg->add_flag("--json", o->as_json, "print the summary as JSON");
  reg->add_flag(
      "--html", o->html,
      "also write OUT/cohort.html: the template with mean attributes (Niivue), per-subject diagnostics");
  reg->footer("Example: gcmap synth -o study --cohort 20 && gcmap cohort register study -o study-out -j 2");
  auto* one = c->add_subcommand("register-one",
                                "One subject: OUT/subjects/<id>/ (a cluster job; see workflow/Snakefile)");
  common_options(one, *o);
  one->add_option("--subject", o->subject, "participant_id")->required();
  auto* gat =
      c->add_subcommand("gather", "OUT/cohort.h5 from the per-subject results (exit 1 if some are missing)");
  common_options(gat, *o);
  return {c, [o, reg, one] {
            if (*reg) return cmd_register_cohort(*o);
            if (*one) return cmd_register_one(*o);
            return cmd_gather(*o);
          }};
}

}  // namespace gcmap::cli
