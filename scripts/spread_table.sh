#!/usr/bin/env bash
# The injective spread of the maps (docs/map.md), printed as a Markdown table: every shipped fsaverage5 and fs_LR
# parcellation and generated brains with long thin strips and protrusions (gcmap synth --thin-strips --protrusions)
# of 1k to 1M vertices; for each, the uniform, intrinsic and area maps without the spread (--spread off: the maps as
# before issue 22) and with it (--spread auto, the default): smallest / median planar face, mean |log area ratio|,
# flipped faces, regions spread, map time (seconds.total).
# Usage: scripts/spread_table.sh [BUILD_DIR] [VERTICES...]
set -euo pipefail
build=${1:-build}
shift || true
sizes=${*:-"1000 10000 100000 1000000"}
g="$build/gcmap"
py=${GCMAP_PYTHON:-$(sed -n "s/^GCMAP_PYTHON:[A-Z]*=//p" "$build/CMakeCache.txt")}
data=${GCMAP_DATA:-$(dirname "$0")/../../shared/data}
methods=${GCMAP_SPREAD_METHODS:-"intrinsic area uniform"}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

run() {  # name surface labels [cut]
  local name=$1 surf=$2 lab=$3 cut=${4:-}
  for m in $methods; do
    for s in off auto; do
      "$g" map "$surf" --labels "$lab" ${cut:+--cut "$cut"} --method "$m" --spread "$s" -o "$tmp/$name.$m.$s.obj" \
        --json > "$tmp/$name.$m.$s.json" 2> /dev/null || true
    done
  done
  echo "$name" >> "$tmp/cases"
}

if [ -d "$data/fsaverage5" ]; then
  for a in "$data"/fsaverage5/label/*.annot; do
    n=$(basename "$a" .annot)
    case $n in *vosdewael*) cut=0 ;; *) cut= ;; esac
    run "fsaverage5 ${n#lh.}" "$data/fsaverage5/surf/lh.white" "$a" "$cut"
  done
fi
if [ -d "$data/fsLR-32k" ]; then
  for a in "$data"/fsLR-32k/parcellations/*.label.gii; do
    n=$(basename "$a" .label.gii)
    case $n in *vosdewael*) cut=0 ;; *) cut= ;; esac
    run "fs_LR ${n%_conte69_lh}" "$data/fsLR-32k/surfaces/fsLR-32k.L.surf.gii" "$a" "$cut"
  done
fi
for v in $sizes; do
  "$g" synth -o "$tmp/synth-$v" --vertices "$v" --regions 40 --thin-strips 8 --protrusions 8 --subjects 0 > /dev/null
  run "generated $v, 8 strips, 8 protrusions" "$tmp/synth-$v/base/surf/lh.white" "$tmp/synth-$v/base/label/lh.aparc.annot"
done

"$py" - "$tmp" "$methods" <<'PY'
import json, os, sys
tmp, methods = sys.argv[1], sys.argv[2].split()
print("| surface (atlas) | vertices | method | smallest / median face: off → auto | mean \\|log area ratio\\|: off → auto | "
      "flips: off / auto | below floor: off / auto | regions spread | map s: off / auto |")
print("|---|---|---|---|---|---|---|---|---|")
for name in open(os.path.join(tmp, "cases")).read().split("\n"):
    if not name:
        continue
    for m in methods:
        try:
            o = json.load(open(os.path.join(tmp, f"{name}.{m}.off.json")))
            a = json.load(open(os.path.join(tmp, f"{name}.{m}.auto.json")))
        except (ValueError, OSError):
            print(f"| {name} | | {m} | failed |")
            continue
        om, am = o["map"], a["map"]
        nv = a["prepare"]["input"]["vertices"]
        sp = am["spread"]
        print(f"| {name} | {nv:,} | {m} | {om['min_face_area_over_median']:.1e} → {am['min_face_area_over_median']:.1e} | "
              f"{om['mean_log_area_distortion']:.3f} → {am['mean_log_area_distortion']:.3f} | "
              f"{om['flipped_faces']} / {am['flipped_faces']} | {om['faces_below_area_floor']} / {am['faces_below_area_floor']} | "
              f"{sp['regions_spread']} of {sp['regions_checked']} | {o['seconds']['total']:.2f} / {a['seconds']['total']:.2f} |")
PY
