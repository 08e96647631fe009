// Label images: read from colours or ids, and cleaned into one 4-connected piece per label with no
// diagonal contacts and no enclosed label, so that their boundaries form a plane graph (label_graph.cpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/morph/image_io.hpp"
#include "gcmap/morph/label_graph.hpp"

namespace gcmap::morph {
namespace {

std::string colour_name(const std::array<std::uint8_t, 3>& c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

// 4-connected pieces: per pixel its piece, and per piece its label and size.
struct Pieces {
  std::vector<int> of;
  std::vector<int> label, size;
};

Pieces pieces_of(const LabelImage& im) {
  Pieces p;
  const int w = im.width, h = im.height;
  p.of.assign(im.labels.size(), -1);
  std::vector<int> stack;
  for (int s = 0; s < w * h; ++s) {
    if (p.of[s] >= 0) continue;
    const int id = static_cast<int>(p.label.size()), l = im.labels[s];
    p.label.push_back(l), p.size.push_back(0);
    p.of[s] = id, stack.push_back(s);
    while (!stack.empty()) {
      const int q = stack.back();
      stack.pop_back();
      ++p.size[id];
      const int x = q % w, y = q / w;
      const int nb[4][2] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
      for (const auto& n : nb) {
        if (n[0] < 0 || n[1] < 0 || n[0] >= w || n[1] >= h) continue;
        const int r = n[1] * w + n[0];
        if (p.of[r] < 0 && im.labels[r] == l) p.of[r] = id, stack.push_back(r);
      }
    }
  }
  return p;
}

// Gives every piece but the largest of its label to the label its border touches most. Returns pieces merged.
int merge_small_pieces(LabelImage& im, LabelCleanup& c) {
  const Pieces p = pieces_of(im);
  const int L = static_cast<int>(im.colours.size());
  std::vector<int> largest(L, -1);
  for (size_t i = 0; i < p.label.size(); ++i)
    if (largest[p.label[i]] < 0 || p.size[i] > p.size[largest[p.label[i]]])
      largest[p.label[i]] = static_cast<int>(i);
  std::vector<int> order;
  for (size_t i = 0; i < p.label.size(); ++i)
    if (largest[p.label[i]] != static_cast<int>(i)) order.push_back(static_cast<int>(i));
  if (order.empty()) return 0;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return p.size[a] < p.size[b]; });
  // Only the smallest piece's neighbourhood is decided per round (its neighbours may be merged pieces
  // themselves).
  const int piece = order.front();
  std::map<int, int> touch;
  const int w = im.width, h = im.height;
  for (int s = 0; s < w * h; ++s) {
    if (p.of[s] != piece) continue;
    const int x = s % w, y = s / w;
    const int nb[4][2] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
    for (const auto& n : nb)
      if (n[0] >= 0 && n[1] >= 0 && n[0] < w && n[1] < h && p.of[n[1] * w + n[0]] != piece)
        ++touch[im.labels[n[1] * w + n[0]]];
  }
  int best = -1, count = -1;
  for (const auto& [l, k] : touch)
    if (k > count) best = l, count = k;
  for (int s = 0; s < w * h; ++s)
    if (p.of[s] == piece) im.labels[s] = best, ++c.pixels_changed;
  ++c.pieces_merged;
  return 1;
}

int fix_diagonals(LabelImage& im, LabelCleanup& c) {
  int fixed = 0;
  for (int y = 0; y + 1 < im.height; ++y)
    for (int x = 0; x + 1 < im.width; ++x) {
      int* tl = &im.labels[static_cast<size_t>(y) * im.width + x];
      const int tr = tl[1], bl = tl[im.width], br = tl[im.width + 1];
      if (*tl == br && tr == bl && *tl != tr) tl[1] = *tl, ++fixed, ++c.pixels_changed;
    }
  c.diagonal_contacts += fixed;
  return fixed;
}

}  // namespace

LabelImage label_image_from_rgb(const RgbImage& rgb, const std::string& name) {
  LabelImage im;
  im.width = rgb.width, im.height = rgb.height;
  std::map<std::array<std::uint8_t, 3>, int> index;
  for (int y = 0; y < rgb.height; ++y)
    for (int x = 0; x < rgb.width; ++x) {
      const std::uint8_t* p = rgb.at(x, y);
      index.try_emplace({p[0], p[1], p[2]}, 0);
      if (index.size() > 256)
        throw InvalidInputError(name +
                                ": more than 256 colours: not a label image (one flat colour per label; JPEG "
                                "compression blurs them, use PNG)");
    }
  for (auto& [c, i] : index)
    i = static_cast<int>(im.colours.size()), im.colours.push_back(c), im.names.push_back(colour_name(c));
  im.labels.resize(static_cast<size_t>(rgb.width) * rgb.height);
  for (int y = 0; y < rgb.height; ++y)
    for (int x = 0; x < rgb.width; ++x) {
      const std::uint8_t* p = rgb.at(x, y);
      im.labels[static_cast<size_t>(y) * rgb.width + x] = index.at({p[0], p[1], p[2]});
    }
  return im;
}

