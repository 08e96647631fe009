#include "gcmap/cohort/learn/classify.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <random>
#include <sstream>

#include "gcmap/errors.hpp"

namespace gcmap::learn {

const char* method_name(Method m) {
  switch (m) {
    case Method::Knn:
      return "knn";
    case Method::SvmLinear:
      return "svm-linear";
    case Method::SvmRbf:
      return "svm-rbf";
    case Method::SvmPoly:
      return "svm-poly";
    case Method::RandomForest:
      return "rf";
  }
  return "?";
}

Method parse_method(const std::string& s) {
  for (Method m : {Method::Knn, Method::SvmLinear, Method::SvmRbf, Method::SvmPoly, Method::RandomForest})
    if (s == method_name(m)) return m;
  throw InvalidInputError("unknown classifier '" + s + "' (knn, svm-linear, svm-rbf, svm-poly, rf)");
}

std::string describe(const ClassifierSpec& s) {
  std::ostringstream o;
  o << method_name(s.method);
  switch (s.method) {
    case Method::Knn:
      o << " k=" << s.k << (s.cosine ? " cosine" : " euclidean");
      break;
    case Method::SvmLinear:
      o << " C=" << s.C;
      break;
    case Method::SvmRbf:
      o << " C=" << s.C << " gamma=" << (s.gamma > 0 ? std::to_string(s.gamma) : "1/p");
      break;
    case Method::SvmPoly:
      o << " C=" << s.C << " gamma=" << (s.gamma > 0 ? std::to_string(s.gamma) : "1/p")
        << " degree=" << s.degree;
      break;
    case Method::RandomForest:
      o << " trees=" << s.trees << " depth=" << s.max_depth;
      break;
  }
  return o.str();
}

Standardizer Standardizer::fit(const Eigen::MatrixXd& X) {
  Standardizer s;
  s.mean = X.colwise().mean();
  s.sd =
      ((X.rowwise() - s.mean).array().square().colwise().sum() / std::max<Eigen::Index>(1, X.rows())).sqrt();
  for (Eigen::Index j = 0; j < s.sd.size(); ++j)
    if (!(s.sd(j) > 1e-12 * std::max(1.0, std::abs(s.mean(j))))) s.sd(j) = 1.0;
  return s;
}

Eigen::MatrixXd Standardizer::apply(const Eigen::MatrixXd& X) const {
  return ((X.rowwise() - mean).array().rowwise() / sd.array()).matrix();
}

namespace {

cv::Mat to_mat(const Eigen::MatrixXd& X, bool unit_rows) {
  cv::Mat m(static_cast<int>(X.rows()), static_cast<int>(X.cols()), CV_32F);
  for (int i = 0; i < m.rows; ++i) {
    double n = unit_rows ? X.row(i).norm() : 1.0;
    if (!(n > 0)) n = 1.0;
    for (int j = 0; j < m.cols; ++j) m.at<float>(i, j) = static_cast<float>(X(i, j) / n);
  }
  return m;
}

void check_finite(const Eigen::MatrixXd& X, const char* what) {
  for (Eigen::Index j = 0; j < X.cols(); ++j)
    for (Eigen::Index i = 0; i < X.rows(); ++i)
      if (!std::isfinite(X(i, j)))
        throw InvalidInputError(std::string(what) + ": feature " + std::to_string(j) + " of row " +
                                std::to_string(i) + " is not finite");
}

}  // namespace

struct TrainedClassifier::Impl {
  ClassifierSpec spec;
  Standardizer z;
  long p = 0;
  cv::Ptr<cv::ml::KNearest> knn;
  cv::Ptr<cv::ml::SVM> svm;
  cv::Ptr<cv::ml::RTrees> rf;
  double svm_sign = 1.0;  // raw OpenCV decision value × svm_sign is larger for class 1

