#include "gcmap/cohort/stats/glm.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "gcmap/errors.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/io/text_table.hpp"

namespace gcmap::stats {

namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r\n"), b = s.find_last_not_of(" \t\r\n");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

bool parse_number(const std::string& s, double& x) {
  if (s.empty()) return false;
  char* end = nullptr;
  x = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(x);
}

// The statistic of a contrast for every column of E, from a QR of the design.
struct Fitter {
  Eigen::MatrixXd Q;     // S×p orthonormal basis of the design
  Eigen::MatrixXd Rinv;  // p×p
  Eigen::MatrixXd G;  // k×p: t: c·R⁻¹ / √(c (XᵀX)⁻¹ cᵀ); F: L⁻¹ C R⁻¹ with L Lᵀ = C (XᵀX)⁻¹ Cᵀ
  bool f_test = false;
};

Fitter make_fitter(const Eigen::MatrixXd& X, const Eigen::MatrixXd& C) {
  const Eigen::Index p = X.cols();
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(X);
  Fitter f;
  f.Q = qr.householderQ() * Eigen::MatrixXd::Identity(X.rows(), p);
  const Eigen::MatrixXd R = qr.matrixQR().topRows(p).triangularView<Eigen::Upper>();
  const double scale = std::max(1.0, R.cwiseAbs().maxCoeff());
  for (Eigen::Index i = 0; i < p; ++i)
    if (!(std::abs(R(i, i)) > 1e-10 * scale))
      throw InvalidInputError("linear model: the design matrix is rank deficient (column " +
                              std::to_string(i + 1) + " depends on the others)");
  f.Rinv = R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
  const Eigen::MatrixXd A = C * f.Rinv;  // k×p
  f.f_test = C.rows() > 1;
  if (!f.f_test) {
    f.G = A / std::sqrt(A.squaredNorm());
  } else {
    const Eigen::LLT<Eigen::MatrixXd> llt(A * A.transpose());
    f.G = llt.matrixL().solve(A);
  }
  return f;
}

// stat per column of E (ss: squared column norms of E), beta when asked.
void statistics(const Fitter& f, const Eigen::MatrixXd& E, const Eigen::RowVectorXd& ss, int df2,
                Eigen::VectorXd& stat, Eigen::MatrixXd* beta = nullptr) {
  const Eigen::MatrixXd B = f.Q.transpose() * E;  // p×V
  const Eigen::MatrixXd GB = f.G * B;             // k×V
  const Eigen::RowVectorXd rss = ss - B.colwise().squaredNorm();
  const auto k = static_cast<double>(f.G.rows());
  stat.resize(E.cols());
  for (Eigen::Index v = 0; v < E.cols(); ++v) {
    const double s2 = std::max(0.0, rss(v)) / df2;
    if (!f.f_test)
      stat(v) = s2 > 0 ? GB(0, v) / std::sqrt(s2) : 0.0;
    else
      stat(v) = s2 > 0 ? GB.col(v).squaredNorm() / (k * s2) : 0.0;
  }
  if (beta) *beta = f.Rinv * B;
}

std::vector<char> finite_columns(const Eigen::MatrixXd& Y) {
  std::vector<char> ok(static_cast<size_t>(Y.cols()), 1);
  for (Eigen::Index v = 0; v < Y.cols(); ++v) ok[static_cast<size_t>(v)] = Y.col(v).allFinite();
  return ok;
}

using Csr = learn::VertexAdjacency;

std::vector<Cluster> clusters_with(const Eigen::VectorXd& stat, double thr, bool two_sided, const Csr& g,
                                   const Eigen::VectorXd& area) {
  std::vector<Cluster> out;
  const Eigen::Index n = stat.size();
  std::vector<char> seen(static_cast<size_t>(n), 0);
  std::vector<int> stack;
  for (int sign : {1, -1}) {
    if (sign < 0 && !two_sided) break;
    auto above = [&](int v) { return std::isfinite(stat(v)) && sign * stat(v) > thr; };
    std::fill(seen.begin(), seen.end(), 0);
    for (int s = 0; s < n; ++s) {
      if (seen[static_cast<size_t>(s)] || !above(s)) continue;
      Cluster c;
      c.sign = sign;
      stack.assign(1, s);
      seen[static_cast<size_t>(s)] = 1;
      while (!stack.empty()) {
        const int v = stack.back();
        stack.pop_back();
        c.vertices.push_back(v);
        c.area += area.size() ? area(v) : 1.0;
        if (c.peak < 0 || std::abs(stat(v)) > std::abs(c.peak_stat)) c.peak = v, c.peak_stat = stat(v);
        for (int e = g.start[static_cast<size_t>(v)]; e < g.start[static_cast<size_t>(v) + 1]; ++e) {
          const int w = g.nbr[static_cast<size_t>(e)];
          if (!seen[static_cast<size_t>(w)] && above(w)) seen[static_cast<size_t>(w)] = 1, stack.push_back(w);
        }
      }
      std::sort(c.vertices.begin(), c.vertices.end());
      out.push_back(std::move(c));
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Cluster& a, const Cluster& b) { return a.area > b.area; });
  return out;
}

Eigen::VectorXd tfce_input(const Eigen::VectorXd& stat, bool f_test) {
  if (!f_test) return stat;
  Eigen::VectorXd s(stat.size());
  for (Eigen::Index v = 0; v < stat.size(); ++v)
    s(v) = std::isfinite(stat(v)) ? std::sqrt(std::max(0.0, stat(v))) : stat(v);
  return s;
}

}  // namespace

