#!/usr/bin/env bash
# Runs every libFuzzer target, in two phases, from seed corpora of valid files made by gcmap itself:
#  1. RUNS executions from small seeds (a 30-vertex mesh), inputs capped at 4 KB (-max_len=4096): many mutations of
#     every header and record kind;
#  2. REAL_RUNS executions (default RUNS/100) from seeds of real size (a 10242-vertex hemisphere, the size of
#     fsaverage5: files of 8 KB to 1.1 MB), inputs up to 2 MB, so counts, offsets and buffers of real files are mutated
#     too. The prepare and ASCII-label targets take small inputs only and are not in phase 2.
# Usage: scripts/fuzz.sh [BUILD_DIR] [RUNS] [REAL_RUNS]
set -euo pipefail
build=${1:-build-fuzz}
runs=${2:-1000000}
real_runs=${3:-$((runs / 100))}
seeds=$build/fuzz-seeds
rm -rf "$seeds" && mkdir -p "$seeds"/{freesurfer_surface,freesurfer_curv,freesurfer_annot,freesurfer_label,obj,ply,off,csv,gifti,prepare}
g=$build/gcmap
$g synth -o "$seeds/s" --vertices 30 --regions 3 >/dev/null
w=$seeds/s/base/surf/lh.white a=$seeds/s/base/label/lh.aparc.annot
cp "$w" "$seeds/freesurfer_surface/"
cp "$a" "$seeds/freesurfer_annot/"
$g convert "$w" "$seeds/obj/m.obj" >/dev/null && cp "$seeds/obj/m.obj" "$seeds/prepare/"
$g convert "$w" "$seeds/ply/b.ply" --labels "$a" >/dev/null
$g convert "$w" "$seeds/ply/a.ply" --labels "$a" --ascii >/dev/null
$g convert "$w" "$seeds/off/m.off" >/dev/null
$g convert "$w" "$seeds/gifti/m.surf.gii" >/dev/null
$g convert "$a" "$seeds/gifti/l.label.gii" >/dev/null
$g convert "$a" "$seeds/csv/l.csv" >/dev/null
printf '\xff\xff\xff\x00\x00\x00\x03\x00\x00\x00\x01\x00\x00\x00\x01\x3f\x80\x00\x00\x40\x00\x00\x00\x40\x40\x00\x00' > "$seeds/freesurfer_curv/lh.curv"
printf '#!ascii label\n2\n1 0.5 1.5 2.5 0.0\n7 1 2 3 1\n' > "$seeds/freesurfer_label/lh.x.label"
# Seeds of real size.
real=$build/fuzz-seeds-real
rm -rf "$real" && mkdir -p "$real"/{freesurfer_surface,freesurfer_curv,freesurfer_annot,obj,ply,off,csv,gifti}
$g synth -o "$real/s" --vertices 10242 --cohort 1 >/dev/null
w=$real/s/base/surf/lh.white a=$real/s/base/label/lh.aparc.annot
cp "$w" "$real/freesurfer_surface/"
cp "$a" "$real/freesurfer_annot/"
cp "$real/s/sub-001/surf/lh.thickness" "$real/freesurfer_curv/"
$g convert "$w" "$real/obj/m.obj" >/dev/null
$g convert "$w" "$real/ply/b.ply" --labels "$a" >/dev/null
$g convert "$w" "$real/ply/a.ply" --labels "$a" --ascii >/dev/null
$g convert "$w" "$real/off/m.off" >/dev/null
$g convert "$w" "$real/gifti/m.surf.gii" >/dev/null
$g convert "$a" "$real/gifti/l.label.gii" >/dev/null
$g convert "$a" "$real/csv/l.csv" >/dev/null
rm -rf "$real/s"
status=0
export LSAN_OPTIONS="suppressions=$(cd "$(dirname "$0")/.." && pwd)/fuzz/lsan.supp"
for t in freesurfer_surface freesurfer_curv freesurfer_annot freesurfer_label obj ply off csv gifti prepare; do
  corpus=$build/fuzz-corpus/$t
  mkdir -p "$corpus"
  start=$(date +%s)
  if "$build/fuzz/fuzz_$t" -runs="$runs" -max_len=4096 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      "$corpus" "$seeds/$t" > "$build/fuzz-$t.log" 2>&1; then
    execs=$(grep -m1 'stat::number_of_executed_units' "$build/fuzz-$t.log" | awk '{print $2}')
    echo "fuzz_$t: $execs executions, no crash ($(( $(date +%s) - start )) s)"
  else
    echo "fuzz_$t: FAILED, see $build/fuzz-$t.log"
    status=1
  fi
done
for t in freesurfer_surface freesurfer_curv freesurfer_annot obj ply off csv gifti; do
  corpus=$build/fuzz-corpus-real/$t
  mkdir -p "$corpus"
  start=$(date +%s)
  if "$build/fuzz/fuzz_$t" -runs="$real_runs" -max_len=2097152 -timeout=60 -rss_limit_mb=4096 -print_final_stats=1 \
      "$corpus" "$real/$t" > "$build/fuzz-real-$t.log" 2>&1; then
    execs=$(grep -m1 'stat::number_of_executed_units' "$build/fuzz-real-$t.log" | awk '{print $2}')
    echo "fuzz_$t (real-size seeds): $execs executions, no crash ($(( $(date +%s) - start )) s)"
  else
    echo "fuzz_$t (real-size seeds): FAILED, see $build/fuzz-real-$t.log"
    status=1
  fi
done
exit $status
