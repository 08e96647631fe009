#include "gcmap/synth/synth_cortex.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <random>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/mesh/sphere_correspondence.hpp"
#include "gcmap/util/number_format.hpp"

namespace gcmap {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Sum of plane waves restricted to the sphere: a smooth, deterministic random field.
struct WaveField {
  std::vector<Eigen::Vector3d> k;
  std::vector<double> phase, amp;
  double operator()(const Eigen::Vector3d& p) const {
    double s = 0;
    for (size_t i = 0; i < k.size(); ++i) s += amp[i] * std::cos(k[i].dot(p) + phase[i]);
    return s;
  }
  Eigen::Vector3d vector(const Eigen::Vector3d& p) const;
};

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized();
}

WaveField make_field(std::mt19937_64& rng, int waves, double freq, double amplitude) {
  WaveField f;
  std::uniform_real_distribution<double> u(0, 2 * kPi), s(0.7, 1.3);
  for (int i = 0; i < waves; ++i) {
    f.k.push_back(random_unit(rng) * freq * s(rng));
    f.phase.push_back(u(rng));
    f.amp.push_back(amplitude / std::sqrt(waves));
  }
  return f;
}

// Three scalar fields make a smooth vector field.
struct VectorField {
  WaveField x, y, z;
  Eigen::Vector3d operator()(const Eigen::Vector3d& p) const { return {x(p), y(p), z(p)}; }
};
VectorField make_vector_field(std::mt19937_64& rng, int waves, double freq, double amplitude) {
  return {make_field(rng, waves, freq, amplitude), make_field(rng, waves, freq, amplitude),
          make_field(rng, waves, freq, amplitude)};
}

// Cube-sphere mesh with k segments per cube edge: 6k²+2 vertices, 12k² triangles, outward orientation.
void cube_sphere(int k, Eigen::MatrixX3d& P, Eigen::MatrixX3i& F) {
  const int n = k + 1;
  // Face f: fixed axis ax at value (0 or k); free axes u, w.
  const int axis[6] = {0, 0, 1, 1, 2, 2};
  const int value[6] = {0, k, 0, k, 0, k};
  std::vector<int> table(6 * n * n, -1);
  auto owner = [&](const int c[3]) {
    for (int f = 0; f < 6; ++f)
      if (c[axis[f]] == value[f]) return f;
    return -1;
  };
  auto local = [&](int f, const int c[3], int& a, int& b) {
    const int u = (axis[f] + 1) % 3, w = (axis[f] + 2) % 3;
    a = c[u], b = c[w];
  };
  const long nv = 6L * k * k + 2;
  P.resize(nv, 3);
  int next = 0;
  for (int f = 0; f < 6; ++f) {
    const int u = (axis[f] + 1) % 3, w = (axis[f] + 2) % 3;
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        int c[3];
        c[axis[f]] = value[f], c[u] = a, c[w] = b;
        const int of = owner(c);
        int id;
        if (of == f) {
          id = next++;
          Eigen::Vector3d q;
          for (int d = 0; d < 3; ++d) q[d] = std::tan((2.0 * c[d] / k - 1.0) * kPi / 4);
          P.row(id) = q.normalized();
        } else {
          int la, lb;
          local(of, c, la, lb);
          id = table[(of * n + la) * n + lb];
        }
        table[(f * n + a) * n + b] = id;
      }
  }
  F.resize(12L * k * k, 3);
  long t = 0;
  for (int f = 0; f < 6; ++f)
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b) {
        const int v00 = table[(f * n + a) * n + b], v10 = table[(f * n + a + 1) * n + b];
        const int v01 = table[(f * n + a) * n + b + 1], v11 = table[(f * n + a + 1) * n + b + 1];
        // Shorter diagonal.
        const bool d1 = (P.row(v00) - P.row(v11)).squaredNorm() <= (P.row(v10) - P.row(v01)).squaredNorm();
        const int tri[2][3] = {{v00, v10, d1 ? v11 : v01}, {d1 ? v00 : v10, v11, v01}};
        for (const auto& tr : tri) {
          const Eigen::Vector3d p0 = P.row(tr[0]), p1 = P.row(tr[1]), p2 = P.row(tr[2]);
          const bool out = (p1 - p0).cross(p2 - p0).dot(p0 + p1 + p2) > 0;
          F.row(t++) << tr[0], out ? tr[1] : tr[2], out ? tr[2] : tr[1];
        }
      }
}

