#pragma once
// Cutting a closed cortical surface to a disk by removing its medial wall (METHOD §1.3, dissertation §3.5).
#include <memory>
#include <set>
#include <vector>

#include "gcmap/mesh/finding.hpp"
#include "gcmap/mesh/labeled_surface.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/mesh/validate.hpp"

namespace gcmap {

/// Removes the largest edge-connected patch of faces whose label is in `cut_labels`, keeps the largest
/// remaining component and splits pinched boundary vertices. A surface that already has a boundary is left as
/// it is. Guarantee: afterwards the surface is a topological disk (one component, χ = 1, one boundary loop).
/// Throws TopologyError if the surface is closed and has no cut-labelled face, or the result is not a disk.
/// `topo`: on entry the topology of s.mesh (or null), on return the topology of the result.
std::vector<Finding> cut_to_disk(LabeledSurface& s, const std::set<int>& cut_labels,
                                 std::shared_ptr<const Topology>& topo);

}  // namespace gcmap
