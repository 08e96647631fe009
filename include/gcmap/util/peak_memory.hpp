#pragma once
// The process's peak memory, for the stage profile the commands report (issue 27: bytes per vertex per
// stage).

namespace gcmap {

/// Peak resident set size of this process so far, in MB (getrusage's ru_maxrss; 0 where unavailable).
/// Monotone: read after each stage, the increase is what that stage added on top of everything before it.
double peak_resident_megabytes();

}  // namespace gcmap
