#!/usr/bin/env bash
# Cohort measurements for docs/cohort.md (run once; they take minutes): end to end on 100 × 20k, per-subject cost at
# 140k, peak memory 20 vs 200 subjects, and the quality table ours / sphere.reg / disk.
#   bench/cohort_bench.sh build/gcmap /tmp/cohort-bench
set -euo pipefail
gcmap=$(realpath "$1"); out=${2:-/tmp/cohort-bench}
mkdir -p "$out"
T() { /usr/bin/time -f "%e s wall, %M KB peak" "$@"; }
summ() { /usr/bin/python3 - "$1" <<'PY'
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1])
d = {k: f["diagnostics/" + k][:] for k in f["diagnostics"]}
ok = f["subjects/status"][:] == 1
def q(x): x = x[ok]; return "min %.4f median %.4f" % (np.nanmin(x), np.nanmedian(x))
print("  status done %d/%d; dice %s; truth_error_mean (mm) %s; flipped max %s; refinement steps median %s; seconds median %.2f"
      % (ok.sum(), len(ok), q(d["dice"]), q(d["truth_error_mean"]), np.nanmax(d["flipped_faces"][ok]) if np.isfinite(d["flipped_faces"]).any() else "-",
         np.nanmedian(d["refinement_steps"][ok]) if np.isfinite(d["refinement_steps"]).any() else "-", np.nanmedian(d["seconds"][ok])))
PY
}
echo "== 100 subjects x 20k vertices, -j 2"
[ -d "$out/s100" ] || "$gcmap" synth -o "$out/s100" --vertices 20000 --cohort 100 --flips 1 --effect-scale 2 > /dev/null
rm -rf "$out/r100"; T "$gcmap" cohort register "$out/s100" -o "$out/r100" -j 2
summ "$out/r100/cohort.h5"
echo "== the same, sphere.reg and disk baselines"
for m in sphere disk; do
  rm -rf "$out/r100-$m"; T "$gcmap" cohort register "$out/s100" -o "$out/r100-$m" -j 2 --method $m --no-gifti || true
  summ "$out/r100-$m/cohort.h5"
done
echo "== resumption (nothing to do)"
T "$gcmap" cohort register "$out/s100" -o "$out/r100" -j 2
echo "== per-subject cost at 140k vertices (-j 1, 3 subjects)"
[ -d "$out/s140k" ] || "$gcmap" synth -o "$out/s140k" --vertices 140000 --cohort 3 --flips 1 > /dev/null
rm -rf "$out/r140k"; T "$gcmap" cohort register "$out/s140k" -o "$out/r140k" -j 1
summ "$out/r140k/cohort.h5"
echo "== peak memory: 20 vs 200 subjects (5k vertices, -j 2, --no-gifti)"
for n in 20 200; do
  [ -d "$out/m$n" ] || "$gcmap" synth -o "$out/m$n" --vertices 5000 --cohort $n > /dev/null
  rm -rf "$out/rm$n"; T "$gcmap" cohort register "$out/m$n" -o "$out/rm$n" -j 2 --no-gifti
done
