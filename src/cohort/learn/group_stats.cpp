#include "gcmap/cohort/learn/group_stats.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <mutex>
#include <numeric>
#include <random>
#include <set>
#include <thread>

#include "gcmap/errors.hpp"

namespace gcmap::learn {

std::vector<std::pair<int, int>> mesh_edges(const Eigen::MatrixX3i& F, int vertex_count) {
  std::vector<std::pair<int, int>> e;
  e.reserve(static_cast<size_t>(F.rows()) * 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      int a = F(f, c), b = F(f, (c + 1) % 3);
      if (a < 0 || b < 0 || a >= vertex_count || b >= vertex_count)
        throw InvalidInputError("mesh edges: face " + std::to_string(f) + " names a vertex outside 0.." +
                                std::to_string(vertex_count - 1));
      if (a > b) std::swap(a, b);
      e.emplace_back(a, b);
    }
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
  return e;
}

namespace {

void check_group(const Eigen::VectorXi& g, Eigen::Index rows, const char* what) {
  if (g.size() != rows)
    throw InvalidInputError(std::string(what) + ": " + std::to_string(g.size()) + " group labels for " +
                            std::to_string(rows) + " subjects");
  int n1 = 0;
  for (Eigen::Index i = 0; i < g.size(); ++i) {
    if (g(i) != 0 && g(i) != 1)
      throw InvalidInputError(std::string(what) + ": group of subject " + std::to_string(i) +
                              " is not 0 or 1");
    n1 += g(i);
  }
  if (n1 < 2 || g.size() - n1 < 2)
    throw InvalidInputError(std::string(what) + ": each group needs at least 2 subjects");
}

std::vector<char> finite_columns(const Eigen::MatrixXd& Y) {
  std::vector<char> ok(static_cast<size_t>(Y.cols()), 1);
  for (Eigen::Index v = 0; v < Y.cols(); ++v) ok[static_cast<size_t>(v)] = Y.col(v).allFinite();
  return ok;
}

// Regularized incomplete beta I_x(a, b) by the continued fraction (modified Lentz).
double beta_cf(double a, double b, double x) {
  const double tiny = 1e-300;
  double c = 1, d = 1 - (a + b) * x / (a + 1);
  if (std::abs(d) < tiny) d = tiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= 500; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a + m2 - 1) * (a + m2));
    d = 1 + aa * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1 + aa / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1));
    d = 1 + aa * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1 + aa / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1) < 1e-15) break;
  }
  return h;
}

double inc_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double lb =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  if (x < (a + 1) / (a + b + 2)) return std::exp(lb) * beta_cf(a, b, x) / a;
  return 1 - std::exp(lb) * beta_cf(b, a, 1 - x) / b;
}

// Statistics of the group column (index 1) of design X against the columns of E.
struct Fit {
  Eigen::MatrixXd Q;       // S×q orthonormal basis
  Eigen::VectorXd rinv_g;  // row of R^{-1} that gives the group coefficient from Q^T y
  double var_factor = 0;   // (X^T X)^{-1}_gg
};

Fit make_fit(const Eigen::MatrixXd& X) {
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(X);
  const Eigen::Index q = X.cols();
  Fit f;
  f.Q = qr.householderQ() * Eigen::MatrixXd::Identity(X.rows(), q);
  const Eigen::MatrixXd R = qr.matrixQR().topRows(q).triangularView<Eigen::Upper>();
  for (Eigen::Index i = 0; i < q; ++i)
    if (!(std::abs(R(i, i)) > 1e-10 * std::max(1.0, R.cwiseAbs().maxCoeff())))
      throw InvalidInputError("group model: the design (intercept, group, covariates) is rank deficient");
  const Eigen::MatrixXd Rinv = R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(q, q));
  f.rinv_g = Rinv.row(1).transpose();
  f.var_factor = f.rinv_g.squaredNorm();
  return f;
}

