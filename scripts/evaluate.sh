#!/usr/bin/env bash
# Registration evaluation (METHOD §7), printed as Markdown tables:
#  1. the real pair fsaverage5 -> fs_LR 32k constrained by Desikan-Killiany, held out Destrieux and Schaefer-100,
#     every method side by side (needs ../shared/data or $GCMAP_DATA);
#  2. generated pairs with planted graph flips: refinement, Dice and distance to the true correspondence against the
#     number of flips, next to the baselines.
# Usage: scripts/evaluate.sh [BUILD_DIR] [SEEDS] [FLIPS] [VERTICES]
set -euo pipefail
build=${1:-build}
seeds=${2:-"2 3 4 5 6 7 8 9"}
flips=${3:-"0 1 2 4 6"}
vertices=${4:-16000}
g="$build/gcmap"
# Python with numpy and nibabel: $GCMAP_PYTHON, else the one the build was configured with (CMake GCMAP_PYTHON).
py=${GCMAP_PYTHON:-$(sed -n "s/^GCMAP_PYTHON:[A-Z]*=//p" "$build/CMakeCache.txt")}
data=${GCMAP_DATA:-$(dirname "$0")/../../shared/data}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

if [ -d "$data/fsaverage5" ] && [ -d "$data/fsLR-32k" ]; then
  fs5=$data/fsaverage5 lr=$data/fsLR-32k
  # The fs_LR Destrieux label.gii names one label only; its values are 1000 + the index in the Destrieux colour
  # table, which the fsaverage5 annotation carries: give the fs_LR labels those names.
  "$py" - "$fs5/label/lh.aparc-a2009s_mics.annot" "$lr/parcellations/aparc-a2009s_conte69_lh.csv" "$tmp/lr.a2009s.annot" <<'PY'
import sys, numpy as np, nibabel as nib
_, ctab, names = nib.freesurfer.read_annot(sys.argv[1])
v = np.loadtxt(sys.argv[2]).astype(int)
ids = np.where(v >= 1000, v - 1000, -1)
nib.freesurfer.write_annot(sys.argv[3], ids, ctab, names, fill_ctab=True)
PY
  echo "## Real pair: fsaverage5 -> fs_LR 32k, constrained by Desikan-Killiany"
  echo
  for held in "a2009s:$fs5/label/lh.aparc-a2009s_mics.annot:$tmp/lr.a2009s.annot" \
              "schaefer-100:$fs5/label/lh.schaefer-100_mics.annot:$lr/parcellations/schaefer-100_conte69_lh.label.gii"; do
    IFS=: read -r name hs ht <<< "$held"
    "$g" register "$fs5/surf/lh.white" "$lr/surfaces/fsLR-32k.L.surf.gii" --labels-src "$fs5/label/lh.aparc_mics.annot" \
      --labels-tgt "$lr/parcellations/aparc-aseg_conte69_lh.label.gii" --score-src "$hs" --score-tgt "$ht" \
      --baselines -o "$tmp/real-$name" --json > "$tmp/real-$name.json"
  done
  "$py" - "$tmp/real-a2009s.json" "$tmp/real-schaefer-100.json" <<'PY'
import json, sys
a, s = (json.load(open(p)) for p in sys.argv[1:])
print("| method | Dice DK (constraint) | held-out Dice Destrieux | held-out Dice Schaefer-100 | flipped faces |")
print("|---|---|---|---|---|")
for ra, rs in zip(a["comparison"], s["comparison"]):
    print(f"| {ra['method']} | {ra['dice']:.3f} | {ra.get('held_out_dice', float('nan')):.3f} | "
          f"{rs.get('held_out_dice', float('nan')):.3f} | {ra.get('flipped_faces', '-')} |")
print(f"\nregistration {a['seconds']['total']:.2f} s; curvature accuracy {a['curvature_accuracy']:.3g}")
PY
  echo
  echo "## Real pair constrained by Destrieux (graphs differ: refined), Desikan-Killiany held out"
  echo
  "$g" register "$fs5/surf/lh.white" "$lr/surfaces/fsLR-32k.L.surf.gii" --labels-src "$fs5/label/lh.aparc-a2009s_mics.annot" \
    --labels-tgt "$tmp/lr.a2009s.annot" --score-src "$fs5/label/lh.aparc_mics.annot" \
    --score-tgt "$lr/parcellations/aparc-aseg_conte69_lh.label.gii" --baselines -o "$tmp/real-dx" --json > "$tmp/real-dx.json"
  "$py" - "$tmp/real-dx.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
