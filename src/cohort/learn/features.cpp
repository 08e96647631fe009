#include "gcmap/cohort/learn/features.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <map>
#include <sstream>

#include "gcmap/cohort/learn/group_stats.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/util/number_format.hpp"

namespace gcmap::learn {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return s;
}

}  // namespace

GroupNames GroupNames::parse(const std::string& text) {
  GroupNames g;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const std::string cls = eq == std::string::npos ? "" : lower(item.substr(0, eq)),
                      value = eq == std::string::npos ? "" : item.substr(eq + 1);
    const int c = cls == "control" ? 0 : cls == "patient" ? 1 : cls == "drop" ? -1 : -2;
    if (c == -2 || value.empty())
      throw InvalidInputError("--groups: '" + item + "' is not control=VALUE, patient=VALUE or drop=VALUE");
    g.names[lower(value)] = c;
  }
  return g;
}

int group_class(const std::string& value, const GroupNames& names) {
  const std::string l = lower(value);
  if (const auto it = names.names.find(l); it != names.names.end()) return it->second;
  for (const char* c : {"control", "controls", "hc", "cn", "nc", "healthy", "ctrl", "0"})
    if (l == c) return 0;
  for (const char* p : {"patient", "patients", "case", "cases", "ad", "pt", "1"})
    if (l == p) return 1;
  return -2;
}

Usable usable_subjects(const CohortStore& c, const GroupNames& names) {
  Usable u;
  std::vector<int> y;
  std::map<std::string, int> unknown;
  int count[2] = {0, 0};
  for (int s = 0; s < c.subjects(); ++s) {
    if (c.status.size() && c.status(s) != 1) continue;
    if (!c.template_name.empty() && c.subject_ids[static_cast<size_t>(s)] == c.template_name)
      continue;  // the reference
    const std::string& g = c.groups[static_cast<size_t>(s)];
    const int k = group_class(g, names);
    if (k == -2) ++unknown[g];
    if (k < 0) continue;
    u.rows.push_back(s);
    y.push_back(k);
    ++count[k];
  }
  if (!unknown.empty()) {
    std::string list, example;
    for (const auto& [g, n] : unknown)
      list += (list.empty() ? "'" : ", '") + g + "' (" + std::to_string(n) + " subjects)";
    throw InvalidInputError(
        "the group values " + list +
        " name neither a control nor a patient; map them with --groups, e.g. --groups control=" +
        unknown.begin()->first + ",patient=VALUE (drop=VALUE leaves a group out)");
  }
  if (count[0] == 0 || count[1] == 0)
    throw InvalidInputError(
        "the cohort has " + std::to_string(count[0]) + " controls and " + std::to_string(count[1]) +
        " patients (done subjects): both groups are needed; map the group values with --groups");
  u.y = Eigen::Map<const Eigen::VectorXi>(y.data(), static_cast<Eigen::Index>(y.size()));
  return u;
}

Eigen::MatrixXd smooth_on_mesh(const Eigen::MatrixXd& values, const std::vector<std::pair<int, int>>& edges,
                               int iterations) {
  Eigen::MatrixXd cur = values;
  for (int it = 0; it < iterations; ++it) {
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(cur.rows(), cur.cols());
    Eigen::MatrixXd cnt = Eigen::MatrixXd::Zero(cur.rows(), cur.cols());
    auto add = [&](int to, int from) {
      for (Eigen::Index k = 0; k < cur.cols(); ++k)
        if (std::isfinite(cur(from, k))) sum(to, k) += cur(from, k), cnt(to, k) += 1;
    };
    for (Eigen::Index v = 0; v < cur.rows(); ++v) add(static_cast<int>(v), static_cast<int>(v));
    for (auto [a, b] : edges) add(a, b), add(b, a);
    for (Eigen::Index v = 0; v < cur.rows(); ++v)
      for (Eigen::Index k = 0; k < cur.cols(); ++k)
        if (std::isfinite(cur(v, k))) cur(v, k) = sum(v, k) / cnt(v, k);
  }
  return cur;
}

