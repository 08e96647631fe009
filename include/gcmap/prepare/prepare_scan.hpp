#pragma once
// Preparation of a surface scan (a face, a nose) into a topological disk for graph-constrained mapping
// (METHOD §1, §8): validate and repair (largest component kept, bow-tie vertices split), keep the outer
// boundary loop as the disk's boundary and fill every inner loop (eyes, mouth, nostrils) with a patch marked
// as filled.
//
// The choice for several boundary loops: *fill*, not cut. Cutting a slit from each hole to the outer boundary
// would make the boundary run through the middle of the face (and a disk map would tear it apart there),
// while a fill patch keeps the face's interior connected as it is, adds no landmark-free boundary, and is
// dropped again from every output. The outer loop is the longest one (3D length): a scan's rim is longer than
// any hole in it.
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "gcmap/mesh/finding.hpp"
#include "gcmap/mesh/labeled_surface.hpp"
#include "gcmap/mesh/mesh.hpp"
#include "gcmap/mesh/validate.hpp"

namespace gcmap {

/// Handles cut open by a ScanOptions::cut_handles hook: the same faces, with the vertices along each cut
/// cycle duplicated for the faces on one side (each cut leaves two new boundary loops, which prepare_scan
/// then fills as it fills the scan's holes). No face is removed.
struct HandleCut {
  Mesh mesh;                          ///< the input's faces (same order), cut vertices duplicated
  std::vector<int> vertex_of;         ///< per vertex of mesh: its vertex in the hook's input
  std::vector<double> cycle_lengths;  ///< per handle cut: the cut cycle's 3D length
  std::vector<int> cycle_edges;       ///< per handle cut: the cut cycle's edge count
  double seconds = 0;
};

struct ScanOptions {
  /// Rings of a fill patch: about one per `edges_per_ring` loop edges, between 1 and max_rings (a fan alone
  /// would leave a single interior vertex, through which no two graph edges could pass).
  int edges_per_ring = 6;
  int max_rings = 6;
  /// Topological noise (handles: genus > 0 once the holes are closed): when set, called on the repaired scan
  /// if it has handles; it returns the scan with every handle cut open (or throws naming its limit). The core
  /// library has none (the morph library's gcmap::morph::cut_handles computes shortest non-contractible
  /// cycles with CGAL).
  std::function<HandleCut(const Mesh&)> cut_handles;
};

struct PreparedScan {
  /// The disk. face_labels: all 0 (one region "surface"); face_origin −1 marks a face of a fill patch (no
  /// input face); the prolongation rows of fill vertices are exact affine combinations of their loop's input
  /// vertices.
  LabeledSurface surface;
  ValidationReport validation;
  std::vector<Finding> findings;  ///< outer boundary, filled holes (after the validation findings)
  std::vector<char> fill_vertex;  ///< #V: vertex added by a fill patch
  int filled_loops = 0, fill_faces = 0, fill_vertices = 0;
  int outer_loop_edges = 0;
  /// Handles cut by ScanOptions::cut_handles (0 without the hook), the vertices the cuts duplicated, the
  /// faces the fills of the cut loops added (part of fill_faces) and the faces the cuts removed (none: a cut
  /// only splits).
  int handles_cut = 0, handle_cut_vertices = 0, handle_fill_faces = 0, handle_faces_removed = 0;
  std::vector<double> handle_cycle_lengths;
  nlohmann::json to_json() const;
};

/// Prepares `input`. Guarantees on return: surface.mesh is a manifold disk (one component, χ = 1, one
/// boundary loop: the input's longest loop after repair). Throws InvalidInputError as validate_and_repair,
/// TopologyError for a closed surface (no boundary to keep) or one that is no disk after filling (handles:
/// genus > 0, without a cut_handles hook or beyond its limits), naming the counts.
PreparedScan prepare_scan(const Mesh& input, const ScanOptions& options = {});

/// Faces of `s` that are not fill faces (face_origin ≥ 0), and the mesh made of them with the vertices they
/// use
/// (`vertex_of`: per kept vertex its index in s.mesh). For outputs that drop the fill again.
struct UnfilledMesh {
  Mesh mesh;
  std::vector<int> vertex_of, face_of;
};
UnfilledMesh drop_filled(const LabeledSurface& s);

}  // namespace gcmap