  Eigen::MatrixXd prepare(const Eigen::MatrixXd& X) const { return spec.standardize ? z.apply(X) : X; }
};

TrainedClassifier::TrainedClassifier(const Eigen::MatrixXd& X, const Eigen::VectorXi& y,
                                     const ClassifierSpec& spec, std::uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  if (X.rows() != y.size() || X.rows() == 0 || X.cols() == 0)
    throw InvalidInputError("classifier: " + std::to_string(X.rows()) + "x" + std::to_string(X.cols()) +
                            " features for " + std::to_string(y.size()) + " labels");
  check_finite(X, "classifier training");
  int n1 = 0;
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    if (y(i) != 0 && y(i) != 1)
      throw InvalidInputError("classifier: label of row " + std::to_string(i) + " is not 0 or 1");
    n1 += y(i);
  }
  if (n1 == 0 || n1 == y.size()) throw InvalidInputError("classifier: the training rows hold a single class");
  Impl& m = *impl_;
  m.spec = spec;
  m.p = X.cols();
  if (spec.standardize) m.z = Standardizer::fit(X);
  const Eigen::MatrixXd Xs = m.prepare(X);
  const double gamma = spec.gamma > 0 ? spec.gamma : 1.0 / static_cast<double>(X.cols());
  switch (spec.method) {
    case Method::Knn: {
      if (spec.k < 1 || spec.k > X.rows())
        throw InvalidInputError("knn: k = " + std::to_string(spec.k) + " with " + std::to_string(X.rows()) +
                                " training rows");
      cv::Mat resp(static_cast<int>(y.size()), 1, CV_32F);
      for (int i = 0; i < resp.rows; ++i) resp.at<float>(i) = static_cast<float>(y(i));
      m.knn = cv::ml::KNearest::create();
      m.knn->setIsClassifier(true);
      m.knn->setDefaultK(spec.k);
      m.knn->setAlgorithmType(cv::ml::KNearest::BRUTE_FORCE);
      m.knn->train(to_mat(Xs, spec.cosine), cv::ml::ROW_SAMPLE, resp);
      break;
    }
    case Method::SvmLinear:
    case Method::SvmRbf:
    case Method::SvmPoly: {
      if (!(spec.C > 0)) throw InvalidInputError("svm: C must be > 0");
      cv::Mat resp(static_cast<int>(y.size()), 1, CV_32S);
      for (int i = 0; i < resp.rows; ++i) resp.at<int>(i) = y(i);
      m.svm = cv::ml::SVM::create();
      m.svm->setType(cv::ml::SVM::C_SVC);
      m.svm->setKernel(spec.method == Method::SvmLinear ? cv::ml::SVM::LINEAR
                       : spec.method == Method::SvmRbf  ? cv::ml::SVM::RBF
                                                        : cv::ml::SVM::POLY);
      m.svm->setC(spec.C);
      m.svm->setGamma(gamma);
      m.svm->setDegree(spec.degree);
      m.svm->setCoef0(spec.method == Method::SvmPoly ? spec.coef0 : 0.0);
      m.svm->setTermCriteria(
          cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 1000000, 1e-3));
      const cv::Mat samples = to_mat(Xs, false);
      if (!m.svm->train(samples, cv::ml::ROW_SAMPLE, resp)) throw SolverError("svm: OpenCV training failed");
      // Orient the raw decision value: OpenCV's sign convention follows its internal class order.
      cv::Mat raw, lab;
      m.svm->predict(samples, raw, cv::ml::StatModel::RAW_OUTPUT);
      m.svm->predict(samples, lab);
      double agree = 0;
      for (int i = 0; i < samples.rows; ++i) {
        const double r = raw.at<float>(i);
        agree += (lab.at<float>(i) > 0.5 ? 1.0 : -1.0) * (r > 0 ? 1.0 : r < 0 ? -1.0 : 0.0);
      }
      m.svm_sign = agree < 0 ? -1.0 : 1.0;
      break;
    }
    case Method::RandomForest: {
      if (spec.trees < 1 || spec.max_depth < 1)
        throw InvalidInputError("rf: trees and max_depth must be >= 1");
      // OpenCV draws the bootstrap samples and split variables from cv::theRNG(), the calling thread's
      // generator, whose state depends on whatever ran in that thread before (so the forests of a fold
      // depended on which worker thread took it). It is reset from the seed here; the seed also shuffles the
      // row order, as before.
      std::vector<int> order(static_cast<size_t>(X.rows()));
      std::iota(order.begin(), order.end(), 0);
      std::mt19937_64 rng(seed);
      std::shuffle(order.begin(), order.end(), rng);
      Eigen::MatrixXd Xo(X.rows(), X.cols());
      cv::Mat resp(static_cast<int>(y.size()), 1, CV_32S);
      for (int i = 0; i < resp.rows; ++i) {
        Xo.row(i) = Xs.row(order[static_cast<size_t>(i)]);
        resp.at<int>(i) = y(order[static_cast<size_t>(i)]);
      }
      m.rf = cv::ml::RTrees::create();
      m.rf->setMaxDepth(spec.max_depth);
      m.rf->setMinSampleCount(std::max(1, spec.min_samples));
      m.rf->setActiveVarCount(spec.active_vars);
      m.rf->setCVFolds(0);
      m.rf->setUseSurrogates(false);
      m.rf->setCalculateVarImportance(true);
      m.rf->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, spec.trees, 0));
      cv::theRNG() = cv::RNG(seed * 0x9E3779B97F4A7C15ull + 0x5851F42D4C957F2Dull);
      if (!m.rf->train(to_mat(Xo, false), cv::ml::ROW_SAMPLE, resp))
        throw SolverError("rf: OpenCV training failed");
      break;
    }
  }
}