// t of the group coefficient for every column of E (with precomputed squared column norms).
void t_values(const Fit& f, const Eigen::MatrixXd& E, const Eigen::RowVectorXd& ss, int dof,
              Eigen::VectorXd& t, Eigen::VectorXd* beta = nullptr) {
  const Eigen::MatrixXd B = f.Q.transpose() * E;  // q×V
  const Eigen::RowVectorXd bg = f.rinv_g.transpose() * B;
  const Eigen::RowVectorXd rss = ss - B.colwise().squaredNorm();
  t.resize(E.cols());
  for (Eigen::Index v = 0; v < E.cols(); ++v) {
    const double s2 = std::max(0.0, rss(v)) / dof;
    t(v) = s2 > 0 ? bg(v) / std::sqrt(s2 * f.var_factor) : 0.0;
  }
  if (beta) *beta = bg.transpose();
}

Eigen::MatrixXd design(const Eigen::VectorXi& g, const Eigen::MatrixXd& C) {
  Eigen::MatrixXd X(g.size(), 2 + C.cols());
  X.col(0).setOnes();
  X.col(1) = g.cast<double>();
  if (C.cols()) X.rightCols(C.cols()) = C;
  return X;
}

}  // namespace

double student_t_two_sided_p(double t, double dof) {
  if (!std::isfinite(t)) return std::isnan(t) ? std::nan("") : 0.0;
  return inc_beta(dof / 2, 0.5, dof / (dof + t * t));
}

double f_upper_p(double f, double df1, double df2) {
  if (std::isnan(f)) return std::nan("");
  if (f <= 0) return 1.0;
  if (!std::isfinite(f)) return 0.0;
  return inc_beta(df2 / 2, df1 / 2, df2 / (df2 + df1 * f));
}

Eigen::VectorXd cohen_d(const Eigen::MatrixXd& Y, const Eigen::VectorXi& g) {
  check_group(g, Y.rows(), "cohen_d");
  Eigen::VectorXd d(Y.cols());
  const double n1 = g.sum(), n0 = static_cast<double>(g.size()) - n1;
  for (Eigen::Index v = 0; v < Y.cols(); ++v) {
    double s[2] = {0, 0}, s2[2] = {0, 0};
    bool ok = true;
    for (Eigen::Index i = 0; i < Y.rows(); ++i) {
      const double x = Y(i, v);
      if (!std::isfinite(x)) ok = false;
      s[g(i)] += x;
    }
    if (!ok) {
      d(v) = std::nan("");
      continue;
    }
    const double m0 = s[0] / n0, m1 = s[1] / n1;
    for (Eigen::Index i = 0; i < Y.rows(); ++i) {
      const double r = Y(i, v) - (g(i) ? m1 : m0);
      s2[g(i)] += r * r;
    }
    const double sp = std::sqrt((s2[0] + s2[1]) / (n0 + n1 - 2));
    d(v) = sp > 0 ? (m1 - m0) / sp : std::nan("");
  }
  return d;
}

GlmResult glm_group_t(const Eigen::MatrixXd& Y, const Eigen::VectorXi& g, const Eigen::MatrixXd& C) {
  check_group(g, Y.rows(), "group model");
  if (C.rows() != Y.rows() && C.cols() > 0)
    throw InvalidInputError("group model: covariates have " + std::to_string(C.rows()) + " rows for " +
                            std::to_string(Y.rows()) + " subjects");
  if (C.cols() && !C.allFinite())
    throw InvalidInputError("group model: a covariate value is missing or not finite");
  const Eigen::MatrixXd X = design(g, C.cols() ? C : Eigen::MatrixXd(Y.rows(), 0));
  GlmResult r;
  r.dof = static_cast<int>(Y.rows() - X.cols());
  if (r.dof < 1)
    throw InvalidInputError("group model: no degrees of freedom left (" + std::to_string(Y.rows()) +
                            " subjects, " + std::to_string(X.cols()) + " regressors)");
  const Fit f = make_fit(X);
  const std::vector<char> ok = finite_columns(Y);
  Eigen::MatrixXd Yc = Y;
  for (Eigen::Index v = 0; v < Y.cols(); ++v)
    if (!ok[static_cast<size_t>(v)]) Yc.col(v).setZero();
  t_values(f, Yc, Yc.colwise().squaredNorm(), r.dof, r.t, &r.beta);
  r.p.resize(Y.cols());
  for (Eigen::Index v = 0; v < Y.cols(); ++v) {
    if (!ok[static_cast<size_t>(v)]) r.t(v) = r.beta(v) = std::nan("");
    r.p(v) = student_t_two_sided_p(r.t(v), r.dof);
  }
  return r;
}

