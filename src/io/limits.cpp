#include "gcmap/io/limits.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "gcmap/errors.hpp"

namespace gcmap::io {

void require_regular_file(const std::string& path, const std::string& what) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    if (e == ENOENT) throw IoError(path + ": no such " + what);
    throw IoError(path + ": cannot open for reading: " + std::strerror(e));
  }
  struct stat st {};
  const bool ok = ::fstat(fd, &st) == 0;
  ::close(fd);
  if (ok && S_ISDIR(st.st_mode)) throw IoError(path + ": is a folder, not a " + what);
  if (!ok || !S_ISREG(st.st_mode))
    throw IoError(path +
                  ": is not a regular file (a FIFO, device or socket); gcmap reads regular files only");
}

unsigned long long max_allocation_bytes() {
  if (const char* e = std::getenv("GCMAP_MAX_BYTES")) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(e, &end, 10);
    if (end != e && *end == 0 && v > 0) return v;
  }
  // The machine's memory (what would end in "out of memory" anyway); 16 GiB when it cannot be asked.
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0
             ? static_cast<unsigned long long>(pages) * static_cast<unsigned long long>(page)
             : 16ull << 30;
}

void check_allocation(const std::string& file, const std::string& what, long double bytes) {
  const unsigned long long limit = max_allocation_bytes();
  if (!(bytes <= static_cast<long double>(limit)))
    throw IoError(file + ": " + what + " need " +
                  std::to_string(static_cast<unsigned long long>(bytes / (1 << 20))) +
                  " MiB, more than the limit of " + std::to_string(limit >> 20) +
                  " MiB (a damaged file? the limit is raised with GCMAP_MAX_BYTES=N)");
}

}  // namespace gcmap::io
