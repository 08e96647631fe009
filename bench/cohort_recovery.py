#!/usr/bin/python3
"""Table 5.6-style summary of bench/cohort_recovery.sh: per effect scale and registration method, the registration
quality (constraint Dice, distance to the true correspondence), the nested-CV AUC of Type 2 features, and the
precision/recall of the planted regions among the selected features (selected in at least half of the outer folds)
and among the regions the TFCE map finds (a region is found when most of its template vertices are TFCE-significant
at 0.05; vertex-level figures use the template labels). Truth: SYNTH/truth/effects.csv (planted 0/1).
    /usr/bin/python3 bench/cohort_recovery.py /tmp/cohort-recovery [--markdown]
"""
import csv
import json
import os
import sys

import h5py
import numpy as np


def planted_regions(synth):
    with open(os.path.join(synth, "truth", "effects.csv")) as f:
        return {r["region"] for r in csv.DictReader(f) if r["planted"] == "1"}


def pr(found, truth):
    tp = len(found & truth)
    precision = tp / len(found) if found else float("nan")
    recall = tp / len(truth) if truth else float("nan")
    return precision, recall, len(found)


def summarise(out):
    rows = []
    for scale in ("1", "0.5", "0.25"):
        synth = os.path.join(out, "s" + scale)
        if not os.path.isdir(synth):
            continue
        truth = planted_regions(synth)
        for method in ("intrinsic", "sphere", "disk"):
            r = os.path.join(out, "r%s-%s" % (scale, method))
            if not os.path.isfile(os.path.join(r, "cohort.h5")):
                continue
            row = {"scale": scale, "method": method, "planted": len(truth)}
            with h5py.File(os.path.join(r, "cohort.h5")) as f:
                ok = f["subjects/status"][:] == 1
                dice = f["diagnostics/dice"][:][ok]
                dist = f["diagnostics/truth_error_mean"][:][ok]
                row.update(subjects=int(ok.sum()), dice_min=float(np.nanmin(dice)), dice_median=float(np.nanmedian(dice)),
                           dist_median=float(np.nanmedian(dist)))
            cj = os.path.join(r, "classify", "classify.json")
            if os.path.isfile(cj):
                doc = json.load(open(cj))
                folds = 10
                for res in doc["results"]:
                    key = "%s/%s" % (res["classifier"], res["selection"])
                    row["auc " + key] = res["pooled"]["auc"]
                    if res["selection"] != "none" and "selected_most_often" in res:
                        sel = {s["feature"].split(":")[0] for s in res["selected_most_often"]
                               if s["folds_selected"] * 2 >= res.get("folds", folds)}
                        row["sel " + key] = pr(sel, truth)
            sj = os.path.join(r, "stats", "stats.json")
            if os.path.isfile(sj):
                doc = json.load(open(sj))
                found = {g["region"] for g in doc["regions"] if g["significant_tfce"] * 2 > g["vertices"]}
                row["tfce regions"] = pr(found, truth)
                sig = sum(g["significant_tfce"] for g in doc["regions"])
                sig_in = sum(g["significant_tfce"] for g in doc["regions"] if g["region"] in truth)
                verts_in = sum(g["vertices"] for g in doc["regions"] if g["region"] in truth)
                row["tfce vertices"] = (sig_in / sig if sig else float("nan"), sig_in / verts_in if verts_in else float("nan"), sig)
                row["significant"] = doc["significant"]
                row["stats seconds"] = doc["seconds"]
            rows.append(row)
    return rows


def fmt_pr(x):
    if not x:
        return "–"
    p, r, n = x
    return "%s / %.2f (%d)" % ("–" if p != p else "%.2f" % p, r, n)


def markdown(rows):
    print("| d × | method | Dice min / median | truth dist. median (mm) | AUC KNN | AUC SVM-lin | AUC RF | "
          "AUC KNN + CFS | AUC KNN + forward | CFS regions P / R (n) | forward regions P / R (n) | "
          "TFCE regions P / R (n) | TFCE vertices P / R (n) |")
    print("|" + "---|" * 13)
    for r in rows:
        g = lambda k: ("%.2f" % r[k]) if k in r else "–"
        print("| %s | %s | %.3f / %.3f | %.2f | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["scale"], r["method"], r["dice_min"], r["dice_median"], r["dist_median"], g("auc knn/none"),
            g("auc svm-linear/none"), g("auc rf/none"), g("auc knn/cfs"), g("auc knn/forward"),
            fmt_pr(r.get("sel knn/cfs")), fmt_pr(r.get("sel knn/forward")), fmt_pr(r.get("tfce regions")),
            fmt_pr(r.get("tfce vertices"))))


if __name__ == "__main__":
    rows = summarise(sys.argv[1])
    if "--json" in sys.argv:
        print(json.dumps(rows, indent=1))
    else:
        markdown(rows)
