#include "gcmap/cohort/cohort_store.hpp"

#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <mutex>

#include "gcmap/errors.hpp"
#include "gcmap/io/temporaries.hpp"

namespace gcmap {
namespace {

std::mutex& h5_lock() {
  static std::mutex m;
  return m;
}

// HDF5 prints nothing (its error stack goes into our messages, see h5_reason), and its atexit clean-up is
// off: after a failed write (a full disk, a file-size limit) that clean-up closed the half-closed datasets
// again, printed its error stack and crashed in H5D_close. H5dont_atexit works only before the library starts
// (else it is a no-op).
void quiet() {
  static std::once_flag once;
  std::call_once(once, [] {
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  });
}

// Closes an HDF5 identifier of any kind at scope exit.
struct Id {
  hid_t id = -1;
  Id() = default;
  explicit Id(hid_t i) : id(i) {}
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  Id(Id&& o) noexcept : id(o.id) { o.id = -1; }
  Id& operator=(Id&& o) noexcept {
    std::swap(id, o.id);
    return *this;
  }
  ~Id() {
    if (id >= 0) H5Idec_ref(id);
  }
  operator hid_t() const { return id; }
};

// The reason HDF5 gives for its last failure, in one line: the deepest entry of its error stack (where the
// system call failed: "... errno = 27, error message = 'File too large' ..." becomes "File too large"), else
// its minor message. The stack is cleared; HDF5 printing is off (quiet), so nothing else reaches the
// terminal.
std::string h5_reason() {
  struct Walk {
    std::string desc, minor;
    bool first = true;
  } w;
  const hid_t stack = H5Eget_current_stack();
  if (stack < 0) return "";
  H5Ewalk2(
      stack, H5E_WALK_UPWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        auto& w = *static_cast<Walk*>(data);
        if (!w.first) return 0;
        w.first = false;
        if (e->desc) w.desc = e->desc;
        char minor[256] = {0};
        H5E_type_t type;
        if (H5Eget_msg(e->min_num, &type, minor, sizeof minor) > 0) w.minor = minor;
        return 0;
      },
      &w);
  H5Eclose_stack(stack);
  const size_t at = w.desc.find("error message = '");
  if (at != std::string::npos) {
    const size_t from = at + 17, to = w.desc.find('\'', from);
    return w.desc.substr(from, to == std::string::npos ? std::string::npos : to - from);
  }
  if (!w.desc.empty() && !w.minor.empty()) return w.minor + ": " + w.desc;
  return !w.desc.empty() ? w.desc : w.minor;
}

struct Ctx {
  std::string file;
  [[noreturn]] void fail(const std::string& what) const {
    const std::string why = h5_reason();
    throw IoError(file + ": HDF5 cannot " + what + (why.empty() ? "" : " (" + why + ")"));
  }
  hid_t check(hid_t id, const std::string& what) const {
    if (id < 0) fail(what);
    return id;
  }
  void check(herr_t e, const std::string& what, int) const {
    if (e < 0) fail(what);
  }
};

Id string_type(const Ctx& c) {
  Id t(c.check(H5Tcopy(H5T_C_S1), "make a string type"));
  c.check(H5Tset_size(t, H5T_VARIABLE), "make a string type", 0);
  c.check(H5Tset_cset(t, H5T_CSET_UTF8), "make a string type", 0);
  return t;
}

void write_strings(const Ctx& c, hid_t loc, const std::string& name, const std::vector<std::string>& v) {
  const hsize_t n = v.size();
  Id space(c.check(H5Screate_simple(1, &n, nullptr), "create a dataspace"));
  Id type = string_type(c);
  Id ds(c.check(H5Dcreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create " + name));
  std::vector<const char*> p;
  for (const auto& s : v) p.push_back(s.c_str());
  if (n) c.check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), "write strings", 0);
}

template <typename T>
void write_array(const Ctx& c, hid_t loc, const std::string& name, hid_t type, const T* data, std::vector<hsize_t> dims) {
  Id space(c.check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), "create a dataspace"));
  Id ds(c.check(H5Dcreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create " + name));
  hsize_t total = 1;
  for (auto d : dims) total *= d;
  if (total) c.check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), ("write " + name).c_str(), 0);
}

void write_string_attribute(const Ctx& c, hid_t loc, const char* name, const std::string& value) {
  Id type = string_type(c);
  Id space(c.check(H5Screate(H5S_SCALAR), "create a dataspace"));
  Id a(c.check(H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT), std::string("create attribute ") + name));
  const char* p = value.c_str();
  c.check(H5Awrite(a, type, &p), "write an attribute", 0);
}

