#include "gcmap/io/cursor.hpp"

#include <algorithm>

namespace gcmap::io {

void Cursor::fail(const std::string& what) const {
  throw IoError(file_ + ": " + what + " (at byte " + std::to_string(pos_) + ")");
}

void Cursor::need_items(long long count, size_t item_bytes, const char* what) const {
  if (count < 0) fail(std::string("negative ") + what + " count " + std::to_string(count));
  if (static_cast<unsigned long long>(count) > remaining() / std::max<size_t>(item_bytes, 1))
    fail(std::string("truncated or corrupt: header says ") + std::to_string(count) + " " + what +
         " but the file holds at most " + std::to_string(remaining() / std::max<size_t>(item_bytes, 1)));
}

}  // namespace gcmap::io
