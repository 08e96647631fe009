#include "gcmap/mesh/validate.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>

#include "gcmap/errors.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap {
namespace {

void keep_faces(Mesh& mesh, std::vector<int>& face_map, const std::vector<char>& keep) {
  const int n = static_cast<int>(std::count(keep.begin(), keep.end(), 1));
  Eigen::MatrixX3i F(n, 3);
  std::vector<int> map(n);
  int j = 0;
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (keep[f]) {
      F.row(j) = mesh.F.row(f);
      map[j++] = face_map[f];
    }
  mesh.F = std::move(F);
  face_map = std::move(map);
}

// Zero-area faces are reported, not removed: removing them would open holes.
template <typename Report>
void report_zero_area(const Mesh& mesh, Report& report) {
  long zero = 0;
  const Eigen::VectorXd a = face_areas(mesh);
  const double total = a.sum();
  for (int f = 0; f < a.size(); ++f)
    if (a[f] <= 1e-14 * total) ++zero;
  if (zero) report("zero_area_faces", zero, false, std::to_string(zero) + " faces have (near) zero area");
}

}  // namespace

void check_mesh_values(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  const int nv = static_cast<int>(V.rows());
  for (int v = 0; v < nv; ++v)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(V(v, c)))
        throw InvalidInputError("vertex " + std::to_string(v) + " has a non-finite coordinate (" +
                                std::to_string(V(v, c)) + ")");
  for (int f = 0; f < static_cast<int>(F.rows()); ++f)
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= nv)
        throw InvalidInputError("face " + std::to_string(f) + " has vertex index " + std::to_string(F(f, k)) +
                                " out of range [0, " + std::to_string(nv) + ")");
}

void check_mesh_values(const Mesh& mesh) {
  check_mesh_values(mesh.V, mesh.F);
}

