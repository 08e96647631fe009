// Per-vertex CSV values.
#include <charconv>

#include "gcmap/errors.hpp"
#include "gcmap/io/formats.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/util/number_format.hpp"

namespace gcmap::io {

CsvTable parse_csv(std::string_view bytes, const std::string& name) {
  CsvTable t;
  size_t pos = 0;
  int line = 0;
  size_t ncols = 0;
  while (pos < bytes.size()) {
    size_t e = bytes.find('\n', pos);
    if (e == std::string_view::npos) e = bytes.size();
    std::string_view l = bytes.substr(pos, e - pos);
    pos = e + 1;
    ++line;
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    if (l.find_first_not_of(" \t") == std::string_view::npos) continue;
    std::vector<std::string_view> cells;
    size_t b = 0;
    while (true) {
      const size_t c = l.find(',', b);
      std::string_view cell = l.substr(b, c == std::string_view::npos ? std::string_view::npos : c - b);
      while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t')) cell.remove_prefix(1);
      while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t')) cell.remove_suffix(1);
      cells.push_back(cell);
      if (c == std::string_view::npos) break;
      b = c + 1;
    }
    std::vector<double> vals(cells.size());
    bool numeric = true;
    for (size_t i = 0; i < cells.size(); ++i) {
      std::string_view c = cells[i];
      if (!c.empty() && c[0] == '+') c.remove_prefix(1);
      auto r = std::from_chars(c.data(), c.data() + c.size(), vals[i]);
      if (c.empty() || r.ec != std::errc() || r.ptr != c.data() + c.size()) numeric = false;
    }
    if (!numeric) {
      if (ncols == 0 && t.header.empty()) {
        for (auto c : cells) t.header.emplace_back(c);
        ncols = cells.size();
        t.columns.assign(ncols, {});
        continue;
      }
      throw IoError(name + ": line " + std::to_string(line) + ": not a number in '" +
                    std::string(l.substr(0, 60)) + "'");
    }
    if (ncols == 0) {
      ncols = cells.size();
      t.columns.assign(ncols, {});
    }
    if (cells.size() != ncols)
      throw IoError(name + ": line " + std::to_string(line) + ": " + std::to_string(cells.size()) +
                    " columns, expected " + std::to_string(ncols));
    for (size_t i = 0; i < ncols; ++i) t.columns[i].push_back(vals[i]);
  }
  if (t.columns.empty() || t.columns[0].empty()) throw IoError(name + ": no numeric rows");
  return t;
}

std::string serialize_csv(const CsvTable& t) {
  std::string out;
  if (!t.header.empty()) {
    for (size_t i = 0; i < t.header.size(); ++i) out += (i ? "," : "") + t.header[i];
    out += '\n';
  }
  const size_t rows = t.columns.empty() ? 0 : t.columns[0].size();
  for (size_t r = 0; r < rows; ++r) {
    for (size_t c = 0; c < t.columns.size(); ++c)
      out += (c ? "," : "") + util::format_double(t.columns[c][r]);
    out += '\n';
  }
  return out;
}

SurfaceTruth read_truth(const std::string& path, int expected_vertices) {
  const CsvTable t = parse_csv(read_file_bytes(path), path);
  const int rows = static_cast<int>(t.columns.empty() ? 0 : t.columns[0].size());
  if (t.columns.size() != 6)
    throw IoError(path + ": a truth.csv has 6 columns (base_sphere_x,y,z, base_x,y,z), not " +
                  std::to_string(t.columns.size()));
  if (expected_vertices >= 0 && rows != expected_vertices)
    throw IoError(path + ": " + std::to_string(rows) + " rows for a surface of " +
                  std::to_string(expected_vertices) + " vertices");
  SurfaceTruth out{Eigen::MatrixX3d(rows, 3), Eigen::MatrixX3d(rows, 3)};
  for (int i = 0; i < rows; ++i)
    for (int k = 0; k < 3; ++k) out.sphere(i, k) = t.columns[k][i], out.points(i, k) = t.columns[3 + k][i];
  return out;
}

}  // namespace gcmap::io
