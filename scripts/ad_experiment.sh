#!/usr/bin/env bash
# The dissertation's Chapter 5 experiment in its shape (Tables 5.2, 5.3, 5.5; docs/cohort-learn.md, section
# "The dissertation's experiment"), on a synthetic Alzheimer's cohort instead of ADNI: 50 AD + 50 controls
# (`gcmap synth --cohort 100 --effects ad`, the cited Cohen's d table data/effects/ad_thickness_dk.csv), registered
# by `gcmap cohort register`, then KNN / SVM (RBF) / RF x k = 5, 7, 9, 10 folds x no selection / FSFS (forward) /
# CFS / VSURF, the nested protocol and the dissertation's "select on all subjects first" side by side. Twice: the
# dissertation's features (Type 2 of eq. 5.1, squared, every attribute) and gcmap's default (signed Type 2,
# thickness); and Table 5.1's Type 1 runs. Prints the tables of the docs. Not part of `make test`: about 30 minutes
# on 2 shared cores (synth 8 s, register 12 s, classify 16-20 min for the 646 Type 2 features of every attribute,
# 100 s for thickness, 5 min for Type 1 of every attribute, under a minute for each Type 1 subset).
# Usage: scripts/ad_experiment.sh [GCMAP] [OUT] [SEED]
set -euo pipefail
g=${1:-build/gcmap}
out=${2:-ad-experiment}
seed=${3:-1}
src=$(cd "$(dirname "$0")/.." && pwd)
py=${GCMAP_PYTHON:-/usr/bin/python3}
mkdir -p "$out"
t0=$SECONDS
# 100 subjects of 10k vertices, one planted atlas-graph flip each, a sphere.reg with 0.03 rad error (as the
# registered-cohort table of docs/cohort-learn.md).
[ -f "$out/study/participants.tsv" ] ||
  "$g" synth -o "$out/study" --vertices 10000 --cohort 100 --effects ad --flips 1 --sphere-reg-error 0.03 --seed "$seed"
[ -f "$out/reg/cohort.h5" ] || "$g" cohort register "$out/study" -o "$out/reg" -j 2 --no-gifti
echo "synth + register: $((SECONDS - t0)) s"
common=(--classifiers knn,svm-rbf,rf --folds 5,7,9,10 --select none,forward,cfs,vsurf --protocol both
  --permutations 0 --threads 2 --json)
for run in "type2-all:--features type2 --attributes all" "type2-signed-thickness:--features type2-signed --attributes thickness"; do
  name=${run%%:*}
  read -r -a opts <<< "${run#*:}"
  if [ ! -f "$out/$name/classify.csv" ]; then
    t=$SECONDS
    "$g" cohort classify "$out/reg/cohort.h5" "${opts[@]}" "${common[@]}" -o "$out/$name" > "$out/$name.json"
    echo "classify $name: $((SECONDS - t)) s"
  fi
done
# Table 5.1: Type 1 (every template vertex x attributes), KNN and SVM, no selection: every attribute, and the
# dissertation's chosen subsets of 5, 6 and 7 attributes (its numbering: 2 mid area, 3 Gaussian curvature white,
# 5 mean curvature white, 6 sulcal depth, 7 thickness, 10 curvedness, 1 pial area, 12 mean curvature).
for run in "type1-all:all" "type1-5:area_mid,gaussian_curvature_white,curv,sulc,thickness" \
  "type1-6:area_mid,gaussian_curvature_white,curv,sulc,thickness,curvedness" \
  "type1-7:area_pial,gaussian_curvature_white,curv,sulc,thickness,curvedness,mean_curvature"; do
  name=${run%%:*}
  if [ ! -f "$out/$name/classify.csv" ]; then
    t=$SECONDS
    "$g" cohort classify "$out/reg/cohort.h5" --features type1 --attributes "${run#*:}" --classifiers knn,svm-rbf \
      --folds 5,7,9,10 --select none --permutations 0 --threads 2 --json -o "$out/$name" > "$out/$name.json"
    echo "classify $name: $((SECONDS - t)) s"
  fi
done
"$py" "$src/scripts/ad_tables.py" "$out"
