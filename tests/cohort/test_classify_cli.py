#!/usr/bin/python3
"""`gcmap cohort classify / plant / plant-store` and `gcmap synth --cohort` as a user meets them (issues 23 and 24):
-o like every command, outputs that never replace an input and appear together or not at all (an error, a kill, a
write limit), options refused with a message naming them, group spellings, bounded work, and synthetic cohorts whose
--effect, --effect-scale 0 and --seed do what they say."""
import argparse
import hashlib
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time


def run(cmd, expect=0, **kw):
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if expect is not None and p.returncode != expect:
        sys.exit("FAIL: %s exited %d (expected %d)\nstdout:\n%s\nstderr:\n%s" % (" ".join(cmd), p.returncode, expect,
                                                                               p.stdout, p.stderr))
    return p


def refused(cmd, *words):
    p = subprocess.run(cmd, capture_output=True, text=True)
    check(p.returncode != 0, "accepted: " + " ".join(cmd))
    check(p.returncode < 128 and p.returncode > 0, "crashed (%d): %s" % (p.returncode, " ".join(cmd)))
    for w in words:
        check(w in p.stderr, "%s: the message does not name %r:\n%s" % (" ".join(cmd), w, p.stderr))
    return p


def check(cond, what):
    if not cond:
        sys.exit("FAIL: " + what)


