// Writes a per-subject result file (HDF5) into the folder argv[1] through the installed gcmap::cohort, reads
// it back and exit 0 when every value, the id, the hash and the diagnostics survive the round trip.
#include <cstdio>
#include <filesystem>
#include <gcmap/cohort/cohort_store.hpp>
#include <string>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::string path = (std::filesystem::path(argv[1]) / "subject.h5").string();
  gcmap::SubjectResult r;
  r.id = "sub-01";
  r.hash = "0123456789abcdef";
  r.data.resize(7, 3);
  for (int i = 0; i < r.data.size(); ++i) r.data(i) = 0.25f * static_cast<float>(i) - 1.0f;
  for (std::size_t d = 0; d < gcmap::cohort_diagnostic_names().size(); ++d) r.diagnostics.push_back(1.5 * d);
  gcmap::write_subject_result(path, r);
  const gcmap::SubjectResult back = gcmap::read_subject_result(path);
  std::printf("%s: %d×%d values, %zu diagnostics, hash %s\n", back.id.c_str(),
              static_cast<int>(back.data.rows()), static_cast<int>(back.data.cols()), back.diagnostics.size(),
              gcmap::subject_result_hash(path).c_str());
  const bool ok = back.id == r.id && back.hash == r.hash && gcmap::subject_result_hash(path) == r.hash &&
                  back.data.rows() == 7 && back.data.cols() == 3 && back.data == r.data &&
                  back.diagnostics == r.diagnostics;
  return ok ? 0 : 1;
}
