#!/usr/bin/python3
"""Cross-check of gcmap's cohort classifiers against scikit-learn on identical features and folds.

gcmap writes a planted-effect table (`gcmap cohort plant`), cross-validates KNN, SVM (RBF, linear) and a random
forest with its out-of-fold predictions and fold numbers (`--predictions`); this script refits scikit-learn on the
same folds, with the standardisation fitted on each training fold as gcmap does, and requires:
  - KNN (k = 5, Euclidean): every prediction identical;
  - SVM RBF and linear (C = 1, gamma = 1/p): accuracy within 0.05 (same libsvm-style solver, float32 vs float64 data);
  - random forest (200 trees, depth 10, sqrt(p) features per split): accuracy within 0.10 (different random streams).
and the 95% AUC interval (the corrected resampled t of Nadeau & Bengio over the test folds) recomputed from the
out-of-fold scores with sklearn.metrics.roc_auc_score per fold and scipy.stats.t, to 1e-4.
Exit 77 (skipped) when scikit-learn is not installed.
"""
import argparse
import csv
import json
import subprocess
import sys
import tempfile
import os

try:
    import numpy as np
    from scipy import stats
    from sklearn.ensemble import RandomForestClassifier
    from sklearn.metrics import roc_auc_score
    from sklearn.neighbors import KNeighborsClassifier
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import SVC
except ImportError as e:  # pragma: no cover
    print("skipped: scikit-learn is not available under /usr/bin/python3:", e)
    sys.exit(77)

ap = argparse.ArgumentParser()
ap.add_argument("--gcmap", required=True)
args = ap.parse_args()

with tempfile.TemporaryDirectory() as tmp:
    table = os.path.join(tmp, "planted.csv")
    preds = os.path.join(tmp, "pred.csv")
    subprocess.run([args.gcmap, "cohort", "plant", table, "--subjects", "80", "--features", "40", "--planted", "6",
                    "--effect", "0.9", "--seed", "3"], check=True, stdout=subprocess.DEVNULL)
    subprocess.run([args.gcmap, "cohort", "classify", "--table", table, "--classifiers", "knn,svm-rbf,svm-linear,rf",
                    "--folds", "5", "--threads", "1", "--permutations", "0", "--predictions", preds, "-o",
                    os.path.join(tmp, "res")], check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(tmp, "res", "classify.json")) as f:
        reported = {r["classifier"]: r for r in json.load(f)["results"]}
    with open(table) as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1:]
    ids = [r[0] for r in data]
    y = np.array([int(r[1]) for r in data])
    X = np.array([[float(v) for v in r[2:]] for r in data])
    ours = {}
    with open(preds) as f:
        for r in csv.DictReader(f):
            ours.setdefault(r["classifier"], {})[r["id"]] = (int(r["fold"]), int(r["predicted"]), float(r["score"]))

p = X.shape[1]
models = {
    "knn": lambda: KNeighborsClassifier(n_neighbors=5),
    "svm-rbf": lambda: SVC(C=1.0, kernel="rbf", gamma=1.0 / p, tol=1e-3),
    "svm-linear": lambda: SVC(C=1.0, kernel="linear", tol=1e-3),
    "rf": lambda: RandomForestClassifier(n_estimators=200, max_depth=10, max_features="sqrt", random_state=0),
}
tolerance = {"knn": 0.0, "svm-rbf": 0.05, "svm-linear": 0.05, "rf": 0.10}
failed = False
for name, make in models.items():
    fold = np.array([ours[name][i][0] for i in ids])
    mine = np.array([ours[name][i][1] for i in ids])
    theirs = np.zeros_like(mine)
    for k in sorted(set(fold)):
        tr, te = fold != k, fold == k
        z = StandardScaler().fit(X[tr])
        m = make().fit(z.transform(X[tr]), y[tr])
        theirs[te] = m.predict(z.transform(X[te]))
    acc_mine, acc_theirs = (mine == y).mean(), (theirs == y).mean()
    same = (mine == theirs).mean()
    ok = same == 1.0 if name == "knn" else abs(acc_mine - acc_theirs) <= tolerance[name] + 1e-12
    print(f"{name:10s} gcmap accuracy {acc_mine:.3f}  sklearn {acc_theirs:.3f}  identical predictions {same:.3f}  "
          f"tolerance {tolerance[name]:.2f}  {'ok' if ok else 'FAILED'}")
    failed |= not ok
    # The interval: per-fold AUC, mean ± t_{J-1} sqrt((1/J + n_test/n_train) s^2).
    score = np.array([ours[name][i][2] for i in ids])
    aucs, ratio = [], []
    for k in sorted(set(fold)):
        te = fold == k
        aucs.append(roc_auc_score(y[te], score[te]))
        ratio.append(te.sum() / (~te).sum())
    J = len(aucs)
    h = stats.t.ppf(0.975, J - 1) * np.sqrt((1 / J + np.mean(ratio)) * np.var(aucs, ddof=1))
    lo, hi = max(0.0, np.mean(aucs) - h), min(1.0, np.mean(aucs) + h)
    got = reported[name]["pooled"]["auc_ci95"]
    ok = abs(got[0] - lo) < 1e-4 and abs(got[1] - hi) < 1e-4 and abs(reported[name]["fold_auc_mean"] - np.mean(aucs)) < 1e-6
    print(f"{name:10s} AUC interval gcmap [{got[0]:.4f}, {got[1]:.4f}]  scipy/sklearn [{lo:.4f}, {hi:.4f}]  {'ok' if ok else 'FAILED'}")
    failed |= not ok
sys.exit(1 if failed else 0)
