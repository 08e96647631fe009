#include "gcmap/io/temporaries.hpp"

#include <fcntl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <random>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/io/limits.hpp"
#include "gcmap/io/write_file.hpp"

namespace gcmap::io {

namespace fs = std::filesystem;

// ---- temporary files
// -------------------------------------------------------------------------------------------- Every
// temporary is named ".NAME.gcmap-PID-RANDOM.tmp.EXT" next to its destination and recorded in a fixed table
// that the signal handler can walk without allocating: on SIGINT, SIGTERM, SIGHUP and SIGXFSZ it unlinks the
// live temporaries and re-raises the signal. A temporary whose PID no longer runs is stale (its run was
// killed with SIGKILL, or died before it could clean up) and is removed the first time this process writes
// into that folder.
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

// Async-signal-safe removal of a folder tree (no allocation: open/getdents64/unlinkat), at most 16 levels
// deep.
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
      if (s.folder)
        unlink_tree_signal_safe(AT_FDCWD, s.path, 0);
      else
        ::unlink(s.path);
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
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH)
      continue;  // still running (or not ours to ask)
    std::error_code rec;
    if (fs::remove_all(it->path(), rec) > 0 && !rec) ++removed;
  }
  return removed;
}

void clean_temporaries_on_signals() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGXFSZ}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL)
      continue;  // respect ignored signals
    struct sigaction sa {};
    sa.sa_handler = gcmap_cleanup_on_signal;
    sigemptyset(&sa.sa_mask);
    ::sigaction(sig, &sa, nullptr);
  }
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

}  // namespace gcmap::io
