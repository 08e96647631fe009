#pragma once
// Whole-file reads for the format readers, with transparent gzip (guarded against decompression bombs).
#include <cstddef>
#include <string>

namespace gcmap::io {

/// Whole file contents; gzip-compressed files (by magic, not name) are inflated, at most 4 GiB, and refused
/// as soon as the first inflated block does not start like a supported format. Only regular files are read: a
/// FIFO, a device (/dev/zero) or a socket is an IoError before anything is read. Throws IoError.
std::string read_file_bytes(const std::string& path);
/// Changes the 4 GiB decompression limit (tests).
void set_inflate_limit_for_testing(size_t bytes);

}  // namespace gcmap::io
