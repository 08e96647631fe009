#include "gcmap/mesh/shape_measures.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "gcmap/errors.hpp"

namespace gcmap {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void check_faces(const Mesh& m) {
  const int nv = m.num_vertices();
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      if (m.F(f, k) < 0 || m.F(f, k) >= nv)
        throw InvalidInputError("face " + std::to_string(f) + " has vertex index " +
                                std::to_string(m.F(f, k)) + " outside 0.." + std::to_string(nv - 1));
}

// Vertex neighbours (one ring) in compressed rows, sorted, without duplicates.
void one_rings(const Mesh& m, std::vector<int>& start, std::vector<int>& nbr) {
  const int nv = m.num_vertices();
  std::vector<int> count(nv + 1, 0);
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) ++count[m.F(f, k) + 1], ++count[m.F(f, (k + 1) % 3) + 1];
  for (int v = 0; v < nv; ++v) count[v + 1] += count[v];
  std::vector<int> all(count[nv]);
  {
    std::vector<int> fill(count.begin(), count.end() - 1);
    for (int f = 0; f < m.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
        all[fill[a]++] = b, all[fill[b]++] = a;
      }
  }
  start.assign(nv + 1, 0);
  nbr.clear();
  nbr.reserve(all.size() / 2 + nv);
  for (int v = 0; v < nv; ++v) {
    const auto b = all.begin() + count[v], e = all.begin() + count[v + 1];
    std::sort(b, e);
    nbr.insert(nbr.end(), b, std::unique(b, e));
    start[v + 1] = static_cast<int>(nbr.size());
  }
}

}  // namespace

TwoRings two_rings(const Mesh& m) {
  check_faces(m);
  const int nv = m.num_vertices();
  std::vector<int> start, nbr;
  one_rings(m, start, nbr);
  TwoRings r;
  r.start.assign(nv + 1, 0);
  r.items.reserve(static_cast<size_t>(nv) * 20);
  std::vector<int> mark(nv, -1);
  for (int v = 0; v < nv; ++v) {
    const size_t begin = r.items.size();
    mark[v] = v;
    for (int i = start[v]; i < start[v + 1]; ++i)
      if (mark[nbr[i]] != v) mark[nbr[i]] = v, r.items.push_back(nbr[i]);
    const size_t first = r.items.size();
    for (size_t j = begin; j < first; ++j)
      for (int i = start[r.items[j]]; i < start[r.items[j] + 1]; ++i)
        if (mark[nbr[i]] != v) mark[nbr[i]] = v, r.items.push_back(nbr[i]);
    r.start[v + 1] = static_cast<int>(r.items.size());
  }
  return r;
}

PrincipalCurvatures principal_curvatures(const Mesh& mesh, const TwoRings& rings) {
  const int nv = mesh.num_vertices();
  const Eigen::MatrixX3d normals = vertex_normals(mesh);
  PrincipalCurvatures out{Eigen::VectorXd::Constant(nv, kNaN), Eigen::VectorXd::Constant(nv, kNaN)};
  for (int v = 0; v < nv; ++v) {
    const int* ring = rings.items.data() + rings.start[v];
    const int ring_size = rings.start[v + 1] - rings.start[v];
    const Eigen::Vector3d n = normals.row(v);
    if (ring_size < 5 || !(n.squaredNorm() > 0.5)) continue;
    // Tangent frame (t1, t2, n).
    const Eigen::Vector3d helper =
        std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d t1 = n.cross(helper).normalized(), t2 = n.cross(t1);
    const Eigen::Vector3d p = mesh.V.row(v);
    Eigen::Matrix<double, 5, 5> ata = Eigen::Matrix<double, 5, 5>::Zero();
    Eigen::Matrix<double, 5, 1> atb = Eigen::Matrix<double, 5, 1>::Zero();
    for (int j = 0; j < ring_size; ++j) {
      const Eigen::Vector3d d = Eigen::Vector3d(mesh.V.row(ring[j])) - p;
      const double x = d.dot(t1), y = d.dot(t2), z = d.dot(n);
      Eigen::Matrix<double, 5, 1> row;
      row << x * x, x * y, y * y, x, y;
      ata += row * row.transpose();
      atb += row * z;
    }
    const Eigen::LDLT<Eigen::Matrix<double, 5, 5>> ldlt(ata);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) continue;
    const Eigen::Matrix<double, 5, 1> c = ldlt.solve(atb);
    // Height function f(x, y): fx = d, fy = e, fxx = 2a, fxy = b, fyy = 2c.
    const double fx = c[3], fy = c[4], fxx = 2 * c[0], fxy = c[1], fyy = 2 * c[2];
    const double E = 1 + fx * fx, F = fx * fy, G = 1 + fy * fy, w = std::sqrt(1 + fx * fx + fy * fy);
    const double L = fxx / w, M = fxy / w, N = fyy / w, det = E * G - F * F;
    const double H = (E * N - 2 * F * M + G * L) / (2 * det), K = (L * N - M * M) / det;
    const double disc = std::sqrt(std::max(0.0, H * H - K));
    if (!std::isfinite(H) || !std::isfinite(disc)) continue;
    out.k1[v] = H + disc;
    out.k2[v] = H - disc;
  }
  return out;
}

