// Image files through OpenCV's imgcodecs.
#include "gcmap/morph/image_io.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string_view>

#include "gcmap/errors.hpp"
#include "gcmap/io/read_file.hpp"

namespace gcmap::morph {
namespace {

bool is_png(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  unsigned char sig[8] = {};
  const size_t n = std::fread(sig, 1, 8, f);
  std::fclose(f);
  static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return n == 8 && std::equal(sig, sig + 8, png);
}

// PNG through cairo: its libpng handlers stay quiet (OpenCV's print libpng warnings, e.g. about colour
// profiles).
RgbImage read_png_cairo(const std::string& path) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    const std::string why = cairo_status_to_string(cairo_surface_status(s));
    cairo_surface_destroy(s);
    throw IoError(path + ": not a PNG image that can be read (" + why + ")");
  }
  const int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
  const cairo_format_t fmt = cairo_image_surface_get_format(s);
  if (w < 2 || h < 2 || (fmt != CAIRO_FORMAT_ARGB32 && fmt != CAIRO_FORMAT_RGB24)) {
    cairo_surface_destroy(s);
    throw IoError(path + ": the image is smaller than 2×2 pixels or has an unsupported pixel format");
  }
  cairo_surface_flush(s);
  const unsigned char* data = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  RgbImage im(w, h);
  for (int y = 0; y < h; ++y) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<size_t>(y) * stride);
    for (int x = 0; x < w; ++x) {
      const std::uint32_t px = row[x];
      const int alpha = fmt == CAIRO_FORMAT_ARGB32 ? int(px >> 24) : 255;
      std::uint8_t* o = im.at(x, y);
      // Premultiplied colour over white.
      for (int k = 0; k < 3; ++k)
        o[k] = static_cast<std::uint8_t>(std::min(255, int((px >> (16 - 8 * k)) & 0xff) + 255 - alpha));
    }
  }
  cairo_surface_destroy(s);
  return im;
}

std::uint32_t be32(std::string_view b, size_t at) {
  const auto* p = reinterpret_cast<const unsigned char*>(b.data() + at);
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}

void check_pixels(const std::string& path, long long w, long long h) {
  const long long limit = max_image_pixels();
  if (w <= 0 || h <= 0 || w > limit || h > limit || w * h > limit)
    throw IoError(path + ": the image is " + std::to_string(w) + "×" + std::to_string(h) +
                  " pixels, more than the limit of " + std::to_string(limit) + " (" +
                  std::to_string(limit / 1000000) +
                  " megapixels); scale it down, or raise the limit with GCMAP_MAX_PIXELS=N");
}

// A JPEG's size from its frame header (SOFn), and whether its entropy-coded data end with the end-of-image
// marker. Marker segments are walked by their lengths (an EXIF thumbnail's own markers stay inside its APP1
// segment).
void check_jpeg(const std::string& path, std::string_view b) {
  size_t i = 2;
  bool sized = false;
  while (i + 4 <= b.size()) {
    if (static_cast<unsigned char>(b[i]) != 0xff)
      throw IoError(path + ": corrupt JPEG (no marker at byte " + std::to_string(i) + ")");
    const unsigned char m = static_cast<unsigned char>(b[i + 1]);
    if (m == 0xff) {
      ++i;
      continue;
    }  // fill byte
    if (m == 0xd8 || (m >= 0xd0 && m <= 0xd7) || m == 0x01) {
      i += 2;
      continue;
    }
    if (m == 0xd9) break;
    const size_t len =
        (size_t(static_cast<unsigned char>(b[i + 2])) << 8) | static_cast<unsigned char>(b[i + 3]);
    if (len < 2 || i + 2 + len > b.size())
      throw IoError(path + ": truncated JPEG (a marker segment runs past the end of the file)");
    const bool sof = m >= 0xc0 && m <= 0xcf && m != 0xc4 && m != 0xc8 && m != 0xcc;
    if (sof && len >= 7) {
      const long long h = (static_cast<unsigned char>(b[i + 5]) << 8) | static_cast<unsigned char>(b[i + 6]);
      const long long w = (static_cast<unsigned char>(b[i + 7]) << 8) | static_cast<unsigned char>(b[i + 8]);
      check_pixels(path, w, h);
      sized = true;
    }
    if (m == 0xda) {  // start of scan: the image data follow; the file must end with FF D9 (trailing bytes
                      // allowed)
      const size_t eoi = b.rfind(std::string_view("\xff\xd9", 2));
      if (eoi == std::string_view::npos || eoi < i + 2 + len)
        throw IoError(
            path + ": truncated JPEG (no end-of-image marker after the image data); the file is incomplete");
      return;
    }
    i += 2 + len;
  }
  if (!sized) throw IoError(path + ": truncated or corrupt JPEG (no frame header)");
  throw IoError(path + ": truncated JPEG (no image data)");
}

}  // namespace

