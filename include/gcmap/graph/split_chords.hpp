#pragma once
// Graph-conformal refinement (METHOD §1.5): no interior mesh edge may join two vertices of the same graph
// chain.
#include <vector>

#include "gcmap/mesh/labeled_surface.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap {

/// Splits every interior, non-graph edge whose two ends lie on a common graph chain (including the chain's
/// end nodes) at its midpoint, so no triangle can collapse when the chains are straightened. Inserted
/// vertices are interior to one region and record their two origin vertices. Returns the number of edges
/// split. Precondition: labels clean (see clean_regions).
int split_graph_chords(LabeledSurface& s);

/// The same with the graph given by `graph_labels` (#F, e.g. merged constraint regions), which is updated
/// alongside. `topo`, when given, is the topology of s.mesh as it is now (saves rebuilding it when nothing
/// needs splitting).
int split_graph_chords(LabeledSurface& s, Eigen::VectorXi& graph_labels, const Topology* topo = nullptr);

}  // namespace gcmap
