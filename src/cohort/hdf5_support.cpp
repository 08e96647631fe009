// HDF5 plumbing of the cohort store (see hdf5_support.hpp).
#include "hdf5_support.hpp"

namespace gcmap::hdf5_detail {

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

}  // namespace gcmap::hdf5_detail