TrainedClassifier::~TrainedClassifier() = default;
TrainedClassifier::TrainedClassifier(TrainedClassifier&&) noexcept = default;
TrainedClassifier& TrainedClassifier::operator=(TrainedClassifier&&) noexcept = default;

Prediction TrainedClassifier::predict(const Eigen::MatrixXd& X) const {
  const Impl& m = *impl_;
  if (X.cols() != m.p)
    throw InvalidInputError("classifier: predicting " + std::to_string(X.cols()) +
                            " features with a model of " + std::to_string(m.p));
  check_finite(X, "classifier prediction");
  Prediction out;
  out.labels.resize(X.rows());
  out.scores.resize(X.rows());
  if (X.rows() == 0) return out;
  const Eigen::MatrixXd Xs = m.prepare(X);
  if (m.knn) {
    cv::Mat res, neigh;
    m.knn->findNearest(to_mat(Xs, m.spec.cosine), m.spec.k, res, neigh);
    for (int i = 0; i < res.rows; ++i) {
      out.labels(i) = res.at<float>(i) > 0.5f ? 1 : 0;
      double s = 0;
      for (int j = 0; j < neigh.cols; ++j) s += neigh.at<float>(i, j);
      out.scores(i) = s / neigh.cols;
    }
  } else if (m.svm) {
    const cv::Mat samples = to_mat(Xs, false);
    cv::Mat raw, lab;
    m.svm->predict(samples, raw, cv::ml::StatModel::RAW_OUTPUT);
    m.svm->predict(samples, lab);
    for (int i = 0; i < samples.rows; ++i) {
      out.labels(i) = lab.at<float>(i) > 0.5f ? 1 : 0;
      out.scores(i) = m.svm_sign * raw.at<float>(i);
    }
  } else {
    const cv::Mat samples = to_mat(Xs, false);
    cv::Mat votes;
    m.rf->getVotes(samples, votes, 0);  // first row: the class labels, then one row per sample
    int col1 = votes.at<int>(0, 0) == 1 ? 0 : 1;
    for (int i = 0; i < samples.rows; ++i) {
      const double v1 = votes.at<int>(i + 1, col1), v0 = votes.at<int>(i + 1, 1 - col1);
      out.scores(i) = v1 / std::max(1.0, v0 + v1);
      out.labels(i) = v1 > v0 ? 1 : 0;
    }
  }
  return out;
}

double TrainedClassifier::oob_error() const {
  return impl_->rf ? impl_->rf->getOOBError() : std::nan("");
}

Eigen::VectorXd TrainedClassifier::importance() const {
  if (!impl_->rf) return {};
  const cv::Mat imp = impl_->rf->getVarImportance();
  Eigen::VectorXd v(static_cast<Eigen::Index>(imp.total()));
  for (int i = 0; i < static_cast<int>(imp.total()); ++i) v(i) = imp.at<float>(i);
  return v;
}

}  // namespace gcmap::learn
