// Cohort registration from the library (issue 9): a subject's row does not depend on how many threads it had.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "gcmap/cohort/register_cohort.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/correspondence.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/synth/synth_cohort.hpp"
#include "test_support.hpp"

using namespace gcmap;
using gcmap::test::CliResult;
using gcmap::test::TempDir;

TEST(CohortRegister, SubjectRowIsTheSameWithOneOrTwoThreads) {
  TempDir d;
  SynthOptions base;
  base.vertices = 3000;
  SynthCohortOptions co;
  co.subjects = 2;
  co.subject.flips = 1;  // refinement and relaxation run
  write_synth_cohort(d / "study", base, co);
  const Study study = load_study(d / "study");
  ASSERT_EQ(study.subjects.size(), 2u);
  CohortRegisterOptions o;
  const CohortTemplate t = load_template(study.template_subject, o);
  for (const StudySubject& s : study.subjects) {
    o.threads_per_subject = 1;
    const SubjectResult one = register_subject(t, s, o, d / "one");
    o.threads_per_subject = 2;
    const SubjectResult two = register_subject(t, s, o, d / "two");
    ASSERT_EQ(one.data.rows(), t.input.mesh.num_vertices());
    ASSERT_EQ(one.data.rows(), two.data.rows());
    ASSERT_EQ(one.data.cols(), two.data.cols());
    long finite = 0;
    for (int i = 0; i < one.data.rows(); ++i)
      for (int j = 0; j < one.data.cols(); ++j) {
        const float a = one.data(i, j), b = two.data(i, j);
        ASSERT_TRUE((std::isnan(a) && std::isnan(b)) || a == b)
            << s.id << " vertex " << i << " attribute " << j;
        finite += std::isfinite(a);
      }
    EXPECT_GT(finite, one.data.size() / 2) << s.id;  // most of the row is carried, not NaN
    EXPECT_EQ(one.hash, two.hash);
    for (int k :
         {0, 1, 2, 4})  // flipped faces, Dice, refinement steps, distance to the truth (not the seconds)
      EXPECT_TRUE(one.diagnostics[k] == two.diagnostics[k]) << s.id << " diagnostic " << k;
    EXPECT_GT(one.diagnostics[1], 0.85) << s.id;  // Dice
    EXPECT_TRUE(std::isfinite(one.diagnostics[4])) << s.id;
  }
}

// `synth --base`: subjects grown from a real surface (fsaverage5 with its DK parcellation), registered back.
TEST(CohortRegister, SubjectsGrownFromFsaverage5RegisterNearTheirTruth) {
  GCMAP_DATA_OR_SKIP(root);
  TempDir d;
  SynthCohortOptions co;
  co.subjects = 2;
  co.patient_fraction = 0.5;
  co.effects = {{"precentral", -1.0}, {"superiortemporal", 0.1}};
  co.effect_scale = 4;
  co.base_surface = root + "/fsaverage5/surf/lh.white";
  co.base_labels = root + "/fsaverage5/label/lh.aparc_mics.annot";
  write_synth_cohort(d / "study", SynthOptions{}, co);
  const Study study = load_study(d / "study");
  ASSERT_EQ(study.subjects.size(), 2u);
  CohortRegisterOptions o;
  const CohortTemplate t = load_template(study.template_subject, o);
  ASSERT_EQ(t.input.mesh.num_vertices(), 10242);
  const Labels base = io::read_labels(co.base_labels, 10242);
  EXPECT_TRUE(t.labels.ids == base.ids);  // the template is fsaverage5 itself
  for (const StudySubject& s : study.subjects) {
    const SubjectResult r = register_subject(t, s, o, d / "out");
    EXPECT_GT(r.diagnostics[1], 0.9) << s.id;  // Dice of the DK labels carried back
    EXPECT_LT(r.diagnostics[4], 3.0)
        << s.id;  // mean distance to the true image, mm (fsaverage5 edges are 3 mm)
  }
  // The planted region is thinner in the patient (sub-002) than in the control, on the same template
  // vertices.
  const SubjectResult c = read_subject_result(subject_result_path(d / "out", "sub-001"));
  const SubjectResult p = read_subject_result(subject_result_path(d / "out", "sub-002"));
  const LabelEntry* pre = t.labels.table.find("precentral");
  ASSERT_NE(pre, nullptr);
  double dc = 0, dp = 0;
  int n = 0;
  for (int v = 0; v < 10242; ++v)
    if (t.labels.ids[v] == pre->id && std::isfinite(c.data(v, 0)) && std::isfinite(p.data(v, 0)))
      dc += c.data(v, 0), dp += p.data(v, 0), ++n;
  ASSERT_GT(n, 100);
  // planted: d = -1 × 4 × 0.3 mm = -1.2 mm; the subjects' own offsets have an SD of 0.18 mm each
  EXPECT_LT(dp / n, dc / n - 0.6) << dp / n << " vs " << dc / n;
  // Options the given base cannot honour are refused.
  co.subject.flips = 1;
  EXPECT_THROW(write_synth_cohort(d / "bad", SynthOptions{}, co), InvalidInputError);
}

