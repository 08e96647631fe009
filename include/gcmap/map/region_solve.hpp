#pragma once
// The sparse solves shared by every planar map and by registration (which places the source in the target's
// domain and relaxes it with them): public so that register/ (and later morph/) need no private header of
// map/. The namespace `detail` says these are building blocks with preconditions stated here, not the maps'
// own entry points.
#include <Eigen/Sparse>
#include <vector>

#include "gcmap/graph/constraint_graph.hpp"
#include "gcmap/mesh/mesh.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap::detail {

enum class InteriorWeights { MeanValue, Cotangent };

/// While alive, an OpenBLAS in the process runs its kernels on one thread (the number it had is restored when
/// the last holder, of any thread, ends); nothing with another BLAS. Solvers that run on several threads of
/// their own hold one, so the two kinds of threads do not oversubscribe the cores.
struct SingleThreadedBlas {
  SingleThreadedBlas();
  ~SingleThreadedBlas();
  SingleThreadedBlas(const SingleThreadedBlas&) = delete;
  SingleThreadedBlas& operator=(const SingleThreadedBlas&) = delete;
};
/// False for a sequential OpenBLAS build, whose kernels must not run on two threads at once (the parallel
/// solves then use one thread).
bool blas_is_thread_safe();

/// Solves A x = B with UMFPACK (A square, non-symmetric allowed). Throws SolverError with `what` in the
/// message.
Eigen::MatrixX2d solve_sparse(const Eigen::SparseMatrix<double>& A, const Eigen::MatrixX2d& B,
                              const char* what);

/// Places every vertex with fixed[v] == 0 as the weighted average of its one-ring, given the positions of
/// fixed vertices in uv. Free vertices in different groups (group[v] in [0, num_groups)) never neighbour each
/// other, so each group is an independent Dirichlet problem; groups are solved in parallel on `threads`
/// threads. `face_scale` (per face, positive; nullptr: none): the weight of each ring neighbour is multiplied
/// by the mean scale of the two faces at that edge, then renormalised; positive weights stay positive, so a
/// region with a convex boundary is still mapped one-to-one. Returns the number of groups solved.
int solve_free_vertices(const Mesh& mesh, const Topology& topo, const std::vector<char>& fixed,
                        const std::vector<int>& group, int num_groups, InteriorWeights weights, int threads,
                        Eigen::MatrixX2d& uv, const Eigen::VectorXd* face_scale = nullptr);

/// Region index of every free (non-graph) vertex, for the per-region solves.
std::vector<int> free_vertex_groups(const Topology& t, const ConstraintGraph& cg, int& num_groups);

/// Once every graph vertex of `uv` (boundary included) is placed, solves each constraint region as its own
/// Dirichlet problem with mean-value weights (times `face_scale` as in solve_free_vertices). Returns (regions
/// solved, interior unknowns).
std::pair<int, int> solve_constraint_regions(const Mesh& mesh, const Topology& topo,
                                             const ConstraintGraph& cg, int threads, Eigen::MatrixX2d& uv,
                                             const Eigen::VectorXd* face_scale = nullptr);

/// The boundary loop placed on the unit circle by 3D arc length, counter-clockwise. Throws TopologyError
/// unless disk.
void boundary_on_circle(const Mesh& mesh, const Topology& topo, Eigen::MatrixX2d& uv);

/// Whether the mesh edge of half-edge h separates two constraint regions (or lies on the boundary).
inline bool is_graph_halfedge(const Topology& t, const Eigen::VectorXi& regions, int h) {
  const int tw = t.twin(h);
  return tw < 0 || regions[Topology::face_of(tw)] != regions[Topology::face_of(h)];
}
/// The graph neighbours of vertex v (vertices joined to it by a graph edge), in ring order, into `out`
/// (cleared).
inline void graph_neighbours(const Topology& t, const Eigen::VectorXi& regions, int v,
                             std::vector<int>& out) {
  out.clear();
  auto [rb, re] = t.ring(v);
  auto [hb, he] = t.ring_halfedges(v);
  (void)he;
  for (int j = 0; j < re - rb; ++j)
    if (hb[j] >= 0 && is_graph_halfedge(t, regions, hb[j])) out.push_back(rb[j]);
}

}  // namespace gcmap::detail
