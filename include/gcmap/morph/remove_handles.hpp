#pragma once
// Topological noise in scans (issue 22 §3): small handles and tunnels cut open along their shortest
// non-contractible cycles (CGAL Surface_mesh_topology, edge-length weighted), one at a time until the surface
// with its holes closed has genus 0. Each cut leaves two boundary loops, which prepare_scan fills like the
// scan's holes (the hook ScanOptions::cut_handles); the faces are kept, only the cycle's vertices are
// duplicated.
#include "gcmap/mesh/mesh.hpp"
#include "gcmap/prepare/prepare_scan.hpp"

namespace gcmap::morph {

struct HandleOptions {
  /// At most this many handles are cut (`gcmap morph --max-handles`); 0: none (a scan with a handle is
  /// refused).
  int max_handles = 16;
  /// A cut cycle may be at most this fraction of the surface's bounding-box diagonal long
  /// (`gcmap morph --max-handle-cycle`): topological noise is small, a longer cycle is a real feature.
  double max_cycle_fraction = 0.15;
  /// Base points tried per handle (farthest-point samples): the cycle through each, its back-and-forth tail
  /// removed, is a candidate; the shortest simple, non-separating one is cut.
  int base_points = 24;
  /// Throws InvalidInputError naming the option when a value is out of range.
  void validate() const;
};

/// Cuts every handle of `mesh` (a manifold surface, one component, with or without boundary) open. Throws
/// TopologyError naming the count of handles and the option when more than max_handles are needed or a cycle
/// is longer than max_cycle_fraction of the bounding-box diagonal, or when no cuttable cycle is found.
HandleCut cut_handles(const Mesh& mesh, const HandleOptions& options = {});

/// Scan options whose cut_handles hook is cut_handles(·, options).
ScanOptions scan_options_with_handle_repair(const HandleOptions& options = {}, const ScanOptions& base = {});

}  // namespace gcmap::morph
