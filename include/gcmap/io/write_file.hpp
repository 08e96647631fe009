#pragma once
// Atomic whole-file writes (a temporary next to the output, then rename), and where an output path is
// written.
#include <string>
#include <string_view>

namespace gcmap::io {

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, then rename. Gzip-compresses
/// when the path ends in ".gz". Throws IoError naming the file and the system's reason (disk full, file-size
/// limit, ...); never leaves a partial file behind. See resolve_output for special paths.
void write_file_atomic(const std::string& path, std::string_view bytes);

/// Where an output named `path` is written. A path that does not exist, or a regular file, is itself; a
/// symbolic link to a regular file (or a dangling one) is written through (the file it names is replaced, the
/// link stays). A folder, a FIFO, a device (/dev/stdout, /dev/null) or a socket is refused with an IoError:
/// outputs are regular files written atomically.
std::string resolve_output(const std::string& path);

}  // namespace gcmap::io
