#pragma once
// The whole preparation of a labelled surface (METHOD §1): validate, face labels, cut to a disk, clean
// regions, graph-conformal chord splitting.
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "gcmap/mesh/labeled_surface.hpp"
#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/validate.hpp"
#include "gcmap/prepare/clean_regions.hpp"

namespace gcmap {

struct PrepareOptions {
  /// Labels cut away as the medial wall, by name (case-insensitive) or decimal id. Empty: the defaults below.
  std::vector<std::string> cut;
  /// Defaults: FreeSurfer, Destrieux, Schaefer, Glasser and Workbench names for the medial wall and unknown.
  static std::vector<std::string> default_cut_names();
  bool cut_unlabeled = true;  ///< vertices without a label (-1) belong to the cut set
  CleanOptions clean;
  bool split_chords = true;
  /// Keep the connectivity of the prepared surface in PreparedSurface::topology, for a caller that maps it
  /// next (map_labeled_surface takes it instead of building it again: 0.3 s and 150 MB of fresh pages at 1M
  /// vertices).
  bool keep_topology = false;
};

struct PrepareReport {
  ValidationReport validation;
  std::vector<Finding> findings;  ///< cut, clean-up and chord findings, in order
  std::set<int> cut_labels;
  int chords_split = 0;
  int regions = 0;
  nlohmann::json to_json(const LabelTable& table) const;
};

struct PreparedSurface {
  LabeledSurface surface;
  PrepareReport report;
  /// With PrepareOptions::keep_topology: the connectivity of surface.mesh as returned; otherwise null.
  std::shared_ptr<const Topology> topology;
};

/// Prepares `input` with per-vertex `labels` (#V of the input). Guarantees on return: the surface is a
/// manifold disk (χ = 1, one boundary loop), every label is one edge-connected piece occupying one fan around
/// each vertex, and no interior edge joins two vertices of one graph chain. Throws InvalidInputError (label
/// count), TopologyError.
PreparedSurface prepare_labeled_surface(const Mesh& input, const Labels& labels,
                                        const PrepareOptions& options = {});

/// Findings as a JSON array (kind, count, repaired, message, and "values": {name: number} when it has any).
nlohmann::json findings_to_json(const std::vector<Finding>& findings);

/// Resolves cut names/ids against a label table.
std::set<int> resolve_cut_labels(const LabelTable& table, const PrepareOptions& options);

}  // namespace gcmap