int cube_k_for(int vertices) {
  if (vertices < 8 || vertices > 20000000)
    throw InvalidInputError("vertex count " + std::to_string(vertices) +
                            " outside the supported range 8 .. 20,000,000");
  return std::max(1, static_cast<int>(std::lround(std::sqrt((vertices - 2) / 6.0))));
}

constexpr double kProtrusionHeight = 0.4, kProtrusionWidth = 0.04;  // relative radius; radians

struct Model {
  WaveField fold;
  double depth;
  std::vector<Eigen::Vector3d> seeds;       // parcel seeds on the unit sphere (id = index + 1)
  std::vector<Eigen::Vector3d> held_seeds;  // seeds of the held-out parcellation (never flipped)
  double cap_cos;
  // Thin strips: the two parcels (indices into seeds) whose shared boundary carries the band, and its
  // half-width as a distance |q·n| from their bisecting plane (n: unit normal of that plane).
  struct Strip {
    int a = -1, b = -1;
    Eigen::Vector3d n;
    double half_width = 0;
    Eigen::Vector3d centre;  // a point of the shared boundary: the band keeps within `reach` of it
    double reach = 0;
  };
  std::vector<Strip> strips;
  std::vector<Eigen::Vector3d> protrusions;  // unit directions of the finger tips
};

// Fibonacci lattice of n seeds on the zone outside the medial cap (axis +x), slightly jittered; `turn`
// rotates it.
std::vector<Eigen::Vector3d> lattice_seeds(int n, double top, double turn, std::mt19937_64& rng) {
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  std::normal_distribution<double> jit(0.0, 0.25 / std::sqrt(n));
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    const double h = -1.0 + (i + 0.5) / n * (1.0 + top);
    const double r = std::sqrt(std::max(0.0, 1 - h * h)), phi = i * golden + turn;
    Eigen::Vector3d p(h, r * std::cos(phi), r * std::sin(phi));
    p += Eigen::Vector3d(jit(rng), jit(rng), jit(rng));
    out.push_back(p.normalized());
  }
  return out;
}

