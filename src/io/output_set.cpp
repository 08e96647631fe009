#include "gcmap/io/output_set.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/io/temporaries.hpp"
#include "gcmap/io/write_file.hpp"

namespace gcmap::io {

namespace fs = std::filesystem;

namespace {

// The nearest existing folder at or above `p` (the current folder for a relative path with none).
fs::path existing_ancestor(fs::path p) {
  std::error_code ec;
  while (!p.empty() && !fs::is_directory(p, ec)) p = p.parent_path();
  return p.empty() ? fs::path(".") : p;
}

// True when `p` names the same existing file as `q` (by any path, link or hard link).
bool same_file(const fs::path& p, const fs::path& q) {
  std::error_code ec;
  return fs::exists(p, ec) && fs::exists(q, ec) && fs::equivalent(p, q, ec) && !ec;
}

}  // namespace

void OutputSet::check_not_an_input(const std::string& final_path, bool is_folder) const {
  std::error_code ec;
  for (const auto& in : inputs_) {
    if (!is_folder && (same_file(final_path, in) || fs::absolute(final_path, ec).lexically_normal() ==
                                                        fs::absolute(in, ec).lexically_normal()))
      throw InvalidInputError(final_path + ": this output would replace the input " + in +
                              "; give another output name");
    if (is_folder) {
      // An input anywhere under the output folder is refused only when the run would write that very file;
      // the files of the set are checked one by one, so here only the folder itself.
      if (same_file(final_path, in))
        throw InvalidInputError(final_path + ": this output folder is the input " + in);
    }
  }
}

void OutputSet::protect_inputs(const std::vector<std::string>& inputs) {
  for (const auto& in : inputs)
    if (!in.empty()) inputs_.push_back(in);
  for (const auto& [p, is_folder] : outputs_) check_not_an_input(p, is_folder);
}

void OutputSet::sweep(const std::string& final_folder, const std::string& prefix, const std::string& suffix) {
  sweeps_.push_back({final_folder, prefix, suffix});
}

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
  check_not_an_input(final_path, is_folder);
  outputs_.emplace_back(final_path, is_folder);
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

std::string OutputSet::file(const std::string& final_path) {
  return staged_path(final_path, false);
}
std::string OutputSet::folder(const std::string& final_folder) {
  return staged_path(final_folder, true);
}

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
  // Every stage locked and listed first: the sweeps below must know the whole set's files (a sweep's folder
  // may be staged under one root while another root's stage holds it: with a sweep per stage, the frames one
  // stage had just moved in were swept by the next).
  struct Listed {
    const Stage* stage;
    int lock;
    std::vector<fs::path> files;
  };
  std::vector<Listed> listed;
  std::set<fs::path> finals;
  for (const auto& s : stages_) {
    Listed l{&s, ::open(s.root.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC), {}};
    if (l.lock >= 0) ::flock(l.lock, LOCK_EX);
    std::error_code ec;
    for (fs::recursive_directory_iterator it(s.staging, ec), end; !ec && it != end; it.increment(ec))
      if (!it->is_directory()) l.files.push_back(it->path());
    std::sort(l.files.begin(), l.files.end());
    // No file of the set may replace an input (a folder output's files are known only now): checked for all
    // of them before any is moved.
    for (const auto& f : l.files) {
      const fs::path dest = (fs::path(s.root) / f.lexically_relative(s.staging)).lexically_normal();
      finals.insert(dest);
      for (const auto& in : inputs_)
        if (error.empty() && same_file(dest, in))
          error =
              dest.string() + ": this output would replace the input " + in + "; give another output name";
    }
    listed.push_back(std::move(l));
  }
  // Numbered files of another run that this set does not write go first (see sweep), in folders the set
  // writes into.
  if (error.empty())
    for (const auto& sw : sweeps_) {
      const fs::path folder = fs::path(sw.folder).lexically_normal();
      const bool ours = std::any_of(stages_.begin(), stages_.end(), [&](const Stage& s) {
        const fs::path rel = folder.lexically_relative(fs::path(s.root).lexically_normal());
        return !rel.empty() && *rel.begin() != "..";
      });
      if (!ours) continue;
      std::error_code ec;
      for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.size() < sw.prefix.size() + sw.suffix.size() ||
            name.compare(0, sw.prefix.size(), sw.prefix) != 0 ||
            name.compare(name.size() - sw.suffix.size(), sw.suffix.size(), sw.suffix) != 0)
          continue;
        std::error_code sec;
        if (!finals.count((folder / name).lexically_normal()) && fs::is_regular_file(it->symlink_status()))
          fs::remove(it->path(), sec);
      }
    }
  for (const Listed& l : listed) {
    const Stage& s = *l.stage;
    for (const auto& f : l.files) {
      if (!error.empty()) break;
      const fs::path dest = fs::path(s.root) / f.lexically_relative(s.staging);
      std::error_code ec;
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
  }
  for (const Listed& l : listed)
    if (l.lock >= 0) ::close(l.lock);  // releases the lock
  committed_ = true;
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  if (!error.empty()) throw IoError(error);
}

}  // namespace gcmap::io
