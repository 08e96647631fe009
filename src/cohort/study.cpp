#include "gcmap/cohort/study.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "gcmap/errors.hpp"
#include "gcmap/io/text_table.hpp"

namespace fs = std::filesystem;

namespace gcmap {
namespace {

constexpr size_t kMaxColumnName = 255;  // the store's readers take HDF5 link names of up to 255 bytes

bool is_file(const std::string& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

const std::vector<std::string>& file_keys() {
  static const std::vector<std::string> k = {"white",  "smoothwm",  "pial",   "sphere",    "sphere.reg",
                                             "labels", "thickness", "area",   "area.pial", "area.mid",
                                             "curv",   "sulc",      "volume", "truth"};
  return k;
}

}  // namespace

void find_subject_files(StudySubject& s, const StudyOptions& o) {
  const std::string surf = s.dir + "/surf/" + o.hemi + ".";
  for (const char* k : {"white", "smoothwm", "pial", "sphere", "sphere.reg"}) {
    if (s.files.count(k)) continue;
    for (const std::string& p : {surf + k, surf + k + ".surf.gii", surf + k + ".ply"})
      if (is_file(p)) {
        s.files[k] = p;
        break;
      }
  }
  for (const char* k : {"thickness", "area", "area.pial", "area.mid", "curv", "sulc", "volume"}) {
    if (s.files.count(k)) continue;
    for (const std::string& p : {surf + k, surf + k + ".shape.gii"})
      if (is_file(p)) {
        s.files[k] = p;
        break;
      }
  }
  if (!s.files.count("labels")) {
    const std::string l = s.dir + "/label/" + o.hemi + "." + o.labels;
    s.files["labels"] = l + ".annot";  // also the name in the error when none exists
    if (!is_file(l + ".annot"))
      for (const char* ext :
           {".label.gii", ".csv"})  // GIfTI, or one label per vertex (what synth --format ply writes)
        if (is_file(l + ext)) {
          s.files["labels"] = l + ext;
          break;
        }
  }
  if (!s.files.count("white"))
    s.files["white"] = surf + "white";  // missing: fails with this name when processed
  if (!s.files.count("truth") && is_file(s.dir + "/truth.csv")) s.files["truth"] = s.dir + "/truth.csv";
}

Study load_study(const std::string& path, const StudyOptions& o) {
  Study st;
  std::error_code ec;
  std::string table_path;
  if (fs::is_directory(path, ec)) {
    st.root = path;
    for (const char* n : {"participants.tsv", "participants.csv"})
      if (is_file(path + "/" + n)) {
        table_path = path + "/" + n;
        break;
      }
  } else if (is_file(path)) {
    table_path = path;
    st.root = fs::path(path).parent_path().string();
    if (st.root.empty()) st.root = ".";
  } else {
    throw IoError(
        path + ": no such study (a participants table, a folder with participants.tsv, or a SUBJECTS_DIR)");
  }
  const std::string subjects_dir = o.subjects_dir.empty() ? st.root : o.subjects_dir;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  if (!table_path.empty()) {
    const io::TextTable t = io::read_text_table(table_path);
    const int cid = t.column("participant_id") >= 0 ? t.column("participant_id") : t.column("subject");
    if (cid < 0) throw IoError(table_path + ": no 'participant_id' column");
    const int cgroup = t.column("group");
    std::vector<int> cov;
    // Column names become HDF5 dataset names of the store (subjects/covariates/NAME): checked here, before
    // any subject is registered.
    for (size_t c = 0; c < t.header.size(); ++c) {
      const std::string& name = t.header[c];
      const std::string col = table_path + ": column " + std::to_string(c + 1);
      if (name.empty())
        throw IoError(col + " has an empty name; name every column of the participants table");
      for (size_t d = 0; d < c; ++d)
        if (t.header[d] == name)
          throw IoError(col + " '" + name + "' repeats column " + std::to_string(d + 1) +
                        "; column names must differ");
      if (name.find('/') != std::string::npos || name == "." || name == "..")
        throw IoError(col + " '" + name +
                      "': a column name may not contain '/' (it names a dataset of the store)");
      if (name.size() > kMaxColumnName)
        throw IoError(col + ": its name has " + std::to_string(name.size()) + " bytes, at most " +
                      std::to_string(kMaxColumnName) + " are allowed");
    }
    for (size_t c = 0; c < t.header.size(); ++c) {
      if (static_cast<int>(c) == cid || static_cast<int>(c) == cgroup) continue;
      if (std::find(file_keys().begin(), file_keys().end(), t.header[c]) != file_keys().end() ||
          t.header[c] == "dir")
        continue;
      cov.push_back(static_cast<int>(c));
      st.covariate_names.push_back(t.header[c]);
    }
    const int cdir = t.column("dir");
    for (size_t r = 0; r < t.rows.size(); ++r) {
      StudySubject s;
      s.id = t.rows[r][cid];
      if (s.id.empty())
        throw IoError(table_path + ": line " + std::to_string(r + 2) + ": empty participant_id");
      if (s.id.find_first_of("/\\") != std::string::npos || s.id == "." || s.id == "..")
        throw IoError(table_path + ": line " + std::to_string(r + 2) + ": participant_id '" + s.id +
                      "' is not a plain name");
      s.group = cgroup >= 0 ? t.rows[r][cgroup] : "";
      s.dir = cdir >= 0 && !t.rows[r][cdir].empty() ? t.rows[r][cdir] : subjects_dir + "/" + s.id;
      for (size_t i = 0; i < cov.size(); ++i) {
        const std::string& cell = t.rows[r][cov[i]];
        double x = nan;
        if (cell == "M" || cell == "m" || cell == "male")
          x = 0;
        else if (cell == "F" || cell == "f" || cell == "female")
          x = 1;
        else if (!cell.empty() && cell != "n/a" && cell != "NA") {
          char* end = nullptr;
          const double v = std::strtod(cell.c_str(), &end);
          if (!*end) x = v;
        }
        s.covariates[st.covariate_names[i]] = x;
      }
      for (const auto& k : file_keys()) {
        const int c = t.column(k);
        if (c >= 0 && !t.rows[r][c].empty()) s.files[k] = t.rows[r][c];
      }
      find_subject_files(s, o);
      st.subjects.push_back(std::move(s));
    }
  } else {
    std::vector<std::string> names = o.subject_list;
    for (const auto& n : names)
      if (n.empty() || n.find_first_of("/\\") != std::string::npos || n == "." || n == "..")
        throw InvalidInputError(
            "--subjects: '" + n + "' is not a plain folder name of " + subjects_dir +
            " (no '/', '\\', '.' or '..'): outputs are written under OUT/subjects/<name>");
    if (names.empty()) {
      for (const auto& e : fs::directory_iterator(path, ec))
        if (e.is_directory() && fs::is_directory(e.path() / "surf"))
          names.push_back(e.path().filename().string());
      std::sort(names.begin(), names.end());
    }
    for (const auto& n : names) {
      StudySubject s;
      s.id = n;
      s.dir = subjects_dir + "/" + n;
      find_subject_files(s, o);
      st.subjects.push_back(std::move(s));
    }
  }
  // Drop duplicate ids.
  for (size_t i = 0; i < st.subjects.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (st.subjects[i].id == st.subjects[j].id)
        throw IoError(path + ": participant '" + st.subjects[i].id + "' is listed twice");
  // The template.
  std::string tid = o.template_id;
  if (tid.empty()) tid = fs::is_directory(subjects_dir + "/base/surf", ec) ? "base" : "";
  if (tid.empty()) {
    if (st.subjects.empty()) throw IoError(path + ": the study lists no subjects");
    st.template_subject = st.subjects.front();
  } else {
    auto it = std::find_if(st.subjects.begin(), st.subjects.end(),
                           [&](const StudySubject& s) { return s.id == tid; });
    if (it != st.subjects.end()) {
      st.template_subject = *it;
    } else {
      st.template_subject.id = tid;
      st.template_subject.dir = fs::is_directory(tid, ec) ? tid : subjects_dir + "/" + tid;
      if (!fs::is_directory(st.template_subject.dir, ec))
        throw IoError(path + ": template subject '" + tid + "' not found (no folder " +
                      st.template_subject.dir + ")");
      st.template_subject.id = fs::path(st.template_subject.dir).filename().string();
      find_subject_files(st.template_subject, o);
    }
  }
  if (st.subjects.empty()) throw IoError(path + ": the study lists no subjects");
  return st;
}

}  // namespace gcmap