Design design_from_formula(const std::string& formula, const std::vector<std::string>& groups,
                           const std::vector<std::string>& covariate_names, const Eigen::MatrixXd& covariates,
                           const std::vector<std::string>& ids, const std::string& source) {
  const auto S = static_cast<Eigen::Index>(ids.size());
  std::vector<std::string> terms;
  const std::string whole = trim(formula);
  if (whole.empty() || whole.front() == '+' || whole.back() == '+')
    throw InvalidInputError("formula '" + formula + "': an empty term (terms are joined by '+')");
  std::stringstream ss(formula);
  std::string item;
  while (std::getline(ss, item, '+')) {
    const std::string t = trim(item);
    if (t.empty())
      throw InvalidInputError("formula '" + formula + "': an empty term (terms are joined by '+')");
    if (t == "1" || t == "intercept") continue;
    if (std::find(terms.begin(), terms.end(), t) != terms.end())
      throw InvalidInputError("formula '" + formula + "': the term '" + t + "' is given twice");
    terms.push_back(t);
  }
  Design d;
  d.X.resize(S, 1 + static_cast<Eigen::Index>(terms.size()));
  d.X.col(0).setOnes();
  d.columns = {"intercept"};
  for (size_t k = 0; k < terms.size(); ++k) {
    const std::string& t = terms[k];
    const auto col = static_cast<Eigen::Index>(k + 1);
    d.columns.push_back(t);
    if (t == "group") {
      for (Eigen::Index i = 0; i < S; ++i) {
        const std::string& g = groups[static_cast<size_t>(i)];
        if (g != "control" && g != "patient")
          throw InvalidInputError(source + ": subject " + ids[static_cast<size_t>(i)] + " is in group '" + g +
                                  "' (the term 'group' needs control or patient)");
        d.X(i, col) = g == "patient" ? 1.0 : 0.0;
      }
      continue;
    }
    const auto it = std::find(covariate_names.begin(), covariate_names.end(), t);
    if (it == covariate_names.end()) {
      std::string known = "group";
      for (const auto& n : covariate_names) known += ", " + n;
      throw InvalidInputError(source + ": formula '" + formula + "': no covariate '" + t +
                              "' (known: " + known + ")");
    }
    const auto c = static_cast<Eigen::Index>(it - covariate_names.begin());
    for (Eigen::Index i = 0; i < S; ++i) {
      d.X(i, col) = covariates(i, c);
      if (!std::isfinite(d.X(i, col)))
        throw InvalidInputError(source + ": covariate " + t + " is missing for subject " +
                                ids[static_cast<size_t>(i)]);
    }
  }
  return d;
}

