#include <dlfcn.h>

#include <Eigen/Geometry>
#include <Eigen/UmfPackSupport>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <map>
#include <mutex>
#include <numeric>
#include <thread>

#include "area_reweighting.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/map/planar_map.hpp"
#include "gcmap/map/weights.hpp"

namespace gcmap::detail {

namespace {

// OpenBLAS, when it is the system's libblas.so.3 (Debian's libopenblas0-pthread), runs its own threads in
// each dense kernel of UMFPACK's frontal matrices; with the regions already solved on every core they
// oversubscribe the machine (1M hemisphere on 2 cores: solve 2.4 s with one BLAS thread, 6.9 s with two). The
// functions are looked up at run time, so the reference BLAS (which has none) links and runs unchanged.
struct BlasThreads {
  using Get = int (*)();
  using Set = void (*)(int);
  Get get = reinterpret_cast<Get>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  Set set = reinterpret_cast<Set>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  // 0: OpenBLAS built sequential, whose buffers are not safe to use from two threads at once (Debian's
  // libopenblas0-serial: 11 of 34 regions of the 1M hemisphere came out tangled when solved on 2 threads).
  Get parallel = reinterpret_cast<Get>(dlsym(RTLD_DEFAULT, "openblas_get_parallel"));
  std::mutex mutex;
  int holders = 0, saved = 1;
};

BlasThreads& blas_threads() {
  static BlasThreads b;
  return b;
}

}  // namespace

SingleThreadedBlas::SingleThreadedBlas() {
  BlasThreads& b = blas_threads();
  if (!b.get || !b.set) return;
  std::lock_guard<std::mutex> lock(b.mutex);
  if (b.holders++ == 0) {
    b.saved = b.get();
    if (b.saved != 1) b.set(1);
  }
}

SingleThreadedBlas::~SingleThreadedBlas() {
  BlasThreads& b = blas_threads();
  if (!b.get || !b.set) return;
  std::lock_guard<std::mutex> lock(b.mutex);
  if (--b.holders == 0 && b.saved != 1) b.set(b.saved);
}

bool blas_is_thread_safe() {
  const BlasThreads& b = blas_threads();
  return !b.parallel || b.parallel() != 0;
}

Eigen::MatrixX2d solve_sparse(const Eigen::SparseMatrix<double>& A, const Eigen::MatrixX2d& B,
                              const char* what) {
  if (A.rows() == 0) return Eigen::MatrixX2d(0, 2);
  const SingleThreadedBlas one_blas_thread;
  Eigen::UmfPackLU<Eigen::SparseMatrix<double>> lu;
  // Mean-value systems have a symmetric pattern and a strong diagonal: UMFPACK's symmetric strategy (AMD on A
  // + Aᵀ, diagonal pivots preferred) factors them faster than the default unsymmetric one.
  lu.umfpackControl()(UMFPACK_STRATEGY) = UMFPACK_STRATEGY_SYMMETRIC;
  // They are also well conditioned (weakly diagonally dominant M-matrices): iterative refinement, which costs
  // extra solves and residuals, is not needed; the map checks verify every result.
  lu.umfpackControl()(UMFPACK_IRSTEP) = 0;
  lu.compute(A);
  if (lu.info() != Eigen::Success)
    throw SolverError(std::string("UMFPACK could not factor the ") + what + " system (" +
                      std::to_string(A.rows()) + " unknowns): singular matrix");
  Eigen::MatrixX2d X = lu.solve(B);
  if (lu.info() != Eigen::Success || !X.allFinite())
    throw SolverError(std::string("UMFPACK could not solve the ") + what + " system");
  return X;
}

void boundary_on_circle(const Mesh& mesh, const Topology& t, Eigen::MatrixX2d& uv) {
  if (!t.is_disk())
    throw TopologyError("a planar map needs a disk: the surface has " +
                        std::to_string(t.boundary_loops().size()) +
                        " boundary loop(s) and Euler characteristic " +
                        std::to_string(t.euler_characteristic()) + " (run 'gcmap prepare' first)");
  const auto& loop = t.boundary_loops()[0];
  const int n = static_cast<int>(loop.size());
  std::vector<double> s(n + 1, 0.0);
  for (int i = 0; i < n; ++i) s[i + 1] = s[i] + (mesh.V.row(loop[(i + 1) % n]) - mesh.V.row(loop[i])).norm();
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * s[i] / s[n];
    uv.row(loop[i]) << std::cos(a), std::sin(a);
  }
}

}  // namespace gcmap::detail

