// Wavefront OBJ reader and writer.
#include <charconv>
#include <cmath>

#include "gcmap/errors.hpp"
#include "gcmap/io/formats.hpp"
#include "gcmap/util/number_format.hpp"

namespace gcmap::io {
namespace {

// Lines are processed independently; a line is split into whitespace tokens.
struct LineSplitter {
  std::string_view text;
  size_t pos = 0;
  int line = 0;
  bool next(std::string_view& out) {
    if (pos >= text.size()) return false;
    size_t e = text.find('\n', pos);
    if (e == std::string_view::npos) e = text.size();
    out = text.substr(pos, e - pos);
    pos = e + 1;
    ++line;
    return true;
  }
};

int split_tokens(std::string_view line, std::string_view* tok, int max) {
  int n = 0;
  size_t i = 0;
  while (i < line.size() && n < max) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i >= line.size()) break;
    const size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    tok[n++] = line.substr(b, i - b);
  }
  return n;
}

}  // namespace

SurfaceFile parse_obj(std::string_view bytes, const std::string& name) {
  std::vector<double> pos, col, tex;
  std::vector<int> faces, face_tex;
  bool any_color = false;
  LineSplitter ls{bytes};
  std::string_view line;
  std::string_view tok[64];
  auto fail = [&](const std::string& what) -> void {
    throw IoError(name + ": line " + std::to_string(ls.line) + ": " + what);
  };
  auto num = [&](std::string_view t) {
    double v;
    auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec != std::errc() || r.ptr != t.data() + t.size())
      fail("bad number '" + std::string(t.substr(0, 40)) + "'");
    return v;
  };
  auto index = [&](std::string_view t, long long count, const char* what) {
    long long v;
    auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec != std::errc() || r.ptr != t.data() + t.size())
      fail(std::string("bad ") + what + " index '" + std::string(t.substr(0, 40)) + "'");
    if (v < 0) v = count + v + 1;  // relative index
    if (v < 1 || v > count)
      fail(std::string(what) + " index " + std::string(t) + " out of range (" + std::to_string(count) +
           " defined so far)");
    return static_cast<int>(v - 1);
  };
  std::vector<int> poly, poly_t;
  while (ls.next(line)) {
    const int n = split_tokens(line, tok, 64);
    if (n == 0 || tok[0][0] == '#') continue;
    if (tok[0] == "v") {
      if (n != 4 && n != 5 && n != 7) fail("a vertex needs 3 coordinates (optionally w, or r g b)");
      for (int k = 1; k <= 3; ++k) pos.push_back(num(tok[k]));
      if (n == 7) {
        any_color = true;
        for (int k = 4; k <= 6; ++k) col.push_back(num(tok[k]));
      } else {
        col.insert(col.end(), {-1.0, -1.0, -1.0});
      }
    } else if (tok[0] == "vt") {
      if (n < 3) fail("a texture coordinate needs 2 values");
      tex.push_back(num(tok[1]));
      tex.push_back(num(tok[2]));
    } else if (tok[0] == "f") {
      if (n < 4) fail("a face needs at least 3 vertices");
      if (n == 64) fail("face has too many vertices");
      poly.clear();
      poly_t.clear();
      for (int k = 1; k < n; ++k) {
        const std::string_view t = tok[k];
        const size_t s1 = t.find('/');
        poly.push_back(index(t.substr(0, s1), static_cast<long long>(pos.size() / 3), "vertex"));
        if (s1 != std::string_view::npos) {
          const size_t s2 = t.find('/', s1 + 1);
          const std::string_view tt =
              t.substr(s1 + 1, s2 == std::string_view::npos ? std::string_view::npos : s2 - s1 - 1);
          if (!tt.empty()) poly_t.push_back(index(tt, static_cast<long long>(tex.size() / 2), "texture"));
        }
      }
      const bool has_t = poly_t.size() == poly.size();
      for (size_t k = 1; k + 1 < poly.size(); ++k) {
        faces.insert(faces.end(), {poly[0], poly[k], poly[k + 1]});
        if (has_t)
          face_tex.insert(face_tex.end(), {poly_t[0], poly_t[k], poly_t[k + 1]});
        else
          face_tex.insert(face_tex.end(), {-1, -1, -1});
      }
    }
    // Other statements (vn, mtllib, usemtl, o, g, s, l) carry nothing gcmap uses.
  }
  SurfaceFile s;
  const int nv = static_cast<int>(pos.size() / 3);
  s.mesh.V = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(pos.data(), nv, 3);
  s.mesh.F = Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>>(faces.data(),
                                                                                      faces.size() / 3, 3);
  if (any_color) {
    s.colors.resize(nv, 4);
    for (int v = 0; v < nv; ++v) {
      for (int k = 0; k < 3; ++k) {
        const double c = col[3 * v + k] < 0 ? 1.0 : col[3 * v + k];
        // Colours are 0..1 by convention; some writers use 0..255.
        const double scaled = c > 1.0 ? c : c * 255.0;
        s.colors(v, k) = static_cast<std::uint8_t>(std::lround(std::min(255.0, std::max(0.0, scaled))));
      }
      s.colors(v, 3) = 255;
    }
  }
  if (!tex.empty()) {
    // Per-vertex UVs: at a texture seam the first corner seen wins.
    s.uv = Eigen::MatrixX2d::Constant(nv, 2, std::nan(""));
    for (size_t i = 0; i < faces.size(); ++i)
      if (face_tex[i] >= 0 && std::isnan(s.uv(faces[i], 0))) {
        s.uv(faces[i], 0) = tex[2 * face_tex[i]];
        s.uv(faces[i], 1) = tex[2 * face_tex[i] + 1];
      }
    for (int v = 0; v < nv; ++v)
      if (std::isnan(s.uv(v, 0))) s.uv.row(v).setZero();
  }
  return s;
}

std::string serialize_obj(const SurfaceFile& s) {
  std::string out = "# written by gcmap\n";
  const auto& m = s.mesh;
  const bool color = s.colors.rows() == m.num_vertices() && m.num_vertices() > 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    out += "v " + util::format_double(m.V(v, 0)) + ' ' + util::format_double(m.V(v, 1)) + ' ' +
           util::format_double(m.V(v, 2));
    if (color)
      for (int k = 0; k < 3; ++k) out += ' ' + util::format_double(s.colors(v, k) / 255.0);
    out += '\n';
  }
  const bool uv = s.uv.rows() == m.num_vertices() && m.num_vertices() > 0;
  if (uv)
    for (int v = 0; v < m.num_vertices(); ++v)
      out += "vt " + util::format_double(s.uv(v, 0)) + ' ' + util::format_double(s.uv(v, 1)) + '\n';
  for (int f = 0; f < m.num_faces(); ++f) {
    out += 'f';
    for (int k = 0; k < 3; ++k) {
      const std::string i = std::to_string(m.F(f, k) + 1);
      out += ' ' + i;
      if (uv) out += '/' + i;
    }
    out += '\n';
  }
  return out;
}

}  // namespace gcmap::io
