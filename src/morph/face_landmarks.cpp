// dlib's frontal face detector and 68-point shape predictor.
#include "gcmap/morph/face_landmarks.hpp"

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/image_transforms.h>

#include <algorithm>
#include <filesystem>

#include "gcmap/errors.hpp"

namespace gcmap::morph {

std::string default_face_model() {
  return GCMAP_DLIB_MODEL;
}

FaceDetection detect_face_landmarks(const RgbImage& image, const std::string& what,
                                    const std::string& model) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(model, ec))
    throw IoError(model + ": dlib's 68-point face model is missing (Debian package libdlib-data)");
  dlib::array2d<dlib::rgb_pixel> img(image.height, image.width);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = image.at(x, y);
      img[y][x] = dlib::rgb_pixel(p[0], p[1], p[2]);
    }
  dlib::pyramid_up(
      img);  // the HOG detector finds faces of about 80 px and more; small faces need the up-sampling
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  const std::vector<dlib::rectangle> boxes = detector(img);
  if (boxes.empty()) throw InvalidInputError("no face found in " + what);
  const dlib::rectangle best = *std::max_element(
      boxes.begin(), boxes.end(), [](const auto& a, const auto& b) { return a.area() < b.area(); });
  dlib::shape_predictor sp;
  try {
    dlib::deserialize(model) >> sp;
  } catch (const std::exception& e) {
    throw IoError(model + ": cannot load dlib's face model (" + e.what() + ")");
  }
  const dlib::full_object_detection shape = sp(img, best);
  if (shape.num_parts() != 68)
    throw InvalidInputError("the face model gave " + std::to_string(shape.num_parts()) + " points, not 68");
  FaceDetection d;
  d.faces_found = static_cast<int>(boxes.size());
  // pyramid_up doubles the size: pixel centres map as x_up = 2x + 0.5 (dlib's pyramid_down<2> mapping), near
  // enough 2x.
  d.box = {static_cast<int>(best.left() / 2), static_cast<int>(best.top() / 2),
           static_cast<int>(best.width() / 2), static_cast<int>(best.height() / 2)};
  d.landmarks.points.resize(68, 2);
  for (int i = 0; i < 68; ++i) {
    double x = shape.part(i).x() / 2.0, y = shape.part(i).y() / 2.0;
    const double cx = std::clamp(x, 1.0, image.width - 2.0), cy = std::clamp(y, 1.0, image.height - 2.0);
    d.clamped += (cx != x || cy != y);
    d.landmarks.points.row(i) << cx, cy;
  }
  return d;
}

}  // namespace gcmap::morph