Model base_model(const SynthOptions& o) {
  check_synth_options(o);
  if (o.regions < 2 || o.regions > 2000) throw InvalidInputError("region count must be in 2 .. 2000");
  std::mt19937_64 rng(o.seed * 0x9E3779B97F4A7C15ull + 17);
  Model m;
  m.fold = make_field(rng, 28, o.fold_frequency, 1.0);
  m.depth = o.fold_depth;
  m.cap_cos = std::cos(o.medial_wall_angle * kPi / 180);
  const double top = m.cap_cos - 0.08;
  m.seeds = lattice_seeds(o.regions, top, 0.0, rng);
  // The held-out parcellation: twice as many cells from its own random stream, so the main outputs do not
  // change.
  std::mt19937_64 held_rng(o.seed * 0xD1B54A32D192ED03ull + 29);
  m.held_seeds = lattice_seeds(2 * o.regions, top, 1.0, held_rng);
  // Strips and protrusions from their own random stream, so that the other outputs do not change.
  std::mt19937_64 extra_rng(o.seed * 0xA24BAED4963EE407ull + 41);
  const double spacing = std::sqrt(4 * kPi / std::max(8, o.vertices));
  std::vector<int> order(m.seeds.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::shuffle(order.begin(), order.end(), extra_rng);
  std::set<int> used;
  for (int a : order) {
    if (static_cast<int>(m.strips.size()) >= o.thin_strips) break;
    if (used.count(a)) continue;
    // The nearest unused seed: a neighbouring parcel.
    int b = -1;
    double best = -2;
    for (size_t j = 0; j < m.seeds.size(); ++j)
      if (static_cast<int>(j) != a && !used.count(static_cast<int>(j)) && m.seeds[a].dot(m.seeds[j]) > best)
        best = m.seeds[a].dot(m.seeds[j]), b = static_cast<int>(j);
    if (b < 0) break;
    Model::Strip st;
    st.a = a, st.b = b;
    st.n = (m.seeds[a] - m.seeds[b]).normalized();
    st.half_width = std::max(1.5 * spacing, 0.9 * kPi / 180);
    st.centre = (m.seeds[a] + m.seeds[b]).normalized();
    st.reach =
        std::acos(std::clamp(best, -1.0, 1.0));  // the parcels' seed distance: most of their shared boundary
    m.strips.push_back(st);
    used.insert(a), used.insert(b);
  }
  for (int a : order) {
    if (static_cast<int>(m.protrusions.size()) >= o.protrusions) break;
    if (used.count(a)) continue;
    m.protrusions.push_back(m.seeds[a]);
    used.insert(a);
  }
  return m;
}

// The 3D surface point of spherical parameter q.
Eigen::Vector3d shape(const Model& m, const WaveField* extra, const Eigen::Vector3d& q) {
  double f = m.fold(q) + (extra ? (*extra)(q) : 0.0);
  // Sulci are narrow grooves along the zero set of a random field (winding curves like real sulci); gyri are
  // the broad crowns between them.
  double r = 1.0 + m.depth * (0.4 * std::tanh(f) - std::exp(-(f * f) / 0.08));
  for (const Eigen::Vector3d& c : m.protrusions) {
    const double t = std::acos(std::clamp(c.dot(q), -1.0, 1.0)) / kProtrusionWidth;
    r += kProtrusionHeight * std::exp(-t * t);
  }
  Eigen::Vector3d p = r * q;
  // Hemisphere proportions (mm): narrow medio-laterally, long antero-posteriorly.
  p = Eigen::Vector3d(32 * p.x(), 68 * p.y(), 52 * p.z());
  // Flatten the medial side with a smooth, strictly increasing clamp (keeps the surface embedded).
  const double c = 18.0, s = 3.0;
  p.x() = c - s * std::log1p(std::exp((c - p.x()) / s)) - 28.0;
  return p;
}

int label_at(const Model& m, const std::vector<Eigen::Vector3d>& seeds, const Eigen::Vector3d& q,
             bool with_strips = false) {
  if (q.x() > m.cap_cos) return 0;
  int best = 0;
  double bd = -2;
  for (size_t i = 0; i < seeds.size(); ++i) {
    const double d = seeds[i].dot(q);
    if (d > bd) bd = d, best = static_cast<int>(i);
  }
  if (with_strips)
    for (size_t k = 0; k < m.strips.size(); ++k) {
      const Model::Strip& st = m.strips[k];
      if ((best == st.a || best == st.b) && std::fabs(q.dot(st.n)) < st.half_width &&
          q.dot(st.centre) > std::cos(st.reach) && q.dot(st.centre) > 0)
        return static_cast<int>(seeds.size() + k) + 1;
    }
  return best + 1;
}

LabelTable make_table(int regions, const char* pattern = "region_%02d") {
  LabelTable t;
  t.entries.push_back({0, "unknown", 25, 5, 25, 255});
  std::set<int> used{25 + (5 << 8) + (25 << 16)};
  for (int i = 1; i <= regions; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, pattern, i);
    LabelEntry e = make_label_entry(i, name);
    while (!used.insert(e.r + (e.g << 8) + (e.b << 16)).second) e.b = static_cast<std::uint8_t>(e.b + 1);
    t.entries.push_back(e);
  }
  return t;
}

