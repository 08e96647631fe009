#!/usr/bin/env bash
# Installs every Debian package gcmap's build, tests, fuzzers and benchmarks need. Idempotent.
set -euo pipefail
packages=(
  cmake g++ make pkg-config
  libeigen3-dev libsuitesparse-dev libcli11-dev nlohmann-json3-dev
  libgiftiio-dev libexpat1-dev zlib1g-dev libcairo2-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-numpy python3-nibabel
  libopencv-ml-dev libhdf5-dev python3-sklearn
)
# libFuzzer targets need Debian's clang and its sanitizer runtimes.
if [ "${GCMAP_WITH_FUZZ:-0}" = 1 ]; then packages+=(clang libclang-rt-14-dev); fi
# Benchmarks compare with CGAL and time whole commands with GNU time.
if [ "${GCMAP_WITH_BENCH:-0}" = 1 ]; then packages+=(libcgal-dev libgmp-dev libmpfr-dev time); fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "installing: ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