namespace gcmap {

std::array<int, 4> place_boundary(const Mesh& mesh, const Topology& t, const MapOptions& o,
                                  Eigen::MatrixX2d& uv) {
  std::array<int, 4> corners{-1, -1, -1, -1};
  if (o.domain == MapDomain::Circle) {
    detail::boundary_on_circle(mesh, t, uv);
    return corners;
  }
  if (!t.is_disk())
    throw TopologyError(
        "a planar map needs a disk: the surface has " + std::to_string(t.boundary_loops().size()) +
        " boundary loop(s) and Euler characteristic " + std::to_string(t.euler_characteristic()));
  const auto& loop = t.boundary_loops()[0];
  const int n = static_cast<int>(loop.size());
  if (n < 4)
    throw TopologyError("a rectangle domain needs at least 4 boundary vertices, the mesh has " +
                        std::to_string(n));
  std::vector<int> pos(mesh.num_vertices(), -1);
  for (int i = 0; i < n; ++i) pos[loop[i]] = i;
  std::array<int, 4> at{};  // loop positions of the corners
  if (o.corners[0] < 0 && o.corners[1] < 0 && o.corners[2] < 0 && o.corners[3] < 0) {
    // The four sharpest turns of the boundary polyline.
    std::vector<std::pair<double, int>> turn(n);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d a = mesh.V.row(loop[(i + n - 1) % n]), b = mesh.V.row(loop[i]),
                            c = mesh.V.row(loop[(i + 1) % n]);
      const Eigen::Vector3d u = b - a, w = c - b;
      turn[i] = {std::atan2(u.cross(w).norm(), u.dot(w)), i};
    }
    std::partial_sort(turn.begin(), turn.begin() + 4, turn.end(),
                      [](const auto& x, const auto& y) { return x.first > y.first; });
    for (int k = 0; k < 4; ++k) at[k] = turn[k].second;
    std::sort(at.begin(), at.end());
    int first = 0;
    for (int k = 1; k < 4; ++k)
      if (mesh.V(loop[at[k]], 0) + mesh.V(loop[at[k]], 1) <
          mesh.V(loop[at[first]], 0) + mesh.V(loop[at[first]], 1))
        first = k;
    std::rotate(at.begin(), at.begin() + first, at.end());
  } else {
    for (int k = 0; k < 4; ++k) {
      const int v = o.corners[k];
      if (v < 0 || v >= mesh.num_vertices() || pos[v] < 0)
        throw InvalidInputError("rectangle corner " + std::to_string(k) + " (vertex " + std::to_string(v) +
                                ") is not a boundary vertex");
      at[k] = pos[v];
    }
    // Counter-clockwise order: the loop positions increase (cyclically) from corner 0.
    for (int k = 1; k < 4; ++k)
      if ((at[k] - at[0] + n) % n <= (at[k - 1] - at[0] + n) % n)
        throw InvalidInputError(
            "rectangle corners must be four distinct boundary vertices in boundary order");
  }
  for (int k = 0; k < 4; ++k) corners[k] = loop[at[k]];
  // Arc length of each side.
  std::array<std::vector<double>, 4> s;
  for (int k = 0; k < 4; ++k) {
    const int len = (at[(k + 1) % 4] - at[k] + n) % n;
    s[k].assign(len + 1, 0.0);
    for (int i = 0; i < len; ++i)
      s[k][i + 1] =
          s[k][i] + (mesh.V.row(loop[(at[k] + i + 1) % n]) - mesh.V.row(loop[(at[k] + i) % n])).norm();
  }
  double aspect = o.aspect;
  if (!(aspect > 0)) {
    const double h = s[1].back() + s[3].back();
    aspect = h > 0 ? (s[0].back() + s[2].back()) / h : 1.0;
  }
  const Eigen::RowVector2d c[4] = {{0, 0}, {aspect, 0}, {aspect, 1}, {0, 1}};
  for (int k = 0; k < 4; ++k) {
    const int len = static_cast<int>(s[k].size()) - 1;
    for (int i = 0; i < len; ++i) {
      const double f = s[k][len] > 0 ? s[k][i] / s[k][len] : double(i) / len;
      uv.row(loop[(at[k] + i) % n]) = (1 - f) * c[k] + f * c[(k + 1) % 4];
    }
  }
  return corners;
}

void solve_region_interiors(const Mesh& mesh, const Topology& t, const ConstraintGraph& cg,
                            const MapOptions& o, Eigen::MatrixX2d& uv) {
  detail::solve_constraint_regions(mesh, t, cg, o.threads, uv);
  if (o.region_area_iterations > 0)
    detail::reweight_region_areas(mesh, t, cg, o.region_area_iterations, o.threads, uv);
}

}  // namespace gcmap

