#!/usr/bin/env bash
# Planted-effect recovery on registered synthetic cohorts (issue 10, docs/cohort-learn.md "Table 5.6"): for ENIGMA d
# scaled x1, x0.5, x0.25 (100 subjects x 10k vertices, one planted flip each, sphere.reg with 0.03 rad error), the
# cohort registered by ours / sphere.reg / disk; Type 2 features classified with nested 10-fold CV (no selection, CFS,
# forward), and vertex-wise thickness maps (TFCE, age and sex as covariates). Precision/recall of the planted
# regions: bench/cohort_recovery.py. Takes ~15 minutes on 2 cores.
#   bench/cohort_recovery.sh build/gcmap /tmp/cohort-recovery
set -euo pipefail
gcmap=$(realpath "$1"); out=${2:-/tmp/cohort-recovery}
here=$(dirname "$(realpath "$0")")
mkdir -p "$out"
T() { /usr/bin/time -f "    %e s wall, %U s user, %S s sys, %M KB peak" "$@"; }
for scale in ${SCALES:-1 0.5 0.25}; do
  s="$out/s$scale"
  [ -d "$s" ] || "$gcmap" synth -o "$s" --vertices 10000 --cohort 100 --flips 1 --sphere-reg-error 0.03 --effect-scale "$scale" > /dev/null
  for m in ${METHODS:-intrinsic sphere disk}; do
    r="$out/r$scale-$m"
    echo "== scale $scale, $m"; uptime
    [ -f "$r/cohort.h5" ] || T "$gcmap" cohort register "$s" -o "$r" -j 2 --method "$m" --no-gifti > /dev/null
    [ -f "$r/classify/classify.json" ] || T "$gcmap" cohort classify "$r/cohort.h5" --features type2 --attributes all --permutations 0 --classifiers knn,svm-linear,rf \
        --folds 10 --select none,cfs,forward --protocol nested --out "$r/classify" > /dev/null
    [ -f "$r/stats/stats.json" ] || T "$gcmap" cohort stats "$r/cohort.h5" --attribute thickness --covariates age,sex \
        --permutations 1000 --out "$r/stats" > /dev/null
  done
done
/usr/bin/python3 "$here/cohort_recovery.py" "$out"
