#include "gcmap/io/bytes.hpp"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

namespace gcmap::io {

namespace fs = std::filesystem;

void Cursor::fail(const std::string& what) const {
  throw IoError(file_ + ": " + what + " (at byte " + std::to_string(pos_) + ")");
}

void Cursor::need_items(long long count, size_t item_bytes, const char* what) const {
  if (count < 0) fail(std::string("negative ") + what + " count " + std::to_string(count));
  if (static_cast<unsigned long long>(count) > remaining() / std::max<size_t>(item_bytes, 1))
    fail(std::string("truncated or corrupt: header says ") + std::to_string(count) + " " + what + " but the file holds at most " +
         std::to_string(remaining() / std::max<size_t>(item_bytes, 1)));
}

std::string read_file_bytes(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path + ": no such file");
  if (fs::is_directory(path, ec)) throw IoError(path + ": is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open for reading");
  std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (raw.size() < 2 || static_cast<unsigned char>(raw[0]) != 0x1f || static_cast<unsigned char>(raw[1]) != 0x8b)
    return raw;
  // gzip: inflate with a size guard against decompression bombs (4 GiB).
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) throw IoError(path + ": zlib initialisation failed");
  std::string out;
  out.resize(std::max<size_t>(raw.size() * 4, 1 << 16));
  zs.next_in = reinterpret_cast<Bytef*>(raw.data());
  zs.avail_in = static_cast<uInt>(raw.size());
  int rc = Z_OK;
  while (true) {
    if (zs.total_out >= out.size()) {
      if (out.size() > (size_t(4) << 30)) {
        inflateEnd(&zs);
        throw IoError(path + ": decompressed data exceeds 4 GiB");
      }
      out.resize(out.size() * 2);
    }
    zs.next_out = reinterpret_cast<Bytef*>(out.data() + zs.total_out);
    zs.avail_out = static_cast<uInt>(out.size() - zs.total_out);
    rc = inflate(&zs, Z_NO_FLUSH);
    if (rc == Z_STREAM_END) {
      // Concatenated gzip members: continue with the next one.
      if (zs.avail_in > 0) {
        const auto total = zs.total_out;
        inflateReset(&zs);
        zs.total_out = total;
        continue;
      }
      break;
    }
    if (rc != Z_OK && rc != Z_BUF_ERROR) break;
    if (rc == Z_BUF_ERROR && zs.avail_in == 0) break;
  }
  const auto total = zs.total_out;
  inflateEnd(&zs);
  if (rc != Z_STREAM_END) throw IoError(path + ": corrupt or truncated gzip data");
  out.resize(total);
  return out;
}

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

std::string base_name_lower(const std::string& path) {
  std::string name = fs::path(path).filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ends_with(name, ".gz")) name.resize(name.size() - 3);
  return name;
}

std::string temp_path_for(const std::string& path) {
  static std::mt19937_64 rng(std::random_device{}());
  const fs::path p(path);
  char suffix[32];
  std::snprintf(suffix, sizeof suffix, ".%016llx.tmp", static_cast<unsigned long long>(rng()));
  // Keep the real extension last so libraries that look at it still see it.
  std::string name = ".";  // built by appending: GCC 12 warns (-Wrestrict, falsely) on "." + std::string&&
  name.append(p.filename().string()).append(suffix).append(p.extension().string());
  return (p.parent_path() / name).string();
}

void commit_temp(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw IoError(path + ": cannot move the finished file into place: " + ec.message());
  }
}

void write_file_atomic(const std::string& path, std::string_view bytes) {
  const std::string tmp = temp_path_for(path);
  bool ok = false;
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
      ok = (gzclose(gz) == Z_OK) && ok;
    }
  } else {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (f) {
      ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
      ok = (std::fclose(f) == 0) && ok;
    }
  }
  if (!ok) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw IoError(path + ": cannot write (folder missing or not writable, or disk full)");
  }
  commit_temp(tmp, path);
}

std::string format_double(double v) {
  char buf[40];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

}  // namespace gcmap::io