ValidationReport validate_and_repair(Mesh& mesh, const ValidateOptions& options) {
  ValidationReport rep;
  rep.input_vertices = mesh.num_vertices();
  rep.input_faces = mesh.num_faces();
  if (mesh.num_faces() == 0) throw InvalidInputError("mesh has no faces");
  if (mesh.num_vertices() < 3) throw InvalidInputError("mesh has fewer than 3 vertices");
  check_mesh_values(mesh);
  rep.face_map.resize(mesh.num_faces());
  std::iota(rep.face_map.begin(), rep.face_map.end(), 0);
  auto report = [&](std::string kind, long count, bool repaired, std::string msg) {
    rep.findings.push_back({std::move(kind), count, repaired, std::move(msg)});
  };

  // Faces with a repeated vertex.
  {
    std::vector<char> keep(mesh.num_faces(), 1);
    long bad = 0;
    for (int f = 0; f < mesh.num_faces(); ++f)
      if (mesh.F(f, 0) == mesh.F(f, 1) || mesh.F(f, 1) == mesh.F(f, 2) || mesh.F(f, 0) == mesh.F(f, 2)) {
        keep[f] = 0;
        ++bad;
      }
    if (bad) {
      keep_faces(mesh, rep.face_map, keep);
      report("degenerate_faces", bad, true, std::to_string(bad) + " faces with a repeated vertex removed");
    }
  }
  if (mesh.num_faces() == 0) throw InvalidInputError("mesh has no non-degenerate faces");

  // Duplicate faces (same vertex set, either orientation): faces bucketed by their smallest vertex (a
  // counting sort, linear; it replaced a sort of 64-bit keys that took 0.14 s per call at 1M vertices),
  // compared within a bucket by their other two; of equal faces the first in the file is kept.
  {
    const int nf = mesh.num_faces(), nv = mesh.num_vertices();
    std::vector<char> keep(nf, 1);
    long dup = 0;
    std::vector<std::array<int, 3>> sorted(nf);
    std::vector<int> offset(nv + 1, 0);
    for (int f = 0; f < nf; ++f) {
      sorted[f] = {mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)};
      std::sort(sorted[f].begin(), sorted[f].end());
      ++offset[sorted[f][0] + 1];
    }
    std::partial_sum(offset.begin(), offset.end(), offset.begin());
    std::vector<int> bucket(nf), fill(offset.begin(), offset.end() - 1);
    for (int f = 0; f < nf; ++f) bucket[fill[sorted[f][0]]++] = f;  // ascending f within each bucket
    for (int v = 0; v < nv; ++v)
      for (int i = offset[v]; i < offset[v + 1]; ++i) {
        const int a = bucket[i];
        if (!keep[a]) continue;
        for (int k = i + 1; k < offset[v + 1]; ++k) {
          const int b = bucket[k];
          if (keep[b] && sorted[b][1] == sorted[a][1] && sorted[b][2] == sorted[a][2]) keep[b] = 0, ++dup;
        }
      }
    if (dup) {
      keep_faces(mesh, rep.face_map, keep);
      report("duplicate_faces", dup, true, std::to_string(dup) + " duplicate faces removed");
    }
  }

  // Unreferenced vertices: compacted (first here, so that a cut surface can take the fast path below, and
  // again after components are removed). vertex_map composes across both.
  rep.vertex_map.resize(mesh.num_vertices());
  std::iota(rep.vertex_map.begin(), rep.vertex_map.end(), 0);
  long unreferenced = 0;
  auto compact = [&]() {
    const int n0 = mesh.num_vertices();
    std::vector<int> newid(n0, -1);
    for (int f = 0; f < mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) newid[mesh.F(f, k)] = 0;
    std::vector<int> map;
    map.reserve(n0);
    int n = 0;
    for (int v = 0; v < n0; ++v)
      if (newid[v] == 0) {
        newid[v] = n++;
        map.push_back(rep.vertex_map[v]);
      }
    if (n == n0) return;
    Eigen::MatrixX3d V(n, 3);
    int i = 0;
    for (int v = 0; v < n0; ++v)
      if (newid[v] >= 0) V.row(i++) = mesh.V.row(v);
    mesh.V = std::move(V);
    for (int f = 0; f < mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) mesh.F(f, k) = newid[mesh.F(f, k)];
    rep.vertex_map = std::move(map);
    unreferenced += n0 - n;
  };
  auto report_unreferenced = [&]() {
    if (unreferenced)
      report("unreferenced_vertices", unreferenced, true,
             std::to_string(unreferenced) + " unreferenced vertices removed");
  };
  compact();

  // Fast path: most meshes are already clean; if the connectivity builds with one component and every vertex
  // used, only the geometric check remains.
  try {
    auto t = std::make_shared<const Topology>(mesh);
    if (t->num_components() == 1 && t->num_referenced_vertices() == mesh.num_vertices()) {
      report_unreferenced();
      report_zero_area(mesh, report);
      rep.topology = std::move(t);
      return rep;
    }
  } catch (const TopologyError&) {
    // repaired or reported by the full path below
  }

  const int nv = mesh.num_vertices();
  // Edge manifoldness and orientation, by breadth-first propagation over edge-adjacent faces.
  {
    const int nf = mesh.num_faces();
    const int nh = 3 * nf;
    std::vector<int> fv(nh);  // row-major copy: the walk below is dominated by these reads
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) fv[3 * f + k] = mesh.F(f, k);
    auto head_of = [&](int h) { return fv[h - h % 3 + (h % 3 + 1) % 3]; };
    // Outgoing half-edges per vertex with their heads, CSR.
    std::vector<int> off(nv + 1, 0), out(nh), out_head(nh);
    for (int h = 0; h < nh; ++h) ++off[fv[h] + 1];
    std::partial_sum(off.begin(), off.end(), off.begin());
    {
      std::vector<int> fill(off.begin(), off.end() - 1);
      for (int h = 0; h < nh; ++h) {
        const int i = fill[fv[h]]++;
        out[i] = h;
        out_head[i] = head_of(h);
      }
    }
    std::vector<int> orient(nf, 0);  // 0 unvisited, +1 keep, -1 flip
    std::vector<int> comp(nf, -1);
    std::vector<int> queue;
    long flipped_faces = 0;
    int ncomp = 0;
    std::vector<int> comp_size;
    for (int seed = 0; seed < nf; ++seed) {
      if (orient[seed]) continue;
      orient[seed] = 1;
      comp[seed] = ncomp;
      queue.assign(1, seed);
      int size = 0;
      long comp_flips = 0;
      for (size_t qi = 0; qi < queue.size(); ++qi) {
        const int f = queue[qi];
        ++size;
        for (int k = 0; k < 3; ++k) {
          const int u = fv[3 * f + k], v = fv[3 * f + (k + 1) % 3];  // as stored
          int count = 0;
          // Faces with u->v (same stored direction) and v->u (opposite).
          for (int pass = 0; pass < 2; ++pass) {
            const int from = pass == 0 ? u : v, to = pass == 0 ? v : u;
            for (int i = off[from]; i < off[from + 1]; ++i) {
              if (out_head[i] != to) continue;
              const int g = out[i] / 3;
              if (++count > 2)
                throw TopologyError("non-manifold edge (" + std::to_string(u) + ", " + std::to_string(v) +
                                    "): shared by more than two faces (e.g. faces " +
                                    std::to_string(rep.face_map[f]) + " and " +
                                    std::to_string(rep.face_map[g]) + ")");
              if (g == f) continue;
              // Same stored direction: g must be flipped relative to f.
              const int want = pass == 0 ? -orient[f] : orient[f];
              if (!orient[g]) {
                orient[g] = want;
                comp[g] = ncomp;
                if (want < 0) ++comp_flips;
                queue.push_back(g);
              } else if (orient[g] != want) {
                throw TopologyError("non-orientable surface: faces " + std::to_string(rep.face_map[f]) +
                                    " and " + std::to_string(rep.face_map[g]) +
                                    " cannot be oriented consistently");
              }
            }
          }
        }
      }
      // Flip the minority so the input orientation is kept where it was consistent.
      if (2 * comp_flips > size) {
        for (int f : queue) orient[f] = -orient[f];
        comp_flips = size - comp_flips;
      }
      flipped_faces += comp_flips;
      comp_size.push_back(size);
      ++ncomp;
    }
    if (flipped_faces) {
      for (int f = 0; f < nf; ++f)
        if (orient[f] < 0) std::swap(mesh.F(f, 1), mesh.F(f, 2));
      report("inconsistent_orientation", flipped_faces, true,
             std::to_string(flipped_faces) + " faces re-oriented to match their neighbours");
    }
    if (ncomp > 1) {
      if (!options.keep_largest_component)
        throw TopologyError("mesh has " + std::to_string(ncomp) + " connected components");
      const int best =
          static_cast<int>(std::max_element(comp_size.begin(), comp_size.end()) - comp_size.begin());
      std::vector<char> keep(nf);
      for (int f = 0; f < nf; ++f) keep[f] = comp[f] == best;
      const long removed = nf - comp_size[best];
      keep_faces(mesh, rep.face_map, keep);
      long second = 0;
      for (int c = 0; c < ncomp; ++c)
        if (c != best) second = std::max<long>(second, comp_size[c]);
      report("components", ncomp, true,
             std::to_string(ncomp) + " connected components: kept the largest (" +
                 std::to_string(comp_size[best]) + " faces), removed " + std::to_string(removed) + " faces" +
                 (2 * second >= comp_size[best]
                      ? " (warning: the largest removed one has " + std::to_string(second) +
                            " faces, as large or nearly: check that the right one was kept)"
                      : std::string()));
    }
  }

  compact();
  report_unreferenced();

  // Bow-tie vertices: one copy per fan.
  {
    const int n = mesh.num_vertices();
    const int nf = mesh.num_faces();
    const int nh = 3 * nf;
    auto tail = [&](int h) { return mesh.F(h / 3, h % 3); };
    auto head = [&](int h) { return mesh.F(h / 3, (h % 3 + 1) % 3); };
    auto prev = [](int h) { return h - h % 3 + (h % 3 + 2) % 3; };
    std::vector<int> off(n + 1, 0), out(nh);
    for (int h = 0; h < nh; ++h) ++off[tail(h) + 1];
    std::partial_sum(off.begin(), off.end(), off.begin());
    {
      std::vector<int> fill(off.begin(), off.end() - 1);
      for (int h = 0; h < nh; ++h) out[fill[tail(h)]++] = h;
    }
    std::vector<int> twin(nh, -1);
    for (int h = 0; h < nh; ++h) {
      const int u = tail(h), v = head(h);
      for (int i = off[v]; i < off[v + 1]; ++i)
        if (head(out[i]) == u) twin[h] = out[i];
    }
    std::vector<int> fan_of(nh, -1);  // per outgoing half-edge: fan index at its tail
    long split = 0;
    std::vector<std::pair<int, int>> new_vertices;  // (original vertex, first half-edge of fan)
    for (int v = 0; v < n; ++v) {
      int fans = 0;
      // Start fans at boundary half-edges first so every fan is walked from its start.
      std::vector<int> starts;
      for (int i = off[v]; i < off[v + 1]; ++i)
        if (twin[out[i]] < 0) starts.push_back(out[i]);
      for (int i = off[v]; i < off[v + 1]; ++i) starts.push_back(out[i]);
      for (int s : starts) {
        if (fan_of[s] >= 0) continue;
        int h = s;
        while (h >= 0 && fan_of[h] < 0) {
          fan_of[h] = fans;
          h = twin[prev(h)];
        }
        if (fans > 0) new_vertices.push_back({v, s});
        ++fans;
      }
      if (fans > 1) split += fans - 1;
    }
    if (split) {
      if (!options.split_nonmanifold_vertices)
        throw TopologyError("non-manifold vertex " + std::to_string(rep.vertex_map[new_vertices[0].first]) +
                            ": several fans of faces meet there");
      Eigen::MatrixX3d V(n + static_cast<int>(new_vertices.size()), 3);
      V.topRows(n) = mesh.V;
      int next_id = n;
      for (auto [v, s] : new_vertices) {
        V.row(next_id) = mesh.V.row(v);
        rep.vertex_map.push_back(rep.vertex_map[v]);
        const int fan = fan_of[s];
        for (int i = off[v]; i < off[v + 1]; ++i)
          if (fan_of[out[i]] == fan) mesh.F(out[i] / 3, out[i] % 3) = next_id;
        ++next_id;
      }
      mesh.V = std::move(V);
      report("nonmanifold_vertices", split, true,
             std::to_string(split) + " extra fans at bow-tie vertices split into separate vertices");
    }
  }

  report_zero_area(mesh, report);
  rep.topology = std::make_shared<const Topology>(mesh);
  return rep;
}

}  // namespace gcmap
