#include "gcmap/io/gifti.hpp"

#include <expat.h>
#include <zlib.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string_view>
#include <vector>

#include "gcmap/errors.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/util/text_encoding.hpp"

namespace gcmap::io {
namespace {

constexpr int kIntentLabel = 1002, kIntentShape = 2005, kIntentPointset = 1008, kIntentTriangle = 1009;

// ---- writing: the document is built in memory and written through write_file_atomic, so a full disk or a
// file-size limit is an IoError and never a truncated file under the final name.

// One DataArray of little-endian 4-byte items (float32 or int32), zlib-compressed and base64-encoded.
// `huffman_only`: entropy coding without string matching (Z_HUFFMAN_ONLY), for per-vertex measurements, whose
// float bytes hold almost no repeated strings: about 2.5× faster than level 6 for files about 5% larger.
template <class T>
std::string data_array(const char* intent, const char* type, const std::vector<T>& items, long long rows,
                       int cols, const std::string& path, bool huffman_only = false) {
  static_assert(sizeof(T) == 4);
  static_assert(std::endian::native == std::endian::little, "the writer assumes a little-endian machine");
  const auto* raw = reinterpret_cast<const Bytef*>(items.data());
  const uLong raw_size = static_cast<uLong>(items.size() * 4);
  uLongf z_size = compressBound(raw_size);
  std::string z(z_size, '\0');
  if (huffman_only) {
    z_stream zs{};
    bool ok = deflateInit2(&zs, 1, Z_DEFLATED, 15, 8, Z_HUFFMAN_ONLY) == Z_OK;
    if (ok) {
      zs.next_in = const_cast<Bytef*>(raw), zs.avail_in = static_cast<uInt>(raw_size);
      zs.next_out = reinterpret_cast<Bytef*>(z.data()), zs.avail_out = static_cast<uInt>(z_size);
      ok = deflate(&zs, Z_FINISH) == Z_STREAM_END;
      z_size = zs.total_out;
      deflateEnd(&zs);
    }
    if (!ok) throw IoError(path + ": cannot compress a data array (out of memory)");
  } else if (compress2(reinterpret_cast<Bytef*>(z.data()), &z_size, raw, raw_size, 6) != Z_OK) {
    throw IoError(path + ": cannot compress a data array (out of memory)");
  }
  z.resize(z_size);
  std::string out = std::string("  <DataArray Intent=\"") + intent + "\" DataType=\"" + type +
                    "\" ArrayIndexingOrder=\"RowMajorOrder\" Dimensionality=\"" + (cols > 1 ? "2" : "1") +
                    "\" Dim0=\"" + std::to_string(rows) + "\"" +
                    (cols > 1 ? " Dim1=\"" + std::to_string(cols) + "\"" : "") +
                    " Encoding=\"GZipBase64Binary\" Endian=\"LittleEndian\" ExternalFileName=\"\" "
                    "ExternalFileOffset=\"\">\n";
  out += "   <MetaData/>\n";
  if (std::string_view(intent) == "NIFTI_INTENT_POINTSET")
    out +=
        "   <CoordinateSystemTransformMatrix>\n    <DataSpace><![CDATA[NIFTI_XFORM_UNKNOWN]]></DataSpace>\n"
        "    <TransformedSpace><![CDATA[NIFTI_XFORM_UNKNOWN]]></TransformedSpace>\n"
        "    <MatrixData>1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1</MatrixData>\n   "
        "</CoordinateSystemTransformMatrix>\n";
  out += "   <Data>" + util::base64_encode(z) + "</Data>\n  </DataArray>\n";
  return out;
}

std::string document(int arrays, const std::string& label_table, const std::string& body) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<!DOCTYPE GIFTI SYSTEM \"http://www.nitrc.org/frs/download.php/115/gifti.dtd\">\n"
         "<GIFTI Version=\"1.0\" NumberOfDataArrays=\"" +
         std::to_string(arrays) + "\">\n <MetaData/>\n" +
         (label_table.empty() ? std::string(" <LabelTable/>\n") : label_table) + body + "</GIFTI>\n";
}

// gifticlib parses in a streaming fashion and crashes on some malformed documents before expat reports the
// error (found by fuzzing). So the document is first checked here: well-formed XML whose elements nest as the
// GIfTI DTD says. Only then is it handed to gifticlib.
struct XmlCheck {
  std::vector<std::string> stack;
  std::string error;
  // The LabelTable, read here rather than from gifticlib, whose colour array can be shorter than its label
  // count on malformed files (found by fuzzing).
  std::vector<LabelEntry> labels;
  bool in_label = false;
  // DataArrays: attributes and the raw text of their Data element.
  struct Array {
    std::map<std::string, std::string> attrs;
    std::string data;
  };
  std::vector<Array> arrays;
  bool in_data = false;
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
        return static_cast<std::uint8_t>(
            std::lround(std::min(1.0, std::max(0.0, std::isfinite(x) ? x : 0.0)) * 255));
      };
      for (int i = 0; atts[i] && atts[i + 1]; i += 2) {
        const std::string_view a = atts[i];
        if (a == "Key" || a == "Index")
          e.id = std::atoi(atts[i + 1]);
        else if (a == "Red")
          e.r = c8(atts[i + 1]);
        else if (a == "Green")
          e.g = c8(atts[i + 1]);
        else if (a == "Blue")
          e.b = c8(atts[i + 1]);
        else if (a == "Alpha")
          e.a = c8(atts[i + 1]);
      }
      c->labels.push_back(e);
      c->in_label = true;
    } else if (std::string_view(name) == "DataArray") {
      Array a;
      for (int i = 0; atts[i] && atts[i + 1]; i += 2) a.attrs[atts[i]] = atts[i + 1];
      c->arrays.push_back(std::move(a));
    } else if (std::string_view(name) == "Data") {
      c->in_data = !c->arrays.empty();
    }
    const std::string parent = c->stack.empty() ? "" : c->stack.back();
    auto it = parents().find(name);
    if (c->error.empty()) {
      if (it == parents().end())
        c->error = std::string("unknown element <") + name + ">";
      else if (std::find(it->second.begin(), it->second.end(), parent) == it->second.end())
        c->error = std::string("element <") + name + "> inside <" + parent + ">";
    }
    c->stack.emplace_back(name);
  }
  static void XMLCALL end(void* ud, const XML_Char*) {
    auto* c = static_cast<XmlCheck*>(ud);
    c->stack.pop_back();
    c->in_label = false;
    c->in_data = false;
  }
  static void XMLCALL text(void* ud, const XML_Char* s, int len) {
    auto* c = static_cast<XmlCheck*>(ud);
    if (c->in_label && !c->labels.empty()) c->labels.back().name.append(s, len);
    if (c->in_data) c->arrays.back().data.append(s, len);
  }
};