SynthSurface build_surface(const Model& m, const WaveField* extra, const std::vector<Eigen::Vector3d>& seeds,
                           int vertices, int regions,
                           const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& warp,
                           const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& deform,
                           Eigen::MatrixX3d* warped_out) {
  SynthSurface s;
  cube_sphere(cube_k_for(vertices), s.sphere, s.mesh.F);
  const int nv = static_cast<int>(s.sphere.rows());
  s.mesh.V.resize(nv, 3);
  s.labels.ids.resize(nv);
  s.held_out.ids.resize(nv);
  if (warped_out) warped_out->resize(nv, 3);
  for (int v = 0; v < nv; ++v) {
    const Eigen::Vector3d p = s.sphere.row(v);
    const Eigen::Vector3d q = warp ? warp(p) : p;
    if (warped_out) warped_out->row(v) = q;
    const Eigen::Vector3d x = shape(m, extra, q);
    s.mesh.V.row(v) = deform ? deform(x) : x;
    s.labels.ids[v] = label_at(m, seeds, q, true);
    s.held_out.ids[v] =
        label_at(m, m.held_seeds, q);  // at the true base parameter: follows the truth, not the flips
  }
  s.labels.table = make_table(regions);
  for (size_t k = 0; k < m.strips.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "strip_%02d", static_cast<int>(k) + 1);
    LabelEntry e = make_label_entry(regions + 1 + static_cast<int>(k), name);
    s.labels.table.entries.push_back(e);
  }
  s.held_out.table = make_table(static_cast<int>(m.held_seeds.size()), "parcel_%03d");
  return s;
}

}  // namespace

namespace {
void check_real(const char* flag, double x, double lo, double hi, bool open_lo = false) {
  if (!std::isfinite(x) || x < lo || x > hi || (open_lo && x == lo)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "synth: %s %g is out of range (expected a finite number in %c%g, %g])",
                  flag, x, open_lo ? '(' : '[', lo, hi);
    throw InvalidInputError(buf);
  }
}
void check_count(const char* flag, long long x, long long lo, long long hi) {
  if (x < lo || x > hi)
    throw InvalidInputError(std::string("synth: ") + flag + " " + std::to_string(x) +
                            " is out of range (expected " + std::to_string(lo) + " to " + std::to_string(hi) +
                            ")");
}
}  // namespace

void check_synth_options(const SynthOptions& o) {
  check_count("--vertices", o.vertices, 8, 20000000);
  check_count("--regions", o.regions, 2, 2000);
  check_real("--fold-depth", o.fold_depth, 0, 0.5);
  check_real("fold_frequency", o.fold_frequency, 0, 100, true);
  check_real("medial_wall_angle", o.medial_wall_angle, 0, 90, true);
  check_count("--thin-strips", o.thin_strips, 0, o.regions / 2);
  check_count("--protrusions", o.protrusions, 0, o.regions - 2 * o.thin_strips);
}

void check_subject_options(const SubjectOptions& o) {
  if (o.vertices != -1) check_count("--subject-vertices", o.vertices, 8, 20000000);
  check_real("--warp", o.warp, 0, 0.5);
  check_count("--flips", o.flips, 0, 1000);
  check_real("--seed-jitter", o.seed_jitter, 0, M_PI);
  check_real("fold_variation", o.fold_variation, 0, 2);
  check_real("--sphere-reg-error", o.sphere_reg_error, 0, M_PI);
}

void check_cohort_options(const CohortOptions& o) {
  check_count("--cohort", o.subjects, 0, 100000);
  check_real("--effect", o.effect, -10, 10);
  check_real("noise", o.noise, 0, 10);
  check_subject_options(o.subject);
}

SynthSurface synth_hemisphere(const SynthOptions& o) {
  const Model m = base_model(o);
  return build_surface(m, nullptr, m.seeds, o.vertices, o.regions, nullptr, nullptr, nullptr);
}

std::vector<std::pair<int, int>> region_adjacency(const Mesh& mesh, const Eigen::VectorXi& vl) {
  std::set<std::pair<int, int>> s;
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = vl[mesh.F(f, k)], b = vl[mesh.F(f, (k + 1) % 3)];
      if (a != b) s.insert({std::min(a, b), std::max(a, b)});
    }
  return {s.begin(), s.end()};
}

namespace {
// The end of every generated subject: its registered sphere (the truth plus a smooth angular error of `error`
// rad) and the flips measured against its base (adjacencies present in one parcellation only).
void finish_subject(SynthSubject& out, const SynthSurface& base, double error, std::mt19937_64& rng) {
  const VectorField ef = make_vector_field(rng, 6, 3.0, error);
  const int nv = out.surface.mesh.num_vertices();
  out.sphere_reg.resize(nv, 3);
  for (int v = 0; v < nv; ++v) {
    const Eigen::Vector3d q = out.truth_sphere.row(v);
    Eigen::Vector3d d = ef(q);
    d -= d.dot(q) * q;
    out.sphere_reg.row(v) = 100.0 * (q + d).normalized();
  }
  const auto a = region_adjacency(base.mesh, base.labels.ids);
  const auto b = region_adjacency(out.surface.mesh, out.surface.labels.ids);
  std::vector<std::pair<int, int>> diff;
  std::set_symmetric_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(diff));
  out.flips_measured = static_cast<int>(diff.size() / 2);
}
}  // namespace

