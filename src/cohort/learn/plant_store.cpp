#include "gcmap/cohort/learn/plant_store.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <sstream>
#include <vector>

#include "gcmap/cohort/learn/features.hpp"
#include "gcmap/cohort/learn/group_stats.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/synth/synth_cohort.hpp"
#include "gcmap/util/number_format.hpp"

namespace gcmap::learn {

namespace {

// The Desikan-Killiany names by the index of aparc_fsa5.csv: FreeSurfer's colour-table order, i.e. the 34
// cortical regions (synth's list) with the medial wall "unknown" at 0 and "corpuscallosum" at 4.
const std::vector<std::string>& aparc_index_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n{"unknown"};
    n.insert(n.end(), desikan_killiany_names().begin(), desikan_killiany_names().end());
    n.insert(n.begin() + 4, "corpuscallosum");
    return n;
  }();
  return names;
}

// The non-empty cells of a CSV line (the ENIGMA tables have no empty cells before the d column).
std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

void PlantStoreOptions::validate() const {
  if (subjects < 4 || subjects > 100000)
    throw InvalidInputError("cohort plant-store: --subjects must be in 4 .. 100000");
  if (!std::isfinite(scale) || std::abs(scale) > 100)
    throw InvalidInputError("cohort plant-store: --scale " + std::to_string(scale) +
                            " is not a finite number in -100 .. 100");
  if (!std::isfinite(noise_sd) || !(noise_sd > 0) || noise_sd > 10)
    throw InvalidInputError("cohort plant-store: --noise " + std::to_string(noise_sd) +
                            " is not in (0, 10] mm");
}

PlantedStore plant_store(const PlantStoreOptions& a) {
  a.validate();
  PlantedStore out;
  CohortStore& c = out.cohort;
  const io::SurfaceFile sf = io::read_surface(a.surface);
  const int V = sf.mesh.num_vertices();
  c.template_mesh = sf.mesh;
  Eigen::VectorXi& labels = c.template_labels.ids;
  labels.resize(V);
  {
    std::istringstream in(io::read_file_bytes(a.labels));
    std::string line;
    for (int v = 0; v < V; ++v) {
      if (!std::getline(in, line)) throw IoError(a.labels + ": fewer than " + std::to_string(V) + " lines");
      int l = -1;
      const std::string t = line.substr(0, line.find_last_not_of(" \t\r") + 1);
      const auto r = std::from_chars(t.data(), t.data() + t.size(), l);
      if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size() || l < 0 || l > 35)
        throw IoError(a.labels + ": line " + std::to_string(v + 1) + ": index " + line + " outside 0..35");
      labels(v) = l;
    }
  }
  const std::vector<std::string>& dk = aparc_index_names();
  for (int i = 0; i <= 35; ++i) c.template_labels.table.entries.push_back(make_label_entry(i, dk[i]));
  std::map<std::string, double> d_of;
  {
    std::istringstream in(io::read_file_bytes(a.effects));
    std::string line;
    std::getline(in, line);  // the header
    while (std::getline(in, line)) {
      const std::vector<std::string> cells = cells_of(line);
      if (cells.size() < 3 || cells[1].rfind("L_", 0) != 0) continue;
      char* end = nullptr;
      const double d = std::strtod(cells[2].c_str(), &end);
      if (cells[2].empty() || *end || !std::isfinite(d))
        throw IoError(a.effects + ": " + cells[1] + ": Cohen's d '" + cells[2] + "' is not a number");
      d_of[cells[1].substr(2)] = d;
    }
  }
  Eigen::VectorXd dv = Eigen::VectorXd::Zero(V);
  for (int v = 0; v < V; ++v) {
    const auto it = d_of.find(dk[labels(v)]);
    if (it != d_of.end()) dv(v) = it->second * a.scale;
  }
  const auto edges = mesh_edges(c.template_mesh.F, V);
  std::mt19937_64 rng(a.seed);
  std::normal_distribution<double> N(0, 1);
  const int S = a.subjects;
  Eigen::MatrixXd noise(V, S);
  for (int v = 0; v < V; ++v)
    for (int s = 0; s < S; ++s) noise(v, s) = N(rng);
  // Smooth like real thickness, then back to unit sd so that d stays in units of the vertex noise.
  noise = smooth_on_mesh(noise, edges, 3);
  noise /= std::sqrt(noise.array().square().mean());
  c.attributes = {"thickness", "region"};
  c.data.assign(2, Eigen::MatrixXf(S, V));
  std::vector<double>& age = c.covariates["age"];
  std::vector<double>& sex = c.covariates["sex"];
  age.resize(S), sex.resize(S);
  for (int s = 0; s < S; ++s) {
    char id[32];
    std::snprintf(id, sizeof id, "sub-%03d", s + 1);
    c.subject_ids.push_back(id);
    const int g = s % 2;
    c.groups.push_back(g ? "patient" : "control");
    age[s] = 50 + 10 * N(rng);
    sex[s] = s % 3 == 0;
    for (int v = 0; v < V; ++v) {
      const bool wall = labels(v) == 0;
      c.data[0](s, v) = wall ? std::nanf("")
                             : static_cast<float>(2.5 + a.noise_sd * (noise(v, s) + (g ? dv(v) : 0.0)) -
                                                  0.005 * (age[s] - 50));
      c.data[1](s, v) = wall ? std::nanf("") : static_cast<float>(labels(v));
    }
  }
  c.status = Eigen::VectorXi::Ones(S);
  c.template_name = "fsaverage5";
  out.truth = "region,cohen_d,planted\n";
  for (int i = 1; i <= 35; ++i) {
    const auto it = d_of.find(dk[i]);
    const double d = it == d_of.end() ? 0.0 : it->second * a.scale;
    out.truth.append(dk[i])
        .append(",")
        .append(util::format_double(d))
        .append(std::abs(d) >= 0.2 ? ",1\n" : ",0\n");
  }
  return out;
}

}  // namespace gcmap::learn