Eigen::VectorXd fdr_bh(const Eigen::VectorXd& p) {
  std::vector<int> idx;
  for (Eigen::Index i = 0; i < p.size(); ++i)
    if (std::isfinite(p(i))) idx.push_back(static_cast<int>(i));
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return p(a) < p(b); });
  Eigen::VectorXd q = Eigen::VectorXd::Constant(p.size(), std::nan(""));
  const double m = static_cast<double>(idx.size());
  double run = 1.0;
  for (size_t r = idx.size(); r-- > 0;) {
    run = std::min(run, p(idx[r]) * m / static_cast<double>(r + 1));
    q(idx[r]) = run;
  }
  return q;
}

namespace {

struct Dsu {
  std::vector<int> parent;
  std::vector<double> size;
  int find(int x) {
    while (parent[static_cast<size_t>(x)] != x) {
      parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
      x = parent[static_cast<size_t>(x)];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a == b) return;
    if (size[static_cast<size_t>(a)] < size[static_cast<size_t>(b)]) std::swap(a, b);
    parent[static_cast<size_t>(b)] = a;
    size[static_cast<size_t>(a)] += size[static_cast<size_t>(b)];
  }
};

// TFCE of the positive part of `v` (sign flipped by the caller for the negative part), accumulated into out.
void tfce_positive(const Eigen::VectorXd& v, const VertexAdjacency& adj, const TfceOptions& o,
                   const Eigen::VectorXd& area, Eigen::VectorXd& out, std::vector<int>& order, Dsu& dsu,
                   std::vector<char>& in) {
  const Eigen::Index n = v.size();
  double vmax = 0;
  order.clear();
  for (Eigen::Index i = 0; i < n; ++i)
    if (v(i) > 0) {
      order.push_back(static_cast<int>(i));
      vmax = std::max(vmax, v(i));
    }
  if (order.empty()) return;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return v(a) > v(b); });
  const double dh = vmax / std::max(1, o.steps);
  dsu.parent.resize(static_cast<size_t>(n));
  dsu.size.resize(static_cast<size_t>(n));
  in.assign(static_cast<size_t>(n), 0);
  size_t added = 0;
  for (int k = std::max(1, o.steps); k >= 1; --k) {
    const double h = k * dh;
    while (added < order.size() && v(order[added]) >= h - 1e-12 * vmax) {
      const int x = order[added++];
      dsu.parent[static_cast<size_t>(x)] = x;
      dsu.size[static_cast<size_t>(x)] = area.size() ? area(x) : 1.0;
      in[static_cast<size_t>(x)] = 1;
      for (int e = adj.start[static_cast<size_t>(x)]; e < adj.start[static_cast<size_t>(x) + 1]; ++e) {
        const int y = adj.nbr[static_cast<size_t>(e)];
        if (in[static_cast<size_t>(y)]) dsu.unite(x, y);
      }
    }
    const double hh = std::pow(h, o.H) * dh;
    for (size_t a = 0; a < added; ++a) {
      const int x = order[a];
      out(x) += std::pow(dsu.size[static_cast<size_t>(dsu.find(x))], o.E) * hh;
    }
  }
}

struct TfceWork {
  std::vector<int> order;
  Dsu dsu;
  std::vector<char> in;
};

