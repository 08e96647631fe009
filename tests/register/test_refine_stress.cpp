// Bounded work of refinement (issue 17): a generated pair with many non-local differences and fine regions is
// refined and registered in a child process whose peak memory (getrusage via wait4) must stay below a stated
// multiple of a single registration's, measured the same way.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <functional>

#include "gcmap/prepare/prepare.hpp"
#include "gcmap/register/refine_graphs.hpp"
#include "gcmap/register/register_surfaces.hpp"
#include "gcmap/synth/synth_differences.hpp"

using namespace gcmap;

namespace {

// Runs `work` in a child; returns its peak resident set (kB) and sets `status` to its exit code (-1 if
// killed).
long child_peak_kb(const std::function<int()>& work, int& status) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    int code = 3;
    try {
      code = work();
    } catch (...) {
      code = 4;
    }
    _exit(code);
  }
  int st = 0;
  rusage ru{};
  if (pid < 0 || wait4(pid, &st, 0, &ru) != pid) return -1;
  status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return ru.ru_maxrss;
}

constexpr int kVertices = 10000, kRegions = 150;

}  // namespace

TEST(RefineStress, PeakMemoryStaysWithinThreeSingleRegistrations) {
  SynthOptions base;
  base.vertices = kVertices;
  base.regions = kRegions;
  // One registration of a consistent pair of the same size (the base onto itself): the unit of memory.
  int single_status = -1;
  const long single = child_peak_kb(
      [&] {
        const SynthSurface b = synth_hemisphere(base);
        const LabeledSurface s = prepare_labeled_surface(b.mesh, b.labels).surface;
        const Registration r = register_surfaces(s, s);
        return r.h_checks.flipped == 0 ? 0 : 1;
      },
      single_status);
  ASSERT_EQ(single_status, 0);
  ASSERT_GT(single, 0);
  // The stress pair: flips plus long contacts, splits and missing regions, refined (local moves, then the
  // merge fallback) and registered.
  int stress_status = -1;
  const long stress = child_peak_kb(
      [&] {
        const SynthSurface b = synth_hemisphere(base);
        SubjectOptions so;
        so.flips = 12;
        so.seed = 11;
        SynthSubject sub = synth_subject(base, so);
        DifferenceOptions d;
        d.long_contacts = 6, d.splits = 4, d.missing = 4;
        if (plant_differences(sub.surface.mesh, sub.surface.sphere, sub.surface.labels, d).size() < 10)
          return 5;
        LabeledSurface src = prepare_labeled_surface(sub.surface.mesh, sub.surface.labels).surface;
        LabeledSurface tgt = prepare_labeled_surface(b.mesh, b.labels).surface;
        const RefineReport rr = refine_pair(src, tgt);
        if (!rr.consistent) return 6;
        if (rr.attempts > RefineOptions{}.max_attempts) return 7;
        const Registration r = register_surfaces(src, tgt);
        return r.h_checks.flipped == 0 ? 0 : 1;
      },
      stress_status);
  EXPECT_EQ(stress_status, 0)
      << "1 folds, 5 too few differences planted, 6 not consistent, 7 attempts over the cap";
  std::printf("peak memory: single registration %ld kB, refined stress pair %ld kB (%.2fx)\n", single, stress,
              static_cast<double>(stress) / single);
  EXPECT_LT(stress, 3 * single) << "refinement used more than 3x a single registration's peak memory";
}