SynthSubject synth_subject(const SynthOptions& base, const SubjectOptions& o) {
  check_subject_options(o);
  const Model m = base_model(base);
  std::mt19937_64 rng(o.seed * 0xD1B54A32D192ED03ull + 5);
  // Smooth tangential warp; amplitude·frequency < 1 keeps it one-to-one.
  const VectorField wf = make_vector_field(rng, 6, 2.0, o.warp);
  auto warp = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    Eigen::Vector3d d = wf(p);
    d -= d.dot(p) * p;
    return (p + d).normalized();
  };
  const WaveField extra = make_field(rng, 20, base.fold_frequency, o.fold_variation);
  // Global 3D deformation: per-axis scaling and a gentle bend.
  std::uniform_real_distribution<double> sc(0.9, 1.1), bend(-0.004, 0.004);
  const Eigen::Vector3d scale(sc(rng), sc(rng), sc(rng));
  const double by = bend(rng);
  auto deform = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d {
    Eigen::Vector3d y = x.cwiseProduct(scale);
    y.z() += by * y.y() * y.y();
    return y;
  };
  // Seeds: jitter, then planted flips.
  std::vector<Eigen::Vector3d> seeds = m.seeds;
  std::normal_distribution<double> jit(0.0, o.seed_jitter);
  if (o.seed_jitter > 0)
    for (auto& s : seeds) s = (s + Eigen::Vector3d(jit(rng), jit(rng), jit(rng))).normalized();
  const SynthSurface base_surface = synth_hemisphere(base);
  if (o.flips > 0) {
    // Candidate flips from the base parcellation's triple points: edge A|B with opposite regions C, D.
    std::map<std::pair<int, int>, std::vector<int>> opposite;
    {
      std::set<std::array<int, 3>> triples;
      const Mesh& bm = base_surface.mesh;
      const auto& bl = base_surface.labels.ids;
      for (int f = 0; f < bm.num_faces(); ++f) {
        std::array<int, 3> t{bl[bm.F(f, 0)], bl[bm.F(f, 1)], bl[bm.F(f, 2)]};
        std::sort(t.begin(), t.end());
        if (t[0] != t[1] && t[1] != t[2] && t[0] > 0) triples.insert(t);
      }
      for (const auto& t : triples)
        for (int i = 0; i < 3; ++i) {
          const int a = t[i], b = t[(i + 1) % 3], c = t[(i + 2) % 3];
          opposite[{std::min(a, b), std::max(a, b)}].push_back(c);
        }
    }
    std::vector<std::array<int, 4>> cands;
    for (const auto& [ab, cs] : opposite)
      if (cs.size() == 2 && cs[0] != cs[1]) cands.push_back({ab.first, ab.second, cs[0], cs[1]});
    std::shuffle(cands.begin(), cands.end(), rng);
    std::set<int> used;
    int planted = 0;
    for (const auto& c : cands) {
      if (planted >= o.flips) break;
      if (used.count(c[0]) || used.count(c[1]) || used.count(c[2]) || used.count(c[3])) continue;
      for (int r : c) used.insert(r);
      // Pull C and D towards the middle of A|B so that C|D becomes the shared edge.
      const Eigen::Vector3d mid = (seeds[c[0] - 1] + seeds[c[1] - 1]).normalized();
      for (int r : {c[2], c[3]}) seeds[r - 1] = (0.62 * seeds[r - 1] + 0.38 * mid).normalized();
      for (int r : {c[0], c[1]}) seeds[r - 1] = (1.1 * seeds[r - 1] - 0.1 * mid).normalized();
      ++planted;
    }
  }
  SynthSubject out;
  out.flips_requested = o.flips;
  out.surface = build_surface(m, &extra, seeds, o.vertices > 0 ? o.vertices : base.vertices, base.regions,
                              warp, deform, &out.truth_sphere);
  const int nv = out.surface.mesh.num_vertices();
  out.truth_points.resize(nv, 3);
  for (int v = 0; v < nv; ++v) out.truth_points.row(v) = shape(m, nullptr, out.truth_sphere.row(v));
  finish_subject(out, base_surface, o.sphere_reg_error, rng);
  return out;
}

