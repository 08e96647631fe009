#pragma once
// Limits a reader checks before it allocates or blocks, and the names errors use for staged outputs (issue
// 24). Defined in src/io/limits.cpp; public_name in src/io/temporaries.cpp, next to the temporary names it
// reads.
#include <string>

namespace gcmap::io {

/// Refuses anything but an existing regular file, without blocking (a FIFO is refused, not waited on):
/// IoError "PATH: no such WHAT", "... is a folder", "... is not a regular file". For readers that hand the
/// name to a library (HDF5's H5Fis_hdf5 blocks on a FIFO).
void require_regular_file(const std::string& path, const std::string& what = "file");

/// Largest single allocation a reader makes from counts in a file's header: the machine's physical memory, or
/// the environment variable GCMAP_MAX_BYTES (bytes). Checked before allocating, so that a damaged or hostile
/// header fails naming the file instead of "out of memory".
unsigned long long max_allocation_bytes();
/// IoError "FILE: WHAT need N MiB, more than the limit of M MiB (GCMAP_MAX_BYTES)" when `bytes` exceeds the
/// limit.
void check_allocation(const std::string& file, const std::string& what, long double bytes);

/// `path` as the user named it: the hidden staging folders (".gcmap-PID-RANDOM.tmp",
/// ".NAME.gcmap-PID-RANDOM.tmp") and temporary names (".NAME.gcmap-PID-RANDOM.tmp.EXT") in it replaced by
/// what they stand for, so that an error while writing a staged output names the output
/// ("out/frame_001.png"), not the staging path.
std::string public_name(const std::string& path);

}  // namespace gcmap::io
