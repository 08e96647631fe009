#!/usr/bin/env bash
# Registration with the area map next to the intrinsic map (docs/area.md), each with and without relaxation η,
# printed as Markdown tables:
#  1. the real pair fsaverage5 -> fs_LR 32k constrained by Desikan-Killiany, held-out Destrieux and Schaefer-100;
#  2. generated pairs with planted graph flips: distance to the true correspondence and held-out Dice.
# Usage: scripts/area_eval.sh [BUILD_DIR] [SEEDS] [FLIPS] [VERTICES]
set -euo pipefail
build=${1:-build}
seeds=${2:-"2 3 4 5"}
flips=${3:-"0 2 4"}
vertices=${4:-16000}
g="$build/gcmap"
py=${GCMAP_PYTHON:-$(sed -n "s/^GCMAP_PYTHON:[A-Z]*=//p" "$build/CMakeCache.txt")}
data=${GCMAP_DATA:-$(dirname "$0")/../../shared/data}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Rows of a register report's comparison by method: "area", "area r" (+ relaxation), "intrinsic", "intrinsic r", ...
rows='
def rows(*paths):
    by = {}
    for p in paths:
        for c in json.load(open(p))["comparison"]:
            m = c["method"]
            key = m.split(" ")[0] + (" r" if "+ relaxation" in m else "")
            by.setdefault(key, c)
    return by
'

if [ -d "$data/fsaverage5" ] && [ -d "$data/fsLR-32k" ]; then
  fs5=$data/fsaverage5 lr=$data/fsLR-32k
  echo "## Real pair: fsaverage5 -> fs_LR 32k, constrained by Desikan-Killiany"
  echo
  for held in "schaefer-100:$fs5/label/lh.schaefer-100_mics.annot:$lr/parcellations/schaefer-100_conte69_lh.label.gii"; do
    IFS=: read -r name hs ht <<< "$held"
    for m in area intrinsic; do
      "$g" register "$fs5/surf/lh.white" "$lr/surfaces/fsLR-32k.L.surf.gii" --labels-src "$fs5/label/lh.aparc_mics.annot" \
        --labels-tgt "$lr/parcellations/aparc-aseg_conte69_lh.label.gii" --score-src "$hs" --score-tgt "$ht" \
        --method $m -o "$tmp/real-$name-$m" --json > "$tmp/real-$name-$m.json"
    done
  done
  "$py" - "$tmp" <<PY
import json, os, sys
$rows
t = sys.argv[1]
print("| held out | method | Dice DK (constraint) | held-out Dice | flipped faces | seconds |")
print("|---|---|---|---|---|---|")
for name in ["schaefer-100"]:
    for m in ["area", "intrinsic"]:
        r = json.load(open(os.path.join(t, f"real-{name}-{m}.json")))
        for c in r["comparison"]:
            print(f"| {name} | {c['method']} | {c['dice']:.3f} | {c.get('held_out_dice', float('nan')):.3f} | "
                  f"{c.get('flipped_faces', '-')} | {r['seconds']['total']:.1f} |")
PY
  echo
fi

echo "## Generated pairs: $vertices-vertex subject onto its base"
echo
for s in $seeds; do
  for f in $flips; do
    d=$tmp/s$s-f$f
    "$g" synth -o "$d" --vertices "$vertices" --subjects 1 --flips "$f" --seed "$s" >/dev/null
    for m in area intrinsic; do
      "$g" register "$d/sub-001/surf/lh.white" "$d/base/surf/lh.white" --labels-src "$d/sub-001/label/lh.aparc.annot" \
        --labels-tgt "$d/base/label/lh.aparc.annot" --truth "$d/sub-001/truth.csv" \
        --score-src "$d/sub-001/label/lh.heldout.annot" --score-tgt "$d/base/label/lh.heldout.annot" \
        --method $m -o "$d/reg-$m" --json > "$d-$m.json" 2> "$d-$m.err" || echo "seed $s flips $f $m: $(cat "$d-$m.err")" >&2
    done
  done
done
"$py" - "$tmp" <<PY
import glob, json, os, sys, collections
$rows
t = sys.argv[1]
groups = collections.defaultdict(list)
for p in sorted(glob.glob(os.path.join(t, "s*-f*-area.json"))):
    q = p.replace("-area.json", "-intrinsic.json")
    try:
        by = rows(p, q)
    except (ValueError, FileNotFoundError):
        continue
    meas = json.load(open(p.replace("-area.json", "/synth.json")))["subjects"][0]["flips_measured"]
    groups[meas].append(by)
keys = ["intrinsic", "intrinsic r", "area", "area r"]
print("| flips (measured) | pairs | truth mean (mm): " + " / ".join(keys) + " | truth max (mm): " + " / ".join(keys) +
      " | held-out Dice: " + " / ".join(keys) + " |")
print("|---|---|---|---|---|")
def mean(xs): return sum(xs) / len(xs) if xs else float("nan")
for k in sorted(groups):
    bs = groups[k]
    def col(key, field, agg):
        vals = [b[key][field] for b in bs if key in b and field in b[key]]
        return f"{agg(vals):.3f}" if vals else "-"
    print(f"| {k} | {len(bs)} | " + " / ".join(col(x, "truth_error_mean", mean) for x in keys) + " | " +
          " / ".join(col(x, "truth_error_max", lambda v: max(v) if v else float('nan')) for x in keys) + " | " +
          " / ".join(col(x, "held_out_dice", mean) for x in keys) + " |")
PY
