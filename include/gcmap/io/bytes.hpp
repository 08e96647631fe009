#pragma once
// Byte-level helpers shared by the format readers and writers: whole-file reads with transparent gzip, atomic
// writes, and a bounds-checked cursor whose errors name the file and the byte offset.
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "gcmap/errors.hpp"

namespace gcmap::io {

/// Whole file contents; gzip-compressed files (by magic, not name) are inflated, at most 4 GiB, and refused as soon
/// as the first inflated block does not start like a supported format. Only regular files are read: a FIFO, a
/// device (/dev/zero) or a socket is an IoError before anything is read. Throws IoError.
std::string read_file_bytes(const std::string& path);
/// Changes the 4 GiB decompression limit (tests).
void set_inflate_limit_for_testing(size_t bytes);

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, then rename. Gzip-compresses when the
/// path ends in ".gz". Throws IoError naming the file and the system's reason (disk full, file-size limit, ...);
/// never leaves a partial file behind. See resolve_output for special paths.
void write_file_atomic(const std::string& path, std::string_view bytes);

/// Where an output named `path` is written. A path that does not exist, or a regular file, is itself; a symbolic
/// link to a regular file (or a dangling one) is written through (the file it names is replaced, the link stays). A
/// folder, a FIFO, a device (/dev/stdout, /dev/null) or a socket is refused with an IoError: outputs are regular
/// files written atomically.
std::string resolve_output(const std::string& path);

/// Temporary path next to `path` (".NAME.gcmap-PID-RANDOM.tmp.EXT") for writers that must go through a library call
/// taking a file name. It is recorded so that clean_temporaries_on_signals can remove it; commit_temp or
/// discard_temp releases it.
std::string temp_path_for(const std::string& path);
/// Renames `tmp` to `path` (through resolve_output), removing `tmp` and throwing IoError with the system's reason
/// on failure.
void commit_temp(const std::string& tmp, const std::string& path);
/// Removes a temporary file or staging folder (if it exists) and forgets it.
void discard_temp(const std::string& tmp);
/// Hidden staging folder next to `folder` (".NAME.gcmap-PID-RANDOM.tmp"), recorded like a temporary file; the caller
/// creates it. The signal handler removes it with everything in it.
std::string staging_folder_for(const std::string& folder);
/// Hidden staging folder inside `folder` (".gcmap-PID-RANDOM.tmp"), recorded the same way; the caller creates it.
std::string staging_folder_in(const std::string& folder);

/// Installs handlers for SIGINT, SIGTERM, SIGHUP and SIGXFSZ (those not ignored) that remove every live temporary
/// of this process, then re-raise the signal (so the exit status still tells the signal).
void clean_temporaries_on_signals();
/// Removes the temporaries and staging folders of gcmap's naming in `folder` whose process no longer runs. Returns
/// how many were removed. Called once per folder by temp_path_for and staging_folder_for.
int remove_stale_temporaries(const std::string& folder);

/// Lower-case file name without a trailing ".gz".
std::string base_name_lower(const std::string& path);
bool ends_with(std::string_view s, std::string_view suffix);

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

/// Standard base64 (RFC 4648, with padding), for GIfTI data arrays and data: URLs in HTML pages.
std::string base64_encode(std::string_view bytes);
/// Text with & < > " escaped, for XML and HTML.
std::string xml_escape(std::string_view text);

/// Shortest decimal text that reads back to exactly `v`.
std::string format_double(double v);

}  // namespace gcmap::io
