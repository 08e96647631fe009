#pragma once
// Cohort registration (METHOD §8, issue 9): the template registered onto every subject (refinement, intrinsic
// maps, relaxation, as `gcmap register`), or through FreeSurfer's sphere.reg, or the unconstrained disk map;
// each subject's attributes carried onto the template vertices; one result per subject, then the HDF5 store.
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gcmap/cohort/cohort_store.hpp"
#include "gcmap/cohort/study.hpp"
#include "gcmap/graph/atlas_graph.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/register/align_features.hpp"

namespace gcmap {

enum class CohortMethod { Intrinsic, Sphere, Disk };
const char* cohort_method_name(CohortMethod m);
/// "intrinsic" | "sphere" | "disk"; InvalidInputError otherwise.
CohortMethod parse_cohort_method(const std::string& name);

struct CohortRegisterOptions {
  CohortMethod method = CohortMethod::Intrinsic;
  std::vector<std::string> cut;  ///< medial-wall labels (prepare's defaults when empty)
  int relax_range = 2;           ///< relaxation of virtual curves (0: off)
  /// In-region alignment of folding features after the relaxation (PairOptions::align; none when empty).
  std::vector<FeatureKind> align;
  bool gifti = true;  ///< also write OUT/subjects/<id>/<attribute>.shape.gii
  /// Threads one subject may use: its attributes are computed alongside its registration and the regions of
  /// the maps solved in parallel. 0: all hardware threads (register_subject), or the hardware threads divided
  /// among the subjects registered at once (register_cohort). Results do not depend on it (not part of the
  /// hash).
  int threads_per_subject = 0;
  /// Throws InvalidInputError for a relax_range outside 0..3 (register_cohort calls it before any work).
  void validate() const;
};

/// The template, read and prepared once (shared read-only by the workers).
struct CohortTemplate {
  StudySubject subject;
  io::SurfaceFile input;
  Labels labels;
  PreparedSurface prepared;
  std::optional<AtlasGraph> graph;  ///< atlas graph of `prepared` (not for the sphere method)
  std::optional<Mesh> sphere;       ///< its ?h.sphere when present (the truth of synthetic cohorts)
  std::string hash;                 ///< of its files
};
/// Throws IoError / InvalidInputError / TopologyError naming the template and the file.
CohortTemplate load_template(const StudySubject& s, const CohortRegisterOptions& o);

/// Content hash (hex) of the subject's input files, the template's, the options and the store layout version.
/// Throws IoError when a file cannot be read.
std::string subject_hash(const CohortTemplate& t, const StudySubject& s, const CohortRegisterOptions& o);

/// Registers the template onto subject `s` and carries its attributes (cohort_attribute_names()) onto the
/// template vertices: #V_template × A, NaN where the template vertex has no image. Writes OUT/subjects/<id>/
/// with correspondence.gcmcorr, the .shape.gii files and, last (atomically), result.h5. Throws a gcmap::Error
/// whose message starts with the subject id and names the file at fault. `hash`: subject_hash(t, s, o) when
/// the caller has it already (empty: computed here).
SubjectResult register_subject(const CohortTemplate& t, const StudySubject& s, const CohortRegisterOptions& o,
                               const std::string& out, const std::string& hash = {});

std::string subject_result_path(const std::string& out, const std::string& id);

struct CohortRunReport {
  int subjects = 0, done = 0, skipped = 0, failed = 0;
  std::vector<std::pair<std::string, std::string>> failures;  ///< id, one-line reason
  double seconds = 0;
  std::string store;
};

/// The run report as `gcmap cohort register --json` prints it: store, method, subjects, done, skipped,
/// failed, failures [{subject, error}], seconds.
nlohmann::json cohort_run_report_to_json(const CohortRunReport& r, CohortMethod method);

/// Every subject (threads workers; skipping those whose result.h5 carries the same hash), then gather_cohort
/// with the hashes checked (a result another study's run left in OUT is never gathered). Before any work: the
/// template is loaded, no output may be one of the study's input files (check_cohort_outputs), and the run
/// takes an exclusive lock on OUT (flock on the folder): a second `cohort register` into the same folder at
/// once is refused with an IoError, never mixed. A run refused for its template or outputs creates nothing
/// (no OUT/subjects/). `progress(done_or_failed, total)` is called after each subject (from the calling
/// thread's lock; may be empty).
CohortRunReport register_cohort(const Study& study, const CohortRegisterOptions& o, const std::string& out,
                                int threads,
                                const std::function<void(int, int, const std::string&)>& progress = {});

/// Refuses (InvalidInputError naming both) any file the run writes into `out` that is one of the study's
/// input files (a subject's thickness kept under OUT/subjects/<id>/, by any path or link).
void check_cohort_outputs(const Study& study, const std::string& out, const CohortRegisterOptions& o);

/// Builds OUT/cohort.h5 from the per-subject results (streaming: one subject in memory); a subject without a
/// result (or with a stale hash when check_hash) is a status-0 NaN row; `known_hashes` (per subject, ""
/// unknown) saves hashing the inputs again. Returns how many rows were filled.
int gather_cohort(const Study& study, const CohortTemplate& t, const CohortRegisterOptions& o,
                  const std::string& out, bool check_hash = true,
                  const std::vector<std::string>& known_hashes = {});

}  // namespace gcmap