Design read_design_csv(const std::string& path, const std::vector<std::string>& ids) {
  const io::TextTable t = io::read_text_table(path);
  if (t.header.size() < 2)
    throw IoError(path + ": a design matrix needs an id column and at least one regressor");
  std::map<std::string, size_t> row_of;
  for (size_t r = 0; r < t.rows.size(); ++r)
    if (!row_of.emplace(t.rows[r][0], r).second)
      throw IoError(path + ": line " + std::to_string(r + 2) + ": subject " + t.rows[r][0] +
                    " is listed twice");
  Design d;
  d.columns.assign(t.header.begin() + 1, t.header.end());
  d.X.resize(static_cast<Eigen::Index>(ids.size()), static_cast<Eigen::Index>(d.columns.size()));
  for (size_t i = 0; i < ids.size(); ++i) {
    const auto it = row_of.find(ids[i]);
    if (it == row_of.end()) throw IoError(path + ": no row for subject " + ids[i]);
    for (size_t c = 0; c < d.columns.size(); ++c) {
      double x = 0;
      if (!parse_number(trim(t.rows[it->second][c + 1]), x))
        throw IoError(path + ": line " + std::to_string(it->second + 2) + ", column " + d.columns[c] + ": '" +
                      t.rows[it->second][c + 1] + "' is not a finite number");
      d.X(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(c)) = x;
    }
  }
  return d;
}

Eigen::MatrixXd parse_contrast(const std::string& text_in, const Design& d) {
  std::string text = text_in;
  std::error_code ec;
  if (!text.empty() && std::filesystem::is_regular_file(text, ec)) {
    text = io::read_file_bytes(text_in);
    std::replace(text.begin(), text.end(), '\n', ';');
  }
  const auto p = static_cast<Eigen::Index>(d.columns.size());
  std::vector<std::vector<std::string>> rows;
  {
    std::stringstream ss(text);
    std::string row;
    while (std::getline(ss, row, ';')) {
      std::replace(row.begin(), row.end(), ',', ' ');
      std::replace(row.begin(), row.end(), '\t', ' ');
      std::stringstream rs(row);
      std::vector<std::string> cells;
      std::string cell;
      while (rs >> cell) cells.push_back(cell);
      if (!cells.empty()) rows.push_back(cells);
    }
  }
  if (rows.empty()) throw InvalidInputError("contrast '" + text_in + "': empty");
  bool numeric = true;
  for (const auto& r : rows)
    for (const auto& c : r) {
      double x;
      numeric = numeric && parse_number(c, x);
    }
  Eigen::MatrixXd C;
  if (numeric) {
    C.resize(static_cast<Eigen::Index>(rows.size()), p);
    for (size_t r = 0; r < rows.size(); ++r) {
      if (static_cast<Eigen::Index>(rows[r].size()) != p)
        throw InvalidInputError("contrast '" + text_in + "': row " + std::to_string(r + 1) + " has " +
                                std::to_string(rows[r].size()) + " numbers for " + std::to_string(p) +
                                " design columns");
      for (Eigen::Index c = 0; c < p; ++c)
        parse_number(rows[r][static_cast<size_t>(c)], C(static_cast<Eigen::Index>(r), c));
    }
  } else {
    if (rows.size() != 1)
      throw InvalidInputError(
          "contrast '" + text_in +
          "': give column names separated by ',' (an F-test of several) or rows of numbers");
    C = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows[0].size()), p);
    for (size_t r = 0; r < rows[0].size(); ++r) {
      std::string name = rows[0][r];
      double sign = 1;
      if (name[0] == '-' || name[0] == '+') sign = name[0] == '-' ? -1 : 1, name = name.substr(1);
      const auto it = std::find(d.columns.begin(), d.columns.end(), name);
      if (it == d.columns.end()) {
        std::string known;
        for (const auto& n : d.columns) known += (known.empty() ? "" : ", ") + n;
        throw InvalidInputError("contrast '" + text_in + "': no design column '" + name +
                                "' (columns: " + known + ")");
      }
      C(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(it - d.columns.begin())) = sign;
    }
  }
  for (Eigen::Index r = 0; r < C.rows(); ++r)
    if (C.row(r).isZero(0))
      throw InvalidInputError("contrast '" + text_in + "': row " + std::to_string(r + 1) + " is all zero");
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(C);
  const auto sv = svd.singularValues();
  if (sv(sv.size() - 1) <= 1e-10 * sv(0))
    throw InvalidInputError("contrast '" + text_in + "': its rows are linearly dependent");
  return C;
}

