#!/bin/sh
# Generated pairs with planted non-local differences (issue 16): every pair registered by the default refinement
# (local contractions, then the merge fallback) and by the local contractions alone, scored against the truth and
# against the perturbed sphere.reg baseline. Usage: scripts/evaluate_nonlocal.sh [BUILD_DIR] [PAIRS]
set -eu
build=${1:-build}
pairs=${2:-40}
g=$build/gcmap
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
vertices=${VERTICES:-12000}
regions=${REGIONS:-60}
i=0
while [ "$i" -lt "$pairs" ]; do
  # Four kinds of pair, cycling: long contacts only; splits only; missing only; all three plus two flips.
  case $((i % 4)) in
    0) diff="--long-contacts 2" ;;
    1) diff="--splits 2" ;;
    2) diff="--missing 2" ;;
    *) diff="--long-contacts 2 --splits 1 --missing 1 --flips 2" ;;
  esac
  d=$tmp/p$i
  "$g" synth -o "$d" --vertices "$vertices" --regions "$regions" --subjects 1 --seed $((i + 1)) $diff \
    --sphere-reg-error 0.03 >/dev/null
  for mode in fallback local; do
    extra=""
    [ "$mode" = local ] && extra="--local-only"
    /usr/bin/time -f "%e %M" -o "$d.$mode.time" "$g" register "$d/sub-001/surf/lh.white" "$d/base/surf/lh.white" \
      --labels-src "$d/sub-001/label/lh.aparc.annot" --labels-tgt "$d/base/label/lh.aparc.annot" \
      --truth "$d/sub-001/truth.csv" \
      --score-src "$d/sub-001/label/lh.heldout.annot" --score-tgt "$d/base/label/lh.heldout.annot" \
      --sphere-src "$d/sub-001/surf/lh.sphere.reg" --sphere-tgt "$d/base/surf/lh.sphere.reg" $extra \
      -o "$d/reg-$mode" --json > "$d.$mode.json" 2> "$d.$mode.err" || true
  done
  i=$((i + 1))
done
"$py" - "$tmp" "$pairs" <<'PY'
import json, os, sys, collections
tmp, n = sys.argv[1], int(sys.argv[2])
kinds = ["long contacts x2", "splits x2", "missing x2", "all three + 2 flips"]
rows = collections.defaultdict(lambda: collections.defaultdict(list))
fails = []
for i in range(n):
    k = kinds[i % 4]
    for mode in ("fallback", "local"):
        p = os.path.join(tmp, f"p{i}.{mode}.json")
        t = open(os.path.join(tmp, f"p{i}.{mode}.time")).read().split()
        try:
            r = json.load(open(p))
        except ValueError:
            if mode == "fallback":
                fails.append((i, open(os.path.join(tmp, f"p{i}.{mode}.err")).read().strip()[:300]))
            rows[k][mode].append(None)
            continue
        ref = r.get("refinement", {})
        merged = sum(len(m["members"]) for m in ref.get("merged_regions", []))
        sph = r.get("sphere_reg_baseline", {})
        rows[k][mode].append(dict(flips=r["flipped_faces"], truth=r["truth_error"]["mean"], dice=r["dice"]["overall"],
                                  held=r["held_out_dice"]["overall"], merged=merged, attempts=ref.get("attempts", 0),
                                  sphere=sph.get("truth_error", {}).get("mean", float("nan")),
                                  sphere_held=sph.get("held_out_dice", {}).get("overall", float("nan")),
                                  seconds=float(t[0]), mb=int(t[1]) / 1024))
def mean(xs): return sum(xs) / len(xs) if xs else float("nan")
print("| pairs | kind | registered (fallback) | folds | regions merged (mean) | attempts (mean) | truth mean mm: fallback / local-only where it registers / sphere.reg | held-out Dice: fallback / sphere.reg | Dice (all original labels) | seconds (mean, end to end) | peak MB (max) | local-only registers |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for k in kinds:
    fb = [x for x in rows[k]["fallback"] if x]
    lo = rows[k]["local"]
    both = [(a, b) for a, b in zip(rows[k]["fallback"], lo) if a and b]
    print(f"| {len(rows[k]['fallback'])} | {k} | {len(fb)} | {sum(x['flips'] for x in fb)} | {mean([x['merged'] for x in fb]):.1f} | "
          f"{mean([x['attempts'] for x in fb]):.1f} | {mean([x['truth'] for x in fb]):.2f} / "
          f"{mean([b['truth'] for a, b in both]):.2f} (vs {mean([a['truth'] for a, b in both]):.2f}, n={len(both)}) / "
          f"{mean([x['sphere'] for x in fb]):.2f} | {mean([x['held'] for x in fb]):.3f} / {mean([x['sphere_held'] for x in fb]):.3f} | "
          f"{mean([x['dice'] for x in fb]):.3f} | {mean([x['seconds'] for x in fb]):.2f} | {max([x['mb'] for x in fb] or [0]):.0f} | "
          f"{sum(1 for x in lo if x)} of {len(lo)} |")
for i, e in fails:
    print(f"pair {i} failed: {e}")
PY
