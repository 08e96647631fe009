#include "gcmap/io/gifti.hpp"

extern "C" {
#include <gifti_io.h>
}

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>

#include <expat.h>

#include <cstdlib>
#include <map>
#include <string_view>
#include <vector>

#include "gcmap/errors.hpp"
#include "gcmap/io/bytes.hpp"

namespace gcmap::io {
namespace {

constexpr int kIntentLabel = 1002, kIntentShape = 2005, kIntentPointset = 1008, kIntentTriangle = 1009;
constexpr int kFloat32 = 16, kFloat64 = 64, kInt32 = 8, kUint8 = 2, kInt16 = 4, kInt8 = 256, kUint16 = 512,
              kUint32 = 768;

struct GiftiDeleter {
  void operator()(gifti_image* g) const { gifti_free_image(g); }
};
using GiftiPtr = std::unique_ptr<gifti_image, GiftiDeleter>;

// gifticlib keeps global state (verbosity, XML buffers); serialise access.
std::mutex& gifti_mutex() {
  static std::mutex m;
  return m;
}

double value_at(const giiDataArray* da, long long i) {
  const void* p = da->data;
  switch (da->datatype) {
    case kFloat32: return static_cast<const float*>(p)[i];
    case kFloat64: return static_cast<const double*>(p)[i];
    case kInt32: return static_cast<const std::int32_t*>(p)[i];
    case kUint8: return static_cast<const std::uint8_t*>(p)[i];
    case kInt16: return static_cast<const std::int16_t*>(p)[i];
    case kInt8: return static_cast<const std::int8_t*>(p)[i];
    case kUint16: return static_cast<const std::uint16_t*>(p)[i];
    case kUint32: return static_cast<const std::uint32_t*>(p)[i];
    default: return std::nan("");
  }
}

// rows × cols of an array; element (r, c) honouring the index order.
struct ArrayView {
  const giiDataArray* da;
  long long rows, cols;
  double at(long long r, long long c) const {
    const bool col_major = da->ind_ord == GIFTI_IND_ORD_COL_MAJOR;
    return value_at(da, col_major ? c * rows + r : r * cols + c);
  }
};

ArrayView view_of(const giiDataArray* da, const std::string& path, int index) {
  if (!da->data) throw IoError(path + ": data array " + std::to_string(index) + " has no data");
  if (da->num_dim < 1 || da->num_dim > 2)
    throw IoError(path + ": data array " + std::to_string(index) + " has " + std::to_string(da->num_dim) +
                  " dimensions; expected 1 or 2");
  const long long rows = da->dims[0], cols = da->num_dim == 2 ? da->dims[1] : 1;
  if (rows < 0 || cols < 0 || rows * cols != da->nvals)
    throw IoError(path + ": data array " + std::to_string(index) + " dimensions do not match its value count");
  if (std::isnan(value_at(da, 0)) && da->nvals > 0 && da->datatype != kFloat32 && da->datatype != kFloat64)
    throw IoError(path + ": data array " + std::to_string(index) + " has unsupported data type " +
                  std::to_string(da->datatype));
  return {da, rows, cols};
}

void finish_write(gifti_image* gim, const std::string& path) {
  const std::string tmp = temp_path_for(path);
  int rc;
  {
    std::lock_guard<std::mutex> lock(gifti_mutex());
    gifti_set_verb(0);
    rc = gifti_write_image(gim, tmp.c_str(), 1);
  }
  if (rc != 0) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw IoError(path + ": gifticlib could not write the file");
  }
  commit_temp(tmp, path);
}

GiftiPtr new_image(int numDA, int intent, int dtype, int rows, int cols) {
  int dims[2] = {rows, cols};
  GiftiPtr g(gifti_create_image(numDA, intent, dtype, cols > 1 ? 2 : 1, dims, 1));
  if (!g) throw IoError("gifticlib could not allocate an image");
  for (int i = 0; i < numDA; ++i) {
    g->darray[i]->encoding = GIFTI_ENCODING_B64GZ;
    g->darray[i]->ind_ord = GIFTI_IND_ORD_ROW_MAJOR;
  }
  return g;
}

// gifticlib parses in a streaming fashion and crashes on some malformed documents before expat reports the error
// (found by fuzzing). So the document is first checked here: well-formed XML whose elements nest as the GIfTI DTD
// says. Only then is it handed to gifticlib.
struct XmlCheck {
  std::vector<std::string> stack;
  std::string error;
  // The LabelTable, read here rather than from gifticlib, whose colour array can be shorter than its label count
  // on malformed files (found by fuzzing).
  std::vector<LabelEntry> labels;
  bool in_label = false;
  static const std::map<std::string, std::vector<std::string>>& parents() {
    static const std::map<std::string, std::vector<std::string>> p = {
        {"GIFTI", {""}},
        {"MetaData", {"GIFTI", "DataArray"}},
        {"MD", {"MetaData"}},
        {"Name", {"MD"}},
        {"Value", {"MD"}},
        {"LabelTable", {"GIFTI"}},
        {"Label", {"LabelTable"}},
        {"DataArray", {"GIFTI"}},
        {"CoordinateSystemTransformMatrix", {"DataArray"}},
        {"DataSpace", {"CoordinateSystemTransformMatrix"}},
        {"TransformedSpace", {"CoordinateSystemTransformMatrix"}},
        {"MatrixData", {"CoordinateSystemTransformMatrix"}},
        {"Data", {"DataArray"}},
    };
    return p;
  }
  static void XMLCALL start(void* ud, const XML_Char* name, const XML_Char** atts) {
    auto* c = static_cast<XmlCheck*>(ud);
    if (std::string_view(name) == "Label") {
      LabelEntry e;
      auto c8 = [](const char* v) {
        const double x = std::atof(v);
        return static_cast<std::uint8_t>(std::lround(std::min(1.0, std::max(0.0, std::isfinite(x) ? x : 0.0)) * 255));
      };
      for (int i = 0; atts[i] && atts[i + 1]; i += 2) {
        const std::string_view a = atts[i];
        if (a == "Key" || a == "Index") e.id = std::atoi(atts[i + 1]);
        else if (a == "Red") e.r = c8(atts[i + 1]);
        else if (a == "Green") e.g = c8(atts[i + 1]);
        else if (a == "Blue") e.b = c8(atts[i + 1]);
        else if (a == "Alpha") e.a = c8(atts[i + 1]);
      }
      c->labels.push_back(e);
      c->in_label = true;
    }
    const std::string parent = c->stack.empty() ? "" : c->stack.back();
    auto it = parents().find(name);
    if (c->error.empty()) {
      if (it == parents().end()) c->error = std::string("unknown element <") + name + ">";
      else if (std::find(it->second.begin(), it->second.end(), parent) == it->second.end())
        c->error = std::string("element <") + name + "> inside <" + parent + ">";
    }
    c->stack.emplace_back(name);
  }
  static void XMLCALL end(void* ud, const XML_Char*) {
    auto* c = static_cast<XmlCheck*>(ud);
    c->stack.pop_back();
    c->in_label = false;
  }
  static void XMLCALL text(void* ud, const XML_Char* s, int len) {
    auto* c = static_cast<XmlCheck*>(ud);
    if (c->in_label && !c->labels.empty()) c->labels.back().name.append(s, len);
  }
};

std::vector<LabelEntry> check_gifti_xml(const std::string& bytes, const std::string& path) {
  XML_Parser p = XML_ParserCreate(nullptr);
  if (!p) throw IoError(path + ": cannot create an XML parser");
  XmlCheck check;
  XML_SetUserData(p, &check);
  XML_SetElementHandler(p, &XmlCheck::start, &XmlCheck::end);
  XML_SetCharacterDataHandler(p, &XmlCheck::text);
  const bool ok = XML_Parse(p, bytes.data(), static_cast<int>(bytes.size()), 1) == XML_STATUS_OK;
  const std::string xml_error = ok ? "" : XML_ErrorString(XML_GetErrorCode(p));
  const long line = ok ? 0 : static_cast<long>(XML_GetCurrentLineNumber(p));
  XML_ParserFree(p);
  if (!ok) throw IoError(path + ": not a readable GIfTI file: malformed XML at line " + std::to_string(line) + " (" + xml_error + ")");
  if (!check.error.empty()) throw IoError(path + ": not a readable GIfTI file: " + check.error);
  for (auto& e : check.labels) {  // trim surrounding white space of names
    const size_t b = e.name.find_first_not_of(" \t\r\n"), t = e.name.find_last_not_of(" \t\r\n");
    e.name = b == std::string::npos ? std::string() : e.name.substr(b, t - b + 1);
  }
  return std::move(check.labels);
}

}  // namespace