f = r["refinement"]
print("| method | Dice Destrieux (constraint) | held-out Dice DK | flipped faces |")
print("|---|---|---|---|")
for c in r["comparison"]:
    print(f"| {c['method']} | {c['dice']:.3f} | {c.get('held_out_dice', float('nan')):.3f} | {c.get('flipped_faces', '-')} |")
print(f"\nrefinement: {f['contracted_source']} + {f['contracted_target']} contractions, "
      f"{f['split_two_edged_regions']} two-edged regions split, relabelled area "
      f"{100 * f['relabeled_area_source']:.2f}% / {100 * f['relabeled_area_target']:.2f}%")
PY
  echo
fi

echo "## Generated pairs: $vertices-vertex subject onto its base, by number of graph flips"
echo
for s in $seeds; do
  for f in $flips; do
    d=$tmp/s$s-f$f
    "$g" synth -o "$d" --vertices "$vertices" --subjects 1 --flips "$f" --seed "$s" --sphere-reg-error 0.03 >/dev/null
    "$g" register "$d/sub-001/surf/lh.white" "$d/base/surf/lh.white" --labels-src "$d/sub-001/label/lh.aparc.annot" \
      --labels-tgt "$d/base/label/lh.aparc.annot" --truth "$d/sub-001/truth.csv" \
      --score-src "$d/sub-001/label/lh.heldout.annot" --score-tgt "$d/base/label/lh.heldout.annot" \
      --sphere-src "$d/sub-001/surf/lh.sphere.reg" --sphere-tgt "$d/base/surf/lh.sphere.reg" \
      --sphere-label "sphere.reg: truth + 0.03 rad noise" --baselines \
      -o "$d/reg" --json > "$d.json" 2> "$d.err" || echo "seed $s flips $f: $(cat "$d.err")" >&2
  done
done
"$py" - "$tmp" <<'PY'
import glob, json, os, sys, collections
rows = collections.defaultdict(list)
for p in sorted(glob.glob(os.path.join(sys.argv[1], "s*-f*.json"))):
    base = p[:-5]
    try:
        r = json.load(open(p))
    except ValueError:
        continue
    meas = json.load(open(base + "/synth.json"))["subjects"][0]["flips_measured"]
    ref = r.get("refinement", {})
    by = {c["method"].split(" ")[0].rstrip(":") + (" r" if "relaxation" in c["method"] and "no" not in c["method"] else ""): c
          for c in r["comparison"]}
    rows[meas].append((r, ref, by))
