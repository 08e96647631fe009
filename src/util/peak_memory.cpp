#include "gcmap/util/peak_memory.hpp"

#include <sys/resource.h>

namespace gcmap {

double peak_resident_megabytes() {
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return 0;
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // kilobytes on Linux
}

}  // namespace gcmap
