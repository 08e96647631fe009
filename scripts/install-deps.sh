#!/usr/bin/env bash
# Installs every Debian package gcmap's build, tests, fuzzers and benchmarks need. Idempotent.
set -euo pipefail
packages=(
  cmake g++ make pkg-config git clang-format  # ctest clang_format checks the written style on the tracked sources
  libeigen3-dev libsuitesparse-dev libcli11-dev nlohmann-json3-dev
  # An optimised BLAS under UMFPACK's frontal matrices (Debian's alternatives make it libblas.so.3): the region
  # solves of a 1M-vertex map take 2.5-3x less than on the reference BLAS (docs/scale.md). The pthread build, not
  # libopenblas0-serial, whose kernels are unsafe on two threads at once (gcmap then solves on one).
  libopenblas0-pthread
  libexpat1-dev zlib1g-dev libcairo2-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-numpy python3-nibabel
  chromium python3-pil
  pybind11-dev python3-pybind11 python3-pytest python3-setuptools python3-wheel python3-venv python3-pip
  python3-scipy  # the Python tests check gcmap.group_maps against scipy.stats.ttest_ind
  libgif-dev
  libhdf5-dev python3-h5py snakemake
  libopencv-ml-dev python3-sklearn
  slurm-wlm munge procps  # ctest slurm_workflow: workflow/Snakefile through sbatch on a one-node SLURM started by the test
)
# Image registration and morphing (gcmap_morph; configure with -DGCMAP_BUILD_MORPH=OFF to do without): CGAL's 2D
# mesher, OpenCV's image codecs, dlib's face detector and its 68-point model.
packages+=(libcgal-dev libgmp-dev libmpfr-dev libopencv-imgcodecs-dev libopencv-imgproc-dev libdlib-dev libdlib-data)
# libFuzzer targets need Debian's clang and its sanitizer runtimes.
if [ "${GCMAP_WITH_FUZZ:-0}" = 1 ]; then packages+=(clang libclang-rt-14-dev); fi
# Benchmarks compare with CGAL and time whole commands with GNU time.
if [ "${GCMAP_WITH_BENCH:-0}" = 1 ]; then packages+=(libcgal-dev libgmp-dev libmpfr-dev time); fi
# Node and npm (for the Niivue bundle) from Debian only when the machine has none of its own.
command -v npm >/dev/null || packages+=(nodejs npm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "installing: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
fi
# The Niivue viewer inlined into HTML pages, from the npm registry at the version the committed lock file pins.
web="$(cd "$(dirname "$0")/.." && pwd)/web"
if [ ! -f "$web/node_modules/@niivue/niivue/dist/niivue.umd.js" ]; then
  if command -v npm >/dev/null; then
    (cd "$web" && npm ci --no-audit --no-fund --loglevel=error)
  else
    echo "npm not found: HTML pages will be written without their 3D view"
  fi
fi
