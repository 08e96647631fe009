// PNG and animated GIF writers for RGB frames, and contact sheets.
#include "gcmap/render/animation.hpp"

#include <cairo.h>
#include <gif_lib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string_view>

#include "gcmap/errors.hpp"
#include "gcmap/io/write_file.hpp"

namespace gcmap {
namespace {

cairo_status_t append_bytes(void* closure, const unsigned char* data, unsigned int length) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(closure);
  out->insert(out->end(), data, data + length);
  return CAIRO_STATUS_SUCCESS;
}

int gif_append(GifFileType* gif, const GifByteType* data, int length) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(gif->UserData);
  out->insert(out->end(), data, data + length);
  return length;
}

void check_gif(int status, GifFileType* gif, const char* what) {
  if (status == GIF_OK) return;
  const int code = gif ? gif->Error : 0;
  throw IoError(std::string("GIF encoder failed at ") + what + ": " +
                (GifErrorString(code) ? GifErrorString(code) : "?"));
}

std::string_view as_view(const std::vector<std::uint8_t>& b) {
  return {reinterpret_cast<const char*>(b.data()), b.size()};
}

}  // namespace

std::vector<std::uint8_t> encode_png(const RgbImage& im) {
  if (im.empty() || im.pixels.size() != static_cast<size_t>(im.width) * im.height * 3)
    throw InvalidInputError("cannot encode an empty image as PNG");
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, im.width, im.height);
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(s);
    throw IoError("cairo could not create a " + std::to_string(im.width) + "×" + std::to_string(im.height) +
                  " image");
  }
  cairo_surface_flush(s);
  unsigned char* data = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  for (int y = 0; y < im.height; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<size_t>(y) * stride);
    for (int x = 0; x < im.width; ++x) {
      const std::uint8_t* p = im.at(x, y);
      row[x] = (std::uint32_t(p[0]) << 16) | (std::uint32_t(p[1]) << 8) | p[2];
    }
  }
  cairo_surface_mark_dirty(s);
  std::vector<std::uint8_t> out;
  const cairo_status_t st = cairo_surface_write_to_png_stream(s, append_bytes, &out);
  cairo_surface_destroy(s);
  if (st != CAIRO_STATUS_SUCCESS)
    throw IoError(std::string("PNG encoding failed: ") + cairo_status_to_string(st));
  return out;
}

void write_png(const std::string& path, const RgbImage& image) {
  io::write_file_atomic(path, as_view(encode_png(image)));
}

std::vector<std::uint8_t> encode_gif(const std::vector<RgbImage>& frames, const GifOptions& o) {
  // The format has 16 bits for it: 70000 would wrap to 44.6 s, -1 to 655 s.
  if (o.delay_cs < 1 || o.delay_cs > 65535)
    throw InvalidInputError("GIF delay " + std::to_string(o.delay_cs) +
                            " (1/100 s per frame) must be between 1 and 65535");
  if (frames.empty()) throw InvalidInputError("an animation needs at least one frame");
  const int w = frames[0].width, h = frames[0].height;
  for (size_t i = 0; i < frames.size(); ++i)
    if (frames[i].width != w || frames[i].height != h || frames[i].empty())
      throw InvalidInputError("animation frame " + std::to_string(i) + " is " +
                              std::to_string(frames[i].width) + "×" + std::to_string(frames[i].height) +
                              ", frame 0 is " + std::to_string(w) + "×" + std::to_string(h));
  std::vector<int> order;
  for (size_t i = 0; i < frames.size(); ++i) order.push_back(static_cast<int>(i));
  if (o.bounce)
    for (int i = static_cast<int>(frames.size()) - 2; i >= 1; --i) order.push_back(i);
  std::vector<std::uint8_t> out;
  int err = 0;
  GifFileType* gif = EGifOpen(&out, gif_append, &err);
  if (!gif) throw IoError(std::string("GIF encoder could not start: ") + GifErrorString(err));
  struct Closer {
    GifFileType* g;
    ~Closer() {
      int e = 0;
      if (g) EGifCloseFile(g, &e);
    }
  } closer{gif};
  EGifSetGifVersion(gif, true);
  check_gif(EGifPutScreenDesc(gif, w, h, 8, 0, nullptr), gif, "screen");
  if (o.loop) {
    check_gif(EGifPutExtensionLeader(gif, APPLICATION_EXT_FUNC_CODE), gif, "loop");
    check_gif(EGifPutExtensionBlock(gif, 11, "NETSCAPE2.0"), gif, "loop");
    const unsigned char loop[3] = {1, 0, 0};
    check_gif(EGifPutExtensionBlock(gif, 3, loop), gif, "loop");
    check_gif(EGifPutExtensionTrailer(gif), gif, "loop");
  }
  const size_t n = static_cast<size_t>(w) * h;
  std::vector<GifByteType> r(n), g(n), b(n), idx(n);
  std::vector<GifColorType> map(256);
  for (int f : order) {
    const RgbImage& im = frames[f];
    for (size_t i = 0; i < n; ++i)
      r[i] = im.pixels[3 * i], g[i] = im.pixels[3 * i + 1], b[i] = im.pixels[3 * i + 2];
    int map_size = 256;
    check_gif(GifQuantizeBuffer(w, h, &map_size, r.data(), g.data(), b.data(), idx.data(), map.data()), gif,
              "quantisation");
    ColorMapObject* cmap = GifMakeMapObject(256, map.data());
    if (!cmap) throw IoError("GIF encoder: out of memory");
    const unsigned char gce[4] = {0x04, static_cast<unsigned char>(o.delay_cs & 0xff),
                                  static_cast<unsigned char>((o.delay_cs >> 8) & 0xff), 0};
    int st = EGifPutExtension(gif, GRAPHICS_EXT_FUNC_CODE, 4, gce);
    if (st == GIF_OK) st = EGifPutImageDesc(gif, 0, 0, w, h, false, cmap);
    for (int y = 0; y < h && st == GIF_OK; ++y)
      st = EGifPutLine(gif, idx.data() + static_cast<size_t>(y) * w, w);
    GifFreeMapObject(cmap);
    check_gif(st, gif, "frame");
  }
  closer.g = nullptr;
  if (EGifCloseFile(gif, &err) != GIF_OK)
    throw IoError(std::string("GIF encoder failed at the end: ") + GifErrorString(err));
  return out;
}