XmlCheck parse_gifti_xml(const std::string& bytes, const std::string& path) {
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
  if (!ok)
    throw IoError(path + ": not a readable GIfTI file: malformed XML at line " + std::to_string(line) + " (" +
                  xml_error + ")");
  if (!check.error.empty()) throw IoError(path + ": not a readable GIfTI file: " + check.error);
  for (auto& e : check.labels) {  // trim surrounding white space of names
    const size_t b = e.name.find_first_not_of(" \t\r\n"), t = e.name.find_last_not_of(" \t\r\n");
    e.name = b == std::string::npos ? std::string() : e.name.substr(b, t - b + 1);
  }
  return check;
}

std::string base64_decode(std::string_view in, const std::string& where) {
  static const auto table = [] {
    std::array<int, 256> t{};
    t.fill(-1);
    const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(a[i])] = i;
    return t;
  }();
  std::string out;
  out.reserve(in.size() * 3 / 4);
  unsigned buf = 0;
  int bits = 0;
  for (char ch : in) {
    if (ch == '=') break;
    if (ch == ' ' || ch == '\n' || ch == '\r' || ch == '\t') continue;
    const int v = table[static_cast<unsigned char>(ch)];
    if (v < 0) throw IoError(where + ": invalid base64 character");
    buf = (buf << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((buf >> bits) & 0xff);
    }
  }
  return out;
}

