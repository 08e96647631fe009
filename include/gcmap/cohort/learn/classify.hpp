#pragma once
// Classifiers for cohort studies (dissertation §5.4.3): k-nearest neighbours, SVM (linear, RBF, polynomial)
// and random forests, all from OpenCV's ml module. Features are standardised with the mean and standard
// deviation of the training rows only; the same transform is applied to the rows predicted.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>

namespace gcmap::learn {

enum class Method { Knn, SvmLinear, SvmRbf, SvmPoly, RandomForest };
const char* method_name(Method m);
/// "knn", "svm-linear", "svm-rbf", "svm-poly", "rf". Throws InvalidInputError naming the text.
Method parse_method(const std::string& s);

/// One classifier and its hyper-parameters (those of the other methods are ignored).
struct ClassifierSpec {
  Method method = Method::Knn;
  int k = 5;            ///< KNN neighbours
  bool cosine = false;  ///< KNN metric: Euclidean, or cosine (Euclidean on unit-length rows)
  double C = 1.0;       ///< SVM box constraint
  double gamma = 0.0;   ///< SVM kernel coefficient; 0: 1 / #features (sklearn's gamma="auto")
  int degree = 3;       ///< polynomial SVM: (gamma x·y + coef0)^degree
  double coef0 = 1.0;
  int trees = 200;  ///< random forest
  int max_depth = 10;
  int min_samples = 2;  ///< smallest node that is split (sklearn's min_samples_split)
  int active_vars = 0;  ///< features tried per split; 0: sqrt(#features)
  bool standardize = true;
};
/// Short text such as "knn k=5 euclidean" or "svm-rbf C=1 gamma=0.01".
std::string describe(const ClassifierSpec& spec);

/// Labels and continuous scores (larger: more likely class 1) of predicted rows.
struct Prediction {
  Eigen::VectorXi labels;  ///< 0 or 1
  Eigen::VectorXd
      scores;  ///< KNN: fraction of class-1 neighbours; SVM: decision value; RF: fraction of votes
};

/// A classifier fitted to training rows (holds the OpenCV model and the standardisation).
class TrainedClassifier {
 public:
  /// X: n×p finite features, y: n labels in {0, 1} with both present. `seed` drives the random forest.
  /// Throws InvalidInputError (shapes, non-finite values, a single class, k > n).
  TrainedClassifier(const Eigen::MatrixXd& X, const Eigen::VectorXi& y, const ClassifierSpec& spec,
                    std::uint64_t seed = 1);
  ~TrainedClassifier();
  TrainedClassifier(TrainedClassifier&&) noexcept;
  TrainedClassifier& operator=(TrainedClassifier&&) noexcept;

  /// Rows of X (m×p, same columns as training).
  Prediction predict(const Eigen::MatrixXd& X) const;
  /// Random forest only: out-of-bag error rate computed by OpenCV while training; NaN for the other methods.
  double oob_error() const;
  /// Random forest only: variable importance (p), OpenCV's permutation importance; empty for the others.
  Eigen::VectorXd importance() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Mean and standard deviation (population, 1 where a column is constant) of the rows of X.
struct Standardizer {
  Eigen::RowVectorXd mean, sd;
  static Standardizer fit(const Eigen::MatrixXd& X);
  Eigen::MatrixXd apply(const Eigen::MatrixXd& X) const;
};

}  // namespace gcmap::learn
