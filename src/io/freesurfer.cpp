// FreeSurfer binary surface, curv and annotation formats, and the ASCII label format.
#include <charconv>
#include <map>
#include <sstream>

#include "gcmap/io/cursor.hpp"
#include "gcmap/io/formats.hpp"
#include "text_scan.hpp"

namespace gcmap::io {
namespace {
constexpr unsigned char kTriangleMagic[3] = {0xff, 0xff, 0xfe};
constexpr unsigned char kCurvMagic[3] = {0xff, 0xff, 0xff};
constexpr int kTagOldColortable = 1;

bool has_magic(std::string_view b, const unsigned char (&m)[3]) {
  return b.size() >= 3 && static_cast<unsigned char>(b[0]) == m[0] &&
         static_cast<unsigned char>(b[1]) == m[1] && static_cast<unsigned char>(b[2]) == m[2];
}
}  // namespace

Mesh parse_freesurfer_surface(std::string_view bytes, const std::string& name) {
  Cursor c(bytes, name);
  if (!has_magic(bytes, kTriangleMagic)) {
    if (bytes.size() >= 3 && static_cast<unsigned char>(bytes[0]) == 0xff &&
        static_cast<unsigned char>(bytes[1]) == 0xff && static_cast<unsigned char>(bytes[2]) == 0xfd)
      c.fail("FreeSurfer quad surfaces are not supported; convert with mris_convert");
    c.fail("not a FreeSurfer triangle surface (magic FF FF FE missing)");
  }
  c.seek(3);
  // The creator comment ends with two newlines.
  const size_t end = bytes.find("\n\n", 3);
  if (end == std::string_view::npos) c.fail("truncated: creator line not terminated");
  c.seek(end + 2);
  const std::int32_t nv = c.be_i32("vertex count"), nf = c.be_i32("face count");
  if (nv <= 0 || nf <= 0)
    c.fail("non-positive vertex or face count (" + std::to_string(nv) + ", " + std::to_string(nf) + ")");
  c.need_items(static_cast<long long>(nv) * 12 + static_cast<long long>(nf) * 12, 1,
               "bytes of vertex and face");
  Mesh m;
  m.V.resize(nv, 3);
  for (int v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k) m.V(v, k) = c.be_f32();
  m.F.resize(nf, 3);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t i = c.be_i32();
      if (i < 0 || i >= nv)
        throw IoError(name + ": face " + std::to_string(f) + " has vertex index " + std::to_string(i) +
                      " out of range [0, " + std::to_string(nv) + ")");
      m.F(f, k) = i;
    }
  return m;
}

std::string serialize_freesurfer_surface(const Mesh& mesh) {
  std::string out;
  out.reserve(64 + 12 * (mesh.V.rows() + mesh.F.rows()));
  out.append(reinterpret_cast<const char*>(kTriangleMagic), 3);
  out += "created by gcmap\n\n";
  put_be_i32(out, mesh.num_vertices());
  put_be_i32(out, mesh.num_faces());
  for (int v = 0; v < mesh.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) put_be_f32(out, static_cast<float>(mesh.V(v, k)));
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) put_be_i32(out, mesh.F(f, k));
  return out;
}

Eigen::VectorXd parse_freesurfer_curv(std::string_view bytes, const std::string& name) {
  Cursor c(bytes, name);
  if (!has_magic(bytes, kCurvMagic))
    c.fail("not a FreeSurfer curv file (magic FF FF FF missing; old-style curv files are not supported)");
  c.seek(3);
  const std::int32_t nv = c.be_i32("vertex count");
  c.be_i32("face count");
  const std::int32_t per = c.be_i32("values per vertex");
  if (per != 1) c.fail("expected 1 value per vertex, header says " + std::to_string(per));
  if (nv <= 0) c.fail("non-positive vertex count " + std::to_string(nv));
  c.need_items(nv, 4, "values");
  Eigen::VectorXd v(nv);
  for (int i = 0; i < nv; ++i) v[i] = c.be_f32();
  return v;
}