std::string inflate_exact(const std::string& in, size_t expected, const std::string& where) {
  std::string out(expected, '\0');
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) throw IoError(where + ": zlib initialisation failed");
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  zs.avail_in = static_cast<uInt>(in.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  const int rc = inflate(&zs, Z_FINISH);
  const size_t got = zs.total_out;
  inflateEnd(&zs);
  if (rc != Z_STREAM_END || got != expected)
    throw IoError(where + ": compressed data is corrupt or does not hold the " + std::to_string(expected) +
                  " bytes its dimensions promise");
  return out;
}

// One DataArray decoded to doubles, with its shape and index order.
struct DecodedArray {
  int intent = 0;
  long long rows = 0, cols = 1;
  bool col_major = false, integral_type = false;
  std::vector<double> v;
  double at(long long r, long long c) const { return v[col_major ? c * rows + r : r * cols + c]; }
};

DecodedArray decode_array(const XmlCheck::Array& a, const std::string& path, int index) {
  const std::string where = path + ": data array " + std::to_string(index);
  auto attr = [&](const char* k) {
    auto it = a.attrs.find(k);
    return it == a.attrs.end() ? std::string() : it->second;
  };
  DecodedArray d;
  const std::string intent = attr("Intent");
  d.intent = intent == "NIFTI_INTENT_POINTSET"   ? kIntentPointset
             : intent == "NIFTI_INTENT_TRIANGLE" ? kIntentTriangle
             : intent == "NIFTI_INTENT_LABEL"    ? kIntentLabel
             : intent == "NIFTI_INTENT_SHAPE"    ? kIntentShape
                                                 : 0;
  const std::string type = attr("DataType");
  int size = 0;
  if (type == "NIFTI_TYPE_FLOAT32")
    size = 4;
  else if (type == "NIFTI_TYPE_FLOAT64")
    size = 8;
  else if (type == "NIFTI_TYPE_INT32" || type == "NIFTI_TYPE_UINT32")
    size = 4, d.integral_type = true;
  else if (type == "NIFTI_TYPE_INT16" || type == "NIFTI_TYPE_UINT16")
    size = 2, d.integral_type = true;
  else if (type == "NIFTI_TYPE_UINT8" || type == "NIFTI_TYPE_INT8")
    size = 1, d.integral_type = true;
  else if (type == "NIFTI_TYPE_INT64")
    size = 8, d.integral_type = true;
  else
    throw IoError(where + ": unsupported DataType '" + type.substr(0, 40) + "'");
  const int ndim = std::atoi(attr("Dimensionality").c_str());
  if (ndim < 1 || ndim > 2)
    throw IoError(where + ": Dimensionality " + attr("Dimensionality").substr(0, 20) + " (expected 1 or 2)");
  auto dim = [&](const char* k) {
    const std::string t = attr(k);
    char* end = nullptr;
    const long long x = std::strtoll(t.c_str(), &end, 10);
    if (t.empty() || *end || x < 0 || x > (1LL << 31))
      throw IoError(where + ": invalid " + k + " '" + t.substr(0, 20) + "'");
    return x;
  };
  d.rows = dim("Dim0");
  d.cols = ndim == 2 ? dim("Dim1") : 1;
  // Each dimension is at most 2^31, so the product cannot overflow; it must fit the int indices of a mesh.
  const long long n = d.rows * d.cols;
  if (n > 0x7fffffffLL || d.rows > 0x7fffffffLL)
    throw IoError(where + ": dimensions " + std::to_string(d.rows) + " × " + std::to_string(d.cols) +
                  " exceed 2^31 − 1 values");
  d.col_major = attr("ArrayIndexingOrder") == "ColumnMajorOrder";
  const std::string enc = attr("Encoding");
  std::string raw;
  if (enc == "ASCII") {
    d.v.reserve(static_cast<size_t>(std::min<long long>(n, static_cast<long long>(a.data.size()))));
    const char* p = a.data.c_str();
    while (true) {
      while (*p == ' ' || *p == '\n' || *p == '\r' || *p == '\t') ++p;
      if (!*p) break;
      char* end = nullptr;
      const double x = std::strtod(p, &end);
      if (end == p) throw IoError(where + ": non-numeric ASCII data");
      d.v.push_back(x);
      p = end;
    }
    if (static_cast<long long>(d.v.size()) != n)
      throw IoError(where + ": holds " + std::to_string(d.v.size()) + " values, dimensions say " +
                    std::to_string(n));
    return d;
  }
  if (enc == "Base64Binary")
    raw = base64_decode(a.data, where);
  else if (enc == "GZipBase64Binary") {
    // The decoded size is known from the dimensions: refuse before allocating more than the data can hold
    // (zlib cannot expand beyond about 1032:1).
    const std::string z = base64_decode(a.data, where);
    if (static_cast<unsigned long long>(n) * size > 1100ULL * z.size() + 1024)
      throw IoError(where + ": dimensions promise more data than the compressed stream can hold");
    raw = inflate_exact(z, static_cast<size_t>(n) * size, where);
  } else if (enc == "ExternalFileBinary") {
    throw IoError(where + ": external data files are not supported");
  } else {
    throw IoError(where + ": unknown Encoding '" + enc.substr(0, 40) + "'");
  }
  if (raw.size() != static_cast<size_t>(n) * size)
    throw IoError(where + ": holds " + std::to_string(raw.size()) + " bytes, dimensions say " +
                  std::to_string(n * size));
  const bool swap = (attr("Endian") == "BigEndian") == (std::endian::native == std::endian::little);
  d.v.resize(static_cast<size_t>(n));
  for (long long i = 0; i < n; ++i) {
    unsigned char b[8];
    std::memcpy(b, raw.data() + i * size, size);
    if (swap) std::reverse(b, b + size);
    double x = 0;
    if (type == "NIFTI_TYPE_FLOAT32") {
      float f;
      std::memcpy(&f, b, 4);
      x = f;
    } else if (type == "NIFTI_TYPE_FLOAT64")
      std::memcpy(&x, b, 8);
    else if (type == "NIFTI_TYPE_INT32") {
      std::int32_t t;
      std::memcpy(&t, b, 4);
      x = t;
    } else if (type == "NIFTI_TYPE_UINT32") {
      std::uint32_t t;
      std::memcpy(&t, b, 4);
      x = t;
    } else if (type == "NIFTI_TYPE_INT16") {
      std::int16_t t;
      std::memcpy(&t, b, 2);
      x = t;
    } else if (type == "NIFTI_TYPE_UINT16") {
      std::uint16_t t;
      std::memcpy(&t, b, 2);
      x = t;
    } else if (type == "NIFTI_TYPE_INT8") {
      std::int8_t t;
      std::memcpy(&t, b, 1);
      x = t;
    } else if (type == "NIFTI_TYPE_UINT8")
      x = b[0];
    else {
      std::int64_t t;
      std::memcpy(&t, b, 8);
      x = static_cast<double>(t);
    }
    d.v[i] = x;
  }
  return d;
}

}  // namespace

