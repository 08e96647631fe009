#pragma once
// A run's outputs, appearing together or not at all. Every output is first written into a hidden staging
// folder
// (".gcmap-PID-RANDOM.tmp") inside the nearest existing folder above its destination; commit() then renames
// every staged file into place while holding an exclusive lock (flock) on that folder, with SIGINT, SIGTERM
// and SIGHUP held back. So:
//  - a run that fails or is stopped before commit() leaves nothing (not even an empty output folder);
//  - two runs into one folder do not mix: each moves its whole set under the lock, the later set replaces the
//    earlier one file by file;
//  - a re-run over an older result either replaces every file of the set or none.
// Files of an older set that the new run does not write stay where they are, except those a sweep names
// (frames: a run of 20 frames after one of 300 leaves 20). Outputs never replace an input: file() and
// folder() refuse an output that is one of the inputs given to protect_inputs (the same file, by any path or
// link). A run killed with SIGKILL leaves its staging folder, which the next run into that folder removes
// (io::remove_stale_temporaries).
#include <map>
#include <string>
#include <vector>

namespace gcmap::io {

class OutputSet {
 public:
  OutputSet() = default;
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  /// Removes the staging folders unless commit() ran.
  ~OutputSet();

  /// Where to write the output whose final path is `final_path`, now. Checks the destination first (a folder,
  /// a FIFO or a device is an IoError, see resolve_output); call it for every output before any work.
  std::string file(const std::string& final_path);
  /// The same for an output folder the run writes a tree into: returns the folder to write into now.
  std::string folder(const std::string& final_folder);
  /// Inputs of the run that no output may replace: an output (given before or after) that is one of them, or
  /// a folder output holding one of them, is an InvalidInputError naming both. Empty names are ignored.
  void protect_inputs(const std::vector<std::string>& inputs);
  /// At commit, files in `final_folder` named PREFIX*SUFFIX that this set does not write are removed (under
  /// the same lock), so that a set of numbered files (frames) is never mixed with an older or concurrent
  /// run's.
  void sweep(const std::string& final_folder, const std::string& prefix, const std::string& suffix);
  /// Moves every staged file into place (see above). Throws IoError; on failure the staged files that were
  /// not yet moved are removed.
  void commit();

 private:
  struct Stage {
    std::string root;     ///< the existing folder the outputs go under
    std::string staging;  ///< the hidden staging folder inside it
  };
  Stage& stage_for(const std::string& existing_folder);
  std::string staged_path(const std::string& final_path, bool is_folder);
  void check_not_an_input(const std::string& final_path, bool is_folder) const;
  std::vector<Stage> stages_;
  std::vector<std::string> inputs_;
  std::vector<std::pair<std::string, bool>> outputs_;  ///< final paths given so far (folder or not)
  struct Sweep {
    std::string folder, prefix, suffix;
  };
  std::vector<Sweep> sweeps_;
  bool committed_ = false;
};

}  // namespace gcmap::io