Eigen::VectorXd vertex_areas(const Mesh& mesh) {
  check_faces(mesh);
  const Eigen::VectorXd fa = face_areas(mesh);
  Eigen::VectorXd a = Eigen::VectorXd::Zero(mesh.num_vertices());
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) a[mesh.F(f, k)] += fa[f] / 3.0;
  return a;
}

PrincipalCurvatures principal_curvatures(const Mesh& mesh) {
  check_faces(mesh);
  return principal_curvatures(mesh, two_rings(mesh));
}

Eigen::VectorXd cotangent_mean_curvature(const Mesh& mesh) {
  check_faces(mesh);
  const int nv = mesh.num_vertices();
  Eigen::MatrixX3d lap = Eigen::MatrixX3d::Zero(nv, 3);
  const Eigen::VectorXd area = vertex_areas(mesh);
  // Boundary vertices: an edge used by one face.
  std::vector<std::pair<long long, int>> edges;
  edges.reserve(3 * mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, (k + 1) % 3), b = mesh.F(f, (k + 2) % 3);
      const Eigen::Vector3d pk = mesh.V.row(mesh.F(f, k)), pa = mesh.V.row(a), pb = mesh.V.row(b);
      const Eigen::Vector3d e1 = pa - pk, e2 = pb - pk;
      const double cr = e1.cross(e2).norm();
      const double cot = cr > 0 ? e1.dot(e2) / cr : 0.0;
      // Corner k faces edge (a, b): cot contributes to both ends.
      lap.row(a) += 0.5 * cot * (mesh.V.row(b) - mesh.V.row(a));
      lap.row(b) += 0.5 * cot * (mesh.V.row(a) - mesh.V.row(b));
      edges.push_back({static_cast<long long>(std::min(a, b)) * nv + std::max(a, b), 0});
    }
  std::sort(edges.begin(), edges.end());
  std::vector<char> boundary(nv, 0);
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].first == edges[i].first) ++j;
    if (j - i == 1) boundary[edges[i].first / nv] = boundary[edges[i].first % nv] = 1;
    i = j;
  }
  const Eigen::MatrixX3d normals = vertex_normals(mesh);
  Eigen::VectorXd h(nv);
  // ΔX = 2 H n (with H > 0 for a sphere and n inward); our sign is against the outward normal.
  for (int v = 0; v < nv; ++v)
    h[v] = boundary[v] || !(area[v] > 0) ? kNaN : 0.5 * lap.row(v).dot(normals.row(v)) / area[v];
  return h;
}

CurvatureMeasures curvature_measures(const PrincipalCurvatures& k) {
  const Eigen::ArrayXd a = k.k1.array(), b = k.k2.array();
  CurvatureMeasures m;
  m.mean = 0.5 * (a + b);
  m.gaussian = a * b;
  m.curvedness = ((a * a + b * b) / 2).sqrt();
  m.bending_energy = a * a + b * b;
  m.folding_index = a.abs() * (a.abs() - b.abs());
  m.sharpness = (a - b).square();
  return m;
}

Eigen::VectorXd vertex_volumes(const Mesh& white, const Mesh& pial) {
  if (white.num_vertices() != pial.num_vertices() || white.num_faces() != pial.num_faces())
    throw InvalidInputError("white and pial surfaces differ in size (" +
                            std::to_string(white.num_vertices()) + " vs " +
                            std::to_string(pial.num_vertices()) + " vertices)");
  const Eigen::VectorXd aw = vertex_areas(white), ap = vertex_areas(pial);
  const Eigen::VectorXd t = (pial.V - white.V).rowwise().norm();
  return (t.array() * 0.5 * (aw + ap).array()).matrix();
}
}  // namespace gcmap
