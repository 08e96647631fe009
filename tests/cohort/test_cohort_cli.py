#!/usr/bin/python3
"""End-to-end test of `gcmap cohort` on a tiny synthetic cohort (run by ctest under /usr/bin/python3):
the store read back by h5py against /work/cohort-store.md, the per-subject GIfTI files, resumption, a failing
subject, and (with --snakefile) the Snakemake workflow giving the same store as the in-process run."""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

try:
    import h5py
    import numpy as np
except ImportError as e:  # pragma: no cover
    print("skipping: " + str(e))
    sys.exit(77)


def run(cmd, expect=0, **kw):
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if expect is not None and p.returncode != expect:
        sys.exit("FAIL: %s exited %d (expected %d)\nstdout:\n%s\nstderr:\n%s" % (" ".join(cmd), p.returncode, expect,
                                                                               p.stdout, p.stderr))
    return p


def check(cond, what):
    if not cond:
        sys.exit("FAIL: " + what)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gcmap", required=True)
    ap.add_argument("--snakefile")
    ap.add_argument("--subjects", type=int, default=3)
    ap.add_argument("--vertices", type=int, default=2000)
    a = ap.parse_args()
    gcmap = a.gcmap
    tmp = tempfile.mkdtemp(prefix="gcmap-cohort-test-")
    try:
        study, out = os.path.join(tmp, "study"), os.path.join(tmp, "out")
        run([gcmap, "synth", "-o", study, "--vertices", str(a.vertices), "--cohort", str(a.subjects), "--effect-scale", "4"])
        for f in ["participants.tsv", "truth/effects.csv", "base/surf/lh.pial", "sub-001/surf/lh.sulc",
                  "sub-001/surf/lh.curv", "sub-001/surf/lh.area", "truth/sub-001.planted.csv"]:
            check(os.path.exists(os.path.join(study, f)), "synth --cohort wrote no " + f)
        p = run([gcmap, "cohort", "register", study, "-o", out, "-j", "2", "--json"])
        rep = json.loads(p.stdout)
        check(rep["done"] == a.subjects and rep["failed"] == 0, "first run: %s" % rep)
        S = a.subjects
        with h5py.File(os.path.join(out, "cohort.h5"), "r") as f:
            check(int(f.attrs["gcmap_cohort_version"]) == 1, "version")
            V = f["template/vertices"].shape[0]
            check(f["template/vertices"].shape == (V, 3) and f["template/vertices"].dtype == np.float64, "vertices")
            check(f["template/faces"].shape[1] == 3 and f["template/faces"].dtype == np.int32, "faces")
            check(f["template/labels"].shape == (V,) and f["template/labels"].dtype == np.int32, "labels")
            ids = f["template/label_ids"][:]
            names = [s.decode() if isinstance(s, bytes) else s for s in f["template/label_names"][:]]
            check(len(ids) == len(names) and "superiortemporal" in names, "label table %s" % names[:5])
            tname = f["template"].attrs["name"]
            check((tname.decode() if isinstance(tname, bytes) else tname) == "base", "template name")
            attrs = [s.decode() for s in f["attributes/names"][:]]
            check(attrs[-1] == "region" and "thickness" in attrs and "sharpness" in attrs, "attribute names")
            A = len(attrs)
            sid = [s.decode() for s in f["subjects/id"][:]]
            check(sid == ["sub-%03d" % (i + 1) for i in range(S)], "subject ids %s" % sid)
            groups = [s.decode() for s in f["subjects/group"][:]]
            check(set(groups) == {"control", "patient"}, "groups %s" % groups)
            for c in ["age", "sex"]:
                check(f["subjects/covariates/" + c].shape == (S,) and f["subjects/covariates/" + c].dtype == np.float64, c)
            d = f["data"]
            check(d.shape == (S, V, A) and d.dtype == np.float32 and d.chunks == (1, V, A), "data %s %s" % (d.shape, d.chunks))
            check(list(f["subjects/status"][:]) == [1] * S, "status")
            check(all(len(h) == 16 for h in f["subjects/hash"][:]), "hashes")
            for n in ["flipped_faces", "dice", "refinement_steps", "seconds", "truth_error_mean"]:
                check(f["diagnostics/" + n].shape == (S,), "diagnostics " + n)
            dice = f["diagnostics/dice"][:]
            check(np.all(dice > 0.85), "Dice %s" % dice)
            check(np.all(f["diagnostics/flipped_faces"][:] == 0), "flips")
            te = f["diagnostics/truth_error_mean"][:]
            check(np.all(np.isfinite(te)) and np.all(te < 3.0), "truth error %s" % te)
            data = d[:]
            th = data[:, :, attrs.index("thickness")]
            ok = np.isfinite(th).mean(axis=1)
            check(np.all(ok > 0.8), "thickness carried onto %s of the template" % ok)
            reg = data[:, :, -1]
            fin = np.isfinite(reg)
            check(np.all(reg[fin] == np.round(reg[fin])), "region values are label ids")
            agree = (reg == f["template/labels"][:][None, :])[fin].mean()
            check(agree > 0.75, "carried region agrees with the template on %.3f" % agree)
        # The per-subject GIfTI holds the same numbers.
        try:
            import nibabel
            g = nibabel.load(os.path.join(out, "subjects/sub-002/thickness.shape.gii")).darrays[0].data
            check(np.allclose(g, data[1, :, attrs.index("thickness")], equal_nan=True), "gifti = store row")
        except ImportError:
            pass
        # Resumption: nothing to do the second time, the same store.
        p = run([gcmap, "cohort", "register", study, "-o", out, "-j", "2", "--json"])
        rep = json.loads(p.stdout)
        check(rep["skipped"] == S and rep["done"] == 0, "resumption: %s" % rep)
        with h5py.File(os.path.join(out, "cohort.h5"), "r") as f:
            check(np.array_equal(f["data"][:], data, equal_nan=True), "resumed store differs")
        # A broken subject: one line naming it and the file, the others kept, exit 1.
        white = os.path.join(study, "sub-003/surf/lh.white")
        shutil.copy(white, white + ".bak")
        with open(white, "r+b") as fh:
            fh.truncate(200)
        p = run([gcmap, "cohort", "register", study, "-o", out, "-j", "2"], expect=1)
        errs = [l for l in p.stderr.splitlines() if l.strip()]
        check(len(errs) == 1 and "sub-003" in errs[0] and "lh.white" in errs[0], "failure line: %r" % p.stderr)
        check("1 failed" in p.stdout, "summary: %r" % p.stdout)
        with h5py.File(os.path.join(out, "cohort.h5"), "r") as f:
            st = f["subjects/status"][:]
            check(list(st) == [1, 1, 0] + [1] * (S - 3), "status after a failure %s" % st)
            check(np.all(np.isnan(f["data"][2])), "failed row is NaN")
            check(np.array_equal(f["data"][0], data[0], equal_nan=True), "other rows kept")
        check(not os.path.exists(os.path.join(out, "subjects/sub-003/result.h5")), "stale result left behind")
        os.replace(white + ".bak", white)
        p = run([gcmap, "cohort", "register", study, "-o", out, "-j", "2", "--json"])
        rep = json.loads(p.stdout)
        check(rep["done"] == 1 and rep["skipped"] == S - 1, "repair: %s" % rep)
        if a.snakefile:
            smk = os.path.join(tmp, "smk")
            run(["snakemake", "-s", a.snakefile, "--cores", "2", "--quiet", "--directory", tmp,
                 "--config", "study=" + study, "out=" + smk, "gcmap=" + gcmap])
            with h5py.File(os.path.join(out, "cohort.h5"), "r") as f, h5py.File(os.path.join(smk, "cohort.h5"), "r") as g:
                x, y = f["data"][:], g["data"][:]
                check(x.shape == y.shape, "snakemake store shape")
                check(np.array_equal(np.isnan(x), np.isnan(y)), "snakemake NaN pattern")
                diff = np.nanmax(np.abs(x - y))
                check(diff <= 1e-6, "snakemake differs from the in-process run by %g" % diff)
                for n in ["flipped_faces", "dice", "refinement_steps", "truth_error_mean"]:
                    check(np.allclose(f["diagnostics/" + n][:], g["diagnostics/" + n][:], atol=1e-6, equal_nan=True), n)
                check(list(f["subjects/hash"][:]) == list(g["subjects/hash"][:]), "hashes")
                print("snakemake store equals the in-process store (max |diff| = %g)" % diff)
        print("cohort CLI test passed")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
