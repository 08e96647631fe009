#pragma once
// Image files through OpenCV's imgcodecs (PNG, JPEG and the other formats it reads): 8-bit RGB in memory.
#include <string>

#include "gcmap/render/rgb_image.hpp"

namespace gcmap::morph {

/// Reads an image as RGB (alpha composited over white, grey expanded). Throws IoError naming the file.
RgbImage read_image(const std::string& path);

/// JPEG bytes of `image` at `quality` (1..100; OpenCV's encoder). Throws IoError when encoding fails.
std::string encode_jpeg(const RgbImage& image, int quality = 90);

}  // namespace gcmap::morph
