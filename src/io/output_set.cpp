#include "gcmap/io/output_set.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "gcmap/errors.hpp"
#include "gcmap/io/bytes.hpp"

namespace gcmap::io {

namespace fs = std::filesystem;

namespace {

// The nearest existing folder at or above `p` (the current folder for a relative path with none).
fs::path existing_ancestor(fs::path p) {
  std::error_code ec;
  while (!p.empty() && !fs::is_directory(p, ec)) p = p.parent_path();
  return p.empty() ? fs::path(".") : p;
}

}  // namespace

OutputSet::~OutputSet() {
  if (committed_) return;
  for (const auto& s : stages_) discard_temp(s.staging);
}

OutputSet::Stage& OutputSet::stage_for(const std::string& root) {
  for (auto& s : stages_)
    if (s.root == root) return s;
  Stage s{root, staging_folder_in(root)};
  std::error_code ec;
  fs::create_directory(s.staging, ec);
  if (ec) {
    discard_temp(s.staging);
    throw IoError(root + ": cannot write into this folder: " + ec.message());
  }
  stages_.push_back(std::move(s));
  return stages_.back();
}

std::string OutputSet::staged_path(const std::string& final_path, bool is_folder) {
  if (committed_) throw IoError(final_path + ": output set already committed");
  const fs::path target = fs::path(is_folder ? final_path : resolve_output(final_path)).lexically_normal();
  std::error_code ec;
  if (is_folder && fs::exists(target, ec) && !fs::is_directory(target, ec))
    throw IoError(final_path + ": exists and is not a folder");
  const fs::path root = existing_ancestor(is_folder ? target : target.parent_path());
  Stage& s = stage_for(root.string());
  const fs::path rel = target.lexically_relative(root);
  const fs::path staged = rel.empty() || rel == "." ? fs::path(s.staging) : fs::path(s.staging) / rel;
  fs::create_directories(is_folder ? staged : staged.parent_path(), ec);
  if (ec) throw IoError(final_path + ": cannot prepare the output: " + ec.message());
  return staged.string();
}

std::string OutputSet::file(const std::string& final_path) { return staged_path(final_path, false); }
std::string OutputSet::folder(const std::string& final_folder) { return staged_path(final_folder, true); }

void OutputSet::commit() {
  if (committed_) return;
  // Hold back the signals that would stop the run half-way through the renames.
  sigset_t block, old;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  sigaddset(&block, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &block, &old);
  std::string error;
  for (const auto& s : stages_) {
    const int lock = ::open(s.root.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (lock >= 0) ::flock(lock, LOCK_EX);
    std::error_code ec;
    std::vector<fs::path> files;
    for (fs::recursive_directory_iterator it(s.staging, ec), end; !ec && it != end; it.increment(ec))
      if (!it->is_directory()) files.push_back(it->path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      if (!error.empty()) break;
      const fs::path dest = fs::path(s.root) / f.lexically_relative(s.staging);
      fs::create_directories(dest.parent_path(), ec);
      std::string to;
      try {
        to = resolve_output(dest.string());
      } catch (const IoError& e) {
        error = e.what();
        break;
      }
      if (::rename(f.c_str(), to.c_str()) != 0)
        error = dest.string() + ": cannot move the finished file into place: " + std::strerror(errno);
    }
    discard_temp(s.staging);
    if (lock >= 0) ::close(lock);  // releases the lock
  }
  committed_ = true;
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  if (!error.empty()) throw IoError(error);
}

}  // namespace gcmap::io