Eigen::VectorXd tfce_with(const Eigen::VectorXd& values, const VertexAdjacency& adj, const TfceOptions& o,
                          const Eigen::VectorXd& area, TfceWork& w) {
  Eigen::VectorXd pos = values, neg = -values;
  for (Eigen::Index i = 0; i < values.size(); ++i)
    if (!std::isfinite(values(i))) pos(i) = neg(i) = 0;
  Eigen::VectorXd a = Eigen::VectorXd::Zero(values.size()), b = Eigen::VectorXd::Zero(values.size());
  tfce_positive(pos, adj, o, area, a, w.order, w.dsu, w.in);
  tfce_positive(neg, adj, o, area, b, w.order, w.dsu, w.in);
  Eigen::VectorXd out = a - b;
  for (Eigen::Index i = 0; i < values.size(); ++i)
    if (!std::isfinite(values(i))) out(i) = std::nan("");
  return out;
}

}  // namespace

Eigen::VectorXd tfce(const Eigen::VectorXd& values, const std::vector<std::pair<int, int>>& edges,
                     const TfceOptions& o, const Eigen::VectorXd& area) {
  if (area.size() && area.size() != values.size())
    throw InvalidInputError("tfce: " + std::to_string(area.size()) + " areas for " +
                            std::to_string(values.size()) + " vertices");
  TfceWork w;
  return tfce_with(values, vertex_adjacency(edges, values.size()), o, area, w);
}

GroupMaps group_maps(const Eigen::MatrixXd& Y, const Eigen::VectorXi& g, const Eigen::MatrixXd& C,
                     const std::vector<std::pair<int, int>>& edges, const GroupMapOptions& o,
                     const Eigen::VectorXd& area) {
  if (o.permutations < 0) throw InvalidInputError("group maps: permutations must be >= 0");
  if (area.size() && area.size() != Y.cols())
    throw InvalidInputError("group maps: " + std::to_string(area.size()) + " areas for " +
                            std::to_string(Y.cols()) + " vertices");
  const GlmResult glm = glm_group_t(Y, g, C);
  GroupMaps m;
  m.d = cohen_d(Y, g);
  m.t = glm.t;
  m.p = glm.p;
  m.dof = glm.dof;
  m.q_fdr = fdr_bh(glm.p);
  m.permutations = o.permutations;
  const Eigen::Index S = Y.rows(), V = Y.cols();
  const std::vector<char> ok = finite_columns(Y);
  const Eigen::MatrixXd Cc = C.cols() ? C : Eigen::MatrixXd(S, 0);
  // Freedman-Lane: residuals of the reduced model (intercept + covariates).
  Eigen::MatrixXd Z(S, 1 + Cc.cols());
  Z.col(0).setOnes();
  if (Cc.cols()) Z.rightCols(Cc.cols()) = Cc;
  Eigen::MatrixXd Yc = Y;
  for (Eigen::Index v = 0; v < V; ++v)
    if (!ok[static_cast<size_t>(v)]) Yc.col(v).setZero();
  const Eigen::HouseholderQR<Eigen::MatrixXd> zqr(Z);
  const Eigen::MatrixXd Qz = zqr.householderQ() * Eigen::MatrixXd::Identity(S, Z.cols());
  const Eigen::MatrixXd Eres = Yc - Qz * (Qz.transpose() * Yc);
  const Eigen::RowVectorXd ss = Eres.colwise().squaredNorm();
  const Eigen::MatrixXd X = design(g, Cc);
  const VertexAdjacency adj = vertex_adjacency(edges, V);
  const double obs_max_t = max_abs_finite(m.t);
  if (o.tfce) {
    TfceWork w;
    m.tfce = tfce_with(m.t, adj, o.tfce_options, area, w);
  }
  m.null_max_t.assign(static_cast<size_t>(o.permutations), 0.0);
  if (o.tfce) m.null_max_tfce.assign(static_cast<size_t>(o.permutations), 0.0);
  // Permutations drawn up front so the result does not depend on the thread count.
  const std::vector<std::vector<int>> perms = draw_permutations(o.permutations, static_cast<int>(S), o.seed);
  auto run = [&](int lo, int hi) {
    TfceWork w;
    Eigen::VectorXd t;
    Eigen::MatrixXd Xp(S, X.cols());
    for (int k = lo; k < hi; ++k) {
      // Regressing the permuted residuals P·e on X equals regressing e on Pᵀ·X.
      const std::vector<int>& p = perms[static_cast<size_t>(k)];
      for (Eigen::Index i = 0; i < S; ++i) Xp.row(p[static_cast<size_t>(i)]) = X.row(i);
      t_values(make_fit(Xp), Eres, ss, glm.dof, t);
      for (Eigen::Index v = 0; v < V; ++v)
        if (!ok[static_cast<size_t>(v)]) t(v) = std::nan("");
      m.null_max_t[static_cast<size_t>(k)] = max_abs_finite(t);
      if (o.tfce)
        m.null_max_tfce[static_cast<size_t>(k)] = max_abs_finite(tfce_with(t, adj, o.tfce_options, area, w));
    }
  };
  for_ranges(o.permutations, o.threads, run);
  (void)obs_max_t;
  m.p_max_t = family_wise_p(m.t, m.null_max_t);
  if (o.tfce) m.p_tfce = family_wise_p(m.tfce, m.null_max_tfce);
  return m;
}