namespace {

std::vector<int> attribute_indices(const CohortStore& c, const std::vector<std::string>& names,
                                   bool drop_region) {
  std::vector<int> a;
  if (names.empty() || (names.size() == 1 && names[0] == "all")) {
    for (size_t i = 0; i < c.attributes.size(); ++i)
      if (!(drop_region && c.attributes[i] == "region")) a.push_back(static_cast<int>(i));
  } else {
    for (const auto& n : names)
      if (!(drop_region && n == "region")) a.push_back(c.attribute(n));
  }
  if (a.empty()) throw InvalidInputError("features: no attribute chosen");
  return a;
}

void check_rows(const CohortStore& c, const std::vector<int>& rows) {
  for (int r : rows)
    if (r < 0 || r >= c.subjects())
      throw InvalidInputError("features: subject row " + std::to_string(r) + " out of range");
}

bool ignored_region_name(const std::string& n) {
  std::string l = n;
  std::transform(l.begin(), l.end(), l.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return l == "unknown" || l == "medialwall" || l == "medial_wall" || l == "???" || l == "corpuscallosum";
}

// Regions of the template: (id, name, vertices).
struct Region {
  int id;
  std::string name;
  std::vector<int> vertices;
};

std::vector<Region> regions(const CohortStore& c) {
  std::map<int, std::vector<int>> by;
  const Eigen::VectorXi& labels = c.template_labels.ids;
  for (Eigen::Index v = 0; v < labels.size(); ++v)
    if (labels(v) >= 0) by[labels(v)].push_back(static_cast<int>(v));
  std::vector<Region> out;
  for (auto& [id, vs] : by) {
    const LabelEntry* e = c.template_labels.table.find(id);
    const std::string name = e ? e->name : "label" + std::to_string(id);
    if (ignored_region_name(name)) continue;
    out.push_back({id, name, vs});
  }
  return out;
}

}  // namespace

FeatureSet type1_features(const CohortStore& c, const std::vector<int>& rows,
                          const std::vector<std::string>& names, int smoothing) {
  check_rows(c, rows);
  const std::vector<int> attrs = attribute_indices(c, names, false);
  const int V = c.vertices();
  const auto edges = smoothing > 0 ? mesh_edges(c.template_mesh.F, V) : std::vector<std::pair<int, int>>{};
  // Per attribute: the rows' values (n×V), smoothed per subject.
  std::vector<Eigen::MatrixXd> vals;
  for (int a : attrs) {
    Eigen::MatrixXd M(static_cast<Eigen::Index>(rows.size()), V);
    for (size_t i = 0; i < rows.size(); ++i)
      M.row(static_cast<Eigen::Index>(i)) = c.data[static_cast<size_t>(a)].row(rows[i]).cast<double>();
    if (smoothing > 0) M = smooth_on_mesh(M.transpose(), edges, smoothing).transpose();
    vals.push_back(std::move(M));
  }
  FeatureSet f;
  std::vector<std::pair<int, int>> cols;  // (attribute slot, vertex)
  for (size_t k = 0; k < attrs.size(); ++k)
    for (int v = 0; v < V; ++v)
      if (vals[k].col(v).allFinite()) cols.emplace_back(static_cast<int>(k), v);
  f.X.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(cols.size()));
  for (size_t j = 0; j < cols.size(); ++j) {
    f.X.col(static_cast<Eigen::Index>(j)) = vals[static_cast<size_t>(cols[j].first)].col(cols[j].second);
    f.names.push_back(c.attributes[static_cast<size_t>(attrs[static_cast<size_t>(cols[j].first)])] + "@" +
                      std::to_string(cols[j].second));
  }
  for (int r : rows) f.ids.push_back(c.subject_ids[static_cast<size_t>(r)]);
  if (f.X.cols() == 0)
    throw InvalidInputError("type 1 features: no template vertex is finite in every subject");
  return f;
}

bool has_template_row(const CohortStore& c) {
  for (int s = 0; s < c.subjects(); ++s)
    if (!c.template_name.empty() && c.subject_ids[static_cast<size_t>(s)] == c.template_name) return true;
  return false;
}

