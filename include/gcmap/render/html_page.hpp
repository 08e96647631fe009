#pragma once
// One self-contained HTML page per result: an interactive 3D view (Niivue, inlined) of surfaces in atlas
// colours with overlays, the planar maps as SVG with region names on hover, and the report's tables. The page
// opens offline from disk: the viewer's bundle is inlined and the meshes are embedded as base64 (FreeSurfer
// binary surfaces, annotations and curv overlays: float32 positions, int32 faces; 36 bytes per vertex of a
// closed mesh before compression). Every binary part is gzip-compressed and stored once (two surfaces with
// the same faces share them); the page inflates them with the browser's DecompressionStream into blob URLs
// for Niivue.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "gcmap/graph/atlas_graph.hpp"
#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"

namespace gcmap {

/// A surface of the 3D view. `label_layers`: per-vertex labellings drawn in their tables' colours (the first
/// shown, the others selectable); `overlays`: per-vertex values (#V each, NaN allowed) drawn with a colour
/// map.
struct HtmlSurface {
  std::string name;
  const Mesh* mesh = nullptr;
  std::vector<std::pair<std::string, const Labels*>> label_layers;
  std::vector<std::pair<std::string, Eigen::VectorXd>> overlays;
};

/// A planar map drawn as SVG: each region of `graph` (its outer boundary cycle in `uv`) filled in its colour
/// from `table` with its name as the hover title; graph edges as lines, nodes as dots.
struct HtmlMap {
  std::string title;
  const Eigen::MatrixX2d* uv = nullptr;
  const AtlasGraph* graph = nullptr;
  const LabelTable* table = nullptr;
  bool y_down =
      false;  ///< uv's second axis points down (an image's rectangle): drawn as the image, not flipped
};

/// A sequence of pictures shown one at a time with a slider (a morph's frames over t). `images`: encoded PNG
/// or JPEG bytes (`mime`), `captions` one per image (e.g. "t = 0.25"). Opening the page as
/// `PAGE.html#frame=K` shows frame K (the slider's own handler runs), which is how the browser test moves the
/// slider.
struct HtmlFrames {
  std::string title;
  std::vector<std::string> images;
  std::vector<std::string> captions;
  std::string mime = "image/png";
};

/// A still picture (encoded bytes of `mime`) with a caption.
struct HtmlImage {
  std::string title;
  std::string bytes;
  std::string mime = "image/png";
};

struct HtmlPage {
  std::string title;
  std::vector<HtmlSurface> surfaces;
  std::vector<HtmlMap> maps;
  std::vector<HtmlFrames> frames;
  std::vector<HtmlImage> images;
  /// Paragraphs of plain text under the title (what the page shows, how it was made).
  std::vector<std::string> notes;
  /// Report sections: a heading and a JSON object (scalars as rows; arrays of objects as tables; the rest as
  /// JSON).
  std::vector<std::pair<std::string, nlohmann::json>> tables;
};

/// The Niivue UMD bundle to inline: $GCMAP_NIIVUE when set, else the checkout's web/node_modules (installed
/// by `make deps` with `npm ci`), else the installed share/gcmap copy. Empty when none exists.
std::string find_niivue_bundle();

/// The page as text. With an empty `niivue_bundle` path (or a missing file) the page is still complete
/// without the 3D view and says why in its place.
std::string html_page(const HtmlPage& page, const std::string& niivue_bundle);

/// Writes html_page(page, find_niivue_bundle()) atomically. Throws IoError.
void write_html_page(const std::string& path, const HtmlPage& page);

}  // namespace gcmap
