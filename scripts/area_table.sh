#!/usr/bin/env bash
# Area distortion of the maps (docs/area.md), printed as a Markdown table: every shipped fsaverage5 and fs_LR
# parcellation and generated brains of 1k to 1M vertices; for each, the area map, the intrinsic map and the unconstrained mean-value
# disk map of the same prepared surface (gcmap map --compare-disk): mean |log(planar share / surface share)| per face,
# smallest / median planar face, faces below the area floor, flipped faces, map time.
# Usage: scripts/area_table.sh [BUILD_DIR] [VERTICES...]
set -euo pipefail
build=${1:-build}
shift || true
sizes=${*:-"1000 10000 100000 1000000"}
g="$build/gcmap"
py=${GCMAP_PYTHON:-$(sed -n "s/^GCMAP_PYTHON:[A-Z]*=//p" "$build/CMakeCache.txt")}
data=${GCMAP_DATA:-$(dirname "$0")/../../shared/data}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

run() {  # name surface labels [cut]
  local name=$1 surf=$2 lab=$3 cut=${4:-}
  "$g" map "$surf" --labels "$lab" ${cut:+--cut "$cut"} --method area --compare-disk -o "$tmp/$name.area.obj" --json \
    > "$tmp/$name.area.json" || true
  "$g" map "$surf" --labels "$lab" ${cut:+--cut "$cut"} --method intrinsic -o "$tmp/$name.intrinsic.obj" --json \
    > "$tmp/$name.intrinsic.json" || true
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
  "$g" synth -o "$tmp/synth-$v" --vertices "$v" --subjects 0 > /dev/null
  run "generated $v" "$tmp/synth-$v/base/surf/lh.white" "$tmp/synth-$v/base/label/lh.aparc.annot"
done

"$py" - "$tmp" <<'PY'
import json, os, sys
tmp = sys.argv[1]
print("| surface (atlas) | vertices | mean \\|log area ratio\\|: area / intrinsic / disk | area / disk | "
      "smallest / median face: area / intrinsic / disk | faces below floor: area / intrinsic | flips: area / intrinsic | "
      "map s: area / intrinsic |")
print("|---|---|---|---|---|---|---|---|")
for name in open(os.path.join(tmp, "cases")).read().split("\n"):
    if not name:
        continue
    try:
        a = json.load(open(os.path.join(tmp, name + ".area.json")))
        i = json.load(open(os.path.join(tmp, name + ".intrinsic.json")))
    except ValueError:
        print(f"| {name} | failed |")
        continue
    m, d, im = a["map"], a["disk_map_baseline"], i["map"]
    nv = a["prepare"]["input"]["vertices"]
    la, li, ld = m["mean_log_area_distortion"], im["mean_log_area_distortion"], d["mean_log_area_distortion"]
    print(f"| {name} | {nv:,} | {la:.3f} / {li:.3f} / {ld:.3f} | {la / ld:.2f} | "
          f"{m['min_face_area_over_median']:.1e} / {im['min_face_area_over_median']:.1e} / {d['min_face_area_over_median']:.1e} | "
          f"{m['faces_below_area_floor']} / {im['faces_below_area_floor']} | {m['flipped_faces']} / {im['flipped_faces']} | "
          f"{a['seconds']['total']:.2f} / {i['seconds']['total']:.2f} |")
PY
