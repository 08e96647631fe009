#include "gcmap/util/number_format.hpp"

#include <charconv>

namespace gcmap::util {

std::string format_double(double v) {
  char buf[40];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

}  // namespace gcmap::util
