#pragma once
// Feature graphs on surfaces that are topological disks (faces; dissertation §6.4, §6.5.2, METHOD §8): nodes
// are landmark vertices plus nodes on the outer boundary, edges are straight segments of each surface's disk
// map lifted back onto the surface and inserted as vertex chains, regions become face labels. Built alike on
// two surfaces, so the two labelled surfaces have isomorphic, 3-connected graphs and register without
// refinement.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "gcmap/graph/atlas_graph.hpp"
#include "gcmap/mesh/labeled_surface.hpp"
#include "gcmap/morph/three_connected.hpp"
#include "gcmap/register/compare_graphs.hpp"

namespace gcmap::morph {

/// Where the boundary nodes go. Boundary node 0 lies where the ray from the centre of the landmark nodes
/// through landmark `reference` leaves the surface's disk map. Rays (default): node k where the ray at angle
/// 2πk/boundary_nodes from the reference direction leaves the disk map. ArcLength: node k at the fraction
/// k/boundary_nodes of the rim's 3D length from node 0, counter-clockwise. docs/morph.md measures both.
enum class BoundaryPlacement { ArcLength, Rays };

/// Whether the graph is drawn in a common domain (see SurfaceGraphDesign::common_domain) and how the disk
/// maps are pulled onto it: Elastic measures the warp's distortion against the disk map it starts from;
/// Plastic against the map each stage ended with, so it reaches farther (and folds more readily where it
/// cannot). Neither always works where the other does (docs/morph.md), so the automatic design tries both.
/// Both pull onto the landmarks' mean 3D shape seen from the front; PlasticMean pulls plastically onto the
/// mean of the two disk-map drawings instead, so each map moves only half their difference: where a crowded
/// disk map cannot reach the 3D shape's layout (james.obj with 17 landmarks), it may reach that one. The
/// automatic design tries it last.
enum class CommonDomain { Off, Elastic, Plastic, PlasticMean };
/// "off", "elastic", "plastic", "plastic_mean".
const char* common_domain_name(CommonDomain c);

/// Which graph to build. Node ids: a landmark index (0..landmarks−1) or landmarks + k for boundary node k.
struct SurfaceGraphDesign {
  std::string name = "automatic";
  int landmarks = 0;
  std::vector<int> nodes;  ///< landmark indices used as nodes (ascending); the others are ignored
  int boundary_nodes = 8;
  BoundaryPlacement boundary_placement = BoundaryPlacement::Rays;
  int reference = 0;  ///< a landmark in `nodes`
  std::vector<std::array<int, 2>>
      edges;  ///< required edges (node ids); boundary-to-boundary edges not allowed
  /// Completed by a constrained Delaunay triangulation of all nodes (in the mean of the two surfaces' disk
  /// maps), dropping completion edges that cross in either surface. False: `edges` are the whole graph.
  bool complete = true;
  /// Before the boundary nodes and edges are placed, both disk maps are moved one-to-one (circles held) so
  /// that every landmark node lies at the mean of its two positions: one drawing then serves both surfaces,
  /// where their own disk maps order some landmarks differently. False: each surface's own disk map.
  CommonDomain common_domain = CommonDomain::Off;
  /// A landmark the completion leaves with fewer than 3 edges (its edges cross in one drawing) is taken out
  /// of the graph instead of refusing it, fewest edges first, the completion redone each time, while 3
  /// landmarks stay pinned (SurfaceGraphPair::unpinned_landmarks lists them): the registration then carries
  /// it like any vertex. False: such a landmark refuses the graph. Landmarks on required edges stay.
  bool unpin_short_landmarks = false;
  std::vector<std::string> groups;  ///< per landmark a group name, for region names (may be empty)
  /// Per landmark how the user knows it in messages (e.g. "point 30 of james.ljson"); empty: "landmark i".
  std::vector<std::string> landmark_labels;
};

/// Automatic graph for any landmark set: all landmarks, `boundary_nodes` boundary nodes, Delaunay completion.
SurfaceGraphDesign automatic_design(int landmarks, int boundary_nodes = 8);
/// The built-in iBUG-68 design after the facial muscle groups: the contours of eyes, brows, nose, lips and
/// the jaw line, the connections between them (brows–eyes–nose bridge, nose–mouth corners, lips, chin),
/// spokes from the jaw and brows to 12 boundary nodes, completed by Delaunay; regions named after the group
/// of most of their landmarks (jaw, right_brow, left_brow, nose, right_eye, left_eye, mouth; outer where a
/// boundary node is on them).
SurfaceGraphDesign ibug68_design();
/// A graph file: JSON {"nodes": [landmark indices] (default all), "boundary_nodes": K (default 8),
/// "reference": i, "edges": [[a, b], [a, "b3"], ...] (landmark indices, "bK" for boundary node K),
/// "complete": false (default: the edges are the graph), "groups": {"name": [landmark indices]},
/// "boundary_placement": "rays" | "arc_length", "common_domain": "off" (default) | "elastic" | "plastic"}.
/// Throws IoError naming the file and element.
SurfaceGraphDesign read_graph_design(const std::string& path, int landmarks);

/// One surface with the graph inserted.
struct EmbeddedGraph {
  LabeledSurface surface;    ///< region labels and names; fill faces keep face_origin −1
  Eigen::MatrixX2d disk_uv;  ///< its unconstrained disk map, rotated so `reference` points up: one row per
                             ///< vertex before the graph-conformal chord splits (appended vertices have none)
  std::vector<int> node_vertex;          ///< per node id its vertex (−1 for landmarks not in the design)
  std::vector<std::vector<int>> chains;  ///< per graph edge (SurfaceGraphPair::edges) its vertex chain
  int crossing_vertices = 0;             ///< vertices inserted where edges cross mesh edges
  int disk_map_spread_vertices =
      0;  ///< vertices the injective spread moved where the disk map crowded (0: none)
  double common_domain_distance =
      -1;  ///< design.common_domain: farthest landmark from its mean position (disk
           ///< units, radius 1) after the pull; −1: not drawn in a common domain
  /// How the common-domain warp was solved: "grid 40" / "grid 80" (an auxiliary triangulation, carried to the
  /// vertices), "whole mesh" (on the disk map itself); empty: not drawn in a common domain.
  std::string common_domain_warp;
  ConnectivityStats stats;  ///< of the atlas graph of the labels (Table 3.1 form)
};

struct SurfaceGraphPair {
  EmbeddedGraph a, b;
  std::vector<std::array<int, 2>> edges;  ///< final graph edges (node ids), boundary arcs included
  std::vector<std::string> region_names;  ///< per label id
  int dropped_edges = 0;                  ///< completion edges removed because they crossed in one surface
  std::vector<int> unpinned_landmarks;    ///< design.unpin_short_landmarks: landmarks left out, in order
  GraphComparison comparison;             ///< of a and b (consistent by construction; checked)
  bool three_connected = false;           ///< the graph plus an outside node (is_three_connected_plane)
};

/// Builds the graph of `design` on both surfaces. `a`, `b`: prepared disks (prepare_scan) with the landmarks
/// inserted as vertices (`vertex_a`, `vertex_b`: per landmark its vertex; both the design's `landmarks`
/// long). Throws InvalidInputError with one line naming the landmarks or edge: different landmark counts,
/// fewer than 3 nodes, a node on the boundary, two nodes coinciding in a disk map, required edges that cross
/// (or pass through a node) in one surface, a node left with fewer than 3 edges, regions that differ between
/// the surfaces; TopologyError when an inserted chain is broken (a bug, named by its edge). `name_a`,
/// `name_b` name the surfaces in messages (their files).
SurfaceGraphPair build_surface_graphs(LabeledSurface a, const std::vector<int>& vertex_a, LabeledSurface b,
                                      const std::vector<int>& vertex_b, const SurfaceGraphDesign& design,
                                      const std::string& name_a = "source",
                                      const std::string& name_b = "target");

/// Name of node id `id` for messages: "landmark 12" (followed by its label when the design has one, e.g.
/// "landmark 18 (point 30 of james.ljson)") or "boundary node 3".
std::string node_name(const SurfaceGraphDesign& d, int id);

}  // namespace gcmap::morph
