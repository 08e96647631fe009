#pragma once
// Feature graphs of label images (issue 12): two segmentations with the same label set give the graph the
// brains' atlas graphs are made of — nodes where three or more labels meet (the outside of the image counts
// as one, so label changes on the border are nodes) and the four corners; edges along the label boundaries —
// on a constrained mesh of each image (triangulate_image), matched node for node between the two images.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "gcmap/mesh/labels.hpp"
#include "gcmap/morph/feature_graph.hpp"
#include "gcmap/morph/triangulate_image.hpp"
#include "gcmap/render/rgb_image.hpp"

namespace gcmap::morph {

/// A label image: one label per pixel (row-major, 0..#labels−1), each label a colour of the file.
struct LabelImage {
  int width = 0, height = 0;
  std::vector<int> labels;
  std::vector<std::array<std::uint8_t, 3>>
      colours;                     ///< per label (sorted by (r, g, b) when read from colours)
  std::vector<std::string> names;  ///< per label: "#rrggbb", or a derived label's name
  int at(int x, int y) const { return labels[static_cast<size_t>(y) * width + x]; }
};

/// Reads a label image: every distinct RGB colour of the file is a label (at most 256). Throws IoError
/// (unreadable) and InvalidInputError (more than 256 colours: not a label image), naming the file.
LabelImage read_label_image(const std::string& path);
/// The same from pixels in memory (`name` in messages): what read_label_image makes of the file's colours.
LabelImage label_image_from_rgb(const RgbImage& rgb, const std::string& name);
/// A label image from one integer id per pixel (row-major, width × height; at most 256 distinct ids): labels
/// numbered in increasing id order, named by the id in decimal, coloured as make_label_entry does. Throws
/// InvalidInputError naming `name` for a size mismatch or too many ids.
LabelImage label_image_from_ids(int width, int height, const std::vector<int>& ids, const std::string& name);

struct LabelCleanup {
  int pieces_merged =
      0;  ///< 4-connected pieces of a label other than its largest, given to a neighbour label
  int pixels_changed = 0;
  int diagonal_contacts = 0;  ///< 2×2 blocks where one label touches itself only diagonally, resolved
  int islands_split = 0;  ///< labels enclosed by one other label, whose surrounding label was split in two
};

/// Makes the label image fit for a plane graph, the same rule for any image: every label one 4-connected
/// piece (each smaller piece takes the label its border touches most, smallest pieces first), no 2×2 block
/// where two labels touch only diagonally (the block's top-right pixel takes its top-left neighbour's label),
/// and no label enclosed by one other label: the enclosing label is cut into `sectors` angular sectors about
/// the island's centre, new labels named "NAME|sector K of ISLAND", so that a fruit on a background is a
/// region with `sectors` junctions, not a hole (the map needs every region to have at least three nodes where
/// three regions meet: nodes between two regions lie on the line between those). Throws InvalidInputError
/// naming `name` when a sector is not one piece.
LabelCleanup clean_label_image(LabelImage& image, const std::string& name, int sectors = 6);

struct LabelGraphOptions {
  int edge_points = 3;  ///< extra nodes on each graph edge, at equal arc-length fractions (both images alike)
  int island_sectors = 6;  ///< sectors of the label around an enclosed label (clean_label_image)
  double tolerance =
      1.5;  ///< Douglas–Peucker tolerance (pixels) for the boundary polylines; halved on a crossing
};

struct LabelGraphPair {
  ImageMesh a, b;    ///< face_regions = label, regions matched, nodes matched through point_vertex
  LabelTable table;  ///< label k: its name and colour
  FeatureGraph nodes_a, nodes_b;  ///< the nodes alone (matched order), for the piecewise-affine baseline
  int junctions = 0, edges = 0, nodes = 0;
  double tolerance = 0;  ///< the simplification tolerance used
  LabelCleanup cleanup_a, cleanup_b;
};

/// The graphs of two label images and their meshes. Throws InvalidInputError naming the files for images of
/// different sizes, different label sets (before and after cleaning), junctions that cannot be told apart
/// (the same labels in the same order twice) and graphs that differ (a junction or edge of one missing in the
/// other).
LabelGraphPair label_graph_pair(LabelImage a, LabelImage b, const std::string& name_a,
                                const std::string& name_b, const ImageMeshOptions& mesh = {},
                                const LabelGraphOptions& options = {});

}  // namespace gcmap::morph
