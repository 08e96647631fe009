#include "cairo_output.hpp"

#include <filesystem>

#include "gcmap/errors.hpp"
#include "gcmap/io/temporaries.hpp"

namespace gcmap::detail {

void commit_cairo_surface(cairo_surface_t* surf, const std::string& tmp, const std::string& path, bool png) {
  cairo_status_t st = CAIRO_STATUS_SUCCESS;
  if (png) st = cairo_surface_write_to_png(surf, tmp.c_str());
  cairo_surface_finish(surf);
  if (st == CAIRO_STATUS_SUCCESS) st = cairo_surface_status(surf);
  cairo_surface_destroy(surf);
  if (st != CAIRO_STATUS_SUCCESS) {
    io::discard_temp(tmp);
    throw IoError(path + ": cannot write the picture: " + cairo_status_to_string(st));
  }
  io::commit_temp(tmp, path);
}

std::string png_bytes(cairo_surface_t* surf, const std::string& what) {
  std::string out;
  auto append = [](void* closure, const unsigned char* data, unsigned int length) {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
    return CAIRO_STATUS_SUCCESS;
  };
  cairo_status_t st = cairo_surface_write_to_png_stream(surf, append, &out);
  cairo_surface_destroy(surf);
  if (st != CAIRO_STATUS_SUCCESS)
    throw IoError(what + ": cannot encode the picture: " + cairo_status_to_string(st));
  return out;
}

}  // namespace gcmap::detail
