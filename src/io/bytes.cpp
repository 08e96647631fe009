#include "gcmap/io/bytes.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <csignal>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <set>

#include "gcmap/io/limits.hpp"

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
        fail("decompressed data exceeds the limit of " + std::to_string(limit >> 20) + " MiB (a decompression bomb?)");
      out.resize(std::min(limit, out.size() * 2));
    }
    if (zs.avail_in == 0 && fed < raw.size()) {
      zs.avail_in = static_cast<uInt>(std::min<size_t>(raw.size() - fed, 1u << 30));
      fed += zs.avail_in;
    }
    zs.next_out = reinterpret_cast<Bytef*>(out.data() + zs.total_out);
    // The first round inflates at most 64 KiB so that its start is checked before the rest is inflated.
    zs.avail_out = static_cast<uInt>(std::min<size_t>(out.size() - zs.total_out, checked ? (1u << 30) : (1u << 16)));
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

void set_inflate_limit_for_testing(size_t bytes) { g_inflate_limit = bytes; }

std::string read_file_bytes(const std::string& path) {
  // Opened without blocking (a FIFO would block open() until a writer appears), then checked to be a regular file:
  // a FIFO, a device such as /dev/zero or a socket is refused before anything is read.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    if (e == ENOENT) throw IoError(path + ": no such file");
    throw IoError(path + ": cannot open for reading: " + std::strerror(e));
  }
  struct stat st{};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    const bool dir = S_ISDIR(st.st_mode);
    ::close(fd);
    if (dir) throw IoError(path + ": is a directory, not a file");
    throw IoError(path + ": is not a regular file (a FIFO, device or socket); gcmap reads regular files only");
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
  if (raw.size() < 2 || static_cast<unsigned char>(raw[0]) != 0x1f || static_cast<unsigned char>(raw[1]) != 0x8b)
    return raw;
  return inflate_guarded(raw, path);
}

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

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

std::string base_name_lower(const std::string& path) {
  std::string name = fs::path(path).filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ends_with(name, ".gz")) name.resize(name.size() - 3);
  return name;
}

// ---- temporary files --------------------------------------------------------------------------------------------
// Every temporary is named ".NAME.gcmap-PID-RANDOM.tmp.EXT" next to its destination and recorded in a fixed table
// that the signal handler can walk without allocating: on SIGINT, SIGTERM, SIGHUP and SIGXFSZ it unlinks the live
// temporaries and re-raises the signal. A temporary whose PID no longer runs is stale (its run was killed with
// SIGKILL, or died before it could clean up) and is removed the first time this process writes into that folder.
namespace {

constexpr int kSlots = 64;
constexpr size_t kPathMax = 4096;
struct Slot {
  std::atomic<int> state{0};  // 0 free, 1 being filled, 2 live
  char path[kPathMax];
  bool folder = false;  // a staging folder (its files are unlinked, then the folder)
};
Slot g_slots[kSlots];
std::mutex g_slots_mutex;

int claim_slot(const std::string& p, bool folder) {
  if (p.size() >= kPathMax) return -1;
  std::lock_guard<std::mutex> lock(g_slots_mutex);
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < kSlots; ++i) {
      int expected = 0;
      if (g_slots[i].state.compare_exchange_strong(expected, 1)) {
        std::memcpy(g_slots[i].path, p.c_str(), p.size() + 1);
        g_slots[i].folder = folder;
        g_slots[i].state.store(2);
        return i;
      }
    }
    // Full: reclaim the slots of temporaries that were never created or are gone (a caller that threw between
    // temp_path_for and the write).
    for (int i = 0; i < kSlots; ++i)
      if (g_slots[i].state.load() == 2 && ::access(g_slots[i].path, F_OK) != 0) g_slots[i].state.store(0);
  }
  return -1;
}

void release_slot(const std::string& p) {
  std::lock_guard<std::mutex> lock(g_slots_mutex);
  for (auto& s : g_slots)
    if (s.state.load() == 2 && p == s.path) {
      s.state.store(0);
      return;
    }
}