SynthSubject synth_subject_from(const SynthSurface& base, const SubjectOptions& o) {
  check_subject_options(o);
  const int nv = base.mesh.num_vertices();
  if (o.flips > 0 || o.seed_jitter > 0)
    throw InvalidInputError(
        "synth: --flips and --seed-jitter need the generated base (a given --base is warped, not "
        "re-parcellated)");
  if (o.vertices > 0 && o.vertices != nv)
    throw InvalidInputError(
        "synth: --subject-vertices needs the generated base (subjects of a given --base have its mesh)");
  if (base.sphere.rows() != nv)
    throw InvalidInputError("synth: the base sphere has " + std::to_string(base.sphere.rows()) +
                            " vertices, the base surface " + std::to_string(nv));
  if (base.labels.ids.size() != nv)
    throw InvalidInputError("synth: the base labels have " + std::to_string(base.labels.ids.size()) +
                            " vertices, the surface " + std::to_string(nv));
  std::mt19937_64 rng(o.seed * 0xD1B54A32D192ED03ull + 5);
  const VectorField wf = make_vector_field(rng, 6, 2.0, o.warp);
  const WaveField extra = make_field(rng, 20, 9.0, o.fold_variation);
  std::uniform_real_distribution<double> sc(0.9, 1.1), bend(-0.004, 0.004);
  const Eigen::Vector3d scale(sc(rng), sc(rng), sc(rng));
  const double by = bend(rng);
  const Eigen::RowVector3d centre = base.mesh.V.colwise().mean();
  SynthSubject out;
  out.truth_sphere.resize(nv, 3);
  for (int v = 0; v < nv; ++v) {
    const Eigen::Vector3d p = base.sphere.row(v);
    Eigen::Vector3d d = wf(p);
    d -= d.dot(p) * p;
    out.truth_sphere.row(v) = (p + d).normalized().transpose();
  }
  const Correspondence c =
      sphere_correspondence(Mesh{out.truth_sphere, base.mesh.F}, Mesh{base.sphere, base.mesh.F});
  const Eigen::MatrixX3d normals = vertex_normals(base.mesh);
  const bool held = base.held_out.ids.size() == nv;
  out.surface.mesh = Mesh{Eigen::MatrixX3d(nv, 3), base.mesh.F};
  out.surface.sphere = base.sphere;
  out.surface.labels.table = base.labels.table;
  out.surface.labels.ids.resize(nv);
  if (held) out.surface.held_out.table = base.held_out.table, out.surface.held_out.ids.resize(nv);
  out.truth_points.resize(nv, 3);
  for (int v = 0; v < nv; ++v) {
    Eigen::Vector3d x = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
      x += c.weights(v, k) * base.mesh.V.row(c.corners(v, k)).transpose(),
          n += c.weights(v, k) * normals.row(c.corners(v, k)).transpose();
    out.truth_points.row(v) = x.transpose();
    if (n.norm() > 0) x += 4.0 * extra(out.truth_sphere.row(v).transpose()) * n.normalized();
    Eigen::Vector3d y = (x - centre.transpose()).cwiseProduct(scale);
    y.z() += by * y.y() * y.y();
    out.surface.mesh.V.row(v) = centre + y.transpose();
    const int nearest = c.dominant_corner(v);
    out.surface.labels.ids[v] = base.labels.ids[nearest];
    if (held) out.surface.held_out.ids[v] = base.held_out.ids[nearest];
  }
  finish_subject(out, base, o.sphere_reg_error, rng);
  return out;
}

