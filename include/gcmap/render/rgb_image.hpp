#pragma once
// A plain 8-bit RGB raster: the image type shared by image morphing, animations and contact sheets.
#include <cstdint>
#include <vector>

namespace gcmap {

/// width × height pixels, row-major, 3 bytes (R, G, B) per pixel; pixel (x, y) has its centre at (x, y).
struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;

  RgbImage() = default;
  RgbImage(int w, int h) : width(w), height(h), pixels(static_cast<size_t>(w) * h * 3, 0) {}
  bool empty() const { return width <= 0 || height <= 0; }
  std::uint8_t* at(int x, int y) { return pixels.data() + (static_cast<size_t>(y) * width + x) * 3; }
  const std::uint8_t* at(int x, int y) const {
    return pixels.data() + (static_cast<size_t>(y) * width + x) * 3;
  }
};

}  // namespace gcmap
