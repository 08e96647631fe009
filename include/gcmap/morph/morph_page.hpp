#pragma once
// The HTML page of an image morph (`gcmap morph-image --html`): the frames with a slider over t, both images
// on their rectangles with the graph drawn (the pictures of map_a.png / map_b.png), both planar maps as SVG
// with the region names on hover, and the report.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gcmap/mesh/labels.hpp"
#include "gcmap/morph/register_images.hpp"
#include "gcmap/render/rgb_image.hpp"

namespace gcmap::morph {

/// Region names and colours for the page: from `labels` when given (label images: region r is the label of
/// rank r), else "region r" with a generated colour per region of r.a.
LabelTable region_table(const ImageRegistration& r, const LabelTable* labels = nullptr);

/// Writes the page atomically. `frames` at t = i / (frames − 1) (embedded as JPEG, quality 90), `map_a` /
/// `map_b` the draw_image_map pictures (PNG). Throws IoError.
void write_morph_image_page(const std::string& path, const std::string& title, const ImageRegistration& r,
                            const std::vector<RgbImage>& frames, const RgbImage& map_a, const RgbImage& map_b,
                            const LabelTable& regions, const nlohmann::json& report);

}  // namespace gcmap::morph