// Async-signal-safe removal of a folder tree (no allocation: open/getdents64/unlinkat), at most 16 levels deep.
void unlink_tree_signal_safe(int parent_fd, const char* name, int depth) {
  if (::unlinkat(parent_fd, name, 0) == 0 || depth > 16) return;
  const int fd = ::openat(parent_fd, name, O_RDONLY | O_DIRECTORY | O_CLOEXEC | O_NOFOLLOW);
  if (fd >= 0) {
    alignas(8) char buf[2048];
    while (true) {
      const long n = ::syscall(SYS_getdents64, fd, buf, sizeof buf);
      if (n <= 0) break;
      for (long off = 0; off < n;) {
        struct Dirent64 {
          std::uint64_t ino;
          std::int64_t off;
          unsigned short reclen;
          unsigned char type;
          char name[1];
        };
        const auto* d = reinterpret_cast<const Dirent64*>(buf + off);
        const char* entry = buf + off + offsetof(Dirent64, name);
        if (!(entry[0] == '.' && (entry[1] == 0 || (entry[1] == '.' && entry[2] == 0))))
          unlink_tree_signal_safe(fd, entry, depth + 1);
        off += d->reclen;
      }
    }
    ::close(fd);
  }
  ::unlinkat(parent_fd, name, AT_REMOVEDIR);
}

extern "C" void gcmap_cleanup_on_signal(int sig) {
  for (auto& s : g_slots)
    if (s.state.load() == 2) {
      if (s.folder) unlink_tree_signal_safe(AT_FDCWD, s.path, 0);
      else ::unlink(s.path);
    }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

std::string own_tag() {
  static std::mt19937_64 rng(std::random_device{}());
  static std::mutex m;
  std::lock_guard<std::mutex> lock(m);
  char tag[64];
  std::snprintf(tag, sizeof tag, ".gcmap-%ld-%012llx.tmp", static_cast<long>(::getpid()),
                static_cast<unsigned long long>(rng() & 0xffffffffffffULL));
  return tag;
}

// PID of a name carrying our temporary tag, or -1.
long tag_pid(const std::string& name) {
  const size_t at = name.rfind(".gcmap-");
  if (at == std::string::npos || name.empty() || name[0] != '.') return -1;
  const char* p = name.c_str() + at + 7;
  char* end = nullptr;
  const long pid = std::strtol(p, &end, 10);
  if (end == p || *end != '-' || pid <= 0) return -1;
  const char* hex = end + 1;
  for (int i = 0; i < 12; ++i)
    if (!std::isxdigit(static_cast<unsigned char>(hex[i]))) return -1;
  if (std::strncmp(hex + 12, ".tmp", 4) != 0) return -1;
  return pid;
}

void remove_stale_once(const fs::path& folder) {
  static std::mutex m;
  static std::set<std::string> done;
  {
    std::lock_guard<std::mutex> lock(m);
    if (!done.insert(folder.empty() ? std::string(".") : folder.string()).second) return;
  }
  remove_stale_temporaries(folder.empty() ? std::string(".") : folder.string());
}

}  // namespace

std::string public_name(const std::string& path) {
  if (path.find(".gcmap-") == std::string::npos) return path;
  fs::path out;
  for (const auto& part : fs::path(path)) {
    const std::string name = part.string();
    const size_t at = name.rfind(".gcmap-");
    if (at == std::string::npos || tag_pid(name) < 0) {
      out /= part;
      continue;
    }
    if (at == 0) continue;  // ".gcmap-PID-RANDOM.tmp": a staging folder inside the output's folder
    // ".NAME.gcmap-PID-RANDOM.tmp[.EXT]": NAME
    out /= name.substr(1, at - 1);
  }
  return out.string();
}