void write_gif(const std::string& path, const std::vector<RgbImage>& frames, const GifOptions& options) {
  io::write_file_atomic(path, as_view(encode_gif(frames, options)));
}

RgbImage resize_bilinear(const RgbImage& im, int nw, int nh) {
  if (im.empty() || nw <= 0 || nh <= 0) throw InvalidInputError("cannot resize an empty image");
  RgbImage out(nw, nh);
  const double sx = nw > 1 ? double(im.width - 1) / (nw - 1) : 0,
               sy = nh > 1 ? double(im.height - 1) / (nh - 1) : 0;
  for (int y = 0; y < nh; ++y) {
    const double fy = y * sy;
    const int y0 = std::min(static_cast<int>(fy), im.height - 1), y1 = std::min(y0 + 1, im.height - 1);
    const double ty = fy - y0;
    for (int x = 0; x < nw; ++x) {
      const double fx = x * sx;
      const int x0 = std::min(static_cast<int>(fx), im.width - 1), x1 = std::min(x0 + 1, im.width - 1);
      const double tx = fx - x0;
      for (int c = 0; c < 3; ++c) {
        const double v = (1 - ty) * ((1 - tx) * im.at(x0, y0)[c] + tx * im.at(x1, y0)[c]) +
                         ty * ((1 - tx) * im.at(x0, y1)[c] + tx * im.at(x1, y1)[c]);
        out.at(x, y)[c] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
      }
    }
  }
  return out;
}

RgbImage contact_sheet(const std::vector<RgbImage>& frames, int columns, int thumb_width, int gap) {
  if (frames.empty() || frames[0].empty())
    throw InvalidInputError("a contact sheet needs at least one frame");
  columns = std::max(1, std::min(columns, static_cast<int>(frames.size())));
  thumb_width = std::max(1, thumb_width);
  gap = std::max(0, gap);
  const int th =
      std::max(1, static_cast<int>(std::lround(double(thumb_width) * frames[0].height / frames[0].width)));
  const int rows = (static_cast<int>(frames.size()) + columns - 1) / columns;
  RgbImage sheet(columns * thumb_width + (columns + 1) * gap, rows * th + (rows + 1) * gap);
  std::fill(sheet.pixels.begin(), sheet.pixels.end(), 255);
  for (size_t i = 0; i < frames.size(); ++i) {
    const RgbImage t = resize_bilinear(frames[i], thumb_width, th);
    const int ox = gap + (static_cast<int>(i) % columns) * (thumb_width + gap);
    const int oy = gap + (static_cast<int>(i) / columns) * (th + gap);
    for (int y = 0; y < th; ++y)
      std::memcpy(sheet.at(ox, oy + y), t.at(0, y), 3 * static_cast<size_t>(thumb_width));
  }
  return sheet;
}

}  // namespace gcmap
