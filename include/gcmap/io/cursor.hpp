#pragma once
// Binary parsing: a bounds-checked cursor over a byte buffer whose errors name the file and the byte offset,
// and the big-endian appenders of the binary writers.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <utility>

#include "gcmap/errors.hpp"

namespace gcmap::io {

/// Bounds-checked reader over a byte buffer.
class Cursor {
 public:
  Cursor(std::string_view data, std::string file) : data_(data), file_(std::move(file)) {}
  size_t pos() const { return pos_; }
  size_t remaining() const { return data_.size() - pos_; }
  bool at_end() const { return pos_ >= data_.size(); }
  const std::string& file() const { return file_; }
  std::string_view data() const { return data_; }
  void seek(size_t p) {
    if (p > data_.size()) fail("offset past end of file");
    pos_ = p;
  }

  /// Throws IoError "FILE: WHAT (at byte N)".
  [[noreturn]] void fail(const std::string& what) const;
  void need(size_t n, const char* what) const {
    if (remaining() < n) fail(std::string("truncated: expected ") + what);
  }
  std::uint8_t u8(const char* what = "a byte") {
    need(1, what);
    return static_cast<std::uint8_t>(data_[pos_++]);
  }
  std::int32_t be_i32(const char* what = "a 32-bit integer") {
    need(4, what);
    const auto* p = reinterpret_cast<const unsigned char*>(data_.data() + pos_);
    pos_ += 4;
    return static_cast<std::int32_t>((std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) |
                                     (std::uint32_t(p[2]) << 8) | std::uint32_t(p[3]));
  }
  float be_f32(const char* what = "a 32-bit float") {
    const std::uint32_t u = static_cast<std::uint32_t>(be_i32(what));
    float f;
    std::memcpy(&f, &u, 4);
    return f;
  }
  std::string_view bytes(size_t n, const char* what) {
    need(n, what);
    std::string_view s = data_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  /// Fails unless `count` items of `item_bytes` each fit in the rest of the file (checked before allocating).
  void need_items(long long count, size_t item_bytes, const char* what) const;

 private:
  std::string_view data_;
  std::string file_;
  size_t pos_ = 0;
};

/// Big-endian appenders for writers.
inline void put_be_i32(std::string& out, std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  const char b[4] = {char(u >> 24), char(u >> 16), char(u >> 8), char(u)};
  out.append(b, 4);
}
inline void put_be_f32(std::string& out, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  put_be_i32(out, static_cast<std::int32_t>(u));
}

}  // namespace gcmap::io
