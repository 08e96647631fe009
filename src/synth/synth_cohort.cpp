#include "gcmap/synth/synth_cohort.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "gcmap/errors.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/io/text_table.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/mesh/shape_measures.hpp"
#include "gcmap/mesh/sphere_correspondence.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/util/number_format.hpp"

namespace fs = std::filesystem;

namespace gcmap {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A smooth random field on the unit sphere with unit variance: a sum of random plane waves.
struct Field {
  std::vector<Eigen::Vector3d> k;
  std::vector<double> phase;
  double amp = 0;
  Field(std::mt19937_64& rng, int waves, double freq) {
    std::normal_distribution<double> n;
    std::uniform_real_distribution<double> u(0, 2 * kPi), s(0.7, 1.3);
    for (int i = 0; i < waves; ++i) {
      Eigen::Vector3d d(n(rng), n(rng), n(rng));
      k.push_back(d.normalized() * freq * s(rng));
      phase.push_back(u(rng));
    }
    amp = std::sqrt(2.0 / waves);
  }
  double operator()(const Eigen::Vector3d& q) const {
    double s = 0;
    for (size_t i = 0; i < k.size(); ++i) s += std::cos(k[i].dot(q) + phase[i]);
    return amp * s;
  }
};

void rename_dk(LabelTable& t) {
  const auto& dk = desikan_killiany_names();
  int used = 0;
  for (const auto& e : t.entries) used += e.id >= 1 && e.id <= 34;
  if (used != 34 || t.entries.size() != 35) return;
  for (auto& e : t.entries)
    if (e.id >= 1 && e.id <= 34) e.name = dk[e.id - 1];
}

// Sulcal depth like FreeSurfer's ?h.sulc: displacement of each vertex from a heavily smoothed copy of the
// surface, along that copy's normal (positive in the depths).
Eigen::VectorXd sulcal_depth(const Mesh& m) {
  const int nv = m.num_vertices();
  std::vector<std::vector<int>> adj(nv);
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) adj[m.F(f, k)].push_back(m.F(f, (k + 1) % 3));
  Eigen::MatrixX3d X = m.V, Y(nv, 3);
  for (int it = 0; it < 60; ++it) {
    for (int v = 0; v < nv; ++v) {
      Eigen::RowVector3d s = Eigen::RowVector3d::Zero();
      for (int u : adj[v]) s += X.row(u);
      Y.row(v) = 0.5 * X.row(v) + 0.5 * s / std::max<size_t>(adj[v].size(), 1);
    }
    X.swap(Y);
  }
  const Eigen::MatrixX3d n = vertex_normals(Mesh{X, m.F});
  Eigen::VectorXd d(nv);
  for (int v = 0; v < nv; ++v) d[v] = (X.row(v) - m.V.row(v)).dot(n.row(v));
  // Smoothing shrinks the surface: depth is relative to the area-weighted mean, as FreeSurfer's is roughly
  // centred.
  const Eigen::VectorXd a = vertex_areas(m);
  return (d.array() - d.dot(a) / a.sum()).matrix();
}

struct FieldModel {
  Field population, subject;
  double offset = 0;
};

std::string csv_number(double x) {
  return util::format_double(x);
}

}  // namespace

const std::vector<std::string>& desikan_killiany_names() {
  static const std::vector<std::string> names = {"bankssts",
                                                 "caudalanteriorcingulate",
                                                 "caudalmiddlefrontal",
                                                 "cuneus",
                                                 "entorhinal",
                                                 "fusiform",
                                                 "inferiorparietal",
                                                 "inferiortemporal",
                                                 "isthmuscingulate",
                                                 "lateraloccipital",
                                                 "lateralorbitofrontal",
                                                 "lingual",
                                                 "medialorbitofrontal",
                                                 "middletemporal",
                                                 "parahippocampal",
                                                 "paracentral",
                                                 "parsopercularis",
                                                 "parsorbitalis",
                                                 "parstriangularis",
                                                 "pericalcarine",
                                                 "postcentral",
                                                 "posteriorcingulate",
                                                 "precentral",
                                                 "precuneus",
                                                 "rostralanteriorcingulate",
                                                 "rostralmiddlefrontal",
                                                 "superiorfrontal",
                                                 "superiorparietal",
                                                 "superiortemporal",
                                                 "supramarginal",
                                                 "frontalpole",
                                                 "temporalpole",
                                                 "transversetemporal",
                                                 "insula"};
  return names;
}