long long max_image_pixels() {
  if (const char* e = std::getenv("GCMAP_MAX_PIXELS")) {
    char* end = nullptr;
    const long long v = std::strtoll(e, &end, 10);
    if (end != e && *end == 0 && v > 0) return v;
  }
  return 50'000'000;
}

RgbImage read_image(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw IoError(path + ": no such image file");
  {
    // The header, before anything is decoded: the size against the limit, and a JPEG's completeness.
    const std::string bytes = io::read_file_bytes(path);
    const std::string_view b(bytes);
    static const char png[8] = {char(0x89), 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (b.size() >= 24 && b.substr(0, 8) == std::string_view(png, 8) && b.substr(12, 4) == "IHDR")
      check_pixels(path, be32(b, 16), be32(b, 20));
    else if (b.size() >= 3 && static_cast<unsigned char>(b[0]) == 0xff &&
             static_cast<unsigned char>(b[1]) == 0xd8 && static_cast<unsigned char>(b[2]) == 0xff)
      check_jpeg(path, b);
  }
  if (is_png(path)) return read_png_cairo(path);
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw IoError(path + ": cannot read the image (" + e.msg + ")");
  }
  if (m.empty()) throw IoError(path + ": not an image OpenCV can read (damaged or unknown format)");
  if (m.dims != 2 || m.cols < 2 || m.rows < 2) throw IoError(path + ": the image is smaller than 2×2 pixels");
  check_pixels(path, m.cols, m.rows);
  if (m.depth() == CV_16U) {
    m.convertTo(m, CV_8U, 1.0 / 257);
  } else if (m.depth() == CV_32F || m.depth() == CV_64F) {
    cv::Mat d;
    m.convertTo(d, CV_64F);
    if (!cv::checkRange(d)) throw IoError(path + ": the image holds NaN or infinite values");
    double lo = 0, hi = 0;
    cv::minMaxLoc(d.reshape(1), &lo, &hi);
    // Floating point TIFF and friends: [0, 1] is the convention; values beyond it are taken as 0..255.
    m.convertTo(m, CV_8U, lo >= 0 && hi <= 1 ? 255.0 : 1.0);
  } else if (m.depth() != CV_8U) {
    m.convertTo(m, CV_8U);
  }
  const int ch = m.channels();
  if (ch != 1 && ch != 3 && ch != 4)
    throw IoError(path + ": " + std::to_string(ch) + " colour channels (expected 1, 3 or 4)");
  RgbImage im(m.cols, m.rows);
  for (int y = 0; y < m.rows; ++y) {
    const std::uint8_t* row = m.ptr<std::uint8_t>(y);
    for (int x = 0; x < m.cols; ++x) {
      std::uint8_t* o = im.at(x, y);
      const std::uint8_t* p = row + static_cast<size_t>(x) * ch;
      if (ch == 1) {
        o[0] = o[1] = o[2] = p[0];
      } else {
        const double alpha = ch == 4 ? p[3] / 255.0 : 1.0;  // over white
        for (int k = 0; k < 3; ++k)
          o[k] = static_cast<std::uint8_t>(std::lround(alpha * p[2 - k] + (1 - alpha) * 255.0));
      }
    }
  }
  return im;
}

std::string encode_jpeg(const RgbImage& image, int quality) {
  cv::Mat m(image.height, image.width, CV_8UC3);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = image.at(x, y);
      std::uint8_t* o = m.ptr<std::uint8_t>(y) + 3 * x;
      o[0] = p[2], o[1] = p[1], o[2] = p[0];
    }
  std::vector<std::uint8_t> buf;
  try {
    if (!cv::imencode(".jpg", m, buf, {cv::IMWRITE_JPEG_QUALITY, std::clamp(quality, 1, 100)}))
      throw IoError("JPEG encoding failed");
  } catch (const cv::Exception& e) {
    throw IoError("JPEG encoding failed (" + e.msg + ")");
  }
  return std::string(buf.begin(), buf.end());
}

}  // namespace gcmap::morph
