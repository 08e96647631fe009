// The per-subject result file a registration job writes (the unit of resumption and of atomic writing).
#include <hdf5.h>

#include <filesystem>
#include <string>

#include "gcmap/cohort/cohort_store.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/temporaries.hpp"
#include "hdf5_support.hpp"

namespace gcmap {

using namespace hdf5_detail;  // the HDF5 plumbing shared by the store's files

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
