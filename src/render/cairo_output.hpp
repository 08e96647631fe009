#pragma once
// Internal: finishing a cairo picture into a file atomically (temporary file, then rename).
#include <cairo.h>

#include <string>

namespace gcmap::detail {

/// Writes `surf` to `tmp` as PNG when `png` (an SVG or PDF surface was created on `tmp` and is finished),
/// releases it, and renames `tmp` to `path`. Throws IoError naming `path` (and removes `tmp`) if cairo
/// reports an error.
void commit_cairo_surface(cairo_surface_t* surf, const std::string& tmp, const std::string& path, bool png);

/// The image surface encoded as PNG bytes; releases it. Throws IoError naming `what` if cairo reports an
/// error.
std::string png_bytes(cairo_surface_t* surf, const std::string& what);

}  // namespace gcmap::detail