GiftiContents read_gifti(const std::string& path) {
  // Read with expat and zlib directly: gifticlib's streaming parser crashes on some malformed files (three
  // distinct crashes found by fuzzing), so it is used for writing only.
  const std::string bytes = read_file_bytes(path);
  if (bytes.size() > 0x7fffffff) throw IoError(path + ": GIfTI files over 2 GiB are not supported");
  const XmlCheck doc = parse_gifti_xml(bytes, path);
  GiftiContents out;
  for (int i = 0; i < static_cast<int>(doc.arrays.size()); ++i) {
    const DecodedArray a = decode_array(doc.arrays[i], path, i);
    if (a.intent == kIntentPointset) {
      if (a.cols != 3)
        throw IoError(path + ": POINTSET array has " + std::to_string(a.cols) + " columns, expected 3");
      Mesh m = out.mesh.value_or(Mesh{});
      m.V.resize(a.rows, 3);
      for (long long r = 0; r < a.rows; ++r)
        for (int c = 0; c < 3; ++c) m.V(r, c) = a.at(r, c);
      out.mesh = std::move(m);
    } else if (a.intent == kIntentTriangle) {
      if (a.cols != 3)
        throw IoError(path + ": TRIANGLE array has " + std::to_string(a.cols) + " columns, expected 3");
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
      if ((a.intent == kIntentLabel || !doc.labels.empty()) && integral && !out.labels) {
        Labels l;
        l.ids.resize(a.rows);
        for (long long r = 0; r < a.rows; ++r) l.ids[r] = static_cast<int>(a.at(r, 0));
        l.table.entries = doc.labels;
        out.labels = std::move(l);
      } else {
        out.arrays.push_back(Eigen::Map<const Eigen::VectorXd>(a.v.data(), a.rows));
      }
    }
  }
  if (out.mesh) {
    if (out.mesh->V.rows() == 0 || out.mesh->F.rows() == 0)
      throw IoError(path + ": GIfTI surface needs both a POINTSET and a TRIANGLE array");
    for (int f = 0; f < out.mesh->F.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        if (out.mesh->F(f, k) >= out.mesh->V.rows())
          throw IoError(path + ": triangle " + std::to_string(f) + " has vertex index " +
                        std::to_string(out.mesh->F(f, k)) + " out of range [0, " +
                        std::to_string(out.mesh->V.rows()) + ")");
  }
  return out;
}

void write_gifti_surface(const std::string& path, const Mesh& mesh) {
  std::vector<float> v(3 * static_cast<size_t>(mesh.num_vertices()));
  for (int i = 0; i < mesh.num_vertices(); ++i)
    for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(mesh.V(i, k));
  std::vector<std::int32_t> t(3 * static_cast<size_t>(mesh.num_faces()));
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) t[3 * f + k] = mesh.F(f, k);
  write_file_atomic(
      path,
      document(2, "",
               data_array("NIFTI_INTENT_POINTSET", "NIFTI_TYPE_FLOAT32", v, mesh.num_vertices(), 3, path) +
                   data_array("NIFTI_INTENT_TRIANGLE", "NIFTI_TYPE_INT32", t, mesh.num_faces(), 3, path)));
}

