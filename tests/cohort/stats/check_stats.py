#!/usr/bin/python3
"""`gcmap cohort stats` against numpy and scipy, and its overlays read back by nibabel (run by ctest under
/usr/bin/python3). A small store is planted by `gcmap cohort plant-store` on a flat 60 mm grid with three
Desikan-Killiany regions and a medial-wall strip (NaN); then, for a group t-contrast, a continuous effect (age), an
F-contrast (age and sex) and a design-matrix CSV, every vertex's statistic and p are recomputed with
numpy.linalg.lstsq and scipy.stats, and every .func.gii and .mgh overlay is compared with stats.csv."""
import argparse
import csv
import os
import shutil
import subprocess
import sys
import tempfile

try:
    import h5py
    import nibabel as nib
    import numpy as np
    from scipy import stats as st
except ImportError as e:  # pragma: no cover
    print("skipping: " + str(e))
    sys.exit(77)


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("FAIL: %s exited %d\n%s%s" % (" ".join(cmd), p.returncode, p.stdout, p.stderr))
    return p


def check(cond, what):
    if not cond:
        sys.exit("FAIL: " + what)
    print("ok: " + what)


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) if r[k] != "" else np.nan for r in rows]) for k in rows[0]}


def same(a, b, rtol=1e-6, atol=1e-9):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return a.shape == b.shape and np.array_equal(np.isnan(a), np.isnan(b)) and \
        np.allclose(a[~np.isnan(a)], b[~np.isnan(b)], rtol=rtol, atol=atol)


