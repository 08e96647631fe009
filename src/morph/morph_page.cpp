#include "gcmap/morph/morph_page.hpp"

#include <cmath>
#include <cstdio>

#include "gcmap/morph/image_io.hpp"
#include "gcmap/render/animation.hpp"
#include "gcmap/render/html_page.hpp"

namespace gcmap::morph {

LabelTable region_table(const ImageRegistration& r, const LabelTable* labels) {
  if (labels) return *labels;
  LabelTable t;
  for (int k = 0; k < r.a.image.regions; ++k) {
    // Hues around the circle by the golden angle, light enough to read the edges over them.
    const double h = std::fmod(k * 137.508, 360.0) / 60.0;
    const double x = 1 - std::abs(std::fmod(h, 2.0) - 1);
    double c[3] = {0, 0, 0};
    const int sector = static_cast<int>(h);
    const int order[6][3] = {{0, 1, 2}, {1, 0, 2}, {2, 0, 1}, {2, 1, 0}, {1, 2, 0}, {0, 2, 1}};
    c[order[sector][0]] = 1, c[order[sector][1]] = x;
    auto ch = [&](int i) { return static_cast<std::uint8_t>(std::lround(255 * (0.45 + 0.5 * c[i]))); };
    t.entries.push_back({k, "region " + std::to_string(k), ch(0), ch(1), ch(2), 255});
  }
  return t;
}

void write_morph_image_page(const std::string& path, const std::string& title, const ImageRegistration& r,
                            const std::vector<RgbImage>& frames, const RgbImage& map_a, const RgbImage& map_b,
                            const LabelTable& regions, const nlohmann::json& report) {
  HtmlPage page;
  page.title = title;
  page.notes.push_back(
      "Frame t warps both images onto the in-between mesh (1 − t)·A + t·f(A) and cross-dissolves "
      "them; frame 0 is the first image, the last frame the second resampled to the first's size. "
      "Below: each image carried onto its rectangle (graph edges red, nodes yellow), and both "
      "rectangle maps with the regions named on hover.");
  HtmlFrames fr;
  fr.title = "Morph";
  fr.mime = "image/jpeg";
  for (size_t i = 0; i < frames.size(); ++i) {
    fr.images.push_back(encode_jpeg(frames[i], 90));
    char buf[32];
    std::snprintf(buf, sizeof buf, "t = %.3f", frames.size() > 1 ? double(i) / (frames.size() - 1) : 0.0);
    fr.captions.push_back(buf);
  }
  page.frames.push_back(std::move(fr));
  auto png = [](const RgbImage& im) {
    const std::vector<std::uint8_t> b = encode_png(im);
    return std::string(b.begin(), b.end());
  };
  page.images.push_back({"A on its rectangle (φ_A)", png(map_a)});
  page.images.push_back({"B on its rectangle (φ_B)", png(map_b)});
  page.maps.push_back({"A: map φ_A", &r.a.map.uv, &r.a.graph.graph, &regions, true});
  page.maps.push_back({"B: map φ_B", &r.b.map.uv, &r.b.graph.graph, &regions, true});
  page.tables.push_back({"Report", report});
  write_html_page(path, page);
}

}  // namespace gcmap::morph