GiftiContents read_gifti(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw IoError(path + ": no such file");
  std::string source = path;
  std::string inflated_tmp;
  const std::string bytes = read_file_bytes(path);
  if (bytes.size() > 0x7fffffff) throw IoError(path + ": GIfTI files over 2 GiB are not supported");
  const std::vector<LabelEntry> label_table = check_gifti_xml(bytes, path);
  if (ends_with(path, ".gz")) {
    // gifticlib reads from a path: inflate to a temporary file first.
    inflated_tmp = (std::filesystem::temp_directory_path() / std::filesystem::path(temp_path_for(path)).filename()).string();
    write_file_atomic(inflated_tmp, bytes);
    source = inflated_tmp;
  }
  GiftiPtr g;
  {
    std::lock_guard<std::mutex> lock(gifti_mutex());
    gifti_set_verb(0);
    // gifticlib's XML parser prints to stderr even at verbosity 0: silence it so the caller's error is the one line.
    std::fflush(stderr);
#ifdef GCMAP_FUZZING
    const int saved = -1;  // keep sanitizer reports visible
#else
    const int saved = dup(2);
#endif
    const int devnull = open("/dev/null", O_WRONLY);
    if (saved >= 0 && devnull >= 0) dup2(devnull, 2);
    g.reset(gifti_read_image(source.c_str(), 1));
    std::fflush(stderr);
    if (saved >= 0 && devnull >= 0) dup2(saved, 2);
    if (saved >= 0) close(saved);
    if (devnull >= 0) close(devnull);
  }
  if (!inflated_tmp.empty()) std::filesystem::remove(inflated_tmp, ec);
  if (!g) throw IoError(path + ": not a readable GIfTI file (malformed XML, bad encoding or truncated data)");
  GiftiContents out;
  for (int i = 0; i < g->numDA; ++i) {
    const giiDataArray* da = g->darray[i];
    if (!da) continue;
    const ArrayView a = view_of(da, path, i);
    if (da->intent == kIntentPointset) {
      if (a.cols != 3) throw IoError(path + ": POINTSET array has " + std::to_string(a.cols) + " columns, expected 3");
      Mesh m = out.mesh.value_or(Mesh{});
      m.V.resize(a.rows, 3);
      for (long long r = 0; r < a.rows; ++r)
        for (int c = 0; c < 3; ++c) m.V(r, c) = a.at(r, c);
      out.mesh = std::move(m);
    } else if (da->intent == kIntentTriangle) {
      if (a.cols != 3) throw IoError(path + ": TRIANGLE array has " + std::to_string(a.cols) + " columns, expected 3");
      Mesh m = out.mesh.value_or(Mesh{});
      m.F.resize(a.rows, 3);
      for (long long r = 0; r < a.rows; ++r)
        for (int c = 0; c < 3; ++c) {
          const double x = a.at(r, c);
          if (!(x >= 0 && x < 2147483647.0) || x != std::floor(x))
            throw IoError(path + ": triangle " + std::to_string(r) + " has an invalid vertex index");
          m.F(r, c) = static_cast<int>(x);
        }
      out.mesh = std::move(m);
    } else if (a.cols == 1) {
      bool integral = true;
      for (long long r = 0; r < a.rows && integral; ++r) {
        const double x = a.at(r, 0);
        integral = x == std::floor(x) && std::fabs(x) < 2147483647.0;
      }
      if ((da->intent == kIntentLabel || !label_table.empty()) && integral && !out.labels) {
        Labels l;
        l.ids.resize(a.rows);
        for (long long r = 0; r < a.rows; ++r) l.ids[r] = static_cast<int>(a.at(r, 0));
        l.table.entries = label_table;
        out.labels = std::move(l);
      } else {
        Eigen::VectorXd v(a.rows);
        for (long long r = 0; r < a.rows; ++r) v[r] = a.at(r, 0);
        out.arrays.push_back(std::move(v));
      }
    }
  }
  if (out.mesh && (out.mesh->V.rows() == 0 || out.mesh->F.rows() == 0))
    throw IoError(path + ": GIfTI surface needs both a POINTSET and a TRIANGLE array");
  return out;
}

