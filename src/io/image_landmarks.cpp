// 2D landmark files for images (see image_landmarks.hpp).
#include "gcmap/io/image_landmarks.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gcmap/errors.hpp"
#include "gcmap/io/read_file.hpp"

namespace gcmap::io {
namespace {

ImageLandmarks landmarks_from_json(const nlohmann::json& j, const std::string& path) {
  const nlohmann::json* pts = &j;
  if (j.is_object()) {
    if (j.contains("landmarks") && j["landmarks"].is_object() && j["landmarks"].contains("points"))
      pts = &j["landmarks"]["points"];
    else if (j.contains("points"))
      pts = &j["points"];
    else
      throw IoError(path + ": JSON landmarks need a \"points\" array");
  }
  if (!pts->is_array()) throw IoError(path + ": \"points\" is not an array");
  ImageLandmarks l;
  l.points.resize(static_cast<Eigen::Index>(pts->size()), 2);
  for (size_t i = 0; i < pts->size(); ++i) {
    const auto& p = (*pts)[i];
    if (!p.is_array() || p.size() < 2 || !p[0].is_number() || !p[1].is_number())
      throw IoError(path + ": point " + std::to_string(i) + " is not [x, y]");
    l.points(static_cast<Eigen::Index>(i), 0) = p[0].get<double>();
    l.points(static_cast<Eigen::Index>(i), 1) = p[1].get<double>();
  }
  if (j.is_object() && j.contains("names")) {
    const auto& nm = j["names"];
    if (!nm.is_array() || nm.size() != pts->size())
      throw IoError(path + ": \"names\" must be an array with one name per point (" +
                    std::to_string(pts->size()) + ")");
    for (size_t i = 0; i < nm.size(); ++i) {
      if (!nm[i].is_string()) throw IoError(path + ": name " + std::to_string(i) + " is not a string");
      l.names.push_back(nm[i].get<std::string>());
    }
  }
  l.file = path;
  return l;
}

// Signed area ×2 of a closed polygon (counter-clockwise in (x, y) positive).
}  // namespace

ImageLandmarks read_image_landmarks(const std::string& path) {
  const std::string text = read_file_bytes(path);
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && (text[first] == '[' || text[first] == '{')) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const std::exception& e) {
      throw IoError(path + ": not valid JSON (" + e.what() + ")");
    }
    return landmarks_from_json(j, path);
  }
  std::vector<std::array<double, 2>> pts;
  std::vector<std::string> names;
  std::vector<int> lines;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  bool header_seen = false;
  auto number = [](const std::string& c, double& v) {
    char* end = nullptr;
    v = std::strtod(c.c_str(), &end);
    if (end == c.c_str() || !std::isfinite(v)) return false;
    while (*end == ' ' || *end == '\t') ++end;
    return *end == '\0';
  };
  auto trim = [](std::string c) {
    const auto b = c.find_first_not_of(" \t\""), e = c.find_last_not_of(" \t\"");
    return b == std::string::npos ? std::string() : c.substr(b, e - b + 1);
  };
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto s = line.find_first_not_of(" \t");
    if (s == std::string::npos || line[s] == '#') continue;
    std::string row = line;
    std::replace(row.begin(), row.end(), ';', ',');
    std::replace(row.begin(), row.end(), '\t', ',');
    std::vector<std::string> cols;
    for (size_t from = 0;;) {
      const size_t c = row.find(',', from);
      cols.push_back(row.substr(from, c == std::string::npos ? std::string::npos : c - from));
      if (c == std::string::npos) break;
      from = c + 1;
    }
    double x = 0, y = 0;
    std::string name;
    bool ok = false;
    if (cols.size() >= 2 && number(cols[0], x) && number(cols[1], y)) {  // x,y[,name with commas]
      ok = true;
      if (cols.size() >= 3) {
        const size_t second = row.find(',', row.find(',') + 1);
        double z = 0;
        if (!number(cols[2], z)) name = trim(line.substr(second + 1));
      }
    } else if (cols.size() >= 3 && !cols[0].empty() && number(cols[1], x) &&
               number(cols[2], y)) {  // name,x,y
      ok = true;
      name = trim(cols[0]);
    }
    if (!ok) {
      if (pts.empty() && !header_seen) {  // one header line before the data
        header_seen = true;
        continue;
      }
      throw IoError(path + ":" + std::to_string(lineno) + ": expected 'x,y', got '" + line + "'");
    }
    pts.push_back({x, y});
    names.push_back(name);
    lines.push_back(lineno);
  }
  ImageLandmarks l;
  l.points.resize(static_cast<Eigen::Index>(pts.size()), 2);
  for (size_t i = 0; i < pts.size(); ++i) l.points.row(static_cast<Eigen::Index>(i)) << pts[i][0], pts[i][1];
  if (pts.empty()) throw IoError(path + ": no landmarks");
  if (std::any_of(names.begin(), names.end(), [](const std::string& n) { return !n.empty(); }))
    l.names = names;
  l.lines = lines;
  l.file = path;
  return l;
}

std::string ImageLandmarks::describe(int i) const {
  std::string s = "landmark " + std::to_string(i);
  if (i >= 0 && static_cast<size_t>(i) < names.size() && !names[i].empty()) s += " '" + names[i] + "'";
  if (i >= 0 && static_cast<size_t>(i) < lines.size())
    s += " (line " + std::to_string(lines[i]) + (file.empty() ? "" : " of " + file) + ")";
  else if (!file.empty())
    s += " (of " + file + ")";
  return s;
}

}  // namespace gcmap::io
