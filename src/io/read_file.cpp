#include "gcmap/io/read_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "gcmap/errors.hpp"

namespace gcmap::io {

namespace {

// Decompressed size limit of gzip input (decompression bombs).
size_t g_inflate_limit = size_t(4) << 30;

// True when the first bytes of a decompressed stream can start one of the formats gcmap reads: a FreeSurfer
// binary magic (0xff 0xff 0xfd/0xfe/0xff), a FreeSurfer annot (big-endian vertex count > 0, then the first
// vertex index), a gcmap correspondence (magic GCMCORR), or text (no NUL and no other control characters but
// tab, CR, LF, FF in the first 512 bytes).
bool plausible_start(std::string_view b) {
  if (b.size() >= 8 && std::memcmp(b.data(), "GCMCORR", 8) == 0)
    return true;  // a gcmap correspondence (.gcmcorr.gz)
  if (b.size() >= 3 && static_cast<unsigned char>(b[0]) == 0xff && static_cast<unsigned char>(b[1]) == 0xff &&
      static_cast<unsigned char>(b[2]) >= 0xfd)
    return true;
  if (b.size() >= 8) {
    auto be = [&](size_t o) {
      const auto* p = reinterpret_cast<const unsigned char*>(b.data() + o);
      return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
    };
    const std::uint32_t n = be(0), first = be(4);
    if (n > 0 && n < 0x80000000u && first < n) return true;
  }
  const size_t k = std::min<size_t>(b.size(), 512);
  for (size_t i = 0; i < k; ++i) {
    const auto c = static_cast<unsigned char>(b[i]);
    if (c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\f') return false;
  }
  return k > 0;
}

std::string inflate_guarded(std::string& raw, const std::string& path) {
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) throw IoError(path + ": zlib initialisation failed");
  const size_t limit = g_inflate_limit;
  std::string out;
  out.resize(std::min(limit, std::max<size_t>(raw.size() * 4, 1 << 16)));
  zs.next_in = reinterpret_cast<Bytef*>(raw.data());
  zs.avail_in = static_cast<uInt>(std::min<size_t>(raw.size(), 1u << 30));
  size_t fed = zs.avail_in;
  int rc = Z_OK;
  bool checked = false;
  auto fail = [&](const std::string& what) {
    inflateEnd(&zs);
    throw IoError(path + ": " + what);
  };
  while (true) {
    if (zs.total_out >= out.size()) {
      if (out.size() >= limit)
        fail("decompressed data exceeds the limit of " + std::to_string(limit >> 20) +
             " MiB (a decompression bomb?)");
      out.resize(std::min(limit, out.size() * 2));
    }
    if (zs.avail_in == 0 && fed < raw.size()) {
      zs.avail_in = static_cast<uInt>(std::min<size_t>(raw.size() - fed, 1u << 30));
      fed += zs.avail_in;
    }
    zs.next_out = reinterpret_cast<Bytef*>(out.data() + zs.total_out);
    // The first round inflates at most 64 KiB so that its start is checked before the rest is inflated.
    zs.avail_out =
        static_cast<uInt>(std::min<size_t>(out.size() - zs.total_out, checked ? (1u << 30) : (1u << 16)));
    rc = inflate(&zs, Z_NO_FLUSH);
    if (!checked && (zs.total_out >= 512 || rc == Z_STREAM_END)) {
      checked = true;
      if (!plausible_start(std::string_view(out.data(), zs.total_out)))
        fail("the decompressed data does not start like any supported format");
    }
    if (rc == Z_STREAM_END) {
      const size_t rest = zs.avail_in + (raw.size() - fed);
      const char* next = reinterpret_cast<const char*>(zs.next_in);
      // Trailing zero bytes (tape padding) are ignored, as gzip does; another member is inflated too.
      if (rest > 0 && std::all_of(next, next + rest, [](char c) { return c == 0; })) break;
      if (rest > 0) {
        const auto total = zs.total_out;
        inflateReset(&zs);
        zs.total_out = total;
        continue;
      }
      break;
    }
    if (rc != Z_OK && rc != Z_BUF_ERROR) break;
    if (rc == Z_BUF_ERROR && zs.avail_in == 0 && fed >= raw.size()) break;
  }
  const auto total = zs.total_out;
  inflateEnd(&zs);
  if (rc != Z_STREAM_END) throw IoError(path + ": corrupt or truncated gzip data");
  out.resize(total);
  return out;
}

}  // namespace

void set_inflate_limit_for_testing(size_t bytes) {
  g_inflate_limit = bytes;
}

std::string read_file_bytes(const std::string& path) {
  // Opened without blocking (a FIFO would block open() until a writer appears), then checked to be a regular
  // file: a FIFO, a device such as /dev/zero or a socket is refused before anything is read.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    if (e == ENOENT) throw IoError(path + ": no such file");
    throw IoError(path + ": cannot open for reading: " + std::strerror(e));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    const bool dir = S_ISDIR(st.st_mode);
    ::close(fd);
    if (dir) throw IoError(path + ": is a directory, not a file");
    throw IoError(path +
                  ": is not a regular file (a FIFO, device or socket); gcmap reads regular files only");
  }
  std::string raw;
  raw.reserve(static_cast<size_t>(st.st_size));
  char buf[1 << 16];
  while (true) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      throw IoError(path + ": cannot read: " + std::strerror(e));
    }
    if (n == 0) break;
    raw.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  if (raw.size() < 2 || static_cast<unsigned char>(raw[0]) != 0x1f ||
      static_cast<unsigned char>(raw[1]) != 0x8b)
    return raw;
  return inflate_guarded(raw, path);
}

}  // namespace gcmap::io
