// The cohort store's in-memory type and its reader (the writer is cohort_store_writer.cpp, the per-subject
// result files subject_result.cpp).
#include "gcmap/cohort/cohort_store.hpp"

#include <hdf5.h>

#include <string>
#include <vector>

#include "gcmap/errors.hpp"
#include "gcmap/io/limits.hpp"
#include "hdf5_support.hpp"

namespace gcmap {
namespace {

using namespace hdf5_detail;  // the HDF5 plumbing shared by the store's files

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

}  // namespace gcmap