std::string read_string_attribute(const Ctx& c, hid_t loc, const char* name) {
  Id a(c.check(H5Aopen(loc, name, H5P_DEFAULT), std::string("open attribute ") + name));
  Id type = string_type(c);
  char* p = nullptr;
  c.check(H5Aread(a, type, &p), "read an attribute", 0);
  std::string s = p ? p : "";
  if (p) H5free_memory(p);
  return s;
}

Id create_group(const Ctx& c, hid_t loc, const char* name) {
  return Id(c.check(H5Gcreate2(loc, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), std::string("create group ") + name));
}

}  // namespace

const std::vector<std::string>& cohort_diagnostic_names() {
  static const std::vector<std::string> n = {"flipped_faces", "dice", "refinement_steps", "seconds", "truth_error_mean"};
  return n;
}

struct CohortStoreWriter::Impl {
  Ctx ctx;
  std::string path, tmp;
  Id file, data, status, hash;
  std::vector<Id> diag;
  hsize_t S = 0, V = 0, A = 0;
  std::vector<char> written;  // rows written so far; commit fills the others with NaN
  bool committed = false;
};

CohortStoreWriter::CohortStoreWriter(const std::string& path, const CohortStoreHeader& h) : impl_(new Impl) {
  std::lock_guard<std::mutex> lock(h5_lock());
  quiet();
  Impl& m = *impl_;
  m.path = path;
  m.tmp = io::temp_path_for(path);
  m.ctx.file = path;
  const Ctx& c = m.ctx;
  m.S = h.subject_ids.size();
  m.V = static_cast<hsize_t>(h.template_mesh.num_vertices());
  m.A = h.attributes.size();
  m.written.assign(m.S, 0);
  if (h.groups.size() != m.S) throw InvalidInputError(path + ": one group per subject expected");
  if (h.template_labels.ids.size() != static_cast<long>(m.V)) throw InvalidInputError(path + ": one template label per vertex expected");
  m.file = Id(c.check(H5Fcreate(m.tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create the file"));
  {
    const int version = 1;
    Id space(c.check(H5Screate(H5S_SCALAR), "create a dataspace"));
    Id a(c.check(H5Acreate2(m.file, "gcmap_cohort_version", H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT), "create the version"));
    c.check(H5Awrite(a, H5T_NATIVE_INT, &version), "write the version", 0);
  }
  {
    Id g = create_group(c, m.file, "template");
    write_string_attribute(c, g, "name", h.template_name);
    Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> V = h.template_mesh.V;
    Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> F = h.template_mesh.F;
    write_array(c, g, "vertices", H5T_NATIVE_DOUBLE, V.data(), {m.V, 3});
    write_array(c, g, "faces", H5T_NATIVE_INT, F.data(), {static_cast<hsize_t>(F.rows()), 3});
    const Eigen::VectorXi ids = h.template_labels.ids;
    write_array(c, g, "labels", H5T_NATIVE_INT, ids.data(), {m.V});
    std::vector<int> lid;
    std::vector<std::string> lname;
    for (const auto& e : h.template_labels.table.entries) lid.push_back(e.id), lname.push_back(e.name);
    write_array(c, g, "label_ids", H5T_NATIVE_INT, lid.data(), {lid.size()});
    write_strings(c, g, "label_names", lname);
  }
  {
    Id g = create_group(c, m.file, "attributes");
    write_strings(c, g, "names", h.attributes);
  }
  {
    Id g = create_group(c, m.file, "subjects");
    write_strings(c, g, "id", h.subject_ids);
    write_strings(c, g, "group", h.groups);
    Id cg = create_group(c, g, "covariates");
    for (const auto& [name, values] : h.covariates) {
      if (name.empty() || name.size() > 255 || name.find('/') != std::string::npos || name == "." ||
          name == "..")
        throw InvalidInputError(path + ": covariate name '" + name.substr(0, 40) +
                                (name.size() > 40 ? "..." : "") +
                                "' cannot name a dataset (empty, over 255 bytes, or with '/')");
      if (values.size() != m.S) throw InvalidInputError(path + ": covariate " + name + " needs one value per subject");
      write_array(c, cg, name, H5T_NATIVE_DOUBLE, values.data(), {m.S});
    }
    const std::vector<int> zeros(m.S, 0);
    write_array(c, g, "status", H5T_NATIVE_INT, zeros.data(), {m.S});
    m.status = Id(c.check(H5Dopen2(g, "status", H5P_DEFAULT), "open status"));
    write_strings(c, g, "hash", std::vector<std::string>(m.S));
    m.hash = Id(c.check(H5Dopen2(g, "hash", H5P_DEFAULT), "open hash"));
  }
  {
    Id g = create_group(c, m.file, "diagnostics");
    const std::vector<double> nan(m.S, std::numeric_limits<double>::quiet_NaN());
    for (const auto& n : cohort_diagnostic_names()) {
      write_array(c, g, n, H5T_NATIVE_DOUBLE, nan.data(), {m.S});
      m.diag.emplace_back(c.check(H5Dopen2(g, n.c_str(), H5P_DEFAULT), "open diagnostics"));
    }
  }
  {
    const hsize_t dims[3] = {m.S, m.V, m.A}, chunk[3] = {1, std::max<hsize_t>(m.V, 1), std::max<hsize_t>(m.A, 1)};
    Id space(c.check(H5Screate_simple(3, dims, nullptr), "create a dataspace"));
    Id plist(c.check(H5Pcreate(H5P_DATASET_CREATE), "make a property list"));
    if (m.S && m.V && m.A) c.check(H5Pset_chunk(plist, 3, chunk), "set the chunk shape", 0);
    const float fill = std::numeric_limits<float>::quiet_NaN();
    c.check(H5Pset_fill_value(plist, H5T_NATIVE_FLOAT, &fill), "set the fill value", 0);
    // Rows are written whole (one chunk each): never write the fill first; commit() writes NaN rows for the rest.
    c.check(H5Pset_fill_time(plist, H5D_FILL_TIME_NEVER), "set the fill time", 0);
    m.data = Id(c.check(H5Dcreate2(m.file, "data", H5T_IEEE_F32LE, space, H5P_DEFAULT, plist, H5P_DEFAULT), "create /data"));
  }
}

CohortStoreWriter::~CohortStoreWriter() {
  if (!impl_ || impl_->committed) return;
  std::lock_guard<std::mutex> lock(h5_lock());
  impl_->data = Id(), impl_->status = Id(), impl_->hash = Id(), impl_->diag.clear(), impl_->file = Id();
  io::discard_temp(impl_->tmp);
}

void CohortStoreWriter::write_subject(int row, const SubjectResult& r) {
  std::lock_guard<std::mutex> lock(h5_lock());
  Impl& m = *impl_;
  const Ctx& c = m.ctx;
  if (row < 0 || static_cast<hsize_t>(row) >= m.S) throw InvalidInputError(m.path + ": subject row " + std::to_string(row) + " out of range");
  if (static_cast<hsize_t>(r.data.rows()) != m.V || static_cast<hsize_t>(r.data.cols()) != m.A)
    throw InvalidInputError(m.path + ": subject " + r.id + " has " + std::to_string(r.data.rows()) + "×" +
                            std::to_string(r.data.cols()) + " values, the store " + std::to_string(m.V) + "×" + std::to_string(m.A));
  if (r.diagnostics.size() != cohort_diagnostic_names().size())
    throw InvalidInputError(m.path + ": subject " + r.id + ": wrong number of diagnostics");
  auto select_row = [&](hid_t ds, int rank, const hsize_t* count) {
    Id space(c.check(H5Dget_space(ds), "get a dataspace"));
    hsize_t start[3] = {static_cast<hsize_t>(row), 0, 0};
    c.check(H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr), "select a row", 0);
    (void)rank;
    return space;
  };
  m.written[row] = 1;
  {
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> d = r.data;
    const hsize_t count[3] = {1, m.V, m.A};
    Id fs = select_row(m.data, 3, count);
    Id ms(c.check(H5Screate_simple(3, count, nullptr), "create a dataspace"));
    c.check(H5Dwrite(m.data, H5T_NATIVE_FLOAT, ms, fs, H5P_DEFAULT, d.data()), "write /data", 0);
  }
  const hsize_t one = 1;
  Id ms(c.check(H5Screate_simple(1, &one, nullptr), "create a dataspace"));
  for (size_t i = 0; i < m.diag.size(); ++i) {
    Id fs = select_row(m.diag[i], 1, &one);
    c.check(H5Dwrite(m.diag[i], H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, &r.diagnostics[i]), "write diagnostics", 0);
  }
  {
    Id fs = select_row(m.hash, 1, &one);
    Id type = string_type(c);
    const char* p = r.hash.c_str();
    c.check(H5Dwrite(m.hash, type, ms, fs, H5P_DEFAULT, &p), "write the hash", 0);
  }
  {
    Id fs = select_row(m.status, 1, &one);
    const int done = 1;
    c.check(H5Dwrite(m.status, H5T_NATIVE_INT, ms, fs, H5P_DEFAULT, &done), "write the status", 0);
  }
}

void CohortStoreWriter::commit() {
  std::lock_guard<std::mutex> lock(h5_lock());
  Impl& m = *impl_;
  {
    // Rows never written (failed or missing subjects) are NaN explicitly (the fill value is not written, see above).
    const Ctx& c = m.ctx;
    std::vector<float> nan;
    for (hsize_t row = 0; row < m.S; ++row) {
      if (m.written[row]) continue;
      if (nan.empty()) nan.assign(m.V * m.A, std::numeric_limits<float>::quiet_NaN());
      const hsize_t count[3] = {1, m.V, m.A}, start[3] = {row, 0, 0};
      Id fs(c.check(H5Dget_space(m.data), "get a dataspace"));
      c.check(H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, nullptr, count, nullptr), "select a row", 0);
      Id ms(c.check(H5Screate_simple(3, count, nullptr), "create a dataspace"));
      c.check(H5Dwrite(m.data, H5T_NATIVE_FLOAT, ms, fs, H5P_DEFAULT, nan.data()), "write /data", 0);
    }
  }
  // Closing the datasets flushes their chunks: that is where a full disk or a file-size limit shows.
  std::string why;
  auto close = [&](Id& id) {
    if (id.id >= 0 && H5Dclose(id.id) < 0 && why.empty()) why = h5_reason();
    id.id = -1;
  };
  close(m.data), close(m.status), close(m.hash);
  for (auto& d : m.diag) close(d);
  m.diag.clear();
  const herr_t e = H5Fclose(m.file.id);
  m.file.id = -1;
  if (e < 0 && why.empty()) why = h5_reason();
  if (e < 0 || !why.empty()) {
    io::discard_temp(m.tmp);
    throw IoError(m.path + ": HDF5 cannot write the store" +
                  (why.empty() ? std::string() : " (" + why + ")"));
  }
  io::commit_temp(m.tmp, m.path);
  m.committed = true;
}

void write_subject_result(const std::string& path, const SubjectResult& r) {
  std::lock_guard<std::mutex> lock(h5_lock());
  quiet();
  const std::string tmp = io::temp_path_for(path);
  Ctx c{path};
  try {
    {
      Id file(c.check(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create the file"));
      write_string_attribute(c, file, "id", r.id);
      write_string_attribute(c, file, "hash", r.hash);
      const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> d = r.data;
      write_array(c, file, "data", H5T_IEEE_F32LE, d.data(), {static_cast<hsize_t>(d.rows()), static_cast<hsize_t>(d.cols())});
      Id g = create_group(c, file, "diagnostics");
      const auto& names = cohort_diagnostic_names();
      if (r.diagnostics.size() != names.size()) throw InvalidInputError(path + ": wrong number of diagnostics");
      for (size_t i = 0; i < names.size(); ++i) write_array(c, g, names[i], H5T_NATIVE_DOUBLE, &r.diagnostics[i], {1});
      if (H5Fclose(file.id) < 0) {
        file.id = -1;
        const std::string why = h5_reason();
        throw IoError(path + ": HDF5 cannot write the file" +
                      (why.empty() ? std::string() : " (" + why + ")"));
      }
      file.id = -1;
    }
    io::commit_temp(tmp, path);
  } catch (...) {
    io::discard_temp(tmp);
    throw;
  }
}

SubjectResult read_subject_result(const std::string& path) {
  std::lock_guard<std::mutex> lock(h5_lock());
  quiet();
  Ctx c{path};
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw IoError(path + ": no such subject result");
  Id file(c.check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open the file (not HDF5?)"));
  SubjectResult r;
  r.id = read_string_attribute(c, file, "id");
  r.hash = read_string_attribute(c, file, "hash");
  {
    Id ds(c.check(H5Dopen2(file, "data", H5P_DEFAULT), "open /data"));
    Id space(c.check(H5Dget_space(ds), "get a dataspace"));
    hsize_t dims[2] = {0, 0};
    if (H5Sget_simple_extent_ndims(space) != 2) throw IoError(path + ": /data is not two-dimensional");
    H5Sget_simple_extent_dims(space, dims, nullptr);
    if (dims[0] > (1u << 28) || dims[1] > 4096 || dims[0] * dims[1] > (1ull << 32))
      throw IoError(path + ": /data has an implausible shape");
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> d(dims[0], dims[1]);
    if (d.size()) c.check(H5Dread(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, d.data()), "read /data", 0);
    r.data = d;
  }
  for (const auto& n : cohort_diagnostic_names()) {
    Id ds(c.check(H5Dopen2(file, ("diagnostics/" + n).c_str(), H5P_DEFAULT), "open diagnostics/" + n));
    double x = 0;
    c.check(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &x), "read diagnostics", 0);
    r.diagnostics.push_back(x);
  }
  return r;
}

std::string subject_result_hash(const std::string& path) {
  std::lock_guard<std::mutex> lock(h5_lock());
  quiet();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return "";
  Ctx c{path};
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return "";
  Id file(f);
  try {
    return read_string_attribute(c, file, "hash");
  } catch (const IoError&) {
    return "";
  }
}

}  // namespace gcmap