Eigen::VectorXd synth_thickness(const SynthOptions& base, const SynthSubject& subject, int group,
                                const CohortOptions& cohort, std::uint64_t seed) {
  check_cohort_options(cohort);
  const Model m = base_model(base);
  std::mt19937_64 rng(seed * 0x94D049BB133111EBull + 3);
  const WaveField smooth = make_field(rng, 12, 3.0, 0.35);
  std::normal_distribution<double> noise(0.0, cohort.noise);
  const std::set<int> effect(cohort.effect_regions.begin(), cohort.effect_regions.end());
  const int nv = static_cast<int>(subject.truth_sphere.rows());
  Eigen::VectorXd t(nv);
  for (int v = 0; v < nv; ++v) {
    const Eigen::Vector3d q = subject.truth_sphere.row(v);
    const int l = label_at(m, m.seeds, q);
    double x = 2.5 + smooth(q) + noise(rng);
    if (group == 1 && effect.count(l)) x -= cohort.effect;
    t[v] = l == 0 ? 0.0 : std::max(0.5, x);
  }
  return t;
}

std::vector<std::string> write_synth_subject(const std::string& dir, const SynthSurface& s,
                                             const SynthSubject* subject, SynthFormat format) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "surf", ec);
  fs::create_directories(fs::path(dir) / "label", ec);
  if (ec) throw IoError(dir + ": cannot create folder: " + ec.message());
  std::vector<std::string> written;
  const std::string surf = (fs::path(dir) / "surf").string(), label = (fs::path(dir) / "label").string();
  const char* ext = format == SynthFormat::Gifti ? ".surf.gii" : format == SynthFormat::Ply ? ".ply" : "";
  io::SurfaceFile white{s.mesh, {}, {}, {}};
  if (format == SynthFormat::Ply) {
    white.labels = s.labels.ids;
    white.colors.resize(s.mesh.num_vertices(), 4);
    for (int v = 0; v < s.mesh.num_vertices(); ++v) {
      const LabelEntry* e = s.labels.table.find(s.labels.ids[v]);
      white.colors.row(v) << (e ? e->r : 160), (e ? e->g : 160), (e ? e->b : 160), 255;
    }
  }
  io::write_surface(surf + "/lh.white" + ext, white);
  written.push_back(surf + "/lh.white" + ext);
  const std::string labels_path = label + (format == SynthFormat::Gifti ? "/lh.aparc.label.gii"
                                           : format == SynthFormat::Ply ? "/lh.aparc.csv"
                                                                        : "/lh.aparc.annot");
  io::write_labels(labels_path, s.labels);
  written.push_back(labels_path);
  const std::string held_path = label + (format == SynthFormat::Gifti ? "/lh.heldout.label.gii"
                                         : format == SynthFormat::Ply ? "/lh.heldout.csv"
                                                                      : "/lh.heldout.annot");
  if (s.held_out.ids.size() == s.mesh.num_vertices()) {  // a given base may have no second parcellation
    io::write_labels(held_path, s.held_out);
    written.push_back(held_path);
  }
  io::write_surface(surf + "/lh.sphere" + ext, Mesh{100.0 * s.sphere, s.mesh.F});
  written.push_back(surf + "/lh.sphere" + ext);
  io::write_surface(surf + "/lh.sphere.reg" + ext,
                    Mesh{subject ? subject->sphere_reg : Eigen::MatrixX3d(100.0 * s.sphere), s.mesh.F});
  written.push_back(surf + "/lh.sphere.reg" + ext);
  if (subject) {
    std::string csv = "base_sphere_x,base_sphere_y,base_sphere_z,base_x,base_y,base_z\n";
    csv.reserve(csv.size() + 120 * subject->truth_sphere.rows());
    for (int v = 0; v < subject->truth_sphere.rows(); ++v) {
      for (int k = 0; k < 3; ++k) csv += util::format_double(subject->truth_sphere(v, k)) + ',';
      for (int k = 0; k < 3; ++k)
        csv += util::format_double(subject->truth_points(v, k)) + (k < 2 ? "," : "\n");
    }
    io::write_file_atomic(dir + "/truth.csv", csv);
    written.push_back(dir + "/truth.csv");
  }
  return written;
}

}  // namespace gcmap
