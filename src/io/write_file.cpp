#include "gcmap/io/write_file.hpp"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "gcmap/errors.hpp"
#include "gcmap/io/file_names.hpp"
#include "gcmap/io/limits.hpp"
#include "gcmap/io/temporaries.hpp"

namespace gcmap::io {

namespace fs = std::filesystem;

std::string resolve_output(const std::string& path) {
  std::error_code ec;
  const fs::file_status link = fs::symlink_status(path, ec);
  if (ec || !fs::exists(link)) return path;
  const fs::file_status st = fs::status(path, ec);
  if (fs::is_directory(st)) throw IoError(path + ": is a folder; give a file name for this output");
  if (fs::exists(st) && !fs::is_regular_file(st))
    throw IoError(path +
                  ": is not a regular file (a FIFO, device or socket); gcmap writes regular files only, "
                  "atomically: write to a file, then copy it (e.g. gcmap ... -o out.ply && cat out.ply)");
  if (fs::is_symlink(link)) {
    // A symlink to a regular file (or a dangling one): write through it, replacing the file it names.
    fs::path target = fs::read_symlink(path, ec);
    if (ec) throw IoError(path + ": cannot read the symbolic link: " + ec.message());
    if (target.is_relative()) target = fs::path(path).parent_path() / target;
    return resolve_output(target.string());
  }
  return path;
}

void write_file_atomic(const std::string& path, std::string_view bytes) {
  const std::string tmp = temp_path_for(path);
  bool ok = false;
  int err = 0;
  if (ends_with(path, ".gz")) {
    gzFile gz = gzopen(tmp.c_str(), "wb6");
    if (gz) {
      ok = true;
      size_t done = 0;
      while (done < bytes.size() && ok) {
        const unsigned chunk = static_cast<unsigned>(std::min<size_t>(bytes.size() - done, 1u << 30));
        ok = gzwrite(gz, bytes.data() + done, chunk) == static_cast<int>(chunk);
        done += chunk;
      }
      if (!ok) err = errno;
      const bool closed = gzclose(gz) == Z_OK;
      if (ok && !closed) err = errno;
      ok = closed && ok;
    } else {
      err = errno;
    }
  } else {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (f) {
      ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
      if (!ok) err = errno;
      const bool closed = std::fclose(f) == 0;
      if (ok && !closed) err = errno;
      ok = closed && ok;
    } else {
      err = errno;
    }
  }
  if (!ok) {
    discard_temp(tmp);
    throw IoError(public_name(path) + ": cannot write: " + (err ? std::strerror(err) : "unknown error") +
                  (err == EFBIG ? " (the file-size limit, ulimit -f)" : ""));
  }
  commit_temp(tmp, path);
}

}  // namespace gcmap::io
