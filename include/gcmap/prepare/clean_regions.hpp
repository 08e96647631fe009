#pragma once
// Making every label one clean region (METHOD §1.4).
#include <set>
#include <vector>

#include "gcmap/mesh/finding.hpp"
#include "gcmap/mesh/labeled_surface.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap {

struct CleanOptions {
  /// Regions with fewer faces are merged into their neighbour (1 keeps every region).
  int min_region_faces = 1;
  int max_iterations = 100;
};

/// Relabels faces until every label is one edge-connected set of faces and occupies one contiguous fan around
/// each vertex. Smaller pieces go to the neighbouring label with the longest shared boundary; faces with a
/// label in `cut_labels` (medial-wall islands) are all relabelled. Precondition: s.mesh is a manifold
/// (Topology builds). Throws TopologyError naming the labels if it does not converge. `topo` is the topology
/// of s.mesh (relabelling never changes it).
std::vector<Finding> clean_regions(LabeledSurface& s, const Topology& topo, const std::set<int>& cut_labels,
                                   const CleanOptions& options = {});

/// Labels that occupy more than one edge-connected piece (empty when clean).
std::vector<int> fragmented_labels(const Mesh& mesh, const Eigen::VectorXi& face_labels);
/// The same on the mesh's topology `topo`, when the caller has it.
std::vector<int> fragmented_labels(const Mesh& mesh, const Topology& topo,
                                   const Eigen::VectorXi& face_labels);

}  // namespace gcmap
