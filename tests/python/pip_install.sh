#!/usr/bin/env bash
# pip install --no-build-isolation . from the checkout into a fresh virtual environment (offline: Debian's setuptools
# and numpy come in through --system-site-packages), then import the package from outside the source tree.
set -euo pipefail
python=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The build happens outside the source tree (issue 24, item 13): no file of the checkout is new or changed after
# it, except in the reused CMake build tree (GCMAP_CMAKE_BUILD_DIR), where setuptools' folders must not appear either.
marker="$work/marker"
touch "$marker"
sleep 1
"$python" -m venv --system-site-packages "$work/venv"
"$work/venv/bin/python" -m pip install --no-build-isolation --no-index --no-deps -q "$src"
reused=${GCMAP_CMAKE_BUILD_DIR:-/nonexistent}
# .git is git's (other worktrees' indexes change there while this runs), not the checkout's files.
written=$(find "$src" \( -path "$reused" -o -path "$src/.git" \) -prune -o -newer "$marker" -print | head -5)
written+=$(find "$reused" -maxdepth 1 \( -name 'lib.*' -o -name 'temp.*' -o -name 'bdist.*' \) -newer "$marker" 2>/dev/null | head -5)
if [ -n "$written" ]; then
  echo "pip install wrote into the source tree: $written" >&2
  exit 1
fi
cd "$work"
"$work/venv/bin/python" - <<'PY'
import gcmap, numpy as np
assert gcmap.__file__.startswith(__import__("sys").prefix), gcmap.__file__
v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
f = np.array([[0, 1, 2]], np.int32)
gcmap.write_surface("t.ply", v, f)
s = gcmap.read_surface("t.ply")
assert np.allclose(s.vertices, v) and (s.faces == f).all()
try:
    gcmap.read_surface("missing.ply")
except gcmap.IoError as e:
    assert isinstance(e, OSError) and "missing.ply" in str(e)
else:
    raise SystemExit("no error for a missing file")
# The stages the build has are there too (morph_images with the morph stage, the cohort calls with HDF5).
assert not gcmap.has_morph or callable(gcmap.morph_images)
assert not gcmap.has_cohort or callable(gcmap.read_cohort) and callable(gcmap.register_cohort)
try:
    gcmap.has_cohort and gcmap.read_cohort("missing.h5")
except gcmap.IoError as e:
    assert "missing.h5" in str(e)
print("installed gcmap imports and works:", gcmap.__file__, "has_morph", gcmap.has_morph, "has_cohort", gcmap.has_cohort)
PY
