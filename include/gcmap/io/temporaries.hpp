#pragma once
// Temporary files and staging folders of gcmap's naming (".NAME.gcmap-PID-RANDOM.tmp[.EXT]"), recorded so
// that a signal handler removes them; stale ones of dead processes are removed on the next write into their
// folder. The machinery under write_file_atomic and OutputSet (output_set.hpp).
#include <string>

namespace gcmap::io {

/// Temporary path next to `path` (".NAME.gcmap-PID-RANDOM.tmp.EXT") for writers that must go through a
/// library call taking a file name. It is recorded so that clean_temporaries_on_signals can remove it;
/// commit_temp or discard_temp releases it.
std::string temp_path_for(const std::string& path);
/// Renames `tmp` to `path` (through resolve_output), removing `tmp` and throwing IoError with the system's
/// reason on failure.
void commit_temp(const std::string& tmp, const std::string& path);
/// Removes a temporary file or staging folder (if it exists) and forgets it.
void discard_temp(const std::string& tmp);
/// Hidden staging folder next to `folder` (".NAME.gcmap-PID-RANDOM.tmp"), recorded like a temporary file; the
/// caller creates it. The signal handler removes it with everything in it.
std::string staging_folder_for(const std::string& folder);
/// Hidden staging folder inside `folder` (".gcmap-PID-RANDOM.tmp"), recorded the same way; the caller creates
/// it.
std::string staging_folder_in(const std::string& folder);

/// Installs handlers for SIGINT, SIGTERM, SIGHUP and SIGXFSZ (those not ignored) that remove every live
/// temporary of this process, then re-raise the signal (so the exit status still tells the signal).
void clean_temporaries_on_signals();
/// Removes the temporaries and staging folders of gcmap's naming in `folder` whose process no longer runs.
/// Returns how many were removed. Called once per folder by temp_path_for and staging_folder_for.
int remove_stale_temporaries(const std::string& folder);

}  // namespace gcmap::io
