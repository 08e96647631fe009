#pragma once
// Shaded 3D preview of a labelled surface (software z-buffer, written as PNG through cairo).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"

typedef struct _cairo_surface cairo_surface_t;  // as cairo.h declares it

namespace gcmap {

struct RenderOptions {
  int width = 1200, height = 560;  ///< whole picture; views are laid out side by side
  /// View directions (from the camera towards the surface). Default: lateral (+x) and medial (−x) views of a
  /// left hemisphere, superior up.
  std::vector<Eigen::Vector3d> views{Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 0, 0)};
  std::vector<std::string> view_titles{"lateral", "medial"};
  Eigen::Vector3d up{0, 0, 1};
  std::string title;
  bool draw_boundaries = true;  ///< darken pixels where the visible label changes
};

/// Renders `mesh` with per-vertex RGB colours (#V×3, 0..255) and writes a PNG atomically. Throws IoError.
void render_surface_png(const std::string& path, const Mesh& mesh,
                        const Eigen::Matrix<unsigned char, Eigen::Dynamic, 3>& colors,
                        const RenderOptions& options = {});

/// The same picture as PNG bytes (for HTML pages and Python), nothing written. Throws IoError.
std::string render_surface_png_bytes(const Mesh& mesh,
                                     const Eigen::Matrix<unsigned char, Eigen::Dynamic, 3>& colors,
                                     const RenderOptions& options = {});

/// The same picture as a cairo image surface (owned by the caller), for composite figures.
cairo_surface_t* render_surface_image(const Mesh& mesh,
                                      const Eigen::Matrix<unsigned char, Eigen::Dynamic, 3>& colors,
                                      const RenderOptions& options = {});

/// One surface of a multi-surface picture: a mesh, its per-vertex colours (#V×3) and a caption.
struct SurfacePanel {
  const Mesh* mesh = nullptr;
  const Eigen::Matrix<unsigned char, Eigen::Dynamic, 3>* colors = nullptr;
  std::string caption;
};

/// Several surfaces side by side (each with options.views, in options.width / #panels), written as PNG
/// atomically. For registrations: the source, the source carried onto the target, the target. Throws IoError.
void render_surfaces_png(const std::string& path, const std::vector<SurfacePanel>& panels,
                         const RenderOptions& options);
/// The same picture as PNG bytes, nothing written. Throws InvalidInputError (no panel), IoError.
std::string render_surfaces_png_bytes(const std::vector<SurfacePanel>& panels, const RenderOptions& options);

/// Per-vertex colours from labels and their table (unlabelled: grey).
Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> label_colors(const Labels& labels);

}  // namespace gcmap
