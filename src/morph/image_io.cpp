// Image files through OpenCV's imgcodecs.
#include "gcmap/morph/image_io.hpp"

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>

#include "gcmap/errors.hpp"

namespace gcmap::morph {

RgbImage read_image(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw IoError(path + ": no such image file");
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

}  // namespace gcmap::morph
