#!/usr/bin/env python3
"""Tables 5.2, 5.3 and 5.5 of the dissertation in their shape, from the classify.csv files that
scripts/ad_experiment.sh writes (OUT/type2-all, OUT/type2-signed-thickness), with the dissertation's ADNI numbers
next to ours. Standard library only. Usage: ad_tables.py OUT"""
import csv
import os
import sys

FOLDS = [5, 7, 9, 10]
SEL = [("none", "all"), ("forward", "FSFS"), ("cfs", "CFS"), ("vsurf", "VSURF")]
# Dissertation Table 5.2 (KNN / SVM accuracy %, ADNI 50 AD + 50 controls, Type 2, 595 features; FSFS with the
# number of features in brackets), Table 5.5 (RF, out-of-bag) and Table 5.3.
DISS = {
    "none": ["70.0/75.0", "74.0/74.0", "73.0/75.0", "71.0/77.0"],
    "forward": ["87.0 (103)/86.0 (106)", "85.0 (194)/83.0 (98)", "87.0 (108)/84.0 (73)", "88.0 (98)/86.0 (98)"],
    "cfs": ["78.0/79.0", "81.0/81.0", "80.3/80.0", "81.5/81.0"],
    "vsurf": ["80.0/82.0", "77.0/79.0", "81.0/80.0", "81.0/82.0"],
}
DISS_RF = {"none": ("78.0", "all"), "forward": ("83.0", "19"), "cfs": ("79.0", "16"), "vsurf": ("80.0", "3")}
DISS_53 = {"knn": ("6.0", "18.0", "88.0", "0.882"), "svm-rbf": ("8.0", "20.0", "86.0", "0.856")}


def load(path):
    rows = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            prot = "all-subjects" if r["protocol"] == "all-subjects" else "nested"
            rows[(r["classifier"], r["selection"], prot, int(r["folds"]))] = r
    return rows


def pct(r, key="accuracy"):
    return "%.0f" % (100 * float(r[key])) if r else "–"


DISS_51 = {"all": ["45.0/48.0", "42.4/68.1", "40.9/60.6", "50.0/65.0"],
           "5": ["75.5/77.0", "80.3/81.5", "81.5/75.5", "83.0/80.0"],
           "6": ["77.0/78.5", "80.3/80.3", "80.3/75.5", "84.0/81.0"],
           "7": ["72.0/77.0", "80.3/78.5", "75.75/75.75", "80.0/81.5"]}


def table51(out):
    """Table 5.1's shape: Type 1, KNN / SVM accuracy % per fold count, every attribute and the three subsets."""
    if not os.path.exists(os.path.join(out, "type1-all", "classify.csv")):
        return
    print("\n#### Type 1 (vertex x attributes), no selection: Table 5.1's shape\n")
    print("Accuracy % (pooled out-of-fold), KNN / SVM-RBF; the dissertation's KNN / SVM below each row:\n")
    print("| attributes | " + " | ".join("%d-fold" % k for k in FOLDS) + " | features |")
    print("|---|" + "---|" * (len(FOLDS) + 1))
    for name, label in [("all", "all 19"), ("5", "5 (2,3,5,6,7)"), ("6", "6 (2,3,5,6,7,10)"), ("7", "7 (1,3,5,6,7,10,12)")]:
        path = os.path.join(out, "type1-" + name, "classify.csv")
        if not os.path.exists(path):
            continue
        rows = load(path)
        cells = [" / ".join(pct(rows.get((c, "none", "nested", k))) for c in ("knn", "svm-rbf")) for k in FOLDS]
        nfeat = "%.0f" % float(rows[("knn", "none", "nested", 10)]["mean_selected"])
        print("| %s | %s | %s |" % (label, " | ".join(cells), nfeat))
        print("| %s, dissertation (ADNI) | %s | %s |" % (label, " | ".join(DISS_51[name]), "vertices x " + name.replace("all", "17")))


def main(out):
    table51(out)
    for name, title in [("type2-all", "Type 2 (eq. 5.1, squared distance from the training controls' mean), all 19 attributes"),
                        ("type2-signed-thickness", "signed Type 2 of thickness (gcmap's default features)")]:
        path = os.path.join(out, name, "classify.csv")
        if not os.path.exists(path):
            continue
        rows = load(path)
        n_feat = ""
        print("\n#### %s\n" % title)
        print("Accuracy % (pooled out-of-fold), KNN / SVM-RBF / RF, and the mean number of features kept at 10 folds:\n")
        print("| selection | protocol | " + " | ".join("%d-fold" % k for k in FOLDS) + " | features (10-fold) |")
        print("|---|---|" + "---|" * (len(FOLDS) + 1))
        for sel, label in SEL:
            for prot in (["nested"] if sel == "none" else ["nested", "all-subjects"]):
                cells = []
                for k in FOLDS:
                    cells.append(" / ".join(pct(rows.get((c, sel, prot, k))) for c in ("knn", "svm-rbf", "rf")))
                r10 = rows.get(("knn", sel, prot, 10))
                kept = "%.0f" % float(r10["mean_selected"]) if r10 else "–"
                print("| %s | %s | %s | %s |" % (label, prot if sel != "none" else "cv (A0 inside)", " | ".join(cells), kept))
            print("| %s | dissertation (ADNI), KNN / SVM | %s | %s |" % (label, " | ".join(DISS[sel]),
                  {"none": "595", "forward": "98", "cfs": "16", "vsurf": "3"}[sel]))
        print("\nAUC (pooled out-of-fold), 10-fold, KNN / SVM-RBF / RF:\n")
        print("| selection | nested | all subjects first |")
        print("|---|---|---|")
        for sel, label in SEL:
            cell = lambda prot: " / ".join("%.2f" % float(rows[(c, sel, prot, 10)]["auc"]) if (c, sel, prot, 10) in rows else "–"
                                           for c in ("knn", "svm-rbf", "rf"))
            print("| %s | %s | %s |" % (label, cell("nested"), cell("all-subjects") if sel != "none" else "(= nested)"))
        print("\nTable 5.3's shape: FSFS (forward), 10-fold:\n")
        print("| classifier | protocol | FPR % | FNR % | accuracy % | AUC |")
        print("|---|---|---|---|---|---|")
        for c in ("knn", "svm-rbf", "rf"):
            for prot in ("nested", "all-subjects"):
                r = rows.get((c, "forward", prot, 10))
                if r:
                    print("| %s | %s | %.0f | %.0f | %.0f | %.2f |" % (c, prot, 100 * (1 - float(r["specificity"])),
                          100 * (1 - float(r["sensitivity"])), 100 * float(r["accuracy"]), float(r["auc"])))
            if c in DISS_53:
                print("| %s | dissertation (ADNI) | %s | %s | %s | %s |" % ((c,) + DISS_53[c]))
        print("\nTable 5.5's shape: RF accuracy % (ours: 10-fold CV; the dissertation: out-of-bag), features kept:\n")
        print("| selection | nested | all subjects first | features (nested) | dissertation (OOB) | its features |")
        print("|---|---|---|---|---|---|")
        for sel, label in SEL:
            rn, ra = rows.get(("rf", sel, "nested", 10)), rows.get(("rf", sel, "all-subjects", 10))
            print("| %s | %s | %s | %s | %s | %s |" % (label, pct(rn), pct(ra) if sel != "none" else "(= nested)",
                  "%.0f" % float(rn["mean_selected"]) if rn else "–", DISS_RF[sel][0], DISS_RF[sel][1]))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "ad-experiment")