std::vector<EffectSize> parse_effect_table(const std::string& csv, const std::string& path,
                                           const std::string& prefix) {
  // '#' lines become blank lines (skipped by the table parser), so the line numbers in errors stay the
  // file's.
  std::string text = csv;
  std::vector<int> data_lines;  // line number of each non-blank, non-comment line: the header, then the rows
  {
    size_t pos = 0;
    int lineno = 0;
    while (pos < text.size()) {
      size_t end = text.find('\n', pos);
      if (end == std::string::npos) end = text.size();
      ++lineno;
      const size_t first = text.find_first_not_of(" \t\r", pos);
      if (first < end && text[first] == '#')
        std::fill(text.begin() + static_cast<std::ptrdiff_t>(pos),
                  text.begin() + static_cast<std::ptrdiff_t>(end), ' ');
      else if (first < end)
        data_lines.push_back(lineno);
      pos = end + 1;
    }
  }
  const io::TextTable t = io::parse_text_table(text, path);
  const int cs = t.column("Structure") >= 0 ? t.column("Structure") : t.column("region");
  int cd = t.column("d_icv");
  if (cd < 0) cd = t.column("cohen_d");
  if (cd < 0) cd = t.column("d");
  if (cs < 0) throw IoError(path + ": no 'Structure' (or 'region') column");
  if (cd < 0) throw IoError(path + ": no 'd_icv' (or 'cohen_d', 'd') column");
  std::vector<EffectSize> out;
  for (size_t r = 0; r < t.rows.size(); ++r) {
    std::string name = t.rows[r][cs];
    const bool hemi = name.size() > 2 && (name.compare(0, 2, "L_") == 0 || name.compare(0, 2, "R_") == 0);
    if (hemi && name.compare(0, prefix.size(), prefix) != 0) continue;
    if (hemi) name = name.substr(2);
    char* end = nullptr;
    const double d = std::strtod(t.rows[r][cd].c_str(), &end);
    const int line = r + 1 < data_lines.size() ? data_lines[r + 1] : static_cast<int>(r) + 2;
    if (t.rows[r][cd].empty() || *end || !std::isfinite(d))
      throw IoError(path + ": line " + std::to_string(line) + ": Cohen's d '" + t.rows[r][cd] + "' of " +
                    name + " is not a number");
    out.push_back({name, d});
  }
  if (out.empty()) throw IoError(path + ": no rows for hemisphere prefix " + prefix);
  return out;
}

std::vector<EffectSize> read_effect_table(const std::string& path, const std::string& prefix) {
  const std::string builtin = builtin_effect_table(path);
  if (!builtin.empty())
    return parse_effect_table(
        builtin, path + " (compiled-in table from " + builtin_effect_table_source(path) + ")", prefix);
  return parse_effect_table(io::read_file_bytes(path), path, prefix);
}

bool synth_effect_planted(const EffectSize& e, const SynthCohortOptions& o) {
  return std::abs(e.d) >= o.min_abs_d && e.d * o.effect_scale != 0;
}

