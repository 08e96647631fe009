#pragma once
// Preparation of a surface scan (a face, a nose) into a topological disk for graph-constrained mapping (METHOD §1,
// §8): validate and repair (largest component kept, bow-tie vertices split), keep the outer boundary loop as the
// disk's boundary and fill every inner loop (eyes, mouth, nostrils) with a patch marked as filled.
//
// The choice for several boundary loops: *fill*, not cut. Cutting a slit from each hole to the outer boundary would
// make the boundary run through the middle of the face (and a disk map would tear it apart there), while a fill patch
// keeps the face's interior connected as it is, adds no landmark-free boundary, and is dropped again from every
// output. The outer loop is the longest one (3D length): a scan's rim is longer than any hole in it.
#include <nlohmann/json.hpp>
#include <vector>

#include "gcmap/mesh/finding.hpp"
#include "gcmap/mesh/labeled_surface.hpp"
#include "gcmap/mesh/mesh.hpp"
#include "gcmap/mesh/validate.hpp"

namespace gcmap {

struct ScanOptions {
  /// Rings of a fill patch: about one per `edges_per_ring` loop edges, between 1 and max_rings (a fan alone would
  /// leave a single interior vertex, through which no two graph edges could pass).
  int edges_per_ring = 6;
  int max_rings = 6;
};

struct PreparedScan {
  /// The disk. face_labels: all 0 (one region "surface"); face_origin −1 marks a face of a fill patch (no input face);
  /// the prolongation rows of fill vertices are exact affine combinations of their loop's input vertices.
  LabeledSurface surface;
  ValidationReport validation;
  std::vector<Finding> findings;    ///< outer boundary, filled holes (after the validation findings)
  std::vector<char> fill_vertex;    ///< #V: vertex added by a fill patch
  int filled_loops = 0, fill_faces = 0, fill_vertices = 0;
  int outer_loop_edges = 0;
  nlohmann::json to_json() const;
};

/// Prepares `input`. Guarantees on return: surface.mesh is a manifold disk (one component, χ = 1, one boundary loop:
/// the input's longest loop after repair). Throws InvalidInputError as validate_and_repair, TopologyError for a closed
/// surface (no boundary to keep) or one that is no disk after filling (handles: genus > 0), naming the counts.
PreparedScan prepare_scan(const Mesh& input, const ScanOptions& options = {});

/// Faces of `s` that are not fill faces (face_origin ≥ 0), and the mesh made of them with the vertices they use
/// (`vertex_of`: per kept vertex its index in s.mesh). For outputs that drop the fill again.
struct UnfilledMesh {
  Mesh mesh;
  std::vector<int> vertex_of, face_of;
};
UnfilledMesh drop_filled(const LabeledSurface& s);

}  // namespace gcmap
