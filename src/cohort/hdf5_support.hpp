#pragma once
// Internal to gcmap_cohort: the HDF5 plumbing the cohort store's reader (cohort_store.cpp), its streaming
// writer (cohort_store_writer.cpp) and the per-subject result files (subject_result.cpp) share: one lock,
// HDF5 kept quiet, identifiers closed at scope exit, failures as IoError naming the file.
#include <hdf5.h>

#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "gcmap/errors.hpp"

namespace gcmap::hdf5_detail {

/// The one lock every HDF5 call is made under (Debian's libhdf5 is not built thread-safe).
std::mutex& h5_lock();

/// Turns HDF5's printing and its atexit clean-up off, once (see hdf5_support.cpp for why).
void quiet();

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

/// The reason HDF5 gives for its last failure, in one line (see hdf5_support.cpp); clears its error stack.
std::string h5_reason();

// Checks of HDF5 results: a failure throws IoError naming the file, what could not be done and why.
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

/// A variable-length UTF-8 string type.
Id string_type(const Ctx& c);

/// A 1D dataset `name` of variable-length strings.
void write_strings(const Ctx& c, hid_t loc, const std::string& name, const std::vector<std::string>& v);

/// An N-D dataset `name` of `type` holding `data` (row-major, `dims`).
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

/// A scalar string attribute on `loc`, and reading one back.
void write_string_attribute(const Ctx& c, hid_t loc, const char* name, const std::string& value);
std::string read_string_attribute(const Ctx& c, hid_t loc, const char* name);

Id create_group(const Ctx& c, hid_t loc, const char* name);

}  // namespace gcmap::hdf5_detail