GlmFit glm_fit(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& X, const Eigen::MatrixXd& C) {
  if (X.rows() != Y.rows())
    throw InvalidInputError("linear model: the design has " + std::to_string(X.rows()) + " rows for " +
                            std::to_string(Y.rows()) + " subjects");
  if (C.cols() != X.cols() || C.rows() < 1)
    throw InvalidInputError("linear model: the contrast has " + std::to_string(C.cols()) + " columns for " +
                            std::to_string(X.cols()) + " design columns");
  if (!X.allFinite() || !C.allFinite())
    throw InvalidInputError("linear model: the design or the contrast holds a value that is not finite");
  GlmFit r;
  r.df1 = static_cast<int>(C.rows());
  r.df2 = static_cast<int>(Y.rows() - X.cols());
  r.f_test = C.rows() > 1;
  if (r.df2 < 1)
    throw InvalidInputError("linear model: no degrees of freedom left (" + std::to_string(Y.rows()) +
                            " subjects, " + std::to_string(X.cols()) + " regressors)");
  if (C.rows() > X.cols())
    throw InvalidInputError("linear model: the contrast has more rows than the design has columns");
  const Fitter f = make_fitter(X, C);
  const std::vector<char> ok = finite_columns(Y);
  Eigen::MatrixXd Yc = Y;
  for (Eigen::Index v = 0; v < Y.cols(); ++v)
    if (!ok[static_cast<size_t>(v)]) Yc.col(v).setZero();
  statistics(f, Yc, Yc.colwise().squaredNorm(), r.df2, r.stat, &r.beta);
  if (!r.f_test) r.effect = (C * r.beta).row(0).transpose();
  r.p.resize(Y.cols());
  for (Eigen::Index v = 0; v < Y.cols(); ++v) {
    if (!ok[static_cast<size_t>(v)]) {
      r.stat(v) = std::nan("");
      r.beta.col(v).setConstant(std::nan(""));
      if (!r.f_test) r.effect(v) = std::nan("");
    }
    r.p(v) =
        r.f_test ? learn::f_upper_p(r.stat(v), r.df1, r.df2) : learn::student_t_two_sided_p(r.stat(v), r.df2);
  }
  return r;
}

