// Landmark files: LJSON, CSV, MeshLab .pp.
#include "gcmap/io/landmarks.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "gcmap/errors.hpp"
#include "gcmap/io/file_names.hpp"
#include "gcmap/io/read_file.hpp"

namespace gcmap::io {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool parse_number(std::string_view t, double& v) {
  while (!t.empty() && (t.front() == ' ' || t.front() == '"' || t.front() == '\'')) t.remove_prefix(1);
  while (!t.empty() && (t.back() == ' ' || t.back() == '"' || t.back() == '\'' || t.back() == '\r'))
    t.remove_suffix(1);
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  const auto sep = [](char c) { return c == ',' || c == ';' || c == '\t' || c == ' ' || c == '\r'; };
  const bool has_delim = line.find_first_of(",;\t") != std::string_view::npos;
  while (i <= line.size()) {
    if (!has_delim)
      while (i < line.size() && sep(line[i])) ++i;
    if (i >= line.size()) break;
    size_t e = i;
    while (e < line.size() &&
           (has_delim ? (line[e] != ',' && line[e] != ';' && line[e] != '\t') : !sep(line[e])))
      ++e;
    out.push_back(line.substr(i, e - i));
    i = e + 1;
  }
  return out;
}

void check_points(const Eigen::MatrixX3d& p, const std::string& name) {
  if (p.rows() == 0) throw IoError(name + ": no landmarks");
  for (int i = 0; i < p.rows(); ++i)
    if (!p.row(i).allFinite())
      throw IoError(name + ": landmark " + std::to_string(i) + " has a non-finite coordinate");
}

// The iBUG-68 groups by the names menpo's files use, with their sizes, in the standard order.
int ibug_group(const std::string& g) {
  static const std::map<std::string, int> k{{"jaw", 0},       {"chin", 0},          {"left_eyebrow", 1},
                                            {"leyebrow", 1},  {"right_eyebrow", 2}, {"reyebrow", 2},
                                            {"nose", 3},      {"left_eye", 4},      {"leye", 4},
                                            {"right_eye", 5}, {"reye", 5},          {"mouth", 6}};
  auto it = k.find(lower(g));
  return it == k.end() ? -1 : it->second;
}

void reorder_ibug68(Landmarks3d& l) {
  static const int sizes[7] = {17, 5, 5, 9, 6, 6, 20};
  if (l.points.rows() != 68 || l.groups.size() != 7) return;
  std::vector<const std::vector<int>*> by(7, nullptr);
  for (const auto& [g, mask] : l.groups) {
    const int k = ibug_group(g);
    if (k < 0 || by[k] || static_cast<int>(mask.size()) != sizes[k]) return;
    by[k] = &mask;
  }
  std::vector<int> order;
  for (const auto* m : by) order.insert(order.end(), m->begin(), m->end());
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 68; ++i)
    if (sorted[i] != i) return;
  bool identity = true;
  for (int i = 0; i < 68; ++i) identity = identity && order[i] == i;
  if (identity) return;
  Eigen::MatrixX3d p(68, 3);
  for (int i = 0; i < 68; ++i) p.row(i) = l.points.row(order[i]);
  l.points = p;
  l.reordered = true;
  l.file_row = order;
}

}  // namespace

