#!/usr/bin/python3
"""scikit-learn's time for the nested protocol of bench_learn.cpp (595 features × 100 subjects, 10 outer folds,
forward selection of 20 features around KNN k = 5 inside each training fold, then KNN on the selected features).
sklearn's SequentialFeatureSelector scores candidates by an inner CV (here 5-fold); gcmap's wrapper by leave-one-out
on a cached distance matrix. `--outer N` runs only the first N outer folds and extrapolates to 10."""
import argparse
import time

import numpy as np
from sklearn.feature_selection import SequentialFeatureSelector
from sklearn.model_selection import StratifiedKFold
from sklearn.neighbors import KNeighborsClassifier
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

ap = argparse.ArgumentParser()
ap.add_argument("--outer", type=int, default=1)
a = ap.parse_args()
rng = np.random.default_rng(1)
y = np.arange(100) % 2
X = rng.normal(size=(100, 595))
X[y == 1, :20] += 0.8
t0 = time.time()
acc = []
for k, (tr, te) in enumerate(StratifiedKFold(10, shuffle=True, random_state=1).split(X, y)):
    if k >= a.outer:
        break
    z = StandardScaler().fit(X[tr])
    sfs = SequentialFeatureSelector(KNeighborsClassifier(5), n_features_to_select=20, direction="forward", cv=5,
                                    scoring="balanced_accuracy", n_jobs=1).fit(z.transform(X[tr]), y[tr])
    cols = sfs.get_support()
    m = make_pipeline(StandardScaler(), KNeighborsClassifier(5)).fit(X[tr][:, cols], y[tr])
    acc.append((m.predict(X[te][:, cols]) == y[te]).mean())
t = time.time() - t0
print(f"sklearn: {a.outer} outer fold(s) in {t:.1f} s, extrapolated to 10 folds: {t * 10 / a.outer:.1f} s; "
      f"mean fold accuracy {np.mean(acc):.3f}")
