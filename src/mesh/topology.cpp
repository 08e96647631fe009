#include "gcmap/mesh/topology.hpp"

#include <numeric>
#include <string>

#include "gcmap/errors.hpp"

namespace gcmap {

Topology::Topology(const Mesh& mesh) : Topology(mesh.F, mesh.num_vertices()) {}

Topology::Topology(const Eigen::MatrixX3i& F, int num_vertices)
    : fv_(3 * F.rows()), num_vertices_(num_vertices) {
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) fv_[3 * f + k] = F(f, k);
  build();
}

int Topology::euler_characteristic() const {
  return referenced_ - num_edges() + num_faces();
}

void Topology::build() {
  const int nh = static_cast<int>(fv_.size());
  const int nf = nh / 3;
  const int nv = num_vertices_;
  for (int h = 0; h < nh; ++h)
    if (fv_[h] < 0 || fv_[h] >= nv)
      throw InvalidInputError("face " + std::to_string(h / 3) + " has vertex index " +
                              std::to_string(fv_[h]) + " out of range [0, " + std::to_string(nv) + ")");

  // Outgoing half-edges per vertex (CSR): twins are found by scanning the head's short list.
  std::vector<int> out_offset(nv + 1, 0), out(nh), out_head(nh);
  for (int h = 0; h < nh; ++h) ++out_offset[tail(h) + 1];
  std::partial_sum(out_offset.begin(), out_offset.end(), out_offset.begin());
  {
    std::vector<int> fill(out_offset.begin(), out_offset.end() - 1);
    for (int h = 0; h < nh; ++h) {
      const int i = fill[tail(h)]++;
      out[i] = h;
      out_head[i] = head(h);
    }
  }
  twin_.assign(nh, -1);
  edge_of_.assign(nh, -1);
  edge_halfedge_.clear();
  edge_halfedge_.reserve(nh / 2 + nf);
  auto edge_name = [](int a, int b) { return "(" + std::to_string(a) + ", " + std::to_string(b) + ")"; };
  for (int h = 0; h < nh; ++h) {
    if (twin_[h] >= 0) continue;  // set from its partner
    const int u = tail(h), v = head(h);
    int same = 0, opposite = 0, found = -1;
    for (int i = out_offset[u]; i < out_offset[u + 1]; ++i) same += out_head[i] == v;
    for (int i = out_offset[v]; i < out_offset[v + 1]; ++i)
      if (out_head[i] == u) {
        ++opposite;
        found = out[i];
      }
    if (same + opposite > 2)
      throw TopologyError("non-manifold edge " + edge_name(u, v) + ": shared by " +
                          std::to_string(same + opposite) + " faces");
    if (same > 1)
      throw TopologyError("inconsistent face orientation at edge " + edge_name(u, v) + " (faces " +
                          std::to_string(h / 3) + " and another traverse it in the same direction)");
    const int e = static_cast<int>(edge_halfedge_.size());
    edge_halfedge_.push_back(h);
    edge_of_[h] = e;
    if (found >= 0) {
      twin_[h] = found;
      twin_[found] = h;
      edge_of_[found] = e;
    }
  }
  // Cyclic one-rings.
  boundary_vertex_.assign(nv, 0);
  ring_offset_.assign(nv + 1, 0);
  ring_.clear();
  ring_he_.clear();
  ring_.reserve(nh + nv);
  ring_he_.reserve(nh + nv);
  referenced_ = 0;
  for (int v = 0; v < nv; ++v) {
    const int begin = out_offset[v], end = out_offset[v + 1];
    if (begin < end) ++referenced_;
    int start = -1, boundary_out = 0;
    for (int i = begin; i < end; ++i)
      if (twin_[out[i]] < 0) {
        start = out[i];
        ++boundary_out;
      }
    if (boundary_out > 1)
      throw TopologyError("non-manifold vertex " + std::to_string(v) + ": " + std::to_string(boundary_out) +
                          " separate fans of faces meet there");
    if (begin < end && start < 0) start = out[begin];
    int visited = 0;
    if (start >= 0) {
      int h = start;
      while (true) {
        ring_.push_back(head(h));
        ring_he_.push_back(h);
        ++visited;
        const int t = twin_[prev(h)];
        if (t < 0) {
          boundary_vertex_[v] = 1;
          ring_.push_back(tail(prev(h)));
          ring_he_.push_back(-1);
          break;
        }
        if (t == start) break;
        h = t;
        if (visited > end - begin) break;
      }
    }
    if (visited != end - begin)
      throw TopologyError("non-manifold vertex " + std::to_string(v) + ": its faces form more than one fan");
    ring_offset_[v + 1] = static_cast<int>(ring_.size());
  }

  // Boundary loops.
  loops_.clear();
  std::vector<char> seen(nh, 0);
  std::vector<int> boundary_out_of(nv, -1);
  for (int h = 0; h < nh; ++h)
    if (twin_[h] < 0) boundary_out_of[tail(h)] = h;
  for (int h0 = 0; h0 < nh; ++h0) {
    if (twin_[h0] >= 0 || seen[h0]) continue;
    std::vector<int> loop;
    int h = h0;
    while (!seen[h]) {
      seen[h] = 1;
      loop.push_back(tail(h));
      h = boundary_out_of[head(h)];
    }
    loops_.push_back(std::move(loop));
  }

  // Face components: a flood over interior edges from each face not yet reached, in face order (so components
  // are numbered by their first face).
  face_component_.assign(nf, -1);
  num_components_ = 0;
  std::vector<int> stack;
  for (int f0 = 0; f0 < nf; ++f0) {
    if (face_component_[f0] >= 0) continue;
    const int c = num_components_++;
    face_component_[f0] = c;
    stack.assign(1, f0);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k) {
        const int t = twin_[3 * f + k];
        if (t >= 0 && face_component_[t / 3] < 0) face_component_[t / 3] = c, stack.push_back(t / 3);
      }
    }
  }
}

}  // namespace gcmap
