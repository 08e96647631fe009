#include "gcmap/cohort/cohort_store.hpp"

#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <mutex>

#include "gcmap/errors.hpp"
#include "gcmap/io/limits.hpp"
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
  Id ds(c.check(H5Dcreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                "create " + name));
  std::vector<const char*> p;
  for (const auto& s : v) p.push_back(s.c_str());
  if (n) c.check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), "write strings", 0);
}

template <typename T>
void write_array(const Ctx& c, hid_t loc, const std::string& name, hid_t type, const T* data,
                 std::vector<hsize_t> dims) {
  Id space(
      c.check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), "create a dataspace"));
  Id ds(c.check(H5Dcreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                "create " + name));
  hsize_t total = 1;
  for (auto d : dims) total *= d;
  if (total) c.check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), ("write " + name).c_str(), 0);
}

void write_string_attribute(const Ctx& c, hid_t loc, const char* name, const std::string& value) {
  Id type = string_type(c);
  Id space(c.check(H5Screate(H5S_SCALAR), "create a dataspace"));
  Id a(c.check(H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT),
               std::string("create attribute ") + name));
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
  return Id(c.check(H5Gcreate2(loc, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                    std::string("create group ") + name));
}

// The reader's checks: each failure names the file and the dataset.
struct Reader {
  std::string path;
  hid_t file;

  [[noreturn]] void fail(const std::string& what) const { throw IoError(path + ": " + what); }

  bool exists(const std::string& name) const {
    // Check each path component so a missing group does not raise an HDF5 error.
    size_t pos = 1;
    while (true) {
      const size_t next = name.find('/', pos);
      const std::string part = name.substr(0, next);
      if (H5Lexists(file, part.c_str(), H5P_DEFAULT) <= 0) return false;
      if (next == std::string::npos) return true;
      pos = next + 1;
    }
  }

  std::vector<hsize_t> dims(hid_t ds, const std::string& name) const {
    Id sp(H5Dget_space(ds));
    const int r = H5Sget_simple_extent_ndims(sp);
    if (r < 0 || r > 3) fail(name + " has an unreadable shape");
    std::vector<hsize_t> d(static_cast<size_t>(r));
    H5Sget_simple_extent_dims(sp, d.data(), nullptr);
    return d;
  }

  Id open(const std::string& name) const {
    if (!exists(name)) fail("missing dataset " + name);
    const hid_t id = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
    if (id < 0) fail("cannot open dataset " + name);
    return Id(id);
  }

