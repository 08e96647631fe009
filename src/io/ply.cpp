// Stanford PLY reader (ASCII, binary little/big endian) and writer.
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>

#include "gcmap/io/formats.hpp"
#include "gcmap/util/number_format.hpp"
#include "text_scan.hpp"

namespace gcmap::io {
namespace {

enum class Type { I8, U8, I16, U16, I32, U32, F32, F64 };

bool parse_type(std::string_view s, Type& t) {
  if (s == "char" || s == "int8")
    t = Type::I8;
  else if (s == "uchar" || s == "uint8")
    t = Type::U8;
  else if (s == "short" || s == "int16")
    t = Type::I16;
  else if (s == "ushort" || s == "uint16")
    t = Type::U16;
  else if (s == "int" || s == "int32")
    t = Type::I32;
  else if (s == "uint" || s == "uint32")
    t = Type::U32;
  else if (s == "float" || s == "float32")
    t = Type::F32;
  else if (s == "double" || s == "float64")
    t = Type::F64;
  else
    return false;
  return true;
}
size_t type_size(Type t) {
  switch (t) {
    case Type::I8:
    case Type::U8:
      return 1;
    case Type::I16:
    case Type::U16:
      return 2;
    case Type::I32:
    case Type::U32:
    case Type::F32:
      return 4;
    default:
      return 8;
  }
}

struct Property {
  std::string name;
  Type type = Type::F32;
  bool is_list = false;
  Type count_type = Type::U8;
};
struct Element {
  std::string name;
  long long count = 0;
  std::vector<Property> props;
};

enum class Format { Ascii, BinaryLE, BinaryBE };

// Reads one scalar of the given type from the body.
class BodyReader {
 public:
  BodyReader(std::string_view body, Format f, const std::string& name, size_t body_offset)
      : body_(body), f_(f), name_(name), offset_(body_offset), text_(body, name) {}
  double read(Type t) {
    if (f_ == Format::Ascii) {
      return text_.number("PLY value");
    }
    const size_t n = type_size(t);
    if (pos_ + n > body_.size())
      throw IoError(name_ + ": truncated binary PLY data (at byte " + std::to_string(offset_ + pos_) + ")");
    unsigned char b[8];
    std::memcpy(b, body_.data() + pos_, n);
    pos_ += n;
    const bool little = std::endian::native == std::endian::little;
    if ((f_ == Format::BinaryLE) != little)
      for (size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
    switch (t) {
      case Type::I8: {
        std::int8_t v;
        std::memcpy(&v, b, 1);
        return v;
      }
      case Type::U8:
        return b[0];
      case Type::I16: {
        std::int16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case Type::U16: {
        std::uint16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case Type::I32: {
        std::int32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case Type::U32: {
        std::uint32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case Type::F32: {
        float v;
        std::memcpy(&v, b, 4);
        return v;
      }
      default: {
        double v;
        std::memcpy(&v, b, 8);
        return v;
      }
    }
  }
  size_t remaining() const { return f_ == Format::Ascii ? text_.remaining() : body_.size() - pos_; }
  [[noreturn]] void fail(const std::string& what) const { throw IoError(name_ + ": " + what); }

 private:
  std::string_view body_;
  Format f_;
  const std::string& name_;
  size_t offset_, pos_ = 0;
  TextScanner text_;
};

size_t min_item_bytes(const Element& e, Format f) {
  size_t n = 0;
  for (const auto& p : e.props)
    n += f == Format::Ascii ? 2 : (p.is_list ? type_size(p.count_type) : type_size(p.type));
  return std::max<size_t>(n, 1);
}

}  // namespace

SurfaceFile parse_ply(std::string_view bytes, const std::string& name) {
  if (bytes.substr(0, 4) != "ply\n" && bytes.substr(0, 5) != "ply\r\n")
    throw IoError(name + ": not a PLY file (first line must be 'ply')");
  const size_t hend = bytes.find("end_header");
  if (hend == std::string_view::npos) throw IoError(name + ": PLY header has no end_header");
  size_t body_start = bytes.find('\n', hend);
  if (body_start == std::string_view::npos) throw IoError(name + ": truncated after end_header");
  ++body_start;
  // Header.
  Format fmt = Format::Ascii;
  bool have_format = false;
  std::vector<Element> elems;
  {
    std::string_view header = bytes.substr(0, hend);
    size_t p = 0;
    int line = 0;
    while (p < header.size()) {
      size_t e = header.find('\n', p);
      if (e == std::string_view::npos) e = header.size();
      std::string_view l = header.substr(p, e - p);
      p = e + 1;
      ++line;
      if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
      std::vector<std::string_view> tok;
      size_t i = 0;
      while (i < l.size()) {
        while (i < l.size() && l[i] == ' ') ++i;
        const size_t b = i;
        while (i < l.size() && l[i] != ' ') ++i;
        if (i > b) tok.push_back(l.substr(b, i - b));
      }
      auto fail = [&](const std::string& what) {
        throw IoError(name + ": PLY header line " + std::to_string(line) + ": " + what);
      };
      if (tok.empty() || tok[0] == "ply" || tok[0] == "comment" || tok[0] == "obj_info") continue;
      if (tok[0] == "format") {
        if (tok.size() < 2) fail("format needs a type");
        if (tok[1] == "ascii")
          fmt = Format::Ascii;
        else if (tok[1] == "binary_little_endian")
          fmt = Format::BinaryLE;
        else if (tok[1] == "binary_big_endian")
          fmt = Format::BinaryBE;
        else
          fail("unknown format '" + std::string(tok[1]) + "'");
        have_format = true;
      } else if (tok[0] == "element") {
        if (tok.size() != 3) fail("element needs a name and a count");
        Element el;
        el.name = tok[1];
        auto r = std::from_chars(tok[2].data(), tok[2].data() + tok[2].size(), el.count);
        if (r.ec != std::errc() || el.count < 0) fail("bad element count '" + std::string(tok[2]) + "'");
        elems.push_back(el);
      } else if (tok[0] == "property") {
        if (elems.empty()) fail("property before any element");
        Property pr;
        if (tok.size() == 5 && tok[1] == "list") {
          pr.is_list = true;
          if (!parse_type(tok[2], pr.count_type) || !parse_type(tok[3], pr.type)) fail("unknown list types");
          pr.name = tok[4];
        } else if (tok.size() == 3) {
          if (!parse_type(tok[1], pr.type)) fail("unknown type '" + std::string(tok[1]) + "'");
          pr.name = tok[2];
        } else {
          fail("malformed property");
        }
        elems.back().props.push_back(pr);
      } else {
        fail("unknown keyword '" + std::string(tok[0]) + "'");
      }
    }
  }
  if (!have_format) throw IoError(name + ": PLY header has no format line");

  SurfaceFile out;
  BodyReader rd(bytes.substr(body_start), fmt, name, body_start);
  std::vector<int> faces;
  bool got_vertices = false;
  for (const auto& el : elems) {
    if (static_cast<unsigned long long>(el.count) > rd.remaining() / min_item_bytes(el, fmt))
      rd.fail("header says " + std::to_string(el.count) + " " + el.name +
              " elements, more than the file holds");
    if (el.name == "vertex") {
      got_vertices = true;
      int ix = -1, iy = -1, iz = -1, ir = -1, ig = -1, ib = -1, ia = -1, il = -1;
      for (int i = 0; i < static_cast<int>(el.props.size()); ++i) {
        const auto& n = el.props[i].name;
        if (el.props[i].is_list) continue;
        if (n == "x")
          ix = i;
        else if (n == "y")
          iy = i;
        else if (n == "z")
          iz = i;
        else if (n == "red" || n == "r")
          ir = i;
        else if (n == "green" || n == "g")
          ig = i;
        else if (n == "blue" || n == "b")
          ib = i;
        else if (n == "alpha" || n == "a")
          ia = i;
        else if (n == "label")
          il = i;
      }
      if (ix < 0 || iy < 0 || iz < 0) rd.fail("vertex element lacks x, y or z");
      const bool color = ir >= 0 && ig >= 0 && ib >= 0;
      out.mesh.V.resize(el.count, 3);
      if (color) out.colors.resize(el.count, 4);
      if (il >= 0) out.labels.resize(el.count);
      std::vector<double> vals(el.props.size());
      for (long long v = 0; v < el.count; ++v) {
        for (size_t i = 0; i < el.props.size(); ++i) {
          const auto& pr = el.props[i];
          if (pr.is_list) {
            const double n = rd.read(pr.count_type);
            if (n < 0 || n > 1e6) rd.fail("bad list length in vertex " + std::to_string(v));
            for (int k = 0; k < static_cast<int>(n); ++k) rd.read(pr.type);
          } else {
            vals[i] = rd.read(pr.type);
          }
        }
        out.mesh.V.row(v) << vals[ix], vals[iy], vals[iz];
        if (color) {
          auto to8 = [&](int i) {
            const double c = vals[i];
            const bool is_float = el.props[i].type == Type::F32 || el.props[i].type == Type::F64;
            return static_cast<std::uint8_t>(
                std::lround(std::min(255.0, std::max(0.0, is_float ? c * 255.0 : c))));
          };
          out.colors.row(v) << to8(ir), to8(ig), to8(ib), static_cast<std::uint8_t>(ia >= 0 ? to8(ia) : 255);
        }
        if (il >= 0) {
          const double l = vals[il];
          if (!(l >= -2147483648.0 && l <= 2147483647.0) || l != std::floor(l))
            rd.fail("vertex " + std::to_string(v) + " has a non-integer label");
          out.labels[v] = static_cast<int>(l);
        }
      }
    } else if (el.name == "face") {
      int il = -1;
      for (int i = 0; i < static_cast<int>(el.props.size()); ++i)
        if (el.props[i].is_list &&
            (el.props[i].name == "vertex_indices" || el.props[i].name == "vertex_index"))
          il = i;
      if (il < 0) rd.fail("face element lacks a vertex_indices list");
      faces.reserve(3 * el.count);
      std::vector<int> poly;
      for (long long f = 0; f < el.count; ++f) {
        for (size_t i = 0; i < el.props.size(); ++i) {
          const auto& pr = el.props[i];
          if (!pr.is_list) {
            rd.read(pr.type);
            continue;
          }
          const double n = rd.read(pr.count_type);
          if (static_cast<int>(i) == il && (n < 3 || n > 1000))
            rd.fail("face " + std::to_string(f) + " has " + std::to_string(n) + " vertices");
          if (n < 0 || n > 1e6) rd.fail("bad list length in face " + std::to_string(f));
          poly.clear();
          for (int k = 0; k < static_cast<int>(n); ++k) {
            const double idx = rd.read(pr.type);
            if (static_cast<int>(i) != il) continue;
            if (!got_vertices || idx < 0 || idx >= out.mesh.V.rows() || idx != std::floor(idx))
              rd.fail("face " + std::to_string(f) + " has vertex index " + util::format_double(idx) +
                      " out of range [0, " + std::to_string(out.mesh.V.rows()) + ")");
            poly.push_back(static_cast<int>(idx));
          }
          if (static_cast<int>(i) == il)
            for (size_t k = 1; k + 1 < poly.size(); ++k)
              faces.insert(faces.end(), {poly[0], poly[k], poly[k + 1]});
        }
      }
    } else {
      for (long long j = 0; j < el.count; ++j)
        for (const auto& pr : el.props) {
          if (!pr.is_list) {
            rd.read(pr.type);
            continue;
          }
          const double n = rd.read(pr.count_type);
          if (n < 0 || n > 1e6) rd.fail("bad list length in element " + el.name);
          for (int k = 0; k < static_cast<int>(n); ++k) rd.read(pr.type);
        }
    }
  }
  if (!got_vertices) throw IoError(name + ": PLY file has no vertex element");
  out.mesh.F = Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>>(faces.data(),
                                                                                        faces.size() / 3, 3);
  return out;
}

std::string serialize_ply(const SurfaceFile& s, bool binary) {
  const auto& m = s.mesh;
  const int nv = m.num_vertices();
  const bool color = s.colors.rows() == nv && nv > 0;
  const bool label = s.labels.size() == nv && nv > 0;
  std::string out = "ply\nformat ";
  out += binary ? "binary_little_endian 1.0\n" : "ascii 1.0\n";
  out += "comment written by gcmap\nelement vertex " + std::to_string(nv) +
         "\nproperty double x\nproperty double y\nproperty double z\n";
  if (color) out += "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
  if (label) out += "property int label\n";
  out += "element face " + std::to_string(m.num_faces()) +
         "\nproperty list uchar int vertex_indices\nend_header\n";
  auto put = [&](const void* p, size_t n) {
    if constexpr (std::endian::native == std::endian::little) {
      out.append(static_cast<const char*>(p), n);
    } else {
      const char* c = static_cast<const char*>(p);
      for (size_t i = 0; i < n; ++i) out += c[n - 1 - i];
    }
  };
  for (int v = 0; v < nv; ++v) {
    if (binary) {
      for (int k = 0; k < 3; ++k) {
        const double x = m.V(v, k);
        put(&x, 8);
      }
      if (color)
        for (int k = 0; k < 4; ++k) out += static_cast<char>(s.colors(v, k));
      if (label) {
        const std::int32_t l = s.labels[v];
        put(&l, 4);
      }
    } else {
      out += util::format_double(m.V(v, 0)) + ' ' + util::format_double(m.V(v, 1)) + ' ' +
             util::format_double(m.V(v, 2));
      if (color)
        for (int k = 0; k < 4; ++k) out += ' ' + std::to_string(s.colors(v, k));
      if (label) out += ' ' + std::to_string(s.labels[v]);
      out += '\n';
    }
  }
  for (int f = 0; f < m.num_faces(); ++f) {
    if (binary) {
      out += static_cast<char>(3);
      for (int k = 0; k < 3; ++k) {
        const std::int32_t i = m.F(f, k);
        put(&i, 4);
      }
    } else {
      out += "3 " + std::to_string(m.F(f, 0)) + ' ' + std::to_string(m.F(f, 1)) + ' ' +
             std::to_string(m.F(f, 2)) + '\n';
    }
  }
  return out;
}

}  // namespace gcmap::io
