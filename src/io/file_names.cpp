#include "gcmap/io/file_names.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace gcmap::io {

namespace fs = std::filesystem;

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

std::string base_name_lower(const std::string& path) {
  std::string name = fs::path(path).filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ends_with(name, ".gz")) name.resize(name.size() - 3);
  return name;
}

std::string strip_surface_extension(const std::string& path) {
  std::string s = path;
  if (ends_with(s, ".gz")) s.resize(s.size() - 3);
  for (const char* e : {".surf.gii", ".gii", ".obj", ".ply", ".off", ".vtk"})
    if (ends_with(s, e)) return s.substr(0, s.size() - std::string(e).size());
  return s;
}

}  // namespace gcmap::io
