#!/usr/bin/python3
"""Issue 26 item 5: one report schema. Runs the commands that write JSON reports on a small generated study and
checks every report against docs/reports.md: each top-level key is documented for its command, every "seconds" is an
object of numbers (never a bare number), and none of the retired names appears anywhere (only_a, only_b, colours,
regions_planted, released_regions)."""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

RETIRED = {"only_a", "only_b", "colours", "regions_planted", "released_regions"}


def run(cmd):
    p = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("FAIL: %s exited %d\n%s\n%s" % (" ".join(map(str, cmd)), p.returncode, p.stdout, p.stderr))
    return p.stdout


def documented(doc):
    """Per command (a '### `gcmap NAME`' heading), the keys of its table's first column."""
    keys, cmd = {}, None
    for line in open(doc, encoding="utf-8"):
        m = re.match(r"^### `gcmap ([a-z -]+)`", line)
        if m:
            cmd = m.group(1).strip()
            keys[cmd] = set()
            continue
        m = re.match(r"^\| (`[A-Za-z0-9_]+`(?:, `[A-Za-z0-9_]+`)*) \|", line)
        if m and cmd:
            keys[cmd].update(re.findall(r"`([A-Za-z0-9_]+)`", m.group(1)))
    return keys


def walk(j, path, errors):
    if isinstance(j, dict):
        for k, v in j.items():
            where = path + "." + k
            if k in RETIRED:
                errors.append(where + ": a retired name")
            if k == "seconds":
                if not isinstance(v, dict) or not all(isinstance(x, (int, float)) for x in v.values()):
                    errors.append(where + ": 'seconds' must be an object of numbers, is " + json.dumps(v)[:80])
            walk(v, where, errors)
    elif isinstance(j, list):
        for i, v in enumerate(j[:50]):
            walk(v, "%s[%d]" % (path, i), errors)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gcmap", required=True)
    ap.add_argument("--doc", required=True)
    a = ap.parse_args()
    g = a.gcmap
    docs = documented(a.doc)
    errors = []
    with tempfile.TemporaryDirectory() as t:
        run([g, "synth", "-o", t + "/s", "--vertices", "3000", "--regions", "20", "--subjects", "1", "--flips", "1"])
        surf, lab = t + "/s/base/surf/lh.white", t + "/s/base/label/lh.aparc.annot"
        sub, sublab = t + "/s/sub-001/surf/lh.white", t + "/s/sub-001/label/lh.aparc.annot"
        reports = {"synth": t + "/s/synth.json"}
        run([g, "prepare", surf, "--labels", lab, "-o", t + "/p.ply"])
        reports["prepare"] = t + "/p.json"
        run([g, "map", surf, "--labels", lab, "-o", t + "/m.obj"])
        reports["map"] = t + "/m.json"
        run([g, "graph", surf, "--labels", lab, "-o", t + "/g.json"])
        reports["graph"] = t + "/g.json"
        run([g, "register", sub, surf, "--labels-src", sublab, "--labels-tgt", lab, "--truth",
             t + "/s/sub-001/truth.csv", "-o", t + "/r"])
        reports["register"] = t + "/r/report.json"
        run([g, "synth", "-o", t + "/c", "--vertices", "2000", "--cohort", "8", "--effect-scale", "4"])
        reports["synth cohort"] = t + "/c/synth.json"
        # cohort register writes its summary to stdout (--json) only
        with open(t + "/cohort-register.json", "w") as f:
            f.write(run([g, "cohort", "register", t + "/c", "-o", t + "/cr", "-j", "2", "--json"]))
        reports["cohort register"] = t + "/cohort-register.json"
        run([g, "cohort", "classify", t + "/cr/cohort.h5", "-o", t + "/k", "--permutations", "0", "--repeats", "1", "--folds", "4"])
        reports["cohort classify"] = t + "/k/classify.json"
        run([g, "cohort", "stats", t + "/cr/cohort.h5", "-o", t + "/st", "--permutations", "0"])
        reports["cohort stats"] = t + "/st/stats.json"
        for cmd, path in reports.items():
            if not os.path.exists(path):
                errors.append("%s: no report at %s (%s)" % (cmd, path, sorted(os.listdir(os.path.dirname(path)))))
                continue
            j = json.load(open(path))
            walk(j, cmd, errors)
            if cmd not in docs:
                errors.append("%s: no section '### `gcmap %s`' in %s" % (cmd, cmd, a.doc))
                continue
            for k in j:
                if k not in docs[cmd]:
                    errors.append("%s: top-level key '%s' is not documented in %s" % (cmd, k, a.doc))
    if errors:
        sys.exit("FAIL:\n  " + "\n  ".join(errors))
    print("ok: %d reports match %s" % (len(reports), a.doc))


if __name__ == "__main__":
    main()