LabelImage read_label_image(const std::string& path) {
  return label_image_from_rgb(read_image(path), path);
}

LabelImage label_image_from_ids(int width, int height, const std::vector<int>& ids, const std::string& name) {
  if (width <= 0 || height <= 0 || ids.size() != static_cast<size_t>(width) * height)
    throw InvalidInputError(name + ": " + std::to_string(ids.size()) + " label ids for a " +
                            std::to_string(width) + "×" + std::to_string(height) + " image");
  std::map<int, int> index;
  for (int id : ids) {
    index.try_emplace(id, 0);
    if (index.size() > 256) throw InvalidInputError(name + ": more than 256 distinct labels");
  }
  LabelImage im;
  im.width = width, im.height = height;
  for (auto& [id, i] : index) {
    i = static_cast<int>(im.colours.size());
    const LabelEntry e = make_label_entry(id, std::to_string(id));
    im.colours.push_back({e.r, e.g, e.b}), im.names.push_back(e.name);
  }
  im.labels.resize(ids.size());
  for (size_t p = 0; p < ids.size(); ++p) im.labels[p] = index.at(ids[p]);
  return im;
}

LabelCleanup clean_label_image(LabelImage& im, const std::string& name, int sectors) {
  if (sectors < 3) throw InvalidInputError(name + ": an enclosed label needs at least 3 sectors around it");
  LabelCleanup c;
  for (int round = 0; round < 100000; ++round) {
    if (merge_small_pieces(im, c)) continue;
    if (fix_diagonals(im, c)) continue;
    break;
  }
  // Islands: a label touching one other label and not the border.
  const int w = im.width, h = im.height;
  for (int l = 0; l < static_cast<int>(im.colours.size()); ++l) {
    std::set<int> around;
    bool border = false;
    int minx = w, maxx = -1;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        if (im.at(x, y) != l) continue;
        minx = std::min(minx, x), maxx = std::max(maxx, x);
        if (x == 0 || y == 0 || x == w - 1 || y == h - 1) border = true;
        const int nb[4][2] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
        for (const auto& n : nb)
          if (n[0] >= 0 && n[1] >= 0 && n[0] < w && n[1] < h && im.at(n[0], n[1]) != l)
            around.insert(im.at(n[0], n[1]));
      }
    if (maxx < 0 || border || around.size() != 1) continue;
    // The enclosing label in `sectors` angular sectors about the island's centre (its bounding box's), sector
    // k a new label "NAME|sector k of ISLAND" (k = 0: the first clockwise from the right, on screen): the
    // island then meets `sectors` labels and has as many junctions (a region needs three to be a polygon in
    // the map; more keep a round island from being squeezed into a triangle).
    const int e = *around.begin();
    int miny = h, maxy = -1;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (im.at(x, y) == l) miny = std::min(miny, y), maxy = std::max(maxy, y);
    const double cx = 0.5 * (minx + maxx) + 0.25,
                 cy = 0.5 * (miny + maxy) + 0.25;  // off the pixel grid's lines
    const int first = static_cast<int>(im.colours.size());
    const auto ce = im.colours[e];
    for (int k = 0; k < sectors; ++k) {
      im.colours.push_back({static_cast<std::uint8_t>((ce[0] + 37 * (k + 1)) % 256),
                            static_cast<std::uint8_t>((ce[1] + 91 * (k + 1)) % 256),
                            static_cast<std::uint8_t>((ce[2] + 53 * (k + 1)) % 256)});
      im.names.push_back(im.names[e] + "|sector " + std::to_string(k) + " of " + im.names[l]);
    }
    const double pi = 3.14159265358979323846;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (im.at(x, y) == e) {
          double t = std::atan2(y - cy, x - cx);
          if (t < 0) t += 2 * pi;
          const int k = std::min(sectors - 1, static_cast<int>(t / (2 * pi / sectors)));
          im.labels[static_cast<size_t>(y) * w + x] = first + k;
        }
    // A sector cut in two by a thin part of the island (a pencil under the fruit): its smaller pieces join a
    // neighbour, as any stray piece does.
    for (int round = 0; round < 100000; ++round) {
      if (merge_small_pieces(im, c)) continue;
      if (fix_diagonals(im, c)) continue;
      break;
    }
    ++c.islands_split;
  }
  // Labels left without pixels (an island's enclosing label, now its sectors) are dropped; the rest
  // renumbered in order.
  std::vector<int> used(im.colours.size(), 0), renumber(im.colours.size(), -1);
  for (int l : im.labels) used[l] = 1;
  std::vector<std::array<std::uint8_t, 3>> colours;
  std::vector<std::string> names;
  for (size_t l = 0; l < used.size(); ++l)
    if (used[l])
      renumber[l] = static_cast<int>(colours.size()), colours.push_back(im.colours[l]),
      names.push_back(im.names[l]);
  for (int& l : im.labels) l = renumber[l];
  im.colours = std::move(colours), im.names = std::move(names);
  return c;
}

}  // namespace gcmap::morph
