#!/usr/bin/env bash
# How the comparison with the generated sphere.reg moves with its chosen error. gcmap synth writes lh.sphere.reg as
# the true correspondence plus --sphere-reg-error radians of angular noise; this registers generated pairs with each
# error and prints, per error, the sphere.reg baseline next to our registration (which does not depend on it).
# Usage: scripts/sphere_reg_error.sh [BUILD_DIR] [SEEDS] [FLIPS] [ERRORS] [VERTICES]
set -euo pipefail
build=${1:-build}
seeds=${2:-"2 3 4"}
flips=${3:-"0 2"}
errors=${4:-"0 0.01 0.03 0.1"}
vertices=${5:-16000}
g="$build/gcmap"
# Python: $GCMAP_PYTHON, else the one the build was configured with (CMake GCMAP_PYTHON).
py=${GCMAP_PYTHON:-$(sed -n "s/^GCMAP_PYTHON:[A-Z]*=//p" "$build/CMakeCache.txt")}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for e in $errors; do
  for s in $seeds; do
    for f in $flips; do
      d=$tmp/e$e-s$s-f$f
      "$g" synth -o "$d" --vertices "$vertices" --subjects 1 --flips "$f" --seed "$s" --sphere-reg-error "$e" >/dev/null
      "$g" register "$d/sub-001/surf/lh.white" "$d/base/surf/lh.white" --labels-src "$d/sub-001/label/lh.aparc.annot" \
        --labels-tgt "$d/base/label/lh.aparc.annot" --truth "$d/sub-001/truth.csv" \
        --score-src "$d/sub-001/label/lh.heldout.annot" --score-tgt "$d/base/label/lh.heldout.annot" \
        --sphere-src "$d/sub-001/surf/lh.sphere.reg" --sphere-tgt "$d/base/surf/lh.sphere.reg" \
        --sphere-label "truth + $e rad noise" -o "$d/reg" --json > "$d.json"
    done
  done
done
"$py" - "$tmp" "$errors" "$flips" <<'PY'
import glob, json, os, sys
tmp, errors, flips = sys.argv[1], sys.argv[2].split(), sys.argv[3].split()
print("| sphere.reg | planted flips | pairs | truth mean (mm): sphere.reg / ours | held-out Dice: sphere.reg / ours | "
      "Dice (constraint): sphere.reg / ours |")
print("|---|---|---|---|---|---|")
def mean(xs): return sum(xs) / len(xs)
for e in errors:
    for f in flips:
        rs = [json.load(open(p)) for p in sorted(glob.glob(os.path.join(tmp, f"e{e}-s*-f{f}.json")))]
        b = [r["sphere_reg_baseline"] for r in rs]
        print(f"| truth + {e} rad noise | {f} | {len(rs)} | {mean([x['truth_error']['mean'] for x in b]):.2f} / "
              f"{mean([r['truth_error']['mean'] for r in rs]):.2f} | {mean([x['held_out_dice']['overall'] for x in b]):.3f} / "
              f"{mean([r['held_out_dice']['overall'] for r in rs]):.3f} | {mean([x['dice']['overall'] for x in b]):.3f} / "
              f"{mean([r['dice']['overall'] for r in rs]):.3f} |")
PY
