// Cohort registration from the library (issue 9): a subject's row does not depend on how many threads it had.
#include <gtest/gtest.h>

#include <cmath>

#include "gcmap/cohort/register_cohort.hpp"
#include "gcmap/synth/synth_cohort.hpp"
#include "test_support.hpp"

using namespace gcmap;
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
        ASSERT_TRUE((std::isnan(a) && std::isnan(b)) || a == b) << s.id << " vertex " << i << " attribute " << j;
        finite += std::isfinite(a);
      }
    EXPECT_GT(finite, one.data.size() / 2) << s.id;  // most of the row is carried, not NaN
    EXPECT_EQ(one.hash, two.hash);
    for (int k : {0, 1, 2, 4})  // flipped faces, Dice, refinement steps, distance to the truth (not the seconds)
      EXPECT_TRUE(one.diagnostics[k] == two.diagnostics[k]) << s.id << " diagnostic " << k;
    EXPECT_GT(one.diagnostics[1], 0.85) << s.id;  // Dice
    EXPECT_TRUE(std::isfinite(one.diagnostics[4])) << s.id;
  }
}
