// OFF reader and writer.
#include "gcmap/io/formats.hpp"
#include "gcmap/util/number_format.hpp"
#include "text_scan.hpp"

namespace gcmap::io {

SurfaceFile parse_off(std::string_view bytes, const std::string& name) {
  // Strip comments first so the scanner sees tokens only.
  std::string text;
  text.reserve(bytes.size());
  bool comment = false;
  for (char ch : bytes) {
    if (ch == '#') comment = true;
    if (ch == '\n') comment = false;
    text += comment ? ' ' : ch;
  }
  TextScanner s(text, name);
  const std::string_view magic = s.token("OFF header");
  if (magic != "OFF")
    s.fail("not an OFF file (expected 'OFF', found '" + std::string(magic.substr(0, 20)) + "')");
  const long long nv = s.integer("vertex count"), nf = s.integer("face count");
  s.integer("edge count");
  if (nv <= 0 || nf <= 0) s.fail("non-positive vertex or face count");
  // Each vertex needs at least 6 bytes of text ("0 0 0\n"), each face 8.
  if (static_cast<unsigned long long>(nv) > s.remaining() / 6 ||
      static_cast<unsigned long long>(nf) > s.remaining() / 8)
    s.fail("header counts (" + std::to_string(nv) + " vertices, " + std::to_string(nf) +
           " faces) exceed the file size");
  SurfaceFile out;
  out.mesh.V.resize(nv, 3);
  for (long long v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k) out.mesh.V(v, k) = s.number("vertex coordinate");
  std::vector<int> faces;
  faces.reserve(3 * nf);
  std::vector<int> poly;
  for (long long f = 0; f < nf; ++f) {
    const long long n = s.integer("face size");
    if (n < 3 || n > 1000) s.fail("face " + std::to_string(f) + " has " + std::to_string(n) + " vertices");
    poly.clear();
    for (long long k = 0; k < n; ++k) {
      const long long i = s.integer("vertex index");
      if (i < 0 || i >= nv)
        s.fail("face " + std::to_string(f) + " has vertex index " + std::to_string(i) + " out of range [0, " +
               std::to_string(nv) + ")");
      poly.push_back(static_cast<int>(i));
    }
    for (size_t k = 1; k + 1 < poly.size(); ++k) faces.insert(faces.end(), {poly[0], poly[k], poly[k + 1]});
    // Optional per-face colour after the indices: skip the rest of the line.
    s.skip_line();
  }
  out.mesh.F = Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>>(faces.data(),
                                                                                        faces.size() / 3, 3);
  return out;
}

std::string serialize_off(const SurfaceFile& s) {
  const auto& m = s.mesh;
  std::string out = "OFF\n" + std::to_string(m.num_vertices()) + ' ' + std::to_string(m.num_faces()) + " 0\n";
  for (int v = 0; v < m.num_vertices(); ++v)
    out += util::format_double(m.V(v, 0)) + ' ' + util::format_double(m.V(v, 1)) + ' ' +
           util::format_double(m.V(v, 2)) + '\n';
  for (int f = 0; f < m.num_faces(); ++f)
    out += "3 " + std::to_string(m.F(f, 0)) + ' ' + std::to_string(m.F(f, 1)) + ' ' +
           std::to_string(m.F(f, 2)) + '\n';
  return out;
}

}  // namespace gcmap::io