int remove_stale_temporaries(const std::string& folder) {
  int removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const long pid = tag_pid(name);
    if (pid < 0 || pid == static_cast<long>(::getpid())) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // still running (or not ours to ask)
    std::error_code rec;
    if (fs::remove_all(it->path(), rec) > 0 && !rec) ++removed;
  }
  return removed;
}

void clean_temporaries_on_signals() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGXFSZ}) {
    struct sigaction old{};
    if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL) continue;  // respect ignored signals
    struct sigaction sa{};
    sa.sa_handler = gcmap_cleanup_on_signal;
    sigemptyset(&sa.sa_mask);
    ::sigaction(sig, &sa, nullptr);
  }
}

std::string resolve_output(const std::string& path) {
  std::error_code ec;
  const fs::file_status link = fs::symlink_status(path, ec);
  if (ec || !fs::exists(link)) return path;
  const fs::file_status st = fs::status(path, ec);
  if (fs::is_directory(st)) throw IoError(path + ": is a folder; give a file name for this output");
  if (fs::exists(st) && !fs::is_regular_file(st))
    throw IoError(path + ": is not a regular file (a FIFO, device or socket); gcmap writes regular files only, "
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

std::string temp_path_for(const std::string& path) {
  const fs::path p(resolve_output(path));
  remove_stale_once(p.parent_path());
  // Keep the real extension last so libraries that look at it still see it.
  std::string name = ".";  // built by appending: GCC 12 warns (-Wrestrict, falsely) on "." + std::string&&
  name.append(p.filename().string()).append(own_tag()).append(p.extension().string());
  const std::string tmp = (p.parent_path() / name).string();
  claim_slot(tmp, false);
  return tmp;
}

std::string staging_folder_for(const std::string& folder) {
  fs::path p = fs::path(folder);
  if (p.filename().empty()) p = p.parent_path();  // "out/" names "out"
  remove_stale_once(p.parent_path());
  std::string name = ".";
  name.append(p.filename().string()).append(own_tag());
  const std::string tmp = (p.parent_path() / name).string();
  claim_slot(tmp, true);
  return tmp;
}

std::string staging_folder_in(const std::string& folder) {
  remove_stale_once(fs::path(folder));
  const std::string tmp = (fs::path(folder) / own_tag()).string();
  claim_slot(tmp, true);
  return tmp;
}

void discard_temp(const std::string& tmp) {
  std::error_code ec;
  fs::remove_all(tmp, ec);
  release_slot(tmp);
}

void commit_temp(const std::string& tmp, const std::string& path) {
  std::string dest;
  try {
    dest = resolve_output(path);
  } catch (...) {
    discard_temp(tmp);
    throw;
  }
  if (::rename(tmp.c_str(), dest.c_str()) != 0) {
    const int e = errno;  // kept before anything else can overwrite it
    discard_temp(tmp);
    throw IoError(public_name(path) + ": cannot move the finished file into place: " + std::strerror(e));
  }
  release_slot(tmp);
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

std::string format_double(double v) {
  char buf[40];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string base64_encode(std::string_view in) {
  static const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out((in.size() + 2) / 3 * 4, '=');
  char* o = out.data();
  const auto* p = reinterpret_cast<const unsigned char*>(in.data());
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3, o += 4) {
    const unsigned v = (unsigned(p[i]) << 16) | (unsigned(p[i + 1]) << 8) | p[i + 2];
    o[0] = a[v >> 18], o[1] = a[(v >> 12) & 63], o[2] = a[(v >> 6) & 63], o[3] = a[v & 63];
  }
  if (i < in.size()) {  // one or two bytes left: padded with '='
    unsigned v = unsigned(p[i]) << 16;
    if (i + 1 < in.size()) v |= unsigned(p[i + 1]) << 8;
    o[0] = a[v >> 18], o[1] = a[(v >> 12) & 63];
    if (i + 1 < in.size()) o[2] = a[(v >> 6) & 63];
  }
  return out;
}

std::string xml_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    if (c == '&') out += "&amp;";
    else if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

}  // namespace gcmap::io