VertexAdjacency vertex_adjacency(const std::vector<std::pair<int, int>>& edges, Eigen::Index n) {
  VertexAdjacency a;
  a.start.assign(static_cast<size_t>(n) + 1, 0);
  for (auto [i, j] : edges) {
    if (i < 0 || j < 0 || i >= n || j >= n)
      throw InvalidInputError("an edge names a vertex outside 0.." + std::to_string(n - 1));
    ++a.start[static_cast<size_t>(i) + 1];
    ++a.start[static_cast<size_t>(j) + 1];
  }
  for (size_t i = 1; i < a.start.size(); ++i) a.start[i] += a.start[i - 1];
  a.nbr.resize(static_cast<size_t>(a.start.back()));
  std::vector<int> fill(a.start.begin(), a.start.end() - 1);
  for (auto [i, j] : edges) {
    a.nbr[static_cast<size_t>(fill[static_cast<size_t>(i)]++)] = j;
    a.nbr[static_cast<size_t>(fill[static_cast<size_t>(j)]++)] = i;
  }
  return a;
}

std::vector<std::vector<int>> draw_permutations(int count, int n, std::uint64_t seed) {
  std::vector<std::vector<int>> perms(static_cast<size_t>(std::max(0, count)));
  std::mt19937_64 rng(seed);
  std::vector<int> base(static_cast<size_t>(std::max(0, n)));
  std::iota(base.begin(), base.end(), 0);
  for (auto& p : perms) {
    p = base;
    std::shuffle(p.begin(), p.end(), rng);
  }
  return perms;
}

void for_ranges(int count, int threads, const std::function<void(int, int)>& body) {
  threads = std::max(1, std::min(threads, std::max(1, count)));
  if (threads == 1) return body(0, count);
  std::vector<std::thread> pool;
  for (int th = 0; th < threads; ++th)
    pool.emplace_back(body, count * th / threads, count * (th + 1) / threads);
  for (auto& th : pool) th.join();
}

Eigen::VectorXd family_wise_p(const Eigen::VectorXd& stat, std::vector<double> null_max) {
  std::sort(null_max.begin(), null_max.end());
  Eigen::VectorXd p(stat.size());
  for (Eigen::Index v = 0; v < stat.size(); ++v) {
    if (!std::isfinite(stat(v))) {
      p(v) = std::nan("");
      continue;
    }
    const double a = std::abs(stat(v)) - 1e-12 * std::max(1.0, std::abs(stat(v)));
    const auto ge = null_max.end() - std::lower_bound(null_max.begin(), null_max.end(), a);
    p(v) = (1.0 + static_cast<double>(ge)) / (1.0 + static_cast<double>(null_max.size()));
  }
  return p;
}

double max_abs_finite(const Eigen::VectorXd& v) {
  double m = 0;
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (std::isfinite(v(i))) m = std::max(m, std::abs(v(i)));
  return m;
}

}  // namespace gcmap::learn
