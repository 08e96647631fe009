#pragma once
// The cohort store (HDF5, layout in docs/cohort.md): subjects × template vertices × attributes in float32
// with the template mesh, its labels, the subject table and per-subject diagnostics; its one in-memory type,
// its one reader and its one (streaming) writer; and the per-subject result file a registration job writes
// (the unit of resumption and of atomic writing). All HDF5 calls are serialised by one lock (Debian's libhdf5
// is not built thread-safe).
#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"

namespace gcmap {

/// Diagnostics of one subject, in store order (NaN when not measured).
const std::vector<std::string>&
cohort_diagnostic_names();  // flipped_faces, dice, refinement_steps, seconds, truth_error_mean

/// What a store holds before any subject is registered: all the streaming writer needs up front.
struct CohortStoreHeader {
  std::string template_name;
  Mesh template_mesh;      ///< input indexing
  Labels template_labels;  ///< #V ids (-1 unlabelled) and the table (the file keeps ids and names only)
  std::vector<std::string> attributes;                    ///< A names
  std::vector<std::string> subject_ids, groups;           ///< S each
  std::map<std::string, std::vector<double>> covariates;  ///< per name, one value per subject (NaN missing)
};

/// A whole store in memory: the header and every subject's row. The one type both cohort registration
/// (through CohortStoreWriter, row by row) and the learning and statistics stages (read_cohort_store) use.
struct CohortStore : CohortStoreHeader {
  Eigen::VectorXi status;  ///< S, 1 done, 0 failed or missing (its data NaN); empty reads as all done
  std::vector<std::string> hashes;  ///< S content hashes ("" unknown); empty when the file has none
  std::map<std::string, std::vector<double>>
      diagnostics;                    ///< per name S values (NaN not measured); may be empty
  std::vector<Eigen::MatrixXf> data;  ///< A matrices S×V (NaN where a template vertex has no image)

  int subjects() const { return static_cast<int>(subject_ids.size()); }
  int vertices() const { return template_mesh.num_vertices(); }
  /// Index of an attribute by name; throws InvalidInputError listing the names when absent.
  int attribute(const std::string& name) const;
};

/// One subject's result: #template V × A values, diagnostics (cohort_diagnostic_names() order) and its
/// content hash.
struct SubjectResult {
  std::string id, hash;
  Eigen::MatrixXf data;
  std::vector<double> diagnostics;
};

/// Streaming writer of OUT/cohort.h5: the file is built under a temporary name and renamed by commit(); /data
/// rows not written read as NaN with status 0. Memory does not depend on the subject count. Throws IoError
/// naming the file on any HDF5 failure; a writer destroyed without commit() removes its temporary.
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

/// Reads OUT/cohort.h5 whole. Tolerates what older or foreign writers leave out (no status: all done; no
/// hash, label table or diagnostics: empty; fixed-length strings). Throws IoError naming the file and the
/// dataset (missing, wrong type or shape, version ≠ 1) and before allocating an implausible S×V×A.
CohortStore read_cohort_store(const std::string& path);

/// Writes `c` through CohortStoreWriter (atomically). Rows whose status is not 1 are stored as not done (NaN,
/// status 0); diagnostics outside cohort_diagnostic_names() are not stored. InvalidInputError on a shape
/// mismatch.
void write_cohort_store(const std::string& path, const CohortStore& c);

/// The per-subject file (HDF5: /data V×A float32, attributes id, hash, and /diagnostics/<name> scalars),
/// written atomically.
void write_subject_result(const std::string& path, const SubjectResult& r);
/// Reads it back; IoError naming the file when it is missing or malformed.
SubjectResult read_subject_result(const std::string& path);
/// The stored hash of a per-subject file, or "" when it is absent or unreadable (cheap: the data are not
/// read).
std::string subject_result_hash(const std::string& path);

}  // namespace gcmap