  template <typename T>
  std::vector<T> numeric(const std::string& name, hid_t type, std::vector<hsize_t> expect) const {
    Id ds = open(name);
    const std::vector<hsize_t> d = dims(ds, name);
    if (d.size() != expect.size())
      fail(name + " has " + std::to_string(d.size()) + " dimensions, expected " +
           std::to_string(expect.size()));
    size_t total = 1;
    for (size_t i = 0; i < d.size(); ++i) {
      if (expect[i] && d[i] != expect[i])
        fail(name + " has " + std::to_string(d[i]) + " entries along dimension " + std::to_string(i) +
             ", expected " + std::to_string(expect[i]));
      if (d[i] > (1ULL << 31)) fail(name + " is implausibly large");
      total *= d[i];
    }
    if (total > (1ULL << 30)) fail(name + " is implausibly large");
    std::vector<T> out(total);
    if (total && H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
      fail("cannot read " + name);
    return out;
  }

  hsize_t length(const std::string& name) const {
    Id ds = open(name);
    const auto d = dims(ds, name);
    if (d.empty()) fail(name + " is not an array");
    return d[0];
  }

  // Variable- or fixed-length (h5py, other writers) strings.
  std::vector<std::string> strings(const std::string& name, hsize_t expect) const {
    Id ds = open(name);
    const auto d = dims(ds, name);
    if (d.size() != 1 || (expect && d[0] != expect))
      fail(name + " should hold " + std::to_string(expect) + " strings");
    if (d[0] > (1ULL << 26)) fail(name + " is implausibly large");
    Id ft(H5Dget_type(ds));
    if (H5Tget_class(ft) != H5T_STRING) fail(name + " does not hold strings");
    std::vector<std::string> out;
    if (H5Tis_variable_str(ft) > 0) {
      Id mt(H5Tcopy(H5T_C_S1));
      H5Tset_size(mt, H5T_VARIABLE);
      H5Tset_cset(mt, H5T_CSET_UTF8);
      std::vector<char*> buf(d[0], nullptr);
      if (d[0] && H5Dread(ds, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0) fail("cannot read " + name);
      for (char* s : buf) out.emplace_back(s ? s : "");
      Id sp(H5Dget_space(ds));
      if (d[0]) H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, buf.data());
    } else {
      const size_t w = H5Tget_size(ft);
      if (w == 0 || w > 65536) fail(name + " has an unreadable string width");
      std::vector<char> buf(d[0] * w);
      Id mt(H5Tcopy(H5T_C_S1));
      H5Tset_size(mt, w);
      if (d[0] && H5Dread(ds, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0) fail("cannot read " + name);
      for (hsize_t i = 0; i < d[0]; ++i) {
        std::string s(buf.data() + i * w, w);
        s.erase(s.find_last_not_of('\0') + 1);
        out.push_back(s);
      }
    }
    return out;
  }

  // A group of one double dataset per column (its name), S values each: covariates, diagnostics. Name order.
  std::map<std::string, std::vector<double>> columns(const std::string& group, hsize_t S) const {
    std::map<std::string, std::vector<double>> out;
    if (!exists(group)) return out;
    Id g(H5Gopen2(file, group.c_str(), H5P_DEFAULT));
    H5G_info_t info;
    if (g < 0 || H5Gget_info(g, &info) < 0) fail("cannot open group " + group);
    std::vector<std::string> names;
    for (hsize_t i = 0; i < info.nlinks; ++i) {
      char name[256] = {0};
      H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof(name) - 1, H5P_DEFAULT);
      names.emplace_back(name);
    }
    for (const auto& n : names) out[n] = numeric<double>(group + "/" + n, H5T_NATIVE_DOUBLE, {S});
    return out;
  }

  // /template's name attribute, variable- or fixed-length; "" when absent or unreadable.
  std::string template_name() const {
    if (!exists("/template")) return "";
    Id g(H5Gopen2(file, "/template", H5P_DEFAULT));
    if (g < 0 || H5Aexists(g, "name") <= 0) return "";
    Id at(H5Aopen(g, "name", H5P_DEFAULT));
    Id ft(H5Aget_type(at));
    std::string out;
    if (H5Tis_variable_str(ft) > 0) {
      Id mt(H5Tcopy(H5T_C_S1));
      H5Tset_size(mt, H5T_VARIABLE);
      char* s = nullptr;
      if (H5Aread(at, mt, &s) >= 0 && s) {
        out = s;
        H5free_memory(s);
      }
    } else {
      const size_t w = H5Tget_size(ft);
      if (w > 0 && w < 4096) {
        std::string s(w, '\0');
        Id mt(H5Tcopy(H5T_C_S1));
        H5Tset_size(mt, w);
        if (H5Aread(at, mt, s.data()) >= 0) out = s.substr(0, s.find('\0'));
      }
    }
    return out;
  }
};

}  // namespace

int CohortStore::attribute(const std::string& name) const {
  for (size_t a = 0; a < attributes.size(); ++a)
    if (attributes[a] == name) return static_cast<int>(a);
  std::string all;
  for (const auto& a : attributes) all += (all.empty() ? "" : ", ") + a;
  throw InvalidInputError("cohort store: no attribute '" + name + "' (has: " + all + ")");
}

