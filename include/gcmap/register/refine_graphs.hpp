#pragma once
// Graph refinement (METHOD §5, dissertation §4.4.1): edges whose region pair one graph has more often than the
// other are contracted by relabelling a thin strip of faces along them until the two graphs are consistent (Case 1),
// then two-edged regions are split the same way in both (Case 2).
#include <string>
#include <vector>

#include "gcmap/prepare/labeled_surface.hpp"
#include "gcmap/register/compare_graphs.hpp"

namespace gcmap {

struct RefineOptions {
  int max_rounds = 200;  ///< rounds of contractions
  /// Case 2: give each two-edged region a third node by the same split in both surfaces (otherwise such regions
  /// are released by the constraint graph, see constraint_graph.hpp).
  bool split_two_edged = true;
  /// A contraction that would make more regions than this meet at one node is refused: the convex map would squeeze
  /// them into slivers around one point.
  int max_node_regions = 8;
};

struct RefineReport {
  int rounds = 0;
  int contracted_a = 0, contracted_b = 0;  ///< edges contracted in each surface
  double relabeled_area_a = 0, relabeled_area_b = 0;  ///< fraction of each surface's area relabelled
  int split_regions = 0;                   ///< two-edged regions split (Case 2)
  std::vector<std::string> two_edged_left; ///< two-edged regions no split could be found for (released when mapped)
  std::vector<std::string> actions;        ///< one line per contraction
  bool consistent = false;
  std::vector<std::string> unmatched;      ///< when not consistent: the edges left unmatched ("A: X|Y")
  /// Faces whose label was changed: where the "virtual" curves run (for relaxation and reporting).
  std::vector<char> virtual_faces_a, virtual_faces_b;
};

/// Refines two prepared surfaces in place (labels by name). Case 1 contracts unmatched edges: an interior flip to one
/// node at the edge's middle where all its regions meet; onto the end node when that end is on the boundary or has
/// more regions; a region's stretch of disk boundary to its middle (or whole to the region at its other end when one
/// end is busy); then, when the region pairs agree but nodes differ, edges whose merged end nodes give a node only the
/// other graph has. Case 2 splits two-edged regions alike in both. Not handled (reported as "cannot contract"): an
/// interior edge from boundary to boundary, an edge at a node where a region meets twice. Region sets that differ
/// are reported at once (unmatched lists them). The mesh is refined locally (edges at the chain halved, so the strip
/// is half a triangle wide and reaches no other region); every step is verified — regions stay one clean piece, none
/// disappears, the region adjacencies change exactly as intended, no node exceeds max_node_regions — and undone
/// otherwise. On return the report says whether the graphs are consistent; the surfaces stay prepared (clean
/// regions, chords split).
RefineReport refine_pair(LabeledSurface& a, LabeledSurface& b, const RefineOptions& options = {});

struct SetRefineReport {
  int passes = 0;
  bool consistent = false;  ///< every surface consistent with the first (so with each other)
  std::vector<int> contracted;  ///< per surface: its edges contracted over all passes
  std::vector<double> relabeled_area;  ///< per surface: fraction of its area relabelled
  std::vector<std::vector<char>> virtual_faces;  ///< per surface (#F): faces relabelled over all passes
  int split_regions = 0;  ///< two-edged regions split alike in every surface (Case 2, after the passes)
  std::vector<std::string> two_edged_left;  ///< two-edged regions no common split was found for
  std::vector<std::string> actions;  ///< "surface i: ..." lines
};

/// Many-surface mode (Experiment II): refines a whole set to one common graph, so any two can be registered through
/// it. Each surface is refined against the first (the reference); a contraction in the reference may undo the
/// consistency of a surface refined earlier, so passes repeat until one changes nothing (at most `max_passes`).
/// Contractions only ever remove adjacencies, so the passes converge. Precondition: at least one surface.
SetRefineReport refine_set(std::vector<LabeledSurface>& surfaces, const RefineOptions& options = {}, int max_passes = 8);

/// Vertices (#V flags) of the faces flagged in `virtual_faces` (#F, e.g. RefineReport::virtual_faces_a): where the
/// virtual curves run, i.e. what relaxation (RegistrationOptions::virtual_vertices) may move.
std::vector<char> virtual_vertices(const Mesh& mesh, const std::vector<char>& virtual_faces);

}  // namespace gcmap
