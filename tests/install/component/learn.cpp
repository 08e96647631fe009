// Trains k-nearest-neighbour and linear-SVM classifiers (OpenCV ml) on two separated point clouds through the
// installed gcmap::learn; exit 0 when both label four held-out points correctly.
#include <cstdio>
#include <gcmap/cohort/learn/classify.hpp>

int main() {
  const int n = 20;
  Eigen::MatrixXd X(n, 2);
  Eigen::VectorXi y(n);
  for (int i = 0; i < n; ++i) {
    y(i) = i % 2;
    const double jitter = 0.1 * (i % 5) - 0.2;  // deterministic spread of ±0.2 around (0, 0) and (3, 3)
    X(i, 0) = 3.0 * y(i) + jitter;
    X(i, 1) = 3.0 * y(i) - 0.5 * jitter;
  }
  Eigen::MatrixXd test(4, 2);
  test << 0.1, -0.1, 2.9, 3.2, -0.3, 0.2, 3.3, 2.8;
  const Eigen::Vector4i expected(0, 1, 0, 1);
  bool ok = true;
  for (const gcmap::learn::Method method : {gcmap::learn::Method::Knn, gcmap::learn::Method::SvmLinear}) {
    gcmap::learn::ClassifierSpec spec;
    spec.method = method;
    spec.k = 3;
    const gcmap::learn::TrainedClassifier classifier(X, y, spec);
    const gcmap::learn::Prediction p = classifier.predict(test);
    std::printf("%s: labels %d %d %d %d\n", gcmap::learn::describe(spec).c_str(), p.labels(0), p.labels(1),
                p.labels(2), p.labels(3));
    ok = ok && p.labels == expected && p.scores(1) > p.scores(0) && p.scores(3) > p.scores(2);
  }
  return ok ? 0 : 1;
}
