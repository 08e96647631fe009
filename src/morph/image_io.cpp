// Image files through OpenCV's imgcodecs.
#include "gcmap/morph/image_io.hpp"

#include <cairo.h>

#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>

#include "gcmap/errors.hpp"
#include <algorithm>
#include <cstdio>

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

// PNG through cairo: its libpng handlers stay quiet (OpenCV's print libpng warnings, e.g. about colour profiles).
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
      for (int k = 0; k < 3; ++k) o[k] = static_cast<std::uint8_t>(std::min(255, int((px >> (16 - 8 * k)) & 0xff) + 255 - alpha));
    }
  }
  cairo_surface_destroy(s);
  return im;
}

}  // namespace

RgbImage read_image(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw IoError(path + ": no such image file");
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
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257);
  else if (m.depth() != CV_8U) m.convertTo(m, CV_8U);
  const int ch = m.channels();
  if (ch != 1 && ch != 3 && ch != 4) throw IoError(path + ": " + std::to_string(ch) + " colour channels (expected 1, 3 or 4)");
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
