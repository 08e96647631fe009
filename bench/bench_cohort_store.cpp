// Throughput of the cohort store writer: S subjects × V vertices × A attributes of float32 streamed into
// OUT/cohort.h5 one subject at a time (as gather_cohort does), then committed. Prints MB/s.
//   gcmap_bench_cohort_store DIR [S=100] [V=140000] [A=19]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "gcmap/cohort/cohort_store.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DIR [subjects] [vertices] [attributes]\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  const int S = argc > 2 ? std::atoi(argv[2]) : 100, V = argc > 3 ? std::atoi(argv[3]) : 140000,
            A = argc > 4 ? std::atoi(argv[4]) : 19;
  std::filesystem::create_directories(dir);
  gcmap::CohortStoreHeader h;
  h.template_name = "bench";
  h.template_mesh.V = Eigen::MatrixX3d::Random(V, 3);
  h.template_mesh.F = Eigen::MatrixX3i::Zero(2 * V, 3);
  h.template_labels.ids = Eigen::VectorXi::Zero(V);
  for (int a = 0; a < A; ++a) h.attributes.push_back("a" + std::to_string(a));
  for (int s = 0; s < S; ++s)
    h.subject_ids.push_back("sub-" + std::to_string(s)), h.groups.push_back("control");
  gcmap::SubjectResult r;
  r.data = Eigen::MatrixXf::Random(V, A);
  r.diagnostics.assign(gcmap::cohort_diagnostic_names().size(), 0.0);
  r.hash = "0123456789abcdef";
  const auto t0 = std::chrono::steady_clock::now();
  {
    gcmap::CohortStoreWriter w(dir + "/cohort.h5", h);
    for (int s = 0; s < S; ++s) {
      r.id = h.subject_ids[s];
      r.data(0, 0) = static_cast<float>(s);
      w.write_subject(s, r);
    }
    w.commit();
  }
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double mb = static_cast<double>(S) * V * A * 4 / 1e6;
  std::printf("wrote %d x %d x %d float32 (%.0f MB of /data) in %.2f s: %.0f MB/s; file %.0f MB\n", S, V, A,
              mb, sec, mb / sec, std::filesystem::file_size(dir + "/cohort.h5") / 1e6);
  return 0;
}
