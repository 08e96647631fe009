#include "gcmap/cohort/learn/learn_store_reader.hpp"

#include <hdf5.h>

#include <cmath>
#include <memory>

#include "gcmap/errors.hpp"
#include "gcmap/io/temporaries.hpp"
#include "gcmap/io/limits.hpp"

namespace gcmap::learn {

int CohortView::attribute(const std::string& name) const {
  for (size_t a = 0; a < attributes.size(); ++a)
    if (attributes[a] == name) return static_cast<int>(a);
  std::string all;
  for (const auto& a : attributes) all += (all.empty() ? "" : ", ") + a;
  throw InvalidInputError("cohort store: no attribute '" + name + "' (has: " + all + ")");
}

namespace {

struct Handle {
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  Handle(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  ~Handle() {
    if (id >= 0 && close) close(id);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  operator hid_t() const { return id; }
};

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
    Handle sp(H5Dget_space(ds), H5Sclose);
    const int r = H5Sget_simple_extent_ndims(sp);
    if (r < 0 || r > 3) fail(name + " has an unreadable shape");
    std::vector<hsize_t> d(static_cast<size_t>(r));
    H5Sget_simple_extent_dims(sp, d.data(), nullptr);
    return d;
  }

  Handle open(const std::string& name) const {
    if (!exists(name)) fail("missing dataset " + name);
    const hid_t id = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
    if (id < 0) fail("cannot open dataset " + name);
    return Handle(id, H5Dclose);
  }

  template <typename T>
  std::vector<T> numeric(const std::string& name, hid_t type, std::vector<hsize_t> expect) const {
    Handle ds = open(name);
    const std::vector<hsize_t> d = dims(ds, name);
    if (d.size() != expect.size()) fail(name + " has " + std::to_string(d.size()) + " dimensions, expected " + std::to_string(expect.size()));
    size_t total = 1;
    for (size_t i = 0; i < d.size(); ++i) {
      if (expect[i] && d[i] != expect[i])
        fail(name + " has " + std::to_string(d[i]) + " entries along dimension " + std::to_string(i) + ", expected " + std::to_string(expect[i]));
      if (d[i] > (1ULL << 31)) fail(name + " is implausibly large");
      total *= d[i];
    }
    if (total > (1ULL << 30)) fail(name + " is implausibly large");
    std::vector<T> out(total);
    if (total && H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) fail("cannot read " + name);
    return out;
  }

  hsize_t length(const std::string& name) const {
    Handle ds = open(name);
    const auto d = dims(ds, name);
    if (d.empty()) fail(name + " is not an array");
    return d[0];
  }

