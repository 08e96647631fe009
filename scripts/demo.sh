#!/usr/bin/env bash
# The main job on built-in synthetic data: generate a hemisphere with a parcellation, prepare it (cut the medial
# wall, clean the regions), map it, draw it, and register a subject (with planted graph flips) onto it; then the
# image and face morphs (with the shared data), and last a small synthetic Alzheimer's cohort: registered,
# classified (AD vs controls) and mapped (the group difference on the template).
# Outputs go to demo-output/.
set -euo pipefail
gcmap=${1:-build/gcmap}
out=demo-output
mkdir -p "$out"
# lh.sphere.reg of the subjects: the true correspondence plus 0.03 rad of angular noise, a stand-in baseline.
"$gcmap" synth -o "$out/synth" --vertices 150000 --regions 34 --subjects 2 --flips 2 --sphere-reg-error 0.03 \
  --render "$out/base.png"
"$gcmap" prepare "$out/synth/base/surf/lh.white" --labels "$out/synth/base/label/lh.aparc.annot" -o "$out/base.disk.ply"
"$gcmap" info "$out/base.disk.ply" --labels "$out/base.disk.annot" | head -4
"$gcmap" graph "$out/synth/base/surf/lh.white" --labels "$out/synth/base/label/lh.aparc.annot" -o "$out/base.graph.json"
"$gcmap" map "$out/synth/base/surf/lh.white" --labels "$out/synth/base/label/lh.aparc.annot" --method intrinsic \
  -o "$out/base.map.obj" --figure "$out/base.maps.png" --html
"$gcmap" render "$out/base.disk.ply" --labels "$out/base.disk.annot" -o "$out/base.disk.png" \
  --title "prepared disk (medial wall removed)"
sub="$out/synth/sub-001" base="$out/synth/base"
"$gcmap" register "$sub/surf/lh.white" "$base/surf/lh.white" --labels-src "$sub/label/lh.aparc.annot" \
  --labels-tgt "$base/label/lh.aparc.annot" --truth "$sub/truth.csv" --sphere-src "$sub/surf/lh.sphere.reg" \
  --sphere-tgt "$base/surf/lh.sphere.reg" --sphere-label "sphere.reg: truth + 0.03 rad noise" --score-src "$sub/label/lh.heldout.annot" \
  --score-tgt "$base/label/lh.heldout.annot" --baselines -o "$out/reg"
echo
echo "demo outputs in $out/:"
echo "  synth/                 base hemisphere and 2 subjects (FreeSurfer surf/ and label/, truth.csv)"
echo "  base.png               3D preview of the synthetic hemisphere in atlas colours"
echo "  base.disk.ply/.annot   the prepared disk surface and its labels; base.disk.json is the report"
echo "  base.disk.png          3D preview of the prepared disk"
echo "  base.graph.json        the atlas graph: nodes, edges, regions, 3-connectivity statistics"
echo "  base.map.obj           intrinsic graph-constrained map (planar mesh with texture coordinates)"
echo "  base.map.png/.svg      the map in atlas colours with the straight-line graph; base.map.json is the report"
echo "  base.maps.png          side by side: 3D surface, disk map, uniform map, intrinsic map"
echo "  base.map.html          one page to open in a browser: 3D view (atlas, area distortion), the map, the report"
echo "  reg/                   sub-001 registered onto the base: correspondence.gcmcorr (+ .csv), deformed.ply,"
echo "                         transferred.annot,"
echo "                         report.json (refinement, Dice, held-out Dice, distance to the truth, every baseline),"
echo "                         registration.png,"
echo "                         carried.png (the subject's atlas and a checkerboard carried onto the base)"
# Image morph (needs the shared photographs; the landmarks are shipped in tests/data/morph).
src=$(cd "$(dirname "$0")/.." && pwd)
data=${GCMAP_DATA:-$src/../shared/data}
if [ -f "$data/images/astronaut.png" ]; then
  echo
  "$gcmap" morph-image "$data/images/astronaut.png" "$data/images/chelsea.png" \
    --landmarks-a "$src/tests/data/morph/astronaut.csv" --landmarks-b "$src/tests/data/morph/chelsea.csv" \
    --frames 20 -o "$out/morph"
  echo "  morph/                 astronaut → cat: frame_000.png … frame_019.png, contact_sheet.png, morph.gif,"
  echo "                         map_a.png / map_b.png (each image on the rectangle with its graph), report.json"
else
  echo "(image morph skipped: $data/images not found; set GCMAP_DATA)"
fi
# Face morph (the shared menpo3d scan and template with their 68 landmarks).
if [ -f "$data/faces_menpo3d/james.obj" ]; then
  echo
  f="$data/faces_menpo3d"
  "$gcmap" morph "$f/james.obj" "$f/template.ply" --landmarks-src "$f/james.ljson" --landmarks-tgt "$f/template.ljson" \
    --frames 20 -o "$out/face-morph"
  echo "  face-morph/            james → template: frames/frame_000.ply … frame_019.ply (blended colour),"
  echo "                         contact_sheet.png, morph.gif, map_source.png (φ1 and h), map_target.png (φ2),"
  echo "                         deformed.ply, correspondence.gcmcorr, report.json"
else
  echo "(face morph skipped: $data/faces_menpo3d not found; set GCMAP_DATA)"
fi
# Last, a small Alzheimer's cohort: 20 AD + 20 controls × 10k vertices, thinner in AD by the literature's Cohen's d per
# Desikan-Killiany region (the compiled-in table data/effects/ad_thickness_dk.csv, cited in its header), the
# template registered onto each, attributes in one HDF5 store.
"$gcmap" synth -o "$out/cohort-study" --vertices 10000 --cohort 40 --effects ad
"$gcmap" cohort register "$out/cohort-study" -o "$out/cohort" -j 2
# Its classification with the defaults: signed Type 2 thickness against the training controls, nested 10-fold CV,
# the corrected t interval and a 100-round permutation p (docs/cohort-learn.md). The dissertation's whole
# experiment (100 subjects, KNN/SVM/RF × 5/7/9/10 folds × four selections, both protocols) is
# scripts/ad_experiment.sh.
"$gcmap" cohort classify "$out/cohort/cohort.h5" -o "$out/classify"
# Its group map: the GLM group t with age and sex as covariates at every template vertex, TFCE family-wise p by
# 500 Freedman-Lane permutations, scored against the planted regions.
"$gcmap" cohort stats "$out/cohort/cohort.h5" --formula "group + age + sex" --contrast group --permutations 500 \
  --truth "$out/cohort-study/truth/effects.csv" -o "$out/stats"
echo
echo "  cohort-study/          40 synthetic subjects, 20 with Alzheimer's thinning (--effects ad): pial, thickness,"
echo "                         curv, sulc, area; participants.tsv; truth/effects.csv (the planted regions)"
echo "  cohort/cohort.h5       subjects × template vertices × attributes (h5py: f['data'], f['attributes/names'])"
echo "  cohort/subjects/<id>/  per-subject .shape.gii on the template mesh and correspondence.gcmcorr"
echo "  classify/              AD vs controls: classify.csv/.json (AUC, fold AUC and its interval, permutation p),"
echo "                         roc.png/.svg"
echo "  stats/                 the group map: map_t.png, map_d.png, map_tfce.png, map_significant.png (TFCE-significant"
echo "                         vertices against the planted regions), stats.csv/.json, clusters.csv, .func.gii/.mgh overlays"
