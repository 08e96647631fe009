#pragma once
// Mesh validation and repair (METHOD §1.1): every finding is either repaired and reported, or an error.
#include <memory>
#include <string>
#include <vector>

#include "gcmap/mesh/finding.hpp"
#include "gcmap/mesh/mesh.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap {

struct ValidateOptions {
  bool keep_largest_component = true;      ///< otherwise several components are an error
  bool split_nonmanifold_vertices = true;  ///< otherwise a bow-tie vertex is an error
};

struct ValidationReport {
  std::vector<Finding> findings;
  /// For each vertex of the repaired mesh, the index of the input vertex it came from.
  std::vector<int> vertex_map;
  /// For each face of the repaired mesh, the index of the input face it came from.
  std::vector<int> face_map;
  int input_vertices = 0, input_faces = 0;
  /// Connectivity of the repaired mesh (built anyway by the checks; reuse it instead of building it again).
  std::shared_ptr<const Topology> topology;
};

/// Checks and repairs `mesh` in place so that a `Topology` can be built from it.
///
/// Errors (InvalidInputError / TopologyError naming the element): no faces, an index out of range, a NaN or
/// infinite coordinate, an edge shared by more than two faces, a non-orientable component. Repairs
/// (reported): faces with a repeated vertex, duplicate faces, inconsistent orientation, components other than
/// the largest, unreferenced vertices (compacted), bow-tie vertices (split into one copy per fan). Zero-area
/// faces are reported, not removed. Guarantee: afterwards `Topology(mesh)` does not throw and has exactly one
/// component.
ValidationReport validate_and_repair(Mesh& mesh, const ValidateOptions& options = {});

/// Checks that no coordinate is NaN/Inf and all indices are in range; throws InvalidInputError naming the
/// element.
void check_mesh_values(const Mesh& mesh);
/// The same over plain V (#V×3) and F (#F×3).
void check_mesh_values(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

}  // namespace gcmap
