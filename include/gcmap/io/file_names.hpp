#pragma once
// File-name tests the readers and writers pick formats by.
#include <string>
#include <string_view>

namespace gcmap::io {

/// Lower-case file name without a trailing ".gz".
std::string base_name_lower(const std::string& path);
bool ends_with(std::string_view s, std::string_view suffix);
/// A path without its surface-format extension (.surf.gii, .gii, .obj, .ply, .off, .vtk) and a trailing .gz.
std::string strip_surface_extension(const std::string& path);

}  // namespace gcmap::io