const std::vector<std::string>& cohort_diagnostic_names() {
  static const std::vector<std::string> n = {"flipped_faces", "dice", "refinement_steps", "seconds",
                                             "truth_error_mean"};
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
  if (h.template_labels.ids.size() != static_cast<long>(m.V))
    throw InvalidInputError(path + ": one template label per vertex expected");
  m.file = Id(c.check(H5Fcreate(m.tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create the file"));
  {
    const int version = 1;
    Id space(c.check(H5Screate(H5S_SCALAR), "create a dataspace"));
    Id a(c.check(H5Acreate2(m.file, "gcmap_cohort_version", H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT),
                 "create the version"));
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
      if (values.size() != m.S)
        throw InvalidInputError(path + ": covariate " + name + " needs one value per subject");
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
    const hsize_t dims[3] = {m.S, m.V, m.A},
                  chunk[3] = {1, std::max<hsize_t>(m.V, 1), std::max<hsize_t>(m.A, 1)};
    Id space(c.check(H5Screate_simple(3, dims, nullptr), "create a dataspace"));
    Id plist(c.check(H5Pcreate(H5P_DATASET_CREATE), "make a property list"));
    if (m.S && m.V && m.A) c.check(H5Pset_chunk(plist, 3, chunk), "set the chunk shape", 0);
    const float fill = std::numeric_limits<float>::quiet_NaN();
    c.check(H5Pset_fill_value(plist, H5T_NATIVE_FLOAT, &fill), "set the fill value", 0);
    // Rows are written whole (one chunk each): never write the fill first; commit() writes NaN rows for the
    // rest.
    c.check(H5Pset_fill_time(plist, H5D_FILL_TIME_NEVER), "set the fill time", 0);
    m.data = Id(c.check(H5Dcreate2(m.file, "data", H5T_IEEE_F32LE, space, H5P_DEFAULT, plist, H5P_DEFAULT),
                        "create /data"));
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
  if (row < 0 || static_cast<hsize_t>(row) >= m.S)
    throw InvalidInputError(m.path + ": subject row " + std::to_string(row) + " out of range");
  if (static_cast<hsize_t>(r.data.rows()) != m.V || static_cast<hsize_t>(r.data.cols()) != m.A)
    throw InvalidInputError(m.path + ": subject " + r.id + " has " + std::to_string(r.data.rows()) + "×" +
                            std::to_string(r.data.cols()) + " values, the store " + std::to_string(m.V) +
                            "×" + std::to_string(m.A));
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
    c.check(H5Dwrite(m.diag[i], H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, &r.diagnostics[i]),
            "write diagnostics", 0);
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
    // Rows never written (failed or missing subjects) are NaN explicitly (the fill value is not written, see
    // above).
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

CohortStore read_cohort_store(const std::string& path) {
  io::require_regular_file(path, "cohort store");  // a FIFO would block H5Fis_hdf5 forever
  std::lock_guard<std::mutex> lock(h5_lock());
  quiet();
  if (H5Fis_hdf5(path.c_str()) <= 0) throw IoError(path + ": not an HDF5 file (or missing)");
  Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (file < 0) throw IoError(path + ": cannot open");
  const Reader r{path, file};
  {
    if (H5Aexists(file, "gcmap_cohort_version") <= 0) r.fail("no gcmap_cohort_version attribute on /");
    Id at(H5Aopen(file, "gcmap_cohort_version", H5P_DEFAULT));
    int version = 0;
    if (H5Aread(at, H5T_NATIVE_INT, &version) < 0 || version != 1)
      r.fail("gcmap_cohort_version is " + std::to_string(version) + ", this reader knows 1");
  }
  CohortStore c;
  const hsize_t V = r.length("/template/vertices");
  const auto vx = r.numeric<double>("/template/vertices", H5T_NATIVE_DOUBLE, {V, 3});
  c.template_mesh.V = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
      vx.data(), static_cast<Eigen::Index>(V), 3);
  const hsize_t F = r.length("/template/faces");
  const auto fx = r.numeric<int>("/template/faces", H5T_NATIVE_INT, {F, 3});
  c.template_mesh.F = Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>>(
      fx.data(), static_cast<Eigen::Index>(F), 3);
  const Eigen::MatrixX3i& faces = c.template_mesh.F;
  for (Eigen::Index f = 0; f < faces.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (faces(f, k) < 0 || faces(f, k) >= static_cast<int>(V))
        r.fail("/template/faces row " + std::to_string(f) + " names vertex " + std::to_string(faces(f, k)) +
               " of " + std::to_string(V));
  const auto lab = r.numeric<int>("/template/labels", H5T_NATIVE_INT, {V});
  c.template_labels.ids = Eigen::Map<const Eigen::VectorXi>(lab.data(), static_cast<Eigen::Index>(V));
  if (r.exists("/template/label_ids")) {
    const auto ids = r.numeric<int>("/template/label_ids", H5T_NATIVE_INT, {0});
    const auto names = r.strings("/template/label_names", ids.size());
    for (size_t k = 0; k < ids.size(); ++k)
      c.template_labels.table.entries.push_back(make_label_entry(ids[k], names[k]));
  }
  c.template_name = r.template_name();
  c.attributes = r.strings("/attributes/names", 0);
  c.subject_ids = r.strings("/subjects/id", 0);
  const hsize_t S = c.subject_ids.size(), A = c.attributes.size();
  c.groups = r.strings("/subjects/group", S);
  if (r.exists("/subjects/status")) {
    const auto st = r.numeric<int>("/subjects/status", H5T_NATIVE_INT, {S});
    c.status = Eigen::Map<const Eigen::VectorXi>(st.data(), static_cast<Eigen::Index>(S));
  } else {
    c.status = Eigen::VectorXi::Ones(static_cast<Eigen::Index>(S));
  }
  if (r.exists("/subjects/hash")) c.hashes = r.strings("/subjects/hash", S);
  c.covariates = r.columns("/subjects/covariates", S);
  c.diagnostics = r.columns("/diagnostics", S);
  // /data: S×V×A, read one subject at a time.
  Id ds = r.open("/data");
  const auto d = r.dims(ds, "/data");
  if (d.size() != 3 || d[0] != S || d[1] != V || d[2] != A)
    r.fail("/data should be " + std::to_string(S) + "x" + std::to_string(V) + "x" + std::to_string(A));
  io::check_allocation(path,
                       std::to_string(S) + " subjects × " + std::to_string(V) + " vertices × " +
                           std::to_string(A) + " attributes",
                       static_cast<long double>(S) * V * A * sizeof(float));  // before allocating
  c.data.assign(A, Eigen::MatrixXf(static_cast<Eigen::Index>(S), static_cast<Eigen::Index>(V)));
  std::vector<float> row(V * A);
  Id fs(H5Dget_space(ds));
  const hsize_t count[3] = {1, V, A};
  Id ms(H5Screate_simple(3, count, nullptr));
  for (hsize_t s = 0; s < S; ++s) {
    const hsize_t start[3] = {s, 0, 0};
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, nullptr, count, nullptr);
    if (H5Dread(ds, H5T_NATIVE_FLOAT, ms, fs, H5P_DEFAULT, row.data()) < 0)
      r.fail("cannot read /data of subject " + c.subject_ids[s]);
    for (hsize_t v = 0; v < V; ++v)
      for (hsize_t a = 0; a < A; ++a)
        c.data[a](static_cast<Eigen::Index>(s), static_cast<Eigen::Index>(v)) = row[v * A + a];
  }
  return c;
}

void write_cohort_store(const std::string& path, const CohortStore& c) {
  const int S = c.subjects(), V = c.vertices(), A = static_cast<int>(c.attributes.size());
  if (c.data.size() != static_cast<size_t>(A))
    throw InvalidInputError(path + ": one data matrix per attribute expected");
  for (const auto& m : c.data)
    if (m.rows() != S || m.cols() != V)
      throw InvalidInputError(path + ": data matrices must be subjects × template vertices");
  if (c.status.size() && c.status.size() != S)
    throw InvalidInputError(path + ": one status per subject expected");
  if (!c.hashes.empty() && c.hashes.size() != static_cast<size_t>(S))
    throw InvalidInputError(path + ": one hash per subject expected");
  for (const auto& [name, values] : c.diagnostics)
    if (values.size() != static_cast<size_t>(S))
      throw InvalidInputError(path + ": diagnostic " + name + " needs one value per subject");
  CohortStoreWriter w(path, c);
  SubjectResult r;
  r.data.resize(V, A);
  for (int s = 0; s < S; ++s) {
    if (c.status.size() && c.status(s) != 1) continue;  // the writer leaves it NaN with status 0
    r.id = c.subject_ids[static_cast<size_t>(s)];
    r.hash = c.hashes.empty() ? "" : c.hashes[static_cast<size_t>(s)];
    for (int a = 0; a < A; ++a) r.data.col(a) = c.data[static_cast<size_t>(a)].row(s).transpose();
    r.diagnostics.clear();
    for (const auto& n : cohort_diagnostic_names()) {
      const auto it = c.diagnostics.find(n);
      r.diagnostics.push_back(it == c.diagnostics.end() ? std::numeric_limits<double>::quiet_NaN()
                                                        : it->second[static_cast<size_t>(s)]);
    }
    w.write_subject(s, r);
  }
  w.commit();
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
      write_array(c, file, "data", H5T_IEEE_F32LE, d.data(),
                  {static_cast<hsize_t>(d.rows()), static_cast<hsize_t>(d.cols())});
      Id g = create_group(c, file, "diagnostics");
      const auto& names = cohort_diagnostic_names();
      if (r.diagnostics.size() != names.size())
        throw InvalidInputError(path + ": wrong number of diagnostics");
      for (size_t i = 0; i < names.size(); ++i)
        write_array(c, g, names[i], H5T_NATIVE_DOUBLE, &r.diagnostics[i], {1});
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
    if (d.size())
      c.check(H5Dread(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, d.data()), "read /data", 0);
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