def sha(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def nothing_left(folder, parent):
    check(not os.path.exists(folder), folder + " was left behind")
    hidden = [f for f in os.listdir(parent) if f.startswith(".gcmap-") or ".tmp" in f]
    check(not hidden, "staging left in %s: %s" % (parent, hidden))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gcmap", required=True)
    a = ap.parse_args()
    g = a.gcmap
    tmp = tempfile.mkdtemp(prefix="gcmap-classify-test-")
    try:
        t = os.path.join(tmp, "t.csv")
        run([g, "cohort", "plant", t, "--subjects", "40", "--features", "8", "--planted", "3", "--effect", "1.5"])
        base = [g, "cohort", "classify", "--table", t, "--permutations", "0", "--classifiers", "knn"]

        # -o and --out; the protocol says what ran inside the training folds; the interval is the corrected t.
        res = os.path.join(tmp, "res")
        run(base + ["-o", res])
        doc = json.load(open(os.path.join(res, "classify.json")))
        row = doc["results"][0]
        check(row["protocol"] == "cv", "fixed hyper-parameters and no selection printed as %r" % row["protocol"])
        check(row["pooled"]["auc"] > 0.8, "planted table: AUC %s" % row["pooled"]["auc"])
        lo, hi = row["pooled"]["auc_ci95"]
        check(lo < row["fold_auc_mean"] < hi, "interval %s around %s" % ((lo, hi), row["fold_auc_mean"]))
        check("Nadeau" in doc["interval"], "interval method not named")
        run(base + ["--out", os.path.join(tmp, "res2")])
        check(os.path.exists(os.path.join(tmp, "res2", "roc.svg")), "--out alias")
        doc = json.loads(run(base + ["--select", "cfs", "--protocol", "nested", "--json"]).stdout)
        check(doc["results"][0]["protocol"] == "nested" and "cfs" in doc["results"][0]["fitted_inside_training_folds"],
              "nested selection: %s" % doc["results"][0])

        # Outputs never replace an input (issue 24.4).
        before = sha(t)
        refused(base + ["--predictions", t], "overwrite")
        check(sha(t) == before, "--predictions replaced the table")
        d = os.path.join(tmp, "d")
        os.makedirs(d)
        shutil.copy(t, os.path.join(d, "roc.svg"))
        refused([g, "cohort", "classify", "--table", os.path.join(d, "roc.svg"), "--permutations", "0", "-o", d], "overwrite")
        check(sha(os.path.join(d, "roc.svg")) == before and sorted(os.listdir(d)) == ["roc.svg"], "-o DIR replaced DIR/roc.svg")

        # Options refused with a message naming them (24.8, 24.12), bounded work (24.6), before any output.
        out = os.path.join(tmp, "never")
        refused(base + ["--knn-k", "0", "-o", out], "--knn-k")
        p = refused(base + ["--folds", "abc", "-o", out], "--folds", "abc")
        check("stoi" not in p.stderr, p.stderr)
        refused(base + ["--repeats", "100000000", "-o", out], "--repeats")
        refused(base + ["--permutations", "1000000", "-o", out], "--permutations")
        refused(base[:-4] + ["--classifiers", "knn", "--repeats", "1000", "--permutations", "100000", "--folds", "10", "-o", out],
                "models")
        refused(base + ["--folds", "30", "-o", out], "--folds 30")  # refused after reading: still nothing written
        nothing_left(out, tmp)

        # A write limit and a kill leave nothing (24.9).
        def limit():
            resource.setrlimit(resource.RLIMIT_FSIZE, (3000, 3000))
        p = subprocess.run(base + ["-o", out], capture_output=True, text=True, preexec_fn=limit)
        check(p.returncode != 0, "a 3000-byte write limit was not noticed")
        nothing_left(out, tmp)
        pr = subprocess.Popen(base[:5] + ["--permutations", "100000", "--classifiers", "rf", "-o", out],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(1.5)
        check(pr.poll() is None, "the long run to kill ended early (%s)" % pr.returncode)
        pr.send_signal(signal.SIGTERM)
        pr.wait(timeout=30)
        nothing_left(out, tmp)

        # Group spellings (24.8): common ones read, others refused naming the values and the option that maps them.
        rows = open(t).read().splitlines()
        def relabel(name, c0, c1):
            path = os.path.join(tmp, name)
            with open(path, "w") as f:
                f.write(rows[0] + "\n")
                for r in rows[1:]:
                    cells = r.split(",")
                    cells[1] = c1 if cells[1] == "1" else c0
                    f.write(",".join(cells) + "\n")
            return path
        cmd = [g, "cohort", "classify", "--permutations", "0", "--classifiers", "knn", "--json", "--table"]
        doc = json.loads(run(cmd + [relabel("pc.csv", "Control", "Patient")]).stdout)
        check(doc["subjects"] == 40 and doc["patients"] == 20, "Control/Patient: %s of 40" % doc["subjects"])
        ep = relabel("ep.csv", "HC", "EP")
        refused(cmd + [ep], "'EP'", "--groups")
        doc = json.loads(run(cmd + [ep, "--groups", "control=HC,patient=EP"]).stdout)
        check(doc["subjects"] == 40 and doc["patients"] == 20, "--groups control=HC,patient=EP")

        # plant / plant-store: non-finite values refused, the surface never replaced.
        refused([g, "cohort", "plant", os.path.join(tmp, "n.csv"), "--effect", "nan"], "--effect")
        x = os.path.join(tmp, "x.gii")
        with open(x, "w") as f:
            f.write("not a surface, but an input all the same\n")
        xs = sha(x)
        refused([g, "cohort", "plant-store", x, "--surface", x, "--labels", t, "--effects", t], "overwrite")
        check(sha(x) == xs, "plant-store replaced its --surface")
        refused([g, "cohort", "plant-store", os.path.join(tmp, "s.h5"), "--surface", x, "--labels", t, "--effects", t,
                 "--scale", "nan"], "--scale")

        # Synthetic cohorts (23.4): --effect honoured or refused, a null plants nothing, --seed reseeds everything.
        def synth(name, *extra):
            o = os.path.join(tmp, name)
            p = run([g, "synth", "-o", o, "--vertices", "800", "--regions", "12", "--cohort", "4"] + list(extra))
            return o, p.stdout
        o1, _ = synth("c1")
        uses_table = "built in" not in json.load(open(os.path.join(o1, "synth.json")))["cohort"]["effects_table"]
        if uses_table:
            refused([g, "synth", "-o", os.path.join(tmp, "c9"), "--vertices", "800", "--cohort", "4", "--effect", "0.6"],
                    "--effect", "--effect-scale")
        for extra in (["--effect", "0"], ["--effect-scale", "0"]):
            o, msg = synth("null" + extra[0], *extra)
            check("(0 regions with a planted effect" in msg, "%s: %s" % (extra, msg))
            planted = [r.split(",")[2] for r in open(os.path.join(o, "truth", "effects.csv")).read().splitlines()[1:]]
            check(set(planted) <= {"0"}, "%s flagged planted regions: %s" % (extra, planted))
        o2, _ = synth("c2", "--seed", "2")
        o1b, _ = synth("c1b")
        same = lambda p, q, f: open(os.path.join(p, f), "rb").read() == open(os.path.join(q, f), "rb").read()
        check(same(o1, o1b, "participants.tsv") and same(o1, o1b, "sub-001/surf/lh.thickness"), "the same seed differs")
        check(not same(o1, o2, "participants.tsv"), "--seed 2 kept the ages and sexes")
        check(not same(o1, o2, "sub-002/surf/lh.thickness"), "--seed 2 kept the thickness")
        print("ok")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