  std::vector<std::string> strings(const std::string& name, hsize_t expect) const {
    Handle ds = open(name);
    const auto d = dims(ds, name);
    if (d.size() != 1 || (expect && d[0] != expect)) fail(name + " should hold " + std::to_string(expect) + " strings");
    if (d[0] > (1ULL << 26)) fail(name + " is implausibly large");
    Handle ft(H5Dget_type(ds), H5Tclose);
    if (H5Tget_class(ft) != H5T_STRING) fail(name + " does not hold strings");
    std::vector<std::string> out;
    if (H5Tis_variable_str(ft) > 0) {
      Handle mt(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mt, H5T_VARIABLE);
      H5Tset_cset(mt, H5T_CSET_UTF8);
      std::vector<char*> buf(d[0], nullptr);
      if (d[0] && H5Dread(ds, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0) fail("cannot read " + name);
      for (char* s : buf) out.emplace_back(s ? s : "");
      Handle sp(H5Dget_space(ds), H5Sclose);
      if (d[0]) H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, buf.data());
    } else {
      const size_t w = H5Tget_size(ft);
      if (w == 0 || w > 65536) fail(name + " has an unreadable string width");
      std::vector<char> buf(d[0] * w);
      Handle mt(H5Tcopy(H5T_C_S1), H5Tclose);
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
};

}  // namespace

CohortView read_cohort_store_for_learning(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  io::require_regular_file(path, "cohort store");  // a FIFO would block H5Fis_hdf5 forever
  if (H5Fis_hdf5(path.c_str()) <= 0) throw IoError(path + ": not an HDF5 file (or missing)");
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (file < 0) throw IoError(path + ": cannot open");
  Reader r{path, file};
  {
    if (H5Aexists(file, "gcmap_cohort_version") <= 0) r.fail("no gcmap_cohort_version attribute on /");
    Handle at(H5Aopen(file, "gcmap_cohort_version", H5P_DEFAULT), H5Aclose);
    int version = 0;
    if (H5Aread(at, H5T_NATIVE_INT, &version) < 0 || version != 1)
      r.fail("gcmap_cohort_version is " + std::to_string(version) + ", this reader knows 1");
  }
  CohortView c;
  const hsize_t V = r.length("/template/vertices");
  const auto vx = r.numeric<double>("/template/vertices", H5T_NATIVE_DOUBLE, {V, 3});
  c.template_vertices = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(vx.data(), static_cast<Eigen::Index>(V), 3);
  const hsize_t F = r.length("/template/faces");
  const auto fx = r.numeric<int>("/template/faces", H5T_NATIVE_INT, {F, 3});
  c.template_faces = Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>>(fx.data(), static_cast<Eigen::Index>(F), 3);
  for (Eigen::Index f = 0; f < c.template_faces.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (c.template_faces(f, k) < 0 || c.template_faces(f, k) >= static_cast<int>(V))
        r.fail("/template/faces row " + std::to_string(f) + " names vertex " + std::to_string(c.template_faces(f, k)) + " of " + std::to_string(V));
  const auto lab = r.numeric<int>("/template/labels", H5T_NATIVE_INT, {V});
  c.template_labels = Eigen::Map<const Eigen::VectorXi>(lab.data(), static_cast<Eigen::Index>(V));
  if (r.exists("/template/label_ids")) {
    c.label_ids = r.numeric<int>("/template/label_ids", H5T_NATIVE_INT, {0});
    c.label_names = r.strings("/template/label_names", c.label_ids.size());
  }
  c.attributes = r.strings("/attributes/names", 0);
  c.ids = r.strings("/subjects/id", 0);
  const hsize_t S = c.ids.size(), A = c.attributes.size();
  c.groups = r.strings("/subjects/group", S);
  if (r.exists("/subjects/status")) {
    const auto st = r.numeric<int>("/subjects/status", H5T_NATIVE_INT, {S});
    c.status = Eigen::Map<const Eigen::VectorXi>(st.data(), static_cast<Eigen::Index>(S));
  } else {
    c.status = Eigen::VectorXi::Ones(static_cast<Eigen::Index>(S));
  }
  // A group of one double dataset per column (its name), S rows each: covariates, diagnostics.
  auto read_columns = [&](const std::string& group, std::vector<std::string>& names, Eigen::MatrixXd& m) {
    if (!r.exists(group)) return;
    Handle g(H5Gopen2(file, group.c_str(), H5P_DEFAULT), H5Gclose);
    H5G_info_t info;
    H5Gget_info(g, &info);
    for (hsize_t i = 0; i < info.nlinks; ++i) {
      char name[256] = {0};
      H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof(name) - 1, H5P_DEFAULT);
      names.emplace_back(name);
    }
    m.resize(static_cast<Eigen::Index>(S), static_cast<Eigen::Index>(names.size()));
    for (size_t k = 0; k < names.size(); ++k) {
      const auto v = r.numeric<double>(group + "/" + names[k], H5T_NATIVE_DOUBLE, {S});
      for (hsize_t i = 0; i < S; ++i) m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = v[i];
    }
  };
  read_columns("/subjects/covariates", c.covariate_names, c.covariates);
  read_columns("/diagnostics", c.diagnostic_names, c.diagnostics);  // cohort_diagnostic_names()
  if (r.exists("/template") ) {
    Handle g(H5Gopen2(file, "/template", H5P_DEFAULT), H5Gclose);
    if (H5Aexists(g, "name") > 0) {
      Handle at(H5Aopen(g, "name", H5P_DEFAULT), H5Aclose);
      Handle ft(H5Aget_type(at), H5Tclose);
      if (H5Tis_variable_str(ft) > 0) {
        Handle mt(H5Tcopy(H5T_C_S1), H5Tclose);
        H5Tset_size(mt, H5T_VARIABLE);
        char* s = nullptr;
        if (H5Aread(at, mt, &s) >= 0 && s) {
          c.template_name = s;
          H5free_memory(s);
        }
      } else {
        const size_t w = H5Tget_size(ft);
        if (w > 0 && w < 4096) {
          std::string s(w, '\0');
          Handle mt(H5Tcopy(H5T_C_S1), H5Tclose);
          H5Tset_size(mt, w);
          if (H5Aread(at, mt, s.data()) >= 0) c.template_name = s.substr(0, s.find('\0'));
        }
      }
    }
  }
  // /data: S×V×A, read one subject at a time.
  Handle ds = r.open("/data");
  const auto d = r.dims(ds, "/data");
  if (d.size() != 3 || d[0] != S || d[1] != V || d[2] != A)
    r.fail("/data should be " + std::to_string(S) + "x" + std::to_string(V) + "x" + std::to_string(A));
  io::check_allocation(path,
                       std::to_string(S) + " subjects × " + std::to_string(V) + " vertices × " +
                           std::to_string(A) + " attributes",
                       static_cast<long double>(S) * V * A * sizeof(float));  // before allocating
  c.data.assign(A, Eigen::MatrixXf(static_cast<Eigen::Index>(S), static_cast<Eigen::Index>(V)));
  std::vector<float> row(V * A);
  Handle fs(H5Dget_space(ds), H5Sclose);
  const hsize_t count[3] = {1, V, A};
  Handle ms(H5Screate_simple(3, count, nullptr), H5Sclose);
  for (hsize_t s = 0; s < S; ++s) {
    const hsize_t start[3] = {s, 0, 0};
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, nullptr, count, nullptr);
    if (H5Dread(ds, H5T_NATIVE_FLOAT, ms, fs, H5P_DEFAULT, row.data()) < 0) r.fail("cannot read /data of subject " + c.ids[s]);
    for (hsize_t v = 0; v < V; ++v)
      for (hsize_t a = 0; a < A; ++a) c.data[a](static_cast<Eigen::Index>(s), static_cast<Eigen::Index>(v)) = row[v * A + a];
  }
  return c;
}

namespace {

void write_strings(hid_t loc, const std::string& name, const std::vector<std::string>& v) {
  Handle mt(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mt, H5T_VARIABLE);
  H5Tset_cset(mt, H5T_CSET_UTF8);
  const hsize_t n = v.size();
  Handle sp(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle ds(H5Dcreate2(loc, name.c_str(), mt, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  std::vector<const char*> p;
  for (const auto& s : v) p.push_back(s.c_str());
  if (ds < 0 || (n && H5Dwrite(ds, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()) < 0)) throw IoError("cannot write " + name);
}

template <typename T>
void write_numeric(hid_t loc, const std::string& name, hid_t ftype, hid_t mtype, const T* data, std::vector<hsize_t> dims) {
  Handle sp(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Handle ds(H5Dcreate2(loc, name.c_str(), ftype, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  if (ds < 0 || H5Dwrite(ds, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) throw IoError("cannot write " + name);
}

}  // namespace

void write_cohort_store_for_learning(const std::string& path, const CohortView& c) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const std::string tmp = io::temp_path_for(path);
  {
    Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (file < 0) throw IoError(path + ": cannot create");
    const int version = 1;
    {
      Handle sp(H5Screate(H5S_SCALAR), H5Sclose);
      Handle at(H5Acreate2(file, "gcmap_cohort_version", H5T_STD_I32LE, sp, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
      H5Awrite(at, H5T_NATIVE_INT, &version);
    }
    for (const char* g : {"/template", "/attributes", "/subjects", "/subjects/covariates"})
      Handle(H5Gcreate2(file, g, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    const hsize_t V = static_cast<hsize_t>(c.template_vertices.rows()), F = static_cast<hsize_t>(c.template_faces.rows());
    const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> vr = c.template_vertices;
    const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> fr = c.template_faces;
    write_numeric(file, "/template/vertices", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, vr.data(), {V, 3});
    write_numeric(file, "/template/faces", H5T_STD_I32LE, H5T_NATIVE_INT, fr.data(), {F, 3});
    write_numeric(file, "/template/labels", H5T_STD_I32LE, H5T_NATIVE_INT, c.template_labels.data(), {V});
    write_numeric(file, "/template/label_ids", H5T_STD_I32LE, H5T_NATIVE_INT, c.label_ids.data(), {c.label_ids.size()});
    write_strings(file, "/template/label_names", c.label_names);
    write_strings(file, "/attributes/names", c.attributes);
    write_strings(file, "/subjects/id", c.ids);
    write_strings(file, "/subjects/group", c.groups);
    const hsize_t S = c.ids.size(), A = c.attributes.size();
    Eigen::VectorXi status = c.status.size() ? c.status : Eigen::VectorXi::Ones(static_cast<Eigen::Index>(S));
    write_numeric(file, "/subjects/status", H5T_STD_I32LE, H5T_NATIVE_INT, status.data(), {S});
    for (size_t k = 0; k < c.covariate_names.size(); ++k) {
      const Eigen::VectorXd col = c.covariates.col(static_cast<Eigen::Index>(k));
      write_numeric(file, "/subjects/covariates/" + c.covariate_names[k], H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, col.data(), {S});
    }
    std::vector<float> all(S * V * A);
    for (hsize_t s = 0; s < S; ++s)
      for (hsize_t v = 0; v < V; ++v)
        for (hsize_t a = 0; a < A; ++a)
          all[(s * V + v) * A + a] = c.data[a](static_cast<Eigen::Index>(s), static_cast<Eigen::Index>(v));
    write_numeric(file, "/data", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, all.data(), {S, V, A});
    {
      Handle g(H5Gopen2(file, "/template", H5P_DEFAULT), H5Gclose);
      Handle mt(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mt, H5T_VARIABLE);
      Handle sp(H5Screate(H5S_SCALAR), H5Sclose);
      Handle at(H5Acreate2(g, "name", mt, sp, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
      const char* s = c.template_name.c_str();
      H5Awrite(at, mt, &s);
    }
  }
  io::commit_temp(tmp, path);
}

}  // namespace gcmap::learn