namespace gcmap::detail {

namespace {

double cot_at(const Mesh& m, int a, int b, int c) {  // cotangent of the angle at a in triangle (a, b, c)
  const Eigen::Vector3d u = Eigen::Vector3d(m.V.row(b)) - Eigen::Vector3d(m.V.row(a));
  const Eigen::Vector3d v = Eigen::Vector3d(m.V.row(c)) - Eigen::Vector3d(m.V.row(a));
  const double s = u.cross(v).norm();
  return s > 0 ? u.dot(v) / s : 0.0;
}

}  // namespace

int solve_free_vertices(const Mesh& mesh, const Topology& t, const std::vector<char>& fixed,
                        const std::vector<int>& group, int num_groups, InteriorWeights weights, int threads,
                        Eigen::MatrixX2d& uv, const Eigen::VectorXd* face_scale) {
  const int nv = mesh.num_vertices();
  std::vector<std::vector<int>> members(num_groups);
  std::vector<int> local(nv, -1);
  for (int v = 0; v < nv; ++v)
    if (!fixed[v] && t.ring_size(v) > 0) {
      local[v] = static_cast<int>(members[group[v]].size());
      members[group[v]].push_back(v);
    }
  std::vector<int> order(num_groups);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return members[a].size() > members[b].size(); });
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&]() {
    std::vector<double> w(64);
    std::vector<Eigen::Triplet<double>> trip;
    while (true) {
      const int k = next.fetch_add(1);
      if (k >= num_groups) return;
      const std::vector<int>& mem = members[order[k]];
      if (mem.empty()) continue;
      try {
        const int n = static_cast<int>(mem.size());
        trip.clear();
        trip.reserve(8 * n);
        Eigen::MatrixX2d B = Eigen::MatrixX2d::Zero(n, 2);
        for (int i = 0; i < n; ++i) {
          const int v = mem[i];
          auto [rb, re] = t.ring(v);
          const int deg = static_cast<int>(re - rb);
          if (deg > static_cast<int>(w.size())) w.resize(deg);
          bool ok = false;
          if (weights == InteriorWeights::MeanValue) {
            ok = mean_value_weights(mesh, v, rb, deg, true, w.data());
            if (!ok) inverse_distance_weights(mesh, v, rb, deg, w.data());
          } else {
            double sum = 0;
            for (int j = 0; j < deg; ++j) {
              const int prev = rb[(j + deg - 1) % deg], cur = rb[j], nxt = rb[(j + 1) % deg];
              w[j] = 0.5 * (cot_at(mesh, prev, v, cur) + cot_at(mesh, nxt, cur, v));
              sum += w[j];
            }
            for (int j = 0; j < deg; ++j) w[j] /= sum;
          }
          if (face_scale) {  // positive multipliers from the two faces at each edge, renormalised
            const int* hb = t.ring_halfedges(v).first;
            double sum = 0;
            for (int j = 0; j < deg; ++j) {
              const int h0 = hb[j], h1 = hb[(j + deg - 1) % deg];
              const double a = h0 >= 0 ? (*face_scale)[Topology::face_of(h0)] : 1.0;
              const double b = h1 >= 0 ? (*face_scale)[Topology::face_of(h1)] : 1.0;
              w[j] *= 0.5 * (a + b);
              sum += w[j];
            }
            for (int j = 0; j < deg; ++j) w[j] /= sum;
          }
          trip.emplace_back(i, i, 1.0);
          for (int j = 0; j < deg; ++j) {
            const int u = rb[j];
            if (fixed[u])
              B.row(i) += w[j] * uv.row(u);
            else
              trip.emplace_back(i, local[u], -w[j]);
          }
        }
        Eigen::SparseMatrix<double> A(n, n);
        A.setFromTriplets(trip.begin(), trip.end());
        const Eigen::MatrixX2d X = solve_sparse(A, B, "region");
        for (int i = 0; i < n; ++i) uv.row(mem[i]) = X.row(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = num_groups;
      }
    }
  };
  const int nthreads =
      blas_is_thread_safe()
          ? std::max(1,
                     std::min(threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency()),
                              num_groups))
          : 1;
  const SingleThreadedBlas one_blas_thread;  // held across the regions, not set and reset per region
  std::vector<std::thread> pool;
  for (int i = 1; i < nthreads; ++i) pool.emplace_back(work);
  work();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
  int solved = 0;
  for (const auto& m : members) solved += !m.empty();
  return solved;
}

// Region index of every free (non-graph) vertex, for the per-region solves.
std::vector<int> free_vertex_groups(const Topology& t, const ConstraintGraph& cg, int& num_groups) {
  std::map<int, int> index;
  for (const auto& r : cg.graph.regions) index.emplace(r.label, static_cast<int>(index.size()));
  num_groups = static_cast<int>(index.size());
  std::vector<int> group(t.num_vertices(), 0);
  for (int v = 0; v < t.num_vertices(); ++v) {
    auto [hb, he] = t.ring_halfedges(v);
    if (hb != he && *hb >= 0) group[v] = index[cg.face_regions[Topology::face_of(*hb)]];
  }
  return group;
}

std::pair<int, int> solve_constraint_regions(const Mesh& mesh, const Topology& t, const ConstraintGraph& cg,
                                             int threads, Eigen::MatrixX2d& uv,
                                             const Eigen::VectorXd* face_scale) {
  std::vector<char> fixed(mesh.num_vertices(), 0);
  for (int v = 0; v < mesh.num_vertices(); ++v)
    fixed[v] = cg.graph.chains.on_graph[v] || t.is_boundary_vertex(v);
  int ngroups = 0;
  const std::vector<int> group = free_vertex_groups(t, cg, ngroups);
  const int solved = solve_free_vertices(mesh, t, fixed, group, ngroups, InteriorWeights::MeanValue, threads,
                                         uv, face_scale);
  return {solved, mesh.num_vertices() - static_cast<int>(std::count(fixed.begin(), fixed.end(), 1))};
}

}  // namespace gcmap::detail