FeatureSet type2_features(const CohortStore& c, const std::vector<int>& rows,
                          const std::vector<std::string>& names, const Type2Options& o) {
  check_rows(c, rows);
  check_rows(c, o.reference_rows);
  const std::vector<int> attrs = attribute_indices(c, names, false);
  const std::vector<Region> regs = regions(c);
  const int V = c.vertices();
  int tmpl = -1;
  for (int s = 0; s < c.subjects(); ++s)
    if (!c.template_name.empty() && c.subject_ids[static_cast<size_t>(s)] == c.template_name) tmpl = s;
  std::vector<int> ref_rows = o.reference_rows;
  if (tmpl < 0 && ref_rows.empty()) {
    const Usable u = usable_subjects(c);
    for (size_t i = 0; i < u.rows.size(); ++i)
      if (u.y(static_cast<Eigen::Index>(i)) == 0) ref_rows.push_back(u.rows[i]);
  }
  if (tmpl < 0 && ref_rows.empty())
    throw InvalidInputError("type 2 features: no reference (no template row and no control)");
  FeatureSet f;
  f.X.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(regs.size() * attrs.size()));
  Eigen::Index col = 0;
  for (const Region& r : regs)
    for (int a : attrs) {
      const std::string& an = c.attributes[static_cast<size_t>(a)];
      f.names.push_back(r.name + ":" + an);
      const Eigen::MatrixXf& D = c.data[static_cast<size_t>(a)];
      Eigen::VectorXd ref(V);
      if (an != "region") {
        for (int v : r.vertices) {
          if (tmpl >= 0) {
            ref(v) = D(tmpl, v);
          } else {
            double s = 0;
            int n = 0;
            for (int k : ref_rows)
              if (std::isfinite(D(k, v))) s += D(k, v), ++n;
            ref(v) = n ? s / n : std::nan("");
          }
        }
      }
      for (size_t i = 0; i < rows.size(); ++i) {
        double d = 0;
        for (int v : r.vertices) {
          const double x = D(rows[i], v);
          if (!std::isfinite(x)) continue;
          if (an == "region") {
            d += static_cast<int>(std::lround(x)) != c.template_labels.ids(v) ? 1.0 : 0.0;
          } else if (std::isfinite(ref(v))) {
            d += o.kind == Type2Kind::Squared ? (ref(v) - x) * (ref(v) - x) : x - ref(v);
          }
        }
        f.X(static_cast<Eigen::Index>(i), col) = d;
      }
      ++col;
    }
  for (int r : rows) f.ids.push_back(c.subject_ids[static_cast<size_t>(r)]);
  if (f.X.cols() == 0) throw InvalidInputError("type 2 features: the template has no labelled region");
  return f;
}

FeatureSet regional_means(const CohortStore& c, const std::vector<int>& rows,
                          const std::vector<std::string>& names) {
  check_rows(c, rows);
  const std::vector<int> attrs = attribute_indices(c, names, true);
  const std::vector<Region> regs = regions(c);
  FeatureSet f;
  f.X.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(regs.size() * attrs.size()));
  Eigen::Index col = 0;
  for (const Region& r : regs)
    for (int a : attrs) {
      f.names.push_back(r.name + ":" + c.attributes[static_cast<size_t>(a)]);
      const Eigen::MatrixXf& D = c.data[static_cast<size_t>(a)];
      for (size_t i = 0; i < rows.size(); ++i) {
        double s = 0;
        int n = 0;
        for (int v : r.vertices)
          if (std::isfinite(D(rows[i], v))) s += D(rows[i], v), ++n;
        f.X(static_cast<Eigen::Index>(i), col) = n ? s / n : std::nan("");
      }
      ++col;
    }
  for (int r : rows) f.ids.push_back(c.subject_ids[static_cast<size_t>(r)]);
  return f;
}

namespace {

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r\"");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\"");
  return s.substr(b, e - b + 1);
}

Csv read_csv_strings(const std::string& path) {
  const std::string bytes = io::read_file_bytes(path);
  Csv c;
  std::istringstream in(bytes);
  std::string line;
  size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (trim(line).empty()) continue;
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) cells.push_back(trim(cell));
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    if (c.header.empty()) {
      c.header = cells;
      continue;
    }
    if (cells.size() != c.header.size())
      throw IoError(path + ": line " + std::to_string(lineno) + " has " + std::to_string(cells.size()) +
                    " cells, the header " + std::to_string(c.header.size()));
    c.rows.push_back(std::move(cells));
  }
  if (c.header.size() < 2 || c.rows.empty())
    throw IoError(path + ": needs a header and at least one row of an id and values");
  return c;
}

double number(const std::string& s, const std::string& path, const std::string& row, const std::string& col) {
  double v = 0;
  const char* b = s.data();
  const auto r = std::from_chars(b, b + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != b + s.size() || !std::isfinite(v))
    throw IoError(path + ": subject " + row + ", column " + col + ": '" + s + "' is not a finite number");
  return v;
}

}  // namespace

