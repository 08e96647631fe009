#!/usr/bin/env bash
# Benchmarks: Google Benchmark figures plus timed CLI runs with peak memory (GNU time).
set -euo pipefail
build=${1:-build-bench}
py=${GCMAP_PYTHON:-$(sed -n "s/^GCMAP_PYTHON:[A-Z]*=//p" "$build/CMakeCache.txt")}  # CMake GCMAP_PYTHON
"$build/bench/gcmap_bench" --benchmark_counters_tabular=true
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$build/bench/gcmap_bench_map" --benchmark_counters_tabular=true --benchmark_out="$tmp/map.json" --benchmark_out_format=json
# Issue 27: the map stage against CGAL's mean-value parameterization of the same disk, in the same run.
"$py" - "$tmp/map.json" <<'PY'
import json, sys
# Names as "BM_IntrinsicMap/150000/min_time:3.000": keyed without the run settings.
b = {x["name"].split("/min_time")[0]: x for x in json.load(open(sys.argv[1]))["benchmarks"]
     if x.get("run_type", "iteration") == "iteration"}
ours = b.get("BM_IntrinsicMap/150000")
for peer in ("BM_CgalMeanValueUmfpack/150000", "BM_CgalMeanValueUmfpackOurSettings/150000"):
    if ours and peer in b:
        print(f"intrinsic map / {peer.split('/')[0][3:]}: {ours['real_time']:.1f} / {b[peer]['real_time']:.1f} "
              f"{ours['time_unit']} = {ours['real_time'] / b[peer]['real_time']:.2f}")
if not any(p in b for p in ("BM_CgalMeanValueUmfpack/150000",)):
    print("CGAL peer not built (GCMAP_BENCH_CGAL off): no ratio")
PY
timed() {
  local what=$1; shift
  /usr/bin/time -f "%e %M" -o "$tmp/time" "$@" >/dev/null
  read -r secs kb < "$tmp/time"
  printf '%-52s %8.2f s %8.1f MB peak\n' "$what" "$secs" "$(awk "BEGIN{print $kb/1024}")"
}
echo
timed "gcmap synth --vertices 1000000 (CLI, incl. writing)" "$build/gcmap" synth -o "$tmp/s1m" --vertices 1000000
timed "gcmap synth --vertices 150000" "$build/gcmap" synth -o "$tmp/s150k" --vertices 150000
timed "gcmap prepare 150k hemisphere (CLI, incl. I/O)" "$build/gcmap" prepare "$tmp/s150k/base/surf/lh.white" \
  --labels "$tmp/s150k/base/label/lh.aparc.annot" -o "$tmp/p.ply"
echo
echo "scaling of 'gcmap map --method intrinsic' (CLI: read, prepare, map, checks, write, pictures):"
for n in 10000 100000 1000000 3000000; do
  "$build/gcmap" synth -o "$tmp/m$n" --vertices $n >/dev/null
  timed "map, $n vertices" "$build/gcmap" map "$tmp/m$n/base/surf/lh.white" --labels "$tmp/m$n/base/label/lh.aparc.annot" \
    --method intrinsic -o "$tmp/m$n.ply"
  "$py" - "$tmp/m$n.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
m = r["map"]
print(f"    map stage {r['seconds']['total']:.3f} s (graph {m['seconds']['graph']:.3f}, assembly {m['seconds']['assembly']:.3f}, "
      f"solve {m['seconds']['solve']:.3f}); flipped {m['flipped_faces']}, crooked {m['crooked_edges']}, non-convex {m['nonconvex_regions']}")
PY
done
