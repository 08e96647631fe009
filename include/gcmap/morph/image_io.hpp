#pragma once
// Image files through OpenCV's imgcodecs (PNG, JPEG and the other formats it reads): 8-bit RGB in memory.
#include <string>

#include "gcmap/render/rgb_image.hpp"

namespace gcmap::morph {

/// Largest image read, in pixels (width × height): 50 megapixels unless the environment variable
/// GCMAP_MAX_PIXELS gives another count. PNG and JPEG sizes are checked in the file's header, before any
/// pixel is decoded (a 390 KB PNG of 20000² pixels is refused at once); other formats after OpenCV decoded
/// them.
long long max_image_pixels();

/// Reads an image as RGB (alpha composited over white, grey expanded). 16-bit images are scaled to 8 bits;
/// floating point images whose values all lie in [0, 1] are scaled by 255 (TIFF's convention), others are
/// taken as 0..255 and clamped; NaN or infinite values are refused. A JPEG without its end-of-image marker (a
/// truncated file) is refused, not shown with a grey bottom. Throws IoError naming the file.
RgbImage read_image(const std::string& path);

/// JPEG bytes of `image` at `quality` (1..100; OpenCV's encoder). Throws IoError when encoding fails.
std::string encode_jpeg(const RgbImage& image, int quality = 90);

}  // namespace gcmap::morph