// Subject folders in FreeSurfer, GIfTI and PLY (+ CSV labels) layouts give the same registrations.
TEST(CohortRegister, GiftiAndPlySubjectFoldersAreFound) {
  TempDir d;
  std::vector<std::vector<double>> diagnostics;
  for (const std::string fmt : {"freesurfer", "gifti", "ply"}) {
    const std::string study = d / fmt, out = d / (fmt + "-out");
    ASSERT_EQ(
        gcmap::test::run_cli("synth -o " + study + " --vertices 3000 --subjects 1 --format " + fmt).exit_code,
        0);
    // PLY and CSV carry no label names: the medial wall is named by its id.
    const CliResult r =
        gcmap::test::run_cli("cohort register " + study + " --subjects sub-001 --template base -o " + out +
                             " --no-gifti" + (fmt == "ply" ? " --cut 0" : ""));
    ASSERT_EQ(r.exit_code, 0) << fmt << ": " << r.output;
    diagnostics.push_back(read_subject_result(subject_result_path(out, "sub-001")).diagnostics);
  }
  for (int k : {0, 1, 2, 4}) {
    EXPECT_EQ(diagnostics[1][k], diagnostics[0][k]) << "gifti, diagnostic " << k;
    EXPECT_NEAR(diagnostics[2][k], diagnostics[0][k], 1e-4)
        << "ply (its own float rounding), diagnostic " << k;
  }
  EXPECT_GT(diagnostics[0][1], 0.85);
}

namespace {

// Registers the study's one subject as the cohort does and as 'gcmap register TEMPLATE SUBJECT' does, and
// expects the same correspondence, exactly. Returns the subject's result and the CLI's report.
std::pair<SubjectResult, nlohmann::json> expect_cohort_subject_equals_register(const std::string& study_dir,
                                                                               const std::string& work) {
  const Study study = load_study(study_dir);
  EXPECT_EQ(study.subjects.size(), 1u);
  CohortRegisterOptions o;
  o.gifti = false;
  const CohortTemplate t = load_template(study.template_subject, o);
  const StudySubject& s = study.subjects.at(0);
  SubjectResult r = register_subject(t, s, o, work + "/out");
  const auto& tf = study.template_subject.files;
  const CliResult cli = gcmap::test::run_cli("register " + tf.at("white") + " " + s.files.at("white") +
                                             " --labels-src " + tf.at("labels") + " --labels-tgt " +
                                             s.files.at("labels") + " --json -o " + work + "/pair");
  EXPECT_EQ(cli.exit_code, 0) << cli.output.substr(0, 2000);
  const Correspondence a =
      io::read_correspondence(work + "/out/subjects/" + s.id + "/correspondence.gcmcorr");
  const Correspondence b = io::read_correspondence(work + "/pair/correspondence.gcmcorr");
  EXPECT_EQ(a.source_vertices, b.source_vertices);
  EXPECT_EQ(a.target_vertices, b.target_vertices);
  EXPECT_TRUE(a.corners == b.corners);
  EXPECT_TRUE(a.weights == b.weights);
  return {std::move(r), nlohmann::json::parse(gcmap::test::read_text(work + "/pair/report.json"))};
}

}  // namespace

// A cohort subject is registered by the pipeline of 'gcmap register' (register_pair), from the template
// prepared once: its correspondence is the one 'gcmap register TEMPLATE SUBJECT' writes, exactly (refinement
// and the relaxation of both sides included).
TEST(CohortRegister, SubjectCorrespondenceIsTheOneGcmapRegisterWrites) {
  TempDir d;
  SynthOptions base;
  base.vertices = 8000;
  SynthCohortOptions co;
  co.subjects = 1;
  co.subject.flips = 2;
  write_synth_cohort(d / "study", base, co);
  const auto [r, report] = expect_cohort_subject_equals_register(d / "study", d.path);
  EXPECT_GT(r.diagnostics[2], 0) << "refinement ran";
}

// The same with subjects grown from fsaverage5 and its Glasser-360 labels, where V2, V3, 3a and DVT lie in
// two parts on both surfaces: the cohort finds the parts per pair as 'gcmap register' does (the template
// prepared again for it).
TEST(CohortRegister, LabelsInPartsAreConstrainedAsGcmapRegisterDoes) {
  GCMAP_DATA_OR_SKIP(root);
  TempDir d;
  const CliResult synth = gcmap::test::run_cli("synth -o " + d / "study" + " --cohort 1 --base " + root +
                                               "/fsaverage5/surf/lh.white --base-labels " + root +
                                               "/fsaverage5/label/lh.glasser-360_mics.annot");
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  const auto [r, report] = expect_cohort_subject_equals_register(d / "study", d.path);
  EXPECT_FALSE(report["label_parts"]["split"].empty()) << "the pair has labels in parts";
}