std::string serialize_freesurfer_curv(const Eigen::VectorXd& values, int num_faces) {
  std::string out;
  out.append(reinterpret_cast<const char*>(kCurvMagic), 3);
  put_be_i32(out, static_cast<int>(values.size()));
  put_be_i32(out, num_faces);
  put_be_i32(out, 1);
  for (int i = 0; i < values.size(); ++i) put_be_f32(out, static_cast<float>(values[i]));
  return out;
}

std::string serialize_freesurfer_mgh(const Eigen::VectorXd& values) {
  constexpr int kHeaderBytes = 284, kMriFloat = 3;
  std::string out;
  put_be_i32(out, 1);                                // version
  put_be_i32(out, static_cast<int>(values.size()));  // width: one "voxel" per vertex
  put_be_i32(out, 1);                                // height
  put_be_i32(out, 1);                                // depth
  put_be_i32(out, 1);                                // frames
  put_be_i32(out, kMriFloat);
  put_be_i32(out, 0);                  // dof
  out.push_back(0), out.push_back(1);  // goodRASflag (int16) = 1: the geometry below is valid
  for (float f : {1.f, 1.f, 1.f, -1.f, 0.f, 0.f, 0.f, 0.f, -1.f, 0.f, 1.f, 0.f, 0.f, 0.f, 0.f})
    put_be_f32(out, f);  // delta, Mdc, c_ras
  out.resize(kHeaderBytes, '\0');
  for (Eigen::Index i = 0; i < values.size(); ++i) put_be_f32(out, static_cast<float>(values[i]));
  for (int k = 0; k < 5; ++k) put_be_f32(out, 0.f);  // TR, flip angle, TE, TI, FoV
  return out;
}

Labels parse_freesurfer_annot(std::string_view bytes, const std::string& name) {
  Cursor c(bytes, name);
  const std::int32_t nv = c.be_i32("vertex count");
  if (nv <= 0) c.fail("non-positive vertex count " + std::to_string(nv));
  c.need_items(nv, 8, "vertex/label pairs");
  std::vector<std::int32_t> value(nv, -1);
  for (int i = 0; i < nv; ++i) {
    const std::int32_t vno = c.be_i32(), val = c.be_i32();
    if (vno < 0 || vno >= nv)
      c.fail("vertex number " + std::to_string(vno) + " out of range [0, " + std::to_string(nv) + ")");
    value[vno] = val;
  }
  Labels labels;
  if (!c.at_end()) {
    const std::int32_t tag = c.be_i32("colour table tag");
    if (tag != kTagOldColortable) c.fail("unknown tag " + std::to_string(tag) + " after the vertex list");
    const std::int32_t n = c.be_i32("colour table size");
    auto read_string = [&](const char* what) {
      const std::int32_t len = c.be_i32(what);
      if (len < 0) c.fail(std::string("negative length of ") + what);
      c.need_items(len, 1, what);
      std::string s(c.bytes(len, what));
      while (!s.empty() && s.back() == '\0') s.pop_back();
      return s;
    };
    auto read_entry = [&](int id) {
      LabelEntry e;
      e.id = id;
      e.name = read_string("label name");
      const std::int32_t r = c.be_i32("red"), g = c.be_i32("green"), b = c.be_i32("blue"),
                         t = c.be_i32("transparency");
      auto clamp = [](std::int32_t x) { return static_cast<std::uint8_t>(std::min(255, std::max(0, x))); };
      e.r = clamp(r), e.g = clamp(g), e.b = clamp(b), e.a = clamp(t < 0 ? 255 : (t > 255 ? 0 : 255 - t));
      return e;
    };
    if (n > 0) {  // old format: n entries, ids 0..n-1
      c.need_items(n, 20, "colour table entries");
      read_string("colour table file name");
      for (int i = 0; i < n; ++i) labels.table.entries.push_back(read_entry(i));
    } else {
      const int version = -n;
      if (version != 2) c.fail("unsupported colour table version " + std::to_string(version));
      c.be_i32("maximum structure id");
      read_string("colour table file name");
      const std::int32_t count = c.be_i32("colour table entry count");
      c.need_items(count, 24, "colour table entries");
      for (int i = 0; i < count; ++i) {
        const std::int32_t id = c.be_i32("structure id");
        if (id < 0) c.fail("negative structure id " + std::to_string(id));
        labels.table.entries.push_back(read_entry(id));
      }
    }
  }
  std::map<std::int32_t, int> id_of_value;
  for (const auto& e : labels.table.entries) id_of_value.emplace(e.r + (e.g << 8) + (e.b << 16), e.id);
  labels.ids.resize(nv);
  for (int i = 0; i < nv; ++i) {
    auto it = id_of_value.find(value[i]);
    labels.ids[i] = it == id_of_value.end() ? kUnlabeled : it->second;
  }
  return labels;
}

