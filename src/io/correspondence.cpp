#include "gcmap/io/correspondence.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "gcmap/errors.hpp"
#include "gcmap/io/file_names.hpp"
#include "gcmap/io/formats.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/util/number_format.hpp"

namespace gcmap::io {
namespace {

constexpr char kMagic[8] = {'G', 'C', 'M', 'C', 'O', 'R', 'R', '\0'};
constexpr std::uint32_t kVersion = 1;
constexpr size_t kHeaderBytes = 8 + 4 + 4 + 3 * 8;
constexpr size_t kRowBytes = 4 * 4 + 3 * 8;

template <class T>
void put_le(std::string& out, T v) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big)
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  out.append(reinterpret_cast<const char*>(b), sizeof(T));
}
template <class T>
T get_le(const char* p) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if constexpr (std::endian::native == std::endian::big)
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

}  // namespace

std::string serialize_correspondence(const Correspondence& c) {
  c.validate("correspondence to write");
  std::string out;
  out.reserve(kHeaderBytes + kRowBytes * static_cast<size_t>(c.source_vertices));
  out.append(kMagic, 8);
  put_le<std::uint32_t>(out, kVersion);
  put_le<std::uint32_t>(out, 0);
  put_le<std::int64_t>(out, c.source_vertices);
  put_le<std::int64_t>(out, c.target_vertices);
  put_le<std::int64_t>(out, c.target_faces);
  for (int v = 0; v < c.corners.rows(); ++v) {
    put_le<std::int32_t>(out, c.target_face[v]);
    for (int k = 0; k < 3; ++k) put_le<std::int32_t>(out, c.corners(v, k));
    for (int k = 0; k < 3; ++k) put_le<double>(out, c.weights(v, k));
  }
  return out;
}

Correspondence parse_correspondence(std::string_view bytes, const std::string& name) {
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw IoError(name + ": not a gcmap correspondence file (magic GCMCORR missing)");
  if (bytes.size() < kHeaderBytes) throw IoError(name + ": truncated correspondence header");
  const char* p = bytes.data() + 8;
  const auto version = get_le<std::uint32_t>(p);
  if (version != kVersion)
    throw IoError(name + ": correspondence format version " + std::to_string(version) +
                  ", this gcmap reads version " + std::to_string(kVersion));
  const auto ns = get_le<std::int64_t>(p + 8), nt = get_le<std::int64_t>(p + 16),
             nf = get_le<std::int64_t>(p + 24);
  if (ns < 0 || nt < 0 || ns > std::numeric_limits<int>::max() || nt > std::numeric_limits<int>::max() ||
      nf < -1 || nf > std::numeric_limits<int>::max())
    throw IoError(name + ": implausible counts in the header (" + std::to_string(ns) + " source vertices, " +
                  std::to_string(nt) + " target vertices, " + std::to_string(nf) + " target faces)");
  const size_t rows_bytes = bytes.size() - kHeaderBytes;
  if (rows_bytes != static_cast<size_t>(ns) * kRowBytes)
    throw IoError(name + ": header says " + std::to_string(ns) + " rows (" + std::to_string(ns * kRowBytes) +
                  " bytes) but the file holds " + std::to_string(rows_bytes) + " bytes of rows");
  Correspondence c = Correspondence::unmapped(ns, nt, nf);
  const char* r = bytes.data() + kHeaderBytes;
  for (int v = 0; v < ns; ++v, r += kRowBytes) {
    c.target_face[v] = get_le<std::int32_t>(r);
    for (int k = 0; k < 3; ++k) c.corners(v, k) = get_le<std::int32_t>(r + 4 + 4 * k);
    for (int k = 0; k < 3; ++k) c.weights(v, k) = get_le<double>(r + 16 + 8 * k);
  }
  try {
    c.validate(name);
  } catch (const InvalidInputError& e) {
    throw IoError(e.what());
  }
  return c;
}

std::string serialize_correspondence_csv(const Correspondence& c) {
  CsvTable t{{"target_v0", "target_v1", "target_v2", "w0", "w1", "w2"}, std::vector<std::vector<double>>(6)};
  for (auto& col : t.columns) col.assign(static_cast<size_t>(c.source_vertices), std::nan(""));
  for (int v = 0; v < c.corners.rows(); ++v) {
    if (!c.is_mapped(v)) continue;
    for (int k = 0; k < 3; ++k) {
      t.columns[k][v] = c.corners(v, k);
      t.columns[3 + k][v] = c.weights(v, k);
    }
  }
  return serialize_csv(t);
}

