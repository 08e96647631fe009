#pragma once
// Connectivity of a manifold, consistently oriented triangle mesh, built once and passed by const reference.
#include <Eigen/Core>
#include <vector>

#include "gcmap/mesh/mesh.hpp"

namespace gcmap {

/// Half-edge connectivity. Half-edge h = 3·f + k runs from F(f,k) to F(f,(k+1)%3).
///
/// Preconditions (checked; TopologyError names the offending edge or vertex): every edge has at most two
/// faces, the two faces of an interior edge traverse it in opposite directions, and every vertex has a single
/// fan of faces. Run `validate_and_repair` first to get such a mesh from arbitrary input.
class Topology {
 public:
  explicit Topology(const Mesh& mesh);
  Topology(const Eigen::MatrixX3i& F, int num_vertices);

  int num_vertices() const { return num_vertices_; }
  int num_faces() const { return static_cast<int>(twin_.size() / 3); }
  int num_edges() const { return static_cast<int>(edge_halfedge_.size()); }

  static int face_of(int h) { return h / 3; }
  static int next(int h) { return h - h % 3 + (h % 3 + 1) % 3; }
  static int prev(int h) { return h - h % 3 + (h % 3 + 2) % 3; }
  int tail(int h) const { return fv_[h]; }
  int head(int h) const { return fv_[next(h)]; }
  /// Opposite half-edge, or -1 on the boundary.
  int twin(int h) const { return twin_[h]; }
  /// Undirected edge index of half-edge h.
  int edge_of(int h) const { return edge_of_[h]; }
  /// One half-edge of edge e (the one in the lower face).
  int edge_halfedge(int e) const { return edge_halfedge_[e]; }
  bool is_boundary_edge(int e) const { return twin_[edge_halfedge_[e]] < 0; }
  bool is_boundary_vertex(int v) const { return boundary_vertex_[v] != 0; }

  /// Neighbours of v in counter-clockwise order. For a boundary vertex the list starts and ends at its two
  /// boundary neighbours (so it has one more entry than faces).
  std::pair<const int*, const int*> ring(int v) const {
    return {ring_.data() + ring_offset_[v], ring_.data() + ring_offset_[v + 1]};
  }
  int ring_size(int v) const { return ring_offset_[v + 1] - ring_offset_[v]; }
  /// Outgoing half-edges of v, parallel to ring(v); for a boundary vertex the last ring entry has no outgoing
  /// half-edge in a face of v (it is -1).
  std::pair<const int*, const int*> ring_halfedges(int v) const {
    return {ring_he_.data() + ring_offset_[v], ring_he_.data() + ring_offset_[v + 1]};
  }

  /// Boundary loops as vertex cycles, each following the face orientation.
  const std::vector<std::vector<int>>& boundary_loops() const { return loops_; }
  /// Connected component id per face, and their number.
  const std::vector<int>& face_component() const { return face_component_; }
  int num_components() const { return num_components_; }
  /// V − E + F over referenced vertices.
  int euler_characteristic() const;
  int num_referenced_vertices() const { return referenced_; }
  /// A disk: one component, Euler characteristic 1, one boundary loop.
  bool is_disk() const { return num_components_ == 1 && euler_characteristic() == 1 && loops_.size() == 1; }

 private:
  void build();

  std::vector<int>
      fv_;  // face vertices, row-major: fv_[3f + k] = F(f, k) (contiguous for cache-friendly walks)
  int num_vertices_ = 0;
  int referenced_ = 0;
  std::vector<int> twin_, edge_of_, edge_halfedge_;
  std::vector<char> boundary_vertex_;
  std::vector<int> ring_offset_, ring_, ring_he_;
  std::vector<std::vector<int>> loops_;
  std::vector<int> face_component_;
  int num_components_ = 0;
};

}  // namespace gcmap