std::string serialize_freesurfer_annot(const Labels& labels, const std::string& name) {
  // An annot identifies a label by its RGB value, so colours must be unique: a repeated colour (GIfTI tables
  // allow them) is nudged in its blue channel to the nearest unused value.
  std::map<std::int32_t, int> seen;
  std::map<int, std::int32_t> value_of;
  for (const auto& e : labels.table.entries) {
    if (e.id < 0)
      throw InvalidInputError(name + ": label id " + std::to_string(e.id) + " cannot be stored in an annot");
    std::int32_t v = e.r + (e.g << 8) + (e.b << 16);
    for (int step = 1; seen.count(v) && step < 512; ++step) {
      const int b = e.b + ((step % 2) ? (step + 1) / 2 : -(step / 2));
      if (b >= 0 && b <= 255) v = e.r + (e.g << 8) + (b << 16);
    }
    if (seen.count(v))
      throw InvalidInputError(name + ": cannot give label " + std::to_string(e.id) + " a unique colour");
    seen.emplace(v, e.id);
    value_of[e.id] = v;
  }
  std::string out;
  const int nv = static_cast<int>(labels.ids.size());
  put_be_i32(out, nv);
  for (int i = 0; i < nv; ++i) {
    put_be_i32(out, i);
    const LabelEntry* e = labels.ids[i] == kUnlabeled ? nullptr : labels.table.find(labels.ids[i]);
    if (!e && labels.ids[i] != kUnlabeled)
      throw InvalidInputError(name + ": vertex " + std::to_string(i) + " has label " +
                              std::to_string(labels.ids[i]) + " which is not in the label table");
    put_be_i32(out, e ? value_of[e->id] : -1);
  }
  put_be_i32(out, kTagOldColortable);
  put_be_i32(out, -2);
  int max_id = 0;
  for (const auto& e : labels.table.entries) max_id = std::max(max_id, e.id + 1);
  put_be_i32(out, max_id);
  const std::string ctab_name = "gcmap";
  put_be_i32(out, static_cast<int>(ctab_name.size()) + 1);
  out += ctab_name;
  out += '\0';
  put_be_i32(out, static_cast<int>(labels.table.entries.size()));
  for (const auto& e : labels.table.entries) {
    put_be_i32(out, e.id);
    put_be_i32(out, static_cast<int>(e.name.size()) + 1);
    out += e.name;
    out += '\0';
    const std::int32_t v = value_of[e.id];
    put_be_i32(out, v & 0xff);
    put_be_i32(out, (v >> 8) & 0xff);
    put_be_i32(out, (v >> 16) & 0xff);
    put_be_i32(out, 255 - e.a);
  }
  return out;
}

SurfaceLabel parse_freesurfer_label(std::string_view bytes, const std::string& name) {
  TextScanner s(bytes, name);
  s.skip_line();  // comment
  const long long n = s.integer("vertex count");
  if (n < 0) s.fail("negative vertex count");
  if (static_cast<unsigned long long>(n) > bytes.size() / 10)
    s.fail("header says " + std::to_string(n) + " vertices, more than the file can hold");
  SurfaceLabel l;
  l.vertices.resize(n);
  l.coords.resize(n, 3);
  l.values.resize(n);
  for (long long i = 0; i < n; ++i) {
    const long long v = s.integer("vertex number");
    if (v < 0 || v > 0x7fffffff) s.fail("vertex number out of range");
    l.vertices[i] = static_cast<int>(v);
    for (int k = 0; k < 3; ++k) l.coords(i, k) = s.number("coordinate");
    l.values[i] = s.number("value");
  }
  return l;
}

}  // namespace gcmap::io
