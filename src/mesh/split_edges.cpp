#include "gcmap/mesh/split_edges.hpp"

#include <unordered_map>

#include "gcmap/errors.hpp"

namespace gcmap {

EdgeSplit split_edges(LabeledSurface& s, const std::vector<std::array<int, 2>>& edges) {
  EdgeSplit out;
  const int nv = s.mesh.num_vertices(), nf = s.mesh.num_faces();
  if (s.prolongation.rows() != nv)
    throw InvalidInputError("split_edges: the provenance has " + std::to_string(s.prolongation.rows()) +
                            " rows for " + std::to_string(nv) +
                            " vertices (set_identity_origin for a surface that is its own input)");
  auto key = [nv](int a, int b) {
    return a < b ? static_cast<long long>(a) * nv + b : static_cast<long long>(b) * nv + a;
  };
  std::unordered_map<long long, int> mid;
  mid.reserve(edges.size() * 2);
  out.midpoint.reserve(edges.size());
  int next_vertex = nv;
  std::vector<std::array<int, 2>> inserted;
  for (const auto& [a, b] : edges) {
    if (a < 0 || b < 0 || a >= nv || b >= nv || a == b)
      throw InvalidInputError("split_edges: {" + std::to_string(a) + ", " + std::to_string(b) +
                              "} is not an edge");
    auto [it, fresh] = mid.try_emplace(key(a, b), next_vertex);
    if (fresh) {
      inserted.push_back({a, b});
      ++next_vertex;
    }
    out.midpoint.push_back(it->second);
  }
  const int added = next_vertex - nv;
  // Only faces with two corners at split-edge ends can hold a split edge: a cheap filter before hashing.
  std::vector<char> end(nv, 0);
  for (const auto& [a, b] : inserted) end[a] = end[b] = 1;
  auto candidate = [&](int f) {
    return end[s.mesh.F(f, 0)] + end[s.mesh.F(f, 1)] + end[s.mesh.F(f, 2)] >= 2;
  };
  {
    // Every pair must be an edge: checked before anything changes.
    std::vector<char> found(added, 0);
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3 && candidate(f); ++k) {
        auto it = mid.find(key(s.mesh.F(f, k), s.mesh.F(f, (k + 1) % 3)));
        if (it != mid.end()) found[it->second - nv] = 1;
      }
    for (int i = 0; i < added; ++i)
      if (!found[i])
        throw InvalidInputError("split_edges: {" + std::to_string(inserted[i][0]) + ", " +
                                std::to_string(inserted[i][1]) + "} is not an edge of the mesh");
  }
  s.mesh.V.conservativeResize(next_vertex, 3);
  for (int i = 0; i < added; ++i) {
    const auto [a, b] = inserted[i];
    s.mesh.V.row(nv + i) = 0.5 * (s.mesh.V.row(a) + s.mesh.V.row(b));
  }
  if (added > 0) {
    // Provenance: the new row is the mean of its ends' rows (exact: halving and adding dyadic weights).
    s.prolongation.makeCompressed();  // the row sizes below are read from the outer index
    Prolongation p(next_vertex, s.prolongation.cols());
    Eigen::VectorXi per_row(next_vertex);
    const auto* outer = s.prolongation.outerIndexPtr();
    for (int v = 0; v < nv; ++v) per_row[v] = static_cast<int>(outer[v + 1] - outer[v]);
    for (int i = 0; i < added; ++i) per_row[nv + i] = per_row[inserted[i][0]] + per_row[inserted[i][1]];
    p.reserve(per_row);
    for (int v = 0; v < nv; ++v)
      for (Prolongation::InnerIterator it(s.prolongation, v); it; ++it) p.insert(v, it.col()) = it.value();
    for (int i = 0; i < added; ++i)
      for (int end : inserted[i])
        for (Prolongation::InnerIterator it(s.prolongation, end); it; ++it)
          p.coeffRef(nv + i, it.col()) += 0.5 * it.value();
    p.makeCompressed();
    s.prolongation = std::move(p);
  }
  std::vector<std::array<int, 3>> pieces;
  auto emit = [&](int f, bool first, int x, int y, int z) {
    if (first)
      s.mesh.F.row(f) << x, y, z;
    else {
      pieces.push_back({x, y, z});
      out.face_parent.push_back(f);
    }
  };
  auto dist2 = [&](int p, int q) { return (s.mesh.V.row(p) - s.mesh.V.row(q)).squaredNorm(); };
  for (int f = 0; f < nf; ++f) {
    if (!candidate(f)) continue;
    int c[3], m[3], count = 0;  // m[k]: midpoint of edge c[k] -> c[k+1], or -1
    for (int k = 0; k < 3; ++k) c[k] = s.mesh.F(f, k);
    for (int k = 0; k < 3; ++k) {
      auto it = mid.find(key(c[k], c[(k + 1) % 3]));
      m[k] = it == mid.end() ? -1 : it->second;
      if (m[k] >= 0) ++count;
    }
    if (count == 0) continue;
    if (count == 3) {
      emit(f, true, c[0], m[0], m[2]);
      emit(f, false, m[0], c[1], m[1]);
      emit(f, false, m[2], m[1], c[2]);
      emit(f, false, m[0], m[1], m[2]);
    } else if (count == 1) {
      int k = 0;
      while (m[k] < 0) ++k;
      emit(f, true, c[k], m[k], c[(k + 2) % 3]);
      emit(f, false, m[k], c[(k + 1) % 3], c[(k + 2) % 3]);
    } else {
      int k = 0;  // the unsplit edge is c[k+1] -> c[k+2]; the corner c[k] lies between the two split edges
      while (!(m[k] >= 0 && m[(k + 2) % 3] >= 0)) ++k;
      const int x = c[k], y = c[(k + 1) % 3], z = c[(k + 2) % 3], mxy = m[k], mzx = m[(k + 2) % 3];
      emit(f, true, x, mxy, mzx);
      if (dist2(mxy, z) <= dist2(y, mzx)) {
        emit(f, false, mxy, y, z);
        emit(f, false, mxy, z, mzx);
      } else {
        emit(f, false, mxy, y, mzx);
        emit(f, false, y, z, mzx);
      }
    }
  }
  const int np = static_cast<int>(pieces.size());
  s.mesh.F.conservativeResize(nf + np, 3);
  s.face_labels.conservativeResize(nf + np);
  s.face_origin.resize(nf + np);
  for (int i = 0; i < np; ++i) {
    s.mesh.F.row(nf + i) << pieces[i][0], pieces[i][1], pieces[i][2];
    s.face_labels[nf + i] = s.face_labels[out.face_parent[i]];
    s.face_origin[nf + i] = s.face_origin[out.face_parent[i]];
  }
  return out;
}

}  // namespace gcmap