fail = len(glob.glob(os.path.join(sys.argv[1], "s*-f*.json"))) - sum(len(v) for v in rows.values())
print("| flips (measured) | pairs | contractions | relabelled area | Dice | held-out Dice: intrinsic + η / truth + 0.03 rad noise | "
      "truth mean / max (mm): intrinsic + η | intrinsic | uniform | disk | truth + 0.03 rad noise | on virtual curves: intrinsic / + η |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
def mean(xs): return sum(xs) / len(xs)
for k in sorted(rows):
    rs = rows[k]
    con = mean([ref.get("contracted_source", 0) + ref.get("contracted_target", 0) for _, ref, _ in rs])
    area = mean([ref.get("relabeled_area_source", 0) for _, ref, _ in rs]) * 100
    dice = mean([r["dice"]["overall"] for r, _, _ in rs])
    def cell(key):
        got = [b[key] for _, _, b in rs if key in b]
        if not got: return "-"
        return f"{mean([g['truth_error_mean'] for g in got]):.2f} / {max(g['truth_error_max'] for g in got):.1f}"
    main = [r["truth_error"] for r, _, _ in rs]
    near = [(b["intrinsic"]["truth_error_virtual_mean"], b["intrinsic r"]["truth_error_virtual_mean"])
            for _, _, b in rs if "intrinsic r" in b and "truth_error_virtual_mean" in b.get("intrinsic", {})]
    near_cell = f"{mean([a for a, _ in near]):.2f} / {mean([b for _, b in near]):.2f}" if near else "-"
    held = mean([r["held_out_dice"]["overall"] for r, _, _ in rs])
    held_s = mean([b["sphere.reg"]["held_out_dice"] for _, _, b in rs])
    print(f"| {k} | {len(rs)} | {con:.1f} | {area:.2f}% | {dice:.3f} | {held:.3f} / {held_s:.3f} | "
          f"{mean([m['mean'] for m in main]):.2f} / "
          f"{max(m['max'] for m in main):.1f} | {cell('intrinsic')} | {cell('uniform')} | {cell('disk')} | "
          f"{cell('sphere.reg')} | {near_cell} |")
print(f"\npairs that failed: {fail}")
PY

# In-region alignment of folding features (issue 25): the same registrations without and with --align sulc,curv.
echo
echo "## In-region alignment (--align sulc,curv): generated pairs, seeds 2-5, planted flips 0 and 4"
echo
for s in 2 3 4 5; do
  for f in 0 4; do
    d=$tmp/al-s$s-f$f
    "$g" synth -o "$d" --vertices "$vertices" --subjects 1 --flips "$f" --seed "$s" >/dev/null
    for al in none sulc,curv; do
      "$g" register "$d/sub-001/surf/lh.white" "$d/base/surf/lh.white" --labels-src "$d/sub-001/label/lh.aparc.annot" \
        --labels-tgt "$d/base/label/lh.aparc.annot" --truth "$d/sub-001/truth.csv" \
        --score-src "$d/sub-001/label/lh.heldout.annot" --score-tgt "$d/base/label/lh.heldout.annot" \
        --align "$al" -o "$d/reg-$al" --json > "$d-$al.json" 2> "$d.err" || echo "seed $s flips $f: $(cat "$d.err")" >&2
    done
  done
done
"$py" - "$tmp" <<'PY'
import glob, json, os, sys
print("| pair | truth mean (mm): without / with alignment | held-out Dice: without / with | flips | alignment s / registration s |")
print("|---|---|---|---|---|")
for p in sorted(glob.glob(os.path.join(sys.argv[1], "al-s*-f*-none.json"))):
    a = json.load(open(p)); b = json.load(open(p.replace("-none.json", "-sulc,curv.json")))
    name = os.path.basename(p)[3:-10]
    print(f"| {name} | {a['truth_error']['mean']:.3f} / {b['truth_error']['mean']:.3f} | "
          f"{a['held_out_dice']['overall']:.4f} / {b['held_out_dice']['overall']:.4f} | {b['flipped_faces']} | "
          f"{b['alignment']['seconds']['total']:.2f} / {a['seconds']['total']:.2f} |")
PY
if [ -d "$data/fsaverage5" ] && [ -d "$data/fsLR-32k" ]; then
  echo
  echo "## In-region alignment on the real pair fsaverage5 -> fs_LR 32k (held-out Dice: without / with --align sulc,curv)"
  echo
  echo "| constraint | held out | without | with | flips | alignment s |"
  echo "|---|---|---|---|---|---|"
  for row in "DK:$fs5/label/lh.aparc_mics.annot:$lr/parcellations/aparc-aseg_conte69_lh.label.gii:Destrieux:$fs5/label/lh.aparc-a2009s_mics.annot:$tmp/lr.a2009s.annot" \
             "DK:$fs5/label/lh.aparc_mics.annot:$lr/parcellations/aparc-aseg_conte69_lh.label.gii:Schaefer-100:$fs5/label/lh.schaefer-100_mics.annot:$lr/parcellations/schaefer-100_conte69_lh.label.gii" \
             "Destrieux:$fs5/label/lh.aparc-a2009s_mics.annot:$tmp/lr.a2009s.annot:DK:$fs5/label/lh.aparc_mics.annot:$lr/parcellations/aparc-aseg_conte69_lh.label.gii" \
             "Glasser-360:$fs5/label/lh.glasser-360_mics.annot:$lr/parcellations/glasser-360_conte69_lh.label.gii:DK:$fs5/label/lh.aparc_mics.annot:$lr/parcellations/aparc-aseg_conte69_lh.label.gii"; do
    IFS=: read -r cn cs ct hn hs ht <<< "$row"
    "$g" register "$fs5/surf/lh.white" "$lr/surfaces/fsLR-32k.L.surf.gii" --labels-src "$cs" --labels-tgt "$ct" \
      --score-src "$hs" --score-tgt "$ht" --align sulc,curv -o "$tmp/al-real-$cn-$hn" --json > "$tmp/al-real.json"
    "$py" - "$tmp/al-real.json" "$cn" "$hn" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"| {sys.argv[2]} | {sys.argv[3]} | {r['without_alignment']['held_out_dice']['overall']:.3f} | "
      f"{r['held_out_dice']['overall']:.3f} | {r['flipped_faces']} | {r['alignment']['seconds']['total']:.2f} |")
PY
  done
fi
