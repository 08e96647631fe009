// The cohort store's streaming writer: the file is laid out up front, rows are written as subjects finish,
// and commit() fills the rest with NaN and renames the file into place.
#include <hdf5.h>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "gcmap/cohort/cohort_store.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/temporaries.hpp"
#include "hdf5_support.hpp"

namespace gcmap {

using namespace hdf5_detail;  // the HDF5 plumbing shared by the store's files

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

}  // namespace gcmap