double critical_value(double p, bool f_test, int df1, int df2) {
  if (!(p > 0 && p < 1))
    throw InvalidInputError("cluster-forming threshold: p must lie in (0, 1), not " + std::to_string(p));
  auto tail = [&](double x) {
    return f_test ? learn::f_upper_p(x, df1, df2) : learn::student_t_two_sided_p(x, df2);
  };
  double lo = 0, hi = 1;
  while (tail(hi) > p && hi < 1e12) hi *= 2;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (tail(mid) > p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::vector<Cluster> find_clusters(const Eigen::VectorXd& stat, double threshold, bool two_sided,
                                   const std::vector<std::pair<int, int>>& edges,
                                   const Eigen::VectorXd& area) {
  if (area.size() && area.size() != stat.size())
    throw InvalidInputError("clusters: " + std::to_string(area.size()) + " areas for " +
                            std::to_string(stat.size()) + " vertices");
  return clusters_with(stat, threshold, two_sided, learn::vertex_adjacency(edges, stat.size()), area);
}

GlmMaps glm_maps(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& X, const Eigen::MatrixXd& C,
                 const std::vector<std::pair<int, int>>& edges, const Eigen::VectorXd& area,
                 const GlmOptions& o) {
  if (o.permutations < 0 || o.permutations > 1000000)
    throw InvalidInputError("linear model: permutations must lie in 0..1000000, not " +
                            std::to_string(o.permutations));
  if (area.size() && area.size() != Y.cols())
    throw InvalidInputError("linear model: " + std::to_string(area.size()) + " areas for " +
                            std::to_string(Y.cols()) + " vertices");
  if (!(o.cluster_p >= 0 && o.cluster_p < 1))
    throw InvalidInputError("linear model: the cluster-forming p must lie in [0, 1)");
  GlmMaps m;
  m.fit = glm_fit(Y, X, C);
  const bool F = m.fit.f_test;
  m.q_fdr = learn::fdr_bh(m.fit.p);
  m.permutations = o.permutations;
  const Eigen::Index S = Y.rows(), V = Y.cols();
  const std::vector<char> ok = finite_columns(Y);
  const Csr g = learn::vertex_adjacency(edges, V);
  // Freedman-Lane: residuals of the model under the null, X·null(C).
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(C, Eigen::ComputeFullV);
  const Eigen::MatrixXd Z = X * svd.matrixV().rightCols(X.cols() - C.rows());
  Eigen::MatrixXd E = Y;
  for (Eigen::Index v = 0; v < V; ++v)
    if (!ok[static_cast<size_t>(v)]) E.col(v).setZero();
  if (Z.cols()) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> zqr(Z);
    const Eigen::MatrixXd Qz = zqr.householderQ() * Eigen::MatrixXd::Identity(S, Z.cols());
    E -= Qz * (Qz.transpose() * E);
  }
  const Eigen::RowVectorXd ss = E.colwise().squaredNorm();
  if (o.tfce) m.tfce = learn::tfce(tfce_input(m.fit.stat, F), edges, o.tfce_options, area);
  if (o.cluster_p > 0) {
    m.cluster_threshold = critical_value(o.cluster_p, F, m.fit.df1, m.fit.df2);
    m.clusters = clusters_with(m.fit.stat, m.cluster_threshold, !F, g, area);
  }
  m.null_max_stat.assign(static_cast<size_t>(o.permutations), 0.0);
  if (o.tfce) m.null_max_tfce.assign(static_cast<size_t>(o.permutations), 0.0);
  if (o.cluster_p > 0) m.null_max_cluster.assign(static_cast<size_t>(o.permutations), 0.0);
  const std::vector<std::vector<int>> perms =
      learn::draw_permutations(o.permutations, static_cast<int>(S), o.seed);
  auto run = [&](int lo, int hi) {
    Eigen::VectorXd t;
    Eigen::MatrixXd Xp(S, X.cols());
    for (int k = lo; k < hi; ++k) {
      // Regressing the permuted residuals P·e on X equals regressing e on Pᵀ·X.
      const std::vector<int>& p = perms[static_cast<size_t>(k)];
      for (Eigen::Index i = 0; i < S; ++i) Xp.row(p[static_cast<size_t>(i)]) = X.row(i);
      statistics(make_fitter(Xp, C), E, ss, m.fit.df2, t);
      for (Eigen::Index v = 0; v < V; ++v)
        if (!ok[static_cast<size_t>(v)]) t(v) = std::nan("");
      m.null_max_stat[static_cast<size_t>(k)] = learn::max_abs_finite(t);
      if (o.tfce)
        m.null_max_tfce[static_cast<size_t>(k)] =
            learn::max_abs_finite(learn::tfce(tfce_input(t, F), edges, o.tfce_options, area));
      if (o.cluster_p > 0) {
        const auto cl = clusters_with(t, m.cluster_threshold, !F, g, area);
        m.null_max_cluster[static_cast<size_t>(k)] = cl.empty() ? 0.0 : cl.front().area;
      }
    }
  };
  learn::for_ranges(o.permutations, o.threads, run);
  m.p_fwe = learn::family_wise_p(m.fit.stat, m.null_max_stat);
  if (o.tfce) m.p_tfce = learn::family_wise_p(m.tfce, m.null_max_tfce);
  if (o.cluster_p > 0 && !m.clusters.empty()) {
    Eigen::VectorXd areas(static_cast<Eigen::Index>(m.clusters.size()));
    for (size_t c = 0; c < m.clusters.size(); ++c) areas(static_cast<Eigen::Index>(c)) = m.clusters[c].area;
    const Eigen::VectorXd p = learn::family_wise_p(areas, m.null_max_cluster);
    for (size_t c = 0; c < m.clusters.size(); ++c) m.clusters[c].p_fwe = p(static_cast<Eigen::Index>(c));
  }
  return m;
}

}  // namespace gcmap::stats
