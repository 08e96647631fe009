#pragma once
// The cohort store (HDF5, layout in /work/cohort-store.md and docs/cohort.md): subjects × template vertices ×
// attributes in float32 with the template mesh, its labels, the subject table and per-subject diagnostics; and the
// per-subject result file a registration job writes (the unit of resumption and of atomic writing).
// All HDF5 calls are serialised by one lock (Debian's libhdf5 is not built thread-safe).
#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"

namespace gcmap {

/// Diagnostics of one subject, in store order (NaN when not measured).
const std::vector<std::string>& cohort_diagnostic_names();  // flipped_faces, dice, refinement_steps, seconds, truth_error_mean

struct CohortStoreHeader {
  std::string template_name;
  Mesh template_mesh;                 ///< input indexing
  Labels template_labels;             ///< #V ids (-1 unlabelled) and the table
  std::vector<std::string> attributes;
  std::vector<std::string> subject_ids, groups;
  std::map<std::string, std::vector<double>> covariates;  ///< per name, one value per subject
};

/// One subject's result: #template V × A values, diagnostics (cohort_diagnostic_names() order) and its content hash.
struct SubjectResult {
  std::string id, hash;
  Eigen::MatrixXf data;
  std::vector<double> diagnostics;
};

/// Streaming writer of OUT/cohort.h5: the file is built under a temporary name and renamed by commit(); /data rows
/// not written read as NaN with status 0. Memory does not depend on the subject count. Throws IoError naming the
/// file on any HDF5 failure; a writer destroyed without commit() removes its temporary.
class CohortStoreWriter {
 public:
  CohortStoreWriter(const std::string& path, const CohortStoreHeader& header);
  ~CohortStoreWriter();
  CohortStoreWriter(const CohortStoreWriter&) = delete;
  CohortStoreWriter& operator=(const CohortStoreWriter&) = delete;
  /// Writes row `row` (data #V × A, NaN allowed) and marks it done. InvalidInputError on a shape mismatch.
  void write_subject(int row, const SubjectResult& r);
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The per-subject file (HDF5: /data V×A float32, attributes id, hash, and /diagnostics/<name> scalars), written
/// atomically.
void write_subject_result(const std::string& path, const SubjectResult& r);
/// Reads it back; IoError naming the file when it is missing or malformed.
SubjectResult read_subject_result(const std::string& path);
/// The stored hash of a per-subject file, or "" when it is absent or unreadable (cheap: the data are not read).
std::string subject_result_hash(const std::string& path);

}  // namespace gcmap