std::vector<std::string> write_synth_cohort(const std::string& dir, const SynthOptions& base,
                                            const SynthCohortOptions& o) {
  check_synth_options(base);
  check_subject_options(o.subject);
  if (o.subjects < 1 || o.subjects > 100000)
    throw InvalidInputError("synth: --cohort must be in 1 .. 100000");
  for (const auto& [name, x, lo, hi] : std::vector<std::tuple<const char*, double, double, double>>{
           {"--patients", o.patient_fraction, 0, 1},
           {"--min-d", o.min_abs_d, 0, 10},
           {"--effect-scale", o.effect_scale, -100, 100},
           {"--thickness-sd", o.thickness_sd, 0, 5},
           {"noise", o.noise, 0, 5},
           {"age_slope", o.age_slope, -1, 1}})
    if (!std::isfinite(x) || x < lo || x > hi)
      throw InvalidInputError(std::string("synth: ") + name + " " + std::to_string(x) + " is out of range [" +
                              std::to_string(lo) + ", " + std::to_string(hi) + "]");
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "truth", ec);
  if (ec) throw IoError(dir + ": cannot create folder: " + ec.message());

  const bool given = !o.base_surface.empty();
  SynthSurface b;
  if (given) {
    b.mesh = io::read_surface(o.base_surface).mesh;
    if (o.base_labels.empty())
      throw InvalidInputError("synth: --base needs --base-labels (its parcellation)");
    b.labels = io::read_labels(o.base_labels, b.mesh.num_vertices());
    std::string sphere = o.base_sphere;
    if (sphere.empty()) {
      const std::string name = fs::path(o.base_surface).filename().string();
      const size_t at = name.find("white");
      if (at == std::string::npos)
        throw InvalidInputError("synth: " + o.base_surface +
                                ": name --base-sphere (the surface's name has no 'white' to replace)");
      sphere =
          (fs::path(o.base_surface).parent_path() / (name.substr(0, at) + "sphere" + name.substr(at + 5)))
              .string();
    }
    const Mesh sm = io::read_surface(sphere).mesh;
    if (sm.num_vertices() != b.mesh.num_vertices())
      throw InvalidInputError("synth: " + sphere + ": " + std::to_string(sm.num_vertices()) +
                              " vertices, the base " + std::to_string(b.mesh.num_vertices()));
    b.sphere = sm.V.rowwise().normalized();
  } else {
    b = synth_hemisphere(base);
    rename_dk(b.labels.table);
  }
  // The medial wall (FreeSurfer's and the generator's names, or unlabelled vertices): no thickness, no
  // effect.
  const std::set<int> wall = resolve_cut_labels(b.labels.table, PrepareOptions{});
  auto on_wall = [&](int id) { return id < 0 || wall.count(id) > 0; };
  // Effects per region id of the base.
  std::map<int, double> effect_mm;  // planted regions only
  std::string effects_csv = "region,cohen_d,planted,effect_mm\n";
  for (const auto& e : o.effects) {
    const LabelEntry* le = b.labels.table.find(e.region);
    const bool planted = le && (given ? !on_wall(le->id) : le->id != 0) && synth_effect_planted(e, o);
    const double mm = planted ? e.d * o.effect_scale * o.thickness_sd : 0.0;
    if (planted) effect_mm[le->id] = mm;
    effects_csv +=
        e.region + "," + csv_number(e.d) + "," + (planted ? "1" : "0") + "," + csv_number(mm) + "\n";
  }
  io::write_file_atomic(dir + "/truth/effects.csv", effects_csv);

  std::mt19937_64 rng(o.seed * 0x9E3779B97F4A7C15ull + 101);
  const Field population(rng, 16, 2.5);
  const int n = o.subjects, patients = static_cast<int>(std::lround(n * o.patient_fraction));
  std::vector<double> age(n);
  std::vector<int> sex(n);
  std::normal_distribution<double> age_dist(62, 8);
  std::bernoulli_distribution sex_dist(0.5);
  for (int i = 0; i < n; ++i)
    age[i] = std::clamp(std::round(age_dist(rng) * 10) / 10, 40.0, 90.0), sex[i] = sex_dist(rng);

  // Writes the per-vertex files of one surface; labels_at: the base region at each vertex's true parameter.
  auto write_fields = [&](const std::string& sdir, const Mesh& white, const Eigen::MatrixX3d& truth_sphere,
                          const Eigen::VectorXi& base_region, const Eigen::VectorXi& own_label, int index) {
    std::mt19937_64 srng(o.seed * 0xD1B54A32D192ED03ull + 977 * static_cast<std::uint64_t>(index + 1));
    const Field own(srng, 14, 3.0);
    std::normal_distribution<double> unit(0, 1), noise(0, o.noise);
    const double offset = index < 0 ? 0.0 : 0.6 * o.thickness_sd * unit(srng);
    const bool patient = index >= n - patients && index >= 0;
    const double age_term = index < 0 ? 0.0 : o.age_slope * (age[index] - 60);
    const int nv = white.num_vertices();
    Eigen::VectorXd th(nv), planted = Eigen::VectorXd::Zero(nv);
    for (int v = 0; v < nv; ++v) {
      const Eigen::Vector3d q = truth_sphere.row(v);
      // Zero on the subject's own medial wall (as FreeSurfer writes it), the effect by the true base region.
      if (given ? on_wall(own_label[v]) : own_label[v] <= 0) {
        th[v] = 0;
        continue;
      }
      double t = 2.5 + 0.45 * population(q) + age_term;
      if (index >= 0) t += offset + 0.8 * o.thickness_sd * own(q) + noise(srng);
      if (patient) {
        auto it = effect_mm.find(base_region[v]);
        if (it != effect_mm.end()) t += it->second, planted[v] = 1;
      }
      th[v] = std::max(0.3, t);
    }
    const Eigen::MatrixX3d nrm = vertex_normals(white);
    Mesh pial{white.V, white.F};
    for (int v = 0; v < nv; ++v) pial.V.row(v) += th[v] * nrm.row(v);
    const std::string surf = sdir + "/surf/";
    io::write_surface(surf + "lh.pial", io::SurfaceFile{pial, {}, {}, {}});
    io::write_values(surf + "lh.thickness", th, "thickness");
    io::write_values(surf + "lh.curv", cotangent_mean_curvature(white), "curv");
    io::write_values(surf + "lh.sulc", sulcal_depth(white), "sulc");
    io::write_values(surf + "lh.area", vertex_areas(white), "area");
    return planted;
  };

  // The template: the base with population-mean fields.
  {
    Eigen::VectorXi region = b.labels.ids;
    write_synth_subject(dir + "/base", b, nullptr, SynthFormat::FreeSurfer);
    write_fields(dir + "/base", b.mesh, b.sphere, region, b.labels.ids, -1);
  }
  std::vector<std::string> ids(n);
  std::vector<std::string> rows(n);
  std::atomic<int> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto work = [&] {
    for (int i; (i = next++) < n;) {
      try {
        SubjectOptions so = o.subject;
        so.seed = o.subject.seed + 1000 * static_cast<std::uint64_t>(i + 1);
        SynthSubject s = given ? synth_subject_from(b, so) : synth_subject(base, so);
        if (!given) rename_dk(s.surface.labels.table);
        char name[32];
        std::snprintf(name, sizeof name, "sub-%03d", i + 1);
        ids[i] = name;
        const std::string sdir = dir + "/" + name;
        const auto files = write_synth_subject(sdir, s.surface, &s, SynthFormat::FreeSurfer);
        // The base region at each subject vertex's true position (not the subject's own, flipped, labels).
        const Correspondence c =
            sphere_correspondence(Mesh{s.truth_sphere, s.surface.mesh.F}, Mesh{b.sphere, b.mesh.F});
        const Eigen::VectorXi region = c.transfer_labels(b.labels.ids);
        const Eigen::VectorXd planted =
            write_fields(sdir, s.surface.mesh, s.truth_sphere, region, s.surface.labels.ids, i);
        io::write_values(dir + "/truth/" + name + ".planted.csv", planted, "planted");
        const auto shown = [&](const std::string& p) {
          return o.named_dir.empty() || p.compare(0, dir.size(), dir) != 0
                     ? p
                     : o.named_dir + p.substr(dir.size());
        };
        rows[i] = std::string(name) + "," + (i >= n - patients ? "1" : "0") + "," + shown(files[0]) + "," +
                  shown(files[1]) + "," + shown(sdir + "/surf/lh.thickness") + "," +
                  std::to_string(s.flips_measured) + "\n";
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error)
          error = std::current_exception();  // rethrown with its type (InvalidInputError, IoError, ...)
      }
    }
  };
  const int threads = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 2);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  io::TextTable participants{{"participant_id", "group", "age", "sex"}, {}};
  std::string cohort_csv = "subject,group,surface,labels,thickness,flips_measured\n";
  for (int i = 0; i < n; ++i) {
    participants.rows.push_back(
        {ids[i], i >= n - patients ? "patient" : "control", csv_number(age[i]), sex[i] ? "F" : "M"});
    cohort_csv += rows[i];
  }
  io::write_file_atomic(dir + "/participants.tsv", io::serialize_tsv(participants));
  io::write_file_atomic(dir + "/cohort.csv", cohort_csv);
  return ids;
}

}  // namespace gcmap