Landmarks3d parse_ljson(std::string_view bytes, const std::string& name) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(bytes);
  } catch (const std::exception& e) {
    throw IoError(name + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  const nlohmann::json* g = &j;
  if (j.is_object() && j.contains("groups") && j["groups"].is_object() && !j["groups"].empty()) {
    if (j["groups"].size() > 1)
      throw IoError(name + ": " + std::to_string(j["groups"].size()) +
                    " landmark groups; gcmap reads files with one");
    g = &j["groups"].begin().value();
  }
  if (!g->is_object() || !g->contains("landmarks") || !(*g)["landmarks"].is_object() ||
      !(*g)["landmarks"].contains("points") || !(*g)["landmarks"]["points"].is_array())
    throw IoError(name + ": no \"landmarks\": {\"points\": [...]} in the LJSON file");
  const auto& pts = (*g)["landmarks"]["points"];
  Landmarks3d l;
  l.points.resize(static_cast<int>(pts.size()), 3);
  for (size_t i = 0; i < pts.size(); ++i) {
    const auto& p = pts[i];
    if (!p.is_array() || p.size() != 3)
      throw IoError(name + ": landmark " + std::to_string(i) + " is not [x, y, z]" +
                    (p.is_null() ? " (missing)" : ""));
    for (int k = 0; k < 3; ++k) {
      if (!p[k].is_number())
        throw IoError(name + ": landmark " + std::to_string(i) +
                      " has a non-numeric coordinate (missing landmark?)");
      l.points(static_cast<int>(i), k) = p[k].get<double>();
    }
  }
  check_points(l.points, name);
  if (g->contains("labels") && (*g)["labels"].is_array())
    for (const auto& lab : (*g)["labels"]) {
      if (!lab.is_object() || !lab.contains("label") || !lab.contains("mask") || !lab["mask"].is_array())
        continue;
      std::vector<int> mask;
      for (const auto& m : lab["mask"]) {
        if (!m.is_number_integer() || m.get<long long>() < 0 || m.get<long long>() >= l.points.rows())
          throw IoError(name + ": group '" + lab["label"].dump() + "' has a mask entry out of range");
        mask.push_back(m.get<int>());
      }
      l.groups.emplace_back(lab["label"].is_string() ? lab["label"].get<std::string>() : lab["label"].dump(),
                            mask);
    }
  reorder_ibug68(l);
  return l;
}

Landmarks3d parse_landmark_csv(std::string_view bytes, const std::string& name) {
  std::vector<double> xyz;
  int cols = -1, ix = -1, iy = -1, iz = -1, line_no = 0;
  size_t pos = 0;
  bool first = true;
  while (pos < bytes.size()) {
    size_t e = bytes.find('\n', pos);
    if (e == std::string_view::npos) e = bytes.size();
    std::string_view line = bytes.substr(pos, e - pos);
    pos = e + 1;
    ++line_no;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.remove_suffix(1);
    if (line.empty() || line.front() == '#') continue;
    const auto f = split_fields(line);
    double v;
    bool numeric = !f.empty();
    for (auto t : f) numeric = numeric && parse_number(t, v);
    if (first && !numeric) {
      first = false;
      cols = static_cast<int>(f.size());
      for (int i = 0; i < cols; ++i) {
        std::string h = lower(std::string(f[i]));
        h.erase(std::remove_if(h.begin(), h.end(), [](char c) { return c == '"' || c == '\'' || c == ' '; }),
                h.end());
        if (h == "x") ix = i;
        if (h == "y") iy = i;
        if (h == "z") iz = i;
      }
      if (ix < 0 || iy < 0 || iz < 0) ix = cols - 3, iy = cols - 2, iz = cols - 1;
      if (cols < 3)
        throw IoError(name + ": line " + std::to_string(line_no) + ": a header with fewer than 3 columns");
      continue;
    }
    first = false;
    if (cols < 0) {
      cols = static_cast<int>(f.size());
      if (cols < 3)
        throw IoError(name + ": line " + std::to_string(line_no) + ": a landmark needs x, y and z");
      ix = cols - 3, iy = cols - 2, iz = cols - 1;
    }
    if (static_cast<int>(f.size()) != cols)
      throw IoError(name + ": line " + std::to_string(line_no) + ": " + std::to_string(f.size()) +
                    " columns where the file has " + std::to_string(cols));
    for (int i : {ix, iy, iz}) {
      if (!parse_number(f[i], v))
        throw IoError(name + ": line " + std::to_string(line_no) + ": bad number '" +
                      std::string(f[i].substr(0, 40)) + "'");
      xyz.push_back(v);
    }
  }
  Landmarks3d l;
  l.points = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(xyz.data(),
                                                                                         xyz.size() / 3, 3);
  check_points(l.points, name);
  return l;
}

Landmarks3d parse_pp(std::string_view bytes, const std::string& name) {
  // Attribute scan of <point .../> elements (the format is flat; a full XML parser adds nothing here).
  std::vector<double> xyz;
  Landmarks3d l;
  size_t pos = 0;
  int index = 0;
  const auto attr = [&](std::string_view el, const char* key, std::string& out) {
    const std::string k = std::string(" ") + key + "=\"";
    size_t a = el.find(k);
    if (a == std::string_view::npos) {
      const std::string k2 = std::string("\t") + key + "=\"";
      a = el.find(k2);
      if (a == std::string_view::npos) return false;
    }
    a += k.size();
    const size_t b = el.find('"', a);
    if (b == std::string_view::npos) return false;
    out = std::string(el.substr(a, b - a));
    return true;
  };
  while ((pos = bytes.find("<point", pos)) != std::string_view::npos) {
    const size_t end = bytes.find('>', pos);
    if (end == std::string_view::npos)
      throw IoError(name + ": point " + std::to_string(index) + " is not closed");
    const std::string_view el = bytes.substr(pos, end - pos);
    pos = end;
    if (el.size() > 6 && el[6] != ' ' && el[6] != '\t' && el[6] != '\n' && el[6] != '/')
      continue;  // <pointset ...>
    std::string sx, sy, sz, active, nm;
    if (!attr(el, "x", sx) || !attr(el, "y", sy) || !attr(el, "z", sz))
      throw IoError(name + ": point " + std::to_string(index) + " lacks x, y or z");
    ++index;
    if (attr(el, "active", active) && active == "0") continue;
    double v[3];
    if (!parse_number(sx, v[0]) || !parse_number(sy, v[1]) || !parse_number(sz, v[2]))
      throw IoError(name + ": point " + std::to_string(index - 1) + " has a bad coordinate");
    xyz.insert(xyz.end(), v, v + 3);
    l.names.push_back(attr(el, "name", nm) ? nm : std::to_string(index - 1));
  }
  l.points = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(xyz.data(),
                                                                                         xyz.size() / 3, 3);
  check_points(l.points, name);
  return l;
}

std::string landmark_label(const Landmarks3d& l, int i, const std::string& file) {
  const int row = i < static_cast<int>(l.file_row.size()) ? l.file_row[i] : i;
  const bool named =
      row < static_cast<int>(l.names.size()) && !l.names[row].empty() && l.names[row] != std::to_string(row);
  if (row == i && !named) return "";
  std::string s =
      "point " + std::to_string(row) + " of " + std::filesystem::path(file).filename().string() + ", from 0";
  if (named) s += ", '" + l.names[row] + "'";
  return s;
}

Landmarks3d read_landmarks_3d(const std::string& path) {
  const std::string bytes = read_file_bytes(path);
  const std::string b = base_name_lower(path);
  if (ends_with(b, ".ljson") || ends_with(b, ".json")) return parse_ljson(bytes, path);
  if (ends_with(b, ".pp")) return parse_pp(bytes, path);
  return parse_landmark_csv(bytes, path);
}

}  // namespace gcmap::io
