#pragma once
// Animations and contact sheets of RGB frames (image morphs, face morphs): PNG and animated GIF writers and a
// grid of thumbnails. Everything is written atomically (temporary file, then rename).
#include <cstdint>
#include <string>
#include <vector>

#include "gcmap/render/rgb_image.hpp"

namespace gcmap {

/// PNG bytes of an image (cairo). Throws InvalidInputError for an empty image.
std::vector<std::uint8_t> encode_png(const RgbImage& image);
void write_png(const std::string& path, const RgbImage& image);

struct GifOptions {
  int delay_cs = 8;     ///< time per frame, 1/100 s
  bool loop = true;     ///< repeat forever (NETSCAPE2.0 extension)
  bool bounce = false;  ///< play forward then backward (frames 1..n−2 repeated in reverse)
};

/// Animated GIF bytes (giflib): each frame quantised to its own 256-colour palette (giflib's median cut).
/// Precondition: at least one frame, all of one size (InvalidInputError otherwise).
std::vector<std::uint8_t> encode_gif(const std::vector<RgbImage>& frames, const GifOptions& options = {});
void write_gif(const std::string& path, const std::vector<RgbImage>& frames, const GifOptions& options = {});

/// The frames side by side in rows of `columns`, each scaled (bilinear) to `thumb_width` pixels wide, with a
/// `gap`-pixel white margin. Precondition: at least one frame.
RgbImage contact_sheet(const std::vector<RgbImage>& frames, int columns = 5, int thumb_width = 160,
                       int gap = 4);

/// Image scaled to new_width × new_height by bilinear sampling (pixel centres aligned at the corners).
RgbImage resize_bilinear(const RgbImage& image, int new_width, int new_height);

}  // namespace gcmap
