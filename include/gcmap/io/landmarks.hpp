#pragma once
// 3D landmark files: menpo LJSON (`.ljson`, e.g. the iBUG 68 scheme), CSV with x, y, z per row (Morpho's
// `*.lm.csv`) and MeshLab picked points (`.pp`). One reader per format behind read_landmarks_3d.
#include <Eigen/Core>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gcmap::io {

struct Landmarks3d {
  Eigen::MatrixX3d points;  ///< #L×3, in the order of the file (see reordered)
  /// Named groups (LJSON labels with their masks, in the file's indexing before any reordering); may be
  /// empty.
  std::vector<std::pair<std::string, std::vector<int>>> groups;
  std::vector<std::string> names;  ///< per point its name when the file gives one (.pp), else empty
  /// True when an LJSON file's groups were the seven iBUG-68 groups in another order and the points were put
  /// in the standard iBUG-68 order (jaw 0–16, brows 17–26, nose 27–35, eyes 36–47, mouth 48–67) by them.
  bool reordered = false;
  /// Per point its row in the file (0-based; differs from the point's index when reordered).
  std::vector<int> file_row;
};

/// How the user knows point i of `l` read from `file`, for messages: "point 30 of james.ljson" (the file's
/// row, 0-based as menpo and the file count), with its name when the file gives one.
std::string landmark_label(const Landmarks3d& l, int i, const std::string& file);

/// Reads landmarks by extension (".ljson" / ".json", ".pp", else CSV). Throws IoError naming the file and the
/// line or element: a missing or malformed file, no points, a non-finite coordinate, rows of different
/// lengths.
Landmarks3d read_landmarks_3d(const std::string& path);

/// LJSON (menpo v1–v3: {"landmarks": {"points": [[x, y, z], ...]}} at the top or under "groups"/<name>, with
/// optional "labels": [{"label", "mask"}]). Points that are null (menpo's missing landmarks) are an error.
Landmarks3d parse_ljson(std::string_view bytes, const std::string& name);
/// CSV: one landmark per row. A first line that is not numeric is a header: columns named x, y, z (any case,
/// quotes allowed) are used; without such names the last three columns are (a leading index or name column is
/// skipped). Separators: comma, semicolon, tab or spaces; `#` comment lines skipped.
Landmarks3d parse_landmark_csv(std::string_view bytes, const std::string& name);
/// MeshLab picked points: <point x=".." y=".." z=".." name=".." active=".."/>; inactive points (active="0")
/// skipped.
Landmarks3d parse_pp(std::string_view bytes, const std::string& name);

}  // namespace gcmap::io
