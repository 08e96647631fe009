#!/usr/bin/env bash
# pip install --no-build-isolation . from the checkout into a fresh virtual environment (offline: Debian's setuptools
# and numpy come in through --system-site-packages), then import the package from outside the source tree.
set -euo pipefail
python=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$src/build-python"  # setuptools writes its egg-info and build folders there (setup.cfg)
"$python" -m venv --system-site-packages "$work/venv"
"$work/venv/bin/python" -m pip install --no-build-isolation --no-index --no-deps -q "$src"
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
print("installed gcmap imports and works:", gcmap.__file__)
PY
