#pragma once
// What `gcmap morph` makes of a face registration besides the correspondence: the surfaces' colours (vertex
// colours or a texture), the frames (linear or as-rigid-as-possible, coloured, each pictured and checked for
// self-intersections), the planar-map figures and the HTML page. Written once in the library; the CLI names
// the files and writes them.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gcmap/io/formats.hpp"
#include "gcmap/morph/register_face_pair.hpp"
#include "gcmap/render/rgb_image.hpp"

namespace gcmap::morph {

/// Per-vertex RGB (#V × 3, 0..255) of an input surface read from `path`: its own colours, else its texture
/// (`texture` when given, else the OBJ's material map_Kd, else an image named like the surface), else light
/// grey. `how` says which ("vertex colours", "texture FILE", "none (grey)"). Throws InvalidInputError when a
/// texture is given for a surface without texture coordinates, IoError for an unreadable image.
Eigen::MatrixXd surface_colors(const io::SurfaceFile& surface, const std::string& path,
                               const std::string& texture, std::string& how);

struct FaceFrameOptions {
  int frames = 20;                       ///< including both ends, 2..1000
  std::string interpolation = "linear";  ///< linear (V_t = (1 − t)·V1 + t·V1′) | arap
  int picture_height = 400;              ///< pixels, 64..4000 (width 9/10 of it)
  /// Throws InvalidInputError naming the option that is out of range.
  void validate() const;
};

struct FaceFrames {
  std::vector<io::SurfaceFile> surfaces;  ///< per frame: output_mesh with the moved vertices and colours
  std::vector<RgbImage> pictures;         ///< per frame, seen from the front of the source's landmarks
  /// Per frame {t, self_intersections} (edge–triangle crossings), and the interpolation {method, ...stats}.
  nlohmann::json frames, interpolation;
  double seconds = 0;
};

/// The vertex positions (#V of pair.output_mesh × 3) of `frames` frames at t = i / (frames − 1), by
/// `interpolation`: linear (V_t = (1 − t)·V1 + t·V1′) or arap (arap_interpolation.hpp). `report`, when given,
/// receives {method} and for arap its statistics. Throws InvalidInputError for a count outside 2..1000 or an
/// unknown interpolation.
std::vector<Eigen::MatrixX3d> face_frame_positions(const FacePairRegistration& pair, int frames,
                                                   const std::string& interpolation,
                                                   nlohmann::json* report = nullptr);

/// The frames of `pair` at t = i / (frames − 1): positions by the chosen interpolation, colours blended
/// from `source_colors` (source input indexing) to `target_colors` (target input indexing) carried through
/// the correspondence. Pictures look along the normal of the source landmarks' best plane (turned towards
/// the surface's normals), the nose bridge up for iBUG-68 landmarks. Throws what options.validate throws.
FaceFrames face_morph_frames(const FacePairRegistration& pair, const Eigen::MatrixXd& source_colors,
                             const Eigen::MatrixXd& target_colors, const Eigen::MatrixX3d& source_landmarks,
                             const FaceFrameOptions& options = {});

/// The planar-map figures (PNG bytes) of the source (its disk map and its image h in the target's domain)
/// and of the target (its map), titled with the surfaces' names.
std::pair<std::string, std::string> face_map_figures_png(const FacePairRegistration& pair,
                                                         const std::string& source_name,
                                                         const std::string& target_name);

/// One page (written atomically): the first and last frame in 3D with the graph's regions, the pictured
/// frames with a slider over t, both planar maps with region names on hover, and `report`.
void write_face_morph_page(const std::string& path, const std::string& title,
                           const FacePairRegistration& pair, const FaceFrames& frames,
                           const nlohmann::json& report);

}  // namespace gcmap::morph