SubjectTable read_subject_table(const std::string& features_csv, const std::string& covariates_csv,
                                const std::string& group_column, const GroupNames& groups) {
  const Csv feat = read_csv_strings(features_csv);
  SubjectTable t;
  std::map<std::string, size_t> seen;
  for (size_t i = 0; i < feat.rows.size(); ++i)
    if (!seen.emplace(feat.rows[i][0], i).second)
      throw IoError(features_csv + ": subject " + feat.rows[i][0] + " appears twice");
  constexpr int kMissing = -9;
  std::vector<int> y(feat.rows.size(), kMissing);
  std::vector<std::vector<double>> cov(feat.rows.size());
  size_t gcol_feat = 0;
  for (size_t j = 1; j < feat.header.size(); ++j)
    if (feat.header[j] == group_column) gcol_feat = j;
  auto parse_group = [&](const std::string& s, const std::string& path, const std::string& id) {
    const int g = group_class(s, groups);
    if (g == -2)
      throw IoError(path + ": subject " + id + ": " + group_column + " is '" + s +
                    "', neither a control (0, control, HC, CN) nor a patient (1, patient, case, AD); map it "
                    "with --groups "
                    "control=VALUE,patient=VALUE (drop=VALUE leaves it out)");
    return g;
  };
  if (!covariates_csv.empty()) {
    const Csv cv = read_csv_strings(covariates_csv);
    size_t gcol = 0;
    for (size_t j = 1; j < cv.header.size(); ++j)
      if (cv.header[j] == group_column) gcol = j;
    if (!gcol) throw IoError(covariates_csv + ": no column '" + group_column + "'");
    for (size_t j = 1; j < cv.header.size(); ++j)
      if (j != gcol) t.covariate_names.push_back(cv.header[j]);
    for (const auto& row : cv.rows) {
      auto it = seen.find(row[0]);
      if (it == seen.end()) continue;
      y[it->second] = parse_group(row[gcol], covariates_csv, row[0]);
      for (size_t j = 1; j < row.size(); ++j)
        if (j != gcol)
          cov[it->second].push_back(row[j].empty() ? std::nan("")
                                                   : number(row[j], covariates_csv, row[0], cv.header[j]));
    }
    for (size_t i = 0; i < feat.rows.size(); ++i)
      if (y[i] == kMissing)
        throw IoError(covariates_csv + ": no row for subject " + feat.rows[i][0] + " of " + features_csv);
  } else {
    if (!gcol_feat) throw IoError(features_csv + ": no column '" + group_column + "' and no covariate table");
    for (size_t i = 0; i < feat.rows.size(); ++i)
      y[i] = parse_group(feat.rows[i][gcol_feat], features_csv, feat.rows[i][0]);
  }
  std::vector<size_t> fcols, kept;  // kept: the rows not left out with drop=
  for (size_t j = 1; j < feat.header.size(); ++j)
    if (j != gcol_feat) fcols.push_back(j);
  for (size_t i = 0; i < feat.rows.size(); ++i)
    if (y[i] >= 0) kept.push_back(i);
  int count[2] = {0, 0};
  for (size_t i : kept) ++count[y[i]];
  if (count[0] == 0 || count[1] == 0)
    throw IoError((covariates_csv.empty() ? features_csv : covariates_csv) + ": column " + group_column +
                  " holds " + std::to_string(count[0]) + " controls and " + std::to_string(count[1]) +
                  " patients: both are needed");
  t.features.X.resize(static_cast<Eigen::Index>(kept.size()), static_cast<Eigen::Index>(fcols.size()));
  for (size_t j : fcols) t.features.names.push_back(feat.header[j]);
  std::vector<int> yk;
  for (size_t r = 0; r < kept.size(); ++r) {
    const size_t i = kept[r];
    t.features.ids.push_back(feat.rows[i][0]);
    yk.push_back(y[i]);
    for (size_t k = 0; k < fcols.size(); ++k)
      t.features.X(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) =
          number(feat.rows[i][fcols[k]], features_csv, feat.rows[i][0], feat.header[fcols[k]]);
  }
  t.y = Eigen::Map<const Eigen::VectorXi>(yk.data(), static_cast<Eigen::Index>(yk.size()));
  t.covariates.resize(static_cast<Eigen::Index>(kept.size()),
                      static_cast<Eigen::Index>(t.covariate_names.size()));
  for (size_t r = 0; r < kept.size(); ++r)
    for (size_t k = 0; k < t.covariate_names.size(); ++k)
      t.covariates(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = cov[kept[r]][k];
  return t;
}

void write_feature_csv(const std::string& path, const FeatureSet& f, const Eigen::VectorXi& y) {
  std::string out = "id,group";
  for (const auto& n : f.names) out += "," + n;
  out += "\n";
  for (Eigen::Index i = 0; i < f.X.rows(); ++i) {
    out += (static_cast<size_t>(i) < f.ids.size() ? f.ids[static_cast<size_t>(i)] : std::to_string(i)) + "," +
           std::to_string(y(i));
    for (Eigen::Index j = 0; j < f.X.cols(); ++j) out += "," + util::format_double(f.X(i, j));
    out += "\n";
  }
  io::write_file_atomic(path, out);
}

}  // namespace gcmap::learn