def glm(Y, X, C):
    """t (one row) or F (several) and p per column of Y, NaN where a column is not finite."""
    n, p = X.shape
    ok = np.isfinite(Y).all(axis=0)
    B, _, rank, _ = np.linalg.lstsq(X, np.where(ok, Y, 0), rcond=None)
    assert rank == p
    df = n - p
    s2 = ((np.where(ok, Y, 0) - X @ B) ** 2).sum(axis=0) / df
    XtXi = np.linalg.inv(X.T @ X)
    CB = C @ B
    s2 = np.where(ok, s2, np.nan)  # the wall: no fit
    if C.shape[0] == 1:
        t = CB[0] / np.sqrt(s2 * (C @ XtXi @ C.T)[0, 0])
        pv = 2 * st.t.sf(np.abs(t), df)
        stat = t
    else:
        M = np.linalg.inv(C @ XtXi @ C.T)
        stat = np.einsum("iv,ij,jv->v", CB, M, CB) / (C.shape[0] * s2)
        pv = st.f.sf(stat, C.shape[0], df)
    stat[~ok] = np.nan
    pv[~ok] = np.nan
    eff = np.where(ok, CB[0], np.nan)
    return stat, pv, eff if C.shape[0] == 1 else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gcmap", required=True)
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="gcmap-stats-test-")
    try:
        # A 20×20 grid of 3 mm squares; regions by x (entorhinal 6, fusiform 7, precuneus 25), the bottom strip wall (0).
        n, h = 20, 3.0
        xs = [(j * h, i * h) for i in range(n + 1) for j in range(n + 1)]
        faces = []
        for i in range(n):
            for j in range(n):
                q = i * (n + 1) + j
                faces += [(q, q + 1, q + n + 2), (q, q + n + 2, q + n + 1)]
        with open(os.path.join(tmp, "grid.off"), "w") as f:
            f.write("OFF\n%d %d 0\n" % (len(xs), len(faces)))
            f.writelines("%g %g 0\n" % p for p in xs)
            f.writelines("3 %d %d %d\n" % t for t in faces)
        with open(os.path.join(tmp, "labels.txt"), "w") as f:
            for x, y in xs:
                f.write("%d\n" % (0 if y < 4 else 6 if x < 20 else 7 if x < 40 else 25))
        with open(os.path.join(tmp, "effects.csv"), "w") as f:
            f.write("i,Structure,d_icv\n1,L_entorhinal,-1.2\n2,L_fusiform,-0.1\n3,L_precuneus,-0.6\n")
        store = os.path.join(tmp, "cohort.h5")
        run([a.gcmap, "cohort", "plant-store", store, "--surface", os.path.join(tmp, "grid.off"), "--labels",
             os.path.join(tmp, "labels.txt"), "--effects", os.path.join(tmp, "effects.csv"), "--subjects", "40",
             "--scale", "2"])
        with h5py.File(store, "r") as f:
            names = [s.decode() if isinstance(s, bytes) else s for s in f["attributes/names"][:]]
            Y = f["data"][:, :, names.index("thickness")].astype(np.float64)
            groups = [s.decode() if isinstance(s, bytes) else s for s in f["subjects/group"][:]]
            ids = [s.decode() if isinstance(s, bytes) else s for s in f["subjects/id"][:]]
            age, sex = f["subjects/covariates/age"][:], f["subjects/covariates/sex"][:]
        g = np.array([1.0 if x == "patient" else 0.0 for x in groups])
        X = np.column_stack([np.ones(len(g)), g, age, sex])
        check(np.isnan(Y).any() and np.isfinite(Y).any(), "the store has a NaN wall and finite vertices")

        cases = [("group", np.array([[0, 1, 0, 0.0]])), ("age", np.array([[0, 0, 1, 0.0]])),
                 ("age,sex", np.array([[0, 0, 1, 0], [0, 0, 0, 1.0]]))]
        for contrast, C in cases:
            out = os.path.join(tmp, "st_" + contrast.replace(",", "_"))
            run([a.gcmap, "cohort", "stats", store, "--formula", "group + age + sex", "--contrast", contrast,
                 "--permutations", "20", "-o", out])
            s = read_csv(os.path.join(out, "stats.csv"))
            ref, pref, eff = glm(Y, X, C)
            name = "F" if C.shape[0] > 1 else "t"
            check(same(s[name], ref, rtol=1e-7, atol=1e-9),
                  "%s-contrast %s: %s equals numpy lstsq (max diff %.2g)" % (name, contrast, name, np.nanmax(np.abs(s[name] - ref))))
            check(same(s["p"], pref, rtol=1e-6, atol=1e-14),
                  "%s-contrast %s: p equals scipy.stats.%s (max diff %.2g)" % (name, contrast, "f.sf" if name == "F" else "t.sf",
                                                                              np.nanmax(np.abs(s["p"] - pref))))
            if eff is not None:
                check(same(s["effect"], eff, rtol=1e-7, atol=1e-10), "%s: the effect c.b equals numpy" % contrast)
            # Every overlay, read by nibabel, holds the map of stats.csv (float32).
            sig = -np.log10(s["p"]) * (1 if name == "F" else np.where(s[name] >= 0, 1, -1))
            cols = {"d": s["d"], name: s[name], "p": s["p"], "q_fdr": s["q_fdr"], "p_max_" + name: s["p_max_" + name],
                    "tfce": s["tfce"], "p_tfce": s["p_tfce"], "cluster": s["cluster"], "sig": sig}
            if name == "t":
                cols["effect"] = s["effect"]
            for key, want in cols.items():
                gii = nib.load(os.path.join(out, key + ".func.gii")).darrays[0].data
                mgh = nib.load(os.path.join(out, key + ".mgh"))
                check(mgh.shape == (len(want), 1, 1) and gii.shape == (len(want),), "%s %s overlays have one value per vertex" % (contrast, key))
                tol = 1e-6 if key == "sig" else 0  # sig: numpy's log10 against the C library's
                check(same(gii, want.astype(np.float32), rtol=tol, atol=0) and
                      same(np.asarray(mgh.dataobj).reshape(-1), want.astype(np.float32), rtol=tol, atol=0),
                      "%s: %s.func.gii and %s.mgh read back equal to stats.csv" % (contrast, key, key))
        # A design-matrix CSV (rows shuffled, matched by id) gives the formula's numbers.
        with open(os.path.join(tmp, "X.csv"), "w") as f:
            f.write("id,one,patient,age\n")
            for i in reversed(range(len(ids))):
                f.write("%s,1,%d,%r\n" % (ids[i], g[i], float(age[i])))
        out = os.path.join(tmp, "st_design")
        run([a.gcmap, "cohort", "stats", store, "--design", os.path.join(tmp, "X.csv"), "--contrast", "0 1 0",
             "--permutations", "0", "--no-tfce", "-o", out])
        ref, _, _ = glm(Y, X[:, :3], np.array([[0, 1, 0.0]]))
        check(same(read_csv(os.path.join(out, "stats.csv"))["t"], ref, rtol=1e-7, atol=1e-9), "a design CSV gives numpy's t")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("stats agree with numpy/scipy; overlays read back by nibabel")


if __name__ == "__main__":
    main()