void write_gifti_surface(const std::string& path, const Mesh& mesh) {
  GiftiPtr g = new_image(2, kIntentPointset, kFloat32, mesh.num_vertices(), 3);
  giiDataArray* tri = g->darray[1];
  tri->intent = kIntentTriangle;
  tri->datatype = kInt32;
  tri->nbyper = 4;
  tri->dims[0] = mesh.num_faces();
  tri->nvals = 3LL * mesh.num_faces();
  std::free(tri->data);
  tri->data = std::calloc(tri->nvals, 4);
  if (!tri->data) throw IoError(path + ": out of memory");
  auto* p = static_cast<float*>(g->darray[0]->data);
  for (int v = 0; v < mesh.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) p[3 * v + k] = static_cast<float>(mesh.V(v, k));
  auto* t = static_cast<std::int32_t*>(tri->data);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) t[3 * f + k] = mesh.F(f, k);
  finish_write(g.get(), path);
}

void write_gifti_labels(const std::string& path, const Labels& labels) {
  GiftiPtr g = new_image(1, kIntentLabel, kInt32, static_cast<int>(labels.ids.size()), 1);
  auto* p = static_cast<std::int32_t*>(g->darray[0]->data);
  for (int i = 0; i < labels.ids.size(); ++i) p[i] = labels.ids[i];
  giiLabelTable& lt = g->labeltable;
  const int n = static_cast<int>(labels.table.entries.size());
  lt.length = n;
  lt.key = static_cast<int*>(std::calloc(std::max(n, 1), sizeof(int)));
  lt.label = static_cast<char**>(std::calloc(std::max(n, 1), sizeof(char*)));
  lt.rgba = static_cast<float*>(std::calloc(4 * std::max(n, 1), sizeof(float)));
  if (!lt.key || !lt.label || !lt.rgba) throw IoError(path + ": out of memory");
  for (int k = 0; k < n; ++k) {
    const auto& e = labels.table.entries[k];
    lt.key[k] = e.id;
    lt.label[k] = gifti_strdup(e.name.c_str());
    lt.rgba[4 * k] = e.r / 255.f, lt.rgba[4 * k + 1] = e.g / 255.f, lt.rgba[4 * k + 2] = e.b / 255.f;
    lt.rgba[4 * k + 3] = e.a / 255.f;
  }
  finish_write(g.get(), path);
}

void write_gifti_values(const std::string& path, const Eigen::VectorXd& values) {
  GiftiPtr g = new_image(1, kIntentShape, kFloat32, static_cast<int>(values.size()), 1);
  auto* p = static_cast<float*>(g->darray[0]->data);
  for (int i = 0; i < values.size(); ++i) p[i] = static_cast<float>(values[i]);
  finish_write(g.get(), path);
}

}  // namespace gcmap::io
