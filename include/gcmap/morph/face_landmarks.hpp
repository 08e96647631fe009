#pragma once
// Human face landmarks in the iBUG 68-point scheme, detected with dlib (frontal HOG face detector after one
// pyramid up-sampling, then the 68-point shape predictor from Debian's libdlib-data; nothing is downloaded).
#include <array>
#include <string>

#include "gcmap/morph/feature_graph.hpp"
#include "gcmap/render/rgb_image.hpp"

namespace gcmap::morph {

/// Where Debian's libdlib-data installs the 68-point model.
std::string default_face_model();

struct FaceDetection {
  io::ImageLandmarks landmarks;  ///< 68 points in pixels, clamped to at least 1 px inside the image
  int faces_found = 0;           ///< boxes the detector returned (the largest is used)
  std::array<int, 4> box{};      ///< x, y, width, height of the box used
  int clamped = 0;               ///< landmarks moved inside the image
};

/// Throws InvalidInputError "no face found in `what`" when the detector finds none, IoError when the model is
/// missing.
FaceDetection detect_face_landmarks(const RgbImage& image, const std::string& what,
                                    const std::string& model = default_face_model());

}  // namespace gcmap::morph
