#pragma once
// 2D landmark files for images (pixel coordinates): CSV x,y[,name] / name,x,y, or JSON point lists (menpo's
// too). The 3D landmark files of surfaces are read by io/landmarks.hpp.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace gcmap::io {

/// Points in pixel coordinates (x right, y down; pixel centres at integers).
struct ImageLandmarks {
  Eigen::MatrixX2d points;  ///< #L×2
  std::vector<std::string>
      names;               ///< empty, or #L names from the file (empty strings where a point has none)
  std::vector<int> lines;  ///< empty, or per point its line in the file (CSV; 1-based)
  std::string file;        ///< the file read, for messages (empty when made in code)
  /// "landmark 4 'nose tip' (line 7 of a.csv)": the point as the user knows it (0-based index as in the
  /// report).
  std::string describe(int i) const;
};

/// Reads landmarks: CSV with one `x,y` pair per line (a header line and `#` comments allowed; a third column
/// is the point's name, commas included, and `name,x,y` is read too), or JSON: `[[x, y], ...]`, `{"points":
/// [[x, y], ...]}` (with an optional `"names": [...]`) or menpo's `{"landmarks": {"points": [...]}}`. Throws
/// IoError naming the file and line / element.
ImageLandmarks read_image_landmarks(const std::string& path);

}  // namespace gcmap::io
