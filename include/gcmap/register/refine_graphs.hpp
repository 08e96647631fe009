#pragma once
// Graph refinement (METHOD §5, dissertation §4.4.1): edges whose region pair one graph has more often than
// the other are contracted by relabelling a thin strip of faces along them until the two graphs are
// consistent (Case 1), then two-edged regions are split the same way in both (Case 2).
#include <functional>
#include <string>
#include <vector>

#include "gcmap/mesh/labeled_surface.hpp"
#include "gcmap/register/compare_graphs.hpp"

namespace gcmap {

/// Where a refinement is: `attempts` of at most `max_attempts` contraction attempts, the unmatched edges
/// left.
struct RefineProgress {
  const char* phase = "contract";  ///< "contract" or "merge"
  int round = 0, attempts = 0, max_attempts = 0, unmatched_edges = 0, merged_groups = 0;
  double seconds = 0;
};

/// Regions mapped as one constraint region on both surfaces by the merge fallback. `name` is the label the
/// merged region carries in both refined surfaces (members joined by '+'); `members` are the original region
/// names, which scoring keeps apart; `why` the conflicts that forced it.
struct MergedRegion {
  std::string name;
  std::vector<std::string> members;
  std::vector<std::string> why;
};

struct RefineOptions {
  int max_rounds = 200;  ///< rounds of contractions
  /// Case 2: give each two-edged region a third node by the same split in both surfaces (otherwise such
  /// regions are released by the constraint graph, see constraint_graph.hpp).
  bool split_two_edged = true;
  /// A contraction that would make more regions than this meet at one node is refused: the convex map would
  /// squeeze them into slivers around one point.
  int max_node_regions = 8;
  /// Bounded work (issue 17): at most this many contraction attempts (each verified and undone on failure)...
  int max_attempts = 400;
  /// ... and no more local contractions once either surface has grown (edge halving) beyond this factor of
  /// faces.
  double max_mesh_growth = 2.0;
  /// Wall-clock bound on the whole refinement, seconds; when it is reached the fallback is skipped and the
  /// report says so (consistent stays false).
  double time_limit = 60.0;
  /// Fallback when the local contractions leave the graphs inconsistent (issue 16): the regions of each
  /// remaining conflict are merged into one constraint region on both surfaces, smallest groups first, until
  /// consistent.
  bool merge_fallback = true;
  int max_merge_rounds = 60;
  /// Merge only the conflict giving up fewest regions per round, then retry the local contractions (false:
  /// every conflict of a round at once, fewer rounds).
  bool merge_one_at_a_time = true;
  /// Called after every round of contractions and every merge round (e.g. for a progress line).
  std::function<void(const RefineProgress&)> progress;
};

struct RefineReport {
  int rounds = 0;
  int contracted_a = 0, contracted_b = 0;             ///< edges contracted in each surface
  double relabeled_area_a = 0, relabeled_area_b = 0;  ///< fraction of each surface's area relabelled
  int split_regions = 0;                              ///< two-edged regions split (Case 2)
  std::vector<std::string>
      two_edged_left;                ///< two-edged regions no split could be found for (released when mapped)
  std::vector<std::string> actions;  ///< one line per contraction
  bool consistent = false;
  std::vector<std::string> unmatched;  ///< when not consistent: the edges left unmatched ("A: X|Y")
  int attempts = 0;                    ///< contraction attempts made (successful or undone)
  /// Why the local contractions stopped early: "" (they ran out of candidates), "attempts", "growth" or
  /// "time".
  std::string limit;
  std::vector<MergedRegion> merged;  ///< what the fallback relaxed (empty: none needed or disabled)
  int merge_rounds = 0;
  double seconds = 0;
  /// Faces whose label was changed: where the "virtual" curves run (for relaxation and reporting).
  std::vector<char> virtual_faces_a, virtual_faces_b;
};

/// Refines two prepared surfaces in place (labels by name). Case 1 contracts unmatched edges: an interior
/// flip to one node at the edge's middle where all its regions meet; onto the end node when that end is on
/// the boundary or has more regions; a region's stretch of disk boundary to its middle (or whole to the
/// region at its other end when one end is busy); then, when the region pairs agree but nodes differ, edges
/// whose merged end nodes give a node only the other graph has. Case 2 splits two-edged regions alike in
/// both. Not handled (reported as "cannot contract"): an interior edge from boundary to boundary, an edge at
/// a node where a region meets twice. Region sets that differ go to the merge fallback first (without it they
/// are reported at once: unmatched lists them). The mesh is refined locally (edges at the chain halved, so
/// the strip is half a triangle wide and reaches no other region); every step is verified — regions stay one
/// clean piece, none disappears, the region adjacencies change exactly as intended, no node exceeds
/// max_node_regions — and undone otherwise. Work is bounded by options.max_attempts, max_mesh_growth and
/// time_limit (only the surfaces and the current step's copy are held). If the graphs are still inconsistent
/// (or region sets differ) and merge_fallback is on, the regions of each remaining conflict (an unmatched
/// edge's two regions, widened to the regions at its nodes when they must be, so the group is one connected
/// piece on both surfaces; a region present on one surface only with its neighbour of longest shared
/// boundary) are relabelled as one merged region on both surfaces, round by round, until consistent. On
/// return the report says whether the graphs are consistent; the surfaces stay prepared (clean regions,
/// chords split). Throws InvalidInputError when the two label tables share no region name.
RefineReport refine_pair(LabeledSurface& a, LabeledSurface& b, const RefineOptions& options = {});

struct SetRefineReport {
  int passes = 0;
  bool consistent = false;             ///< every surface consistent with the first (so with each other)
  std::vector<int> contracted;         ///< per surface: its edges contracted over all passes
  std::vector<double> relabeled_area;  ///< per surface: fraction of its area relabelled
  std::vector<std::vector<char>> virtual_faces;  ///< per surface (#F): faces relabelled over all passes
  int split_regions = 0;  ///< two-edged regions split alike in every surface (Case 2, after the passes)
  std::vector<std::string> two_edged_left;  ///< two-edged regions no common split was found for
  std::vector<std::string> actions;         ///< "surface i: ..." lines
  std::vector<MergedRegion>
      merged;  ///< what the merge fallback relaxed on every surface (empty: none needed or disabled)
  int merge_rounds = 0;
};

/// Many-surface mode (Experiment II): refines a whole set to one common graph, so any two can be registered
/// through it. Each surface is refined against the first (the reference); a contraction in the reference may
/// undo the consistency of a surface refined earlier, so passes repeat until one changes nothing (at most
/// `max_passes`). Contractions only ever remove adjacencies, so the passes converge. When they leave a
/// surface inconsistent and options.merge_fallback is on, the conflict (with the reference) giving up fewest
/// regions is merged into one constraint region on every surface, then the passes run again, round by round
/// (at most max_merge_rounds). `passes` counts every local pass. Precondition: at least one surface.
SetRefineReport refine_set(std::vector<LabeledSurface>& surfaces, const RefineOptions& options = {},
                           int max_passes = 8);

/// Vertices (#V flags) of the faces flagged in `virtual_faces` (#F, e.g. RefineReport::virtual_faces_a):
/// where the virtual curves run, i.e. what relaxation (RegistrationOptions::virtual_vertices) may move.
std::vector<char> virtual_vertices(const Mesh& mesh, const std::vector<char>& virtual_faces);

}  // namespace gcmap