namespace {

// The CSV with every empty cell written "nan": the docs' form of an unmapped row (all six cells empty,
// ",,,,,") and gcmap's own ("nan,nan,...") read alike. Blank lines stay blank.
std::string empty_cells_as_nan(std::string_view bytes) {
  std::string out;
  out.reserve(bytes.size() + 64);
  size_t pos = 0;
  while (pos <= bytes.size()) {
    size_t e = bytes.find('\n', pos);
    if (e == std::string_view::npos) e = bytes.size();
    std::string_view l = bytes.substr(pos, e - pos);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    if (l.find_first_not_of(" \t") != std::string_view::npos) {
      size_t b = 0;
      while (true) {
        const size_t c = l.find(',', b);
        std::string_view cell = l.substr(b, c == std::string_view::npos ? std::string_view::npos : c - b);
        out.append(cell.find_first_not_of(" \t") == std::string_view::npos ? std::string_view("nan") : cell);
        if (c == std::string_view::npos) break;
        out += ',';
        b = c + 1;
      }
    }
    out += '\n';
    if (e == bytes.size()) break;
    pos = e + 1;
  }
  return out;
}

}  // namespace

Correspondence parse_correspondence_csv(std::string_view bytes, const std::string& name, long long nt) {
  const CsvTable t = parse_csv(empty_cells_as_nan(bytes), name);
  const std::vector<std::string> want{"target_v0", "target_v1", "target_v2", "w0", "w1", "w2"};
  if (t.columns.size() != 6 || t.header != want)
    throw IoError(name + ": a correspondence CSV has the 6 columns target_v0,target_v1,target_v2,w0,w1,w2");
  if (nt < 0) throw IoError(name + ": a correspondence CSV needs the target's vertex count to be checked");
  const size_t n = t.columns[0].size();
  Correspondence c = Correspondence::unmapped(static_cast<long long>(n), nt);
  for (size_t v = 0; v < n; ++v) {
    const std::string row = name + ": line " + std::to_string(v + 2);
    int nans = 0;
    for (int k = 0; k < 6; ++k) nans += std::isnan(t.columns[k][v]);
    if (nans == 6) continue;
    if (nans != 0) throw IoError(row + " is partly empty (an unmapped row leaves all six cells empty)");
    for (int k = 0; k < 3; ++k) {
      const double x = t.columns[k][v];
      if (!(x >= 0 && x < static_cast<double>(nt)) || x != std::floor(x))
        throw IoError(row + ": target_v" + std::to_string(k) + " = " + util::format_double(x) +
                      " is not a vertex index of a target with " + std::to_string(nt) + " vertices");
      c.corners(static_cast<int>(v), k) = static_cast<int>(x);
      c.weights(static_cast<int>(v), k) = t.columns[3 + k][v];
    }
  }
  try {
    c.validate(name);
  } catch (const InvalidInputError& e) {
    throw IoError(e.what());
  }
  return c;
}

void write_correspondence(const std::string& path, const Correspondence& c) {
  if (ends_with(base_name_lower(path), ".csv"))
    write_file_atomic(path, serialize_correspondence_csv(c));
  else
    write_file_atomic(path, serialize_correspondence(c));
}

bool is_correspondence_file(const std::string& path) {
  const std::string b = read_file_bytes(path);
  return b.size() >= 8 && std::memcmp(b.data(), kMagic, 8) == 0;
}

Correspondence read_correspondence(const std::string& path, long long csv_target_vertices) {
  const std::string b = read_file_bytes(path);
  if (b.size() >= 8 && std::memcmp(b.data(), kMagic, 8) == 0) return parse_correspondence(b, path);
  if (ends_with(base_name_lower(path), ".csv")) return parse_correspondence_csv(b, path, csv_target_vertices);
  throw IoError(path + ": not a gcmap correspondence (neither the binary format nor a .csv export)");
}

}  // namespace gcmap::io