void write_gifti_labels(const std::string& path, const Labels& labels) {
  std::vector<std::int32_t> ids(labels.ids.data(), labels.ids.data() + labels.ids.size());
  std::string table = " <LabelTable>\n";
  char rgba[128];
  for (const auto& e : labels.table.entries) {
    std::snprintf(rgba, sizeof rgba, "\" Red=\"%.6g\" Green=\"%.6g\" Blue=\"%.6g\" Alpha=\"%.6g\">",
                  e.r / 255.0, e.g / 255.0, e.b / 255.0, e.a / 255.0);
    const bool cdata = e.name.find("]]>") == std::string::npos;
    table += "  <Label Key=\"" + std::to_string(e.id) + rgba +
             (cdata ? "<![CDATA[" + e.name + "]]>" : util::xml_escape(e.name)) + "</Label>\n";
  }
  table += " </LabelTable>\n";
  write_file_atomic(path, document(1, table,
                                   data_array("NIFTI_INTENT_LABEL", "NIFTI_TYPE_INT32", ids,
                                              static_cast<long long>(ids.size()), 1, path)));
}

void write_gifti_values(const std::string& path, const Eigen::VectorXd& values) {
  std::vector<float> v(values.size());
  for (int i = 0; i < values.size(); ++i) v[i] = static_cast<float>(values[i]);
  write_file_atomic(path, document(1, "",
                                   data_array("NIFTI_INTENT_SHAPE", "NIFTI_TYPE_FLOAT32", v,
                                              static_cast<long long>(v.size()), 1, path, true)));
}

}  // namespace gcmap::io
