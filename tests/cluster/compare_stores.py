#!/usr/bin/python3
"""Compares two cohort stores (OUT/cohort.h5) array by array: the same groups, datasets and attributes, each dataset
of the same shape and type with equal values (NaN equal to NaN). `diagnostics/seconds` (a subject's wall time) is
only checked for shape and finiteness. Exit 0 when equal, 1 with the differences listed, 77 without h5py."""
import sys

try:
    import h5py
    import numpy as np
except ImportError as e:  # pragma: no cover
    print("skipping: " + str(e))
    sys.exit(77)

TIMES = {"diagnostics/seconds"}


def items(f):
    out = {}
    f.visititems(lambda name, obj: out.__setitem__(name, obj))
    return out


def attrs(obj):
    return {k: obj.attrs[k] for k in obj.attrs}


def same(x, y):
    x, y = np.asarray(x), np.asarray(y)
    if x.shape != y.shape or x.dtype != y.dtype:
        return False
    if x.dtype.kind == "f":
        return np.array_equal(x, y, equal_nan=True)
    return np.array_equal(x, y)


def main():
    a, b = sys.argv[1], sys.argv[2]
    bad = []
    n = 0
    with h5py.File(a, "r") as f, h5py.File(b, "r") as g:
        fa, ga = attrs(f), attrs(g)
        if fa.keys() != ga.keys() or any(not same(fa[k], ga[k]) for k in fa):
            bad.append("root attributes %s vs %s" % (fa, ga))
        fi, gi = items(f), items(g)
        if fi.keys() != gi.keys():
            bad.append("objects only in %s: %s; only in %s: %s" % (a, sorted(fi.keys() - gi.keys()), b,
                                                                  sorted(gi.keys() - fi.keys())))
        for name in sorted(fi.keys() & gi.keys()):
            x, y = fi[name], gi[name]
            xa, ya = attrs(x), attrs(y)
            if xa.keys() != ya.keys() or any(not same(xa[k], ya[k]) for k in xa):
                bad.append("%s: attributes differ" % name)
            if isinstance(x, h5py.Group) != isinstance(y, h5py.Group):
                bad.append("%s: a group in one store only" % name)
                continue
            if isinstance(x, h5py.Group):
                continue
            n += 1
            if x.shape != y.shape or x.dtype != y.dtype:
                bad.append("%s: %s %s vs %s %s" % (name, x.shape, x.dtype, y.shape, y.dtype))
            elif name in TIMES:
                if not (np.all(np.isfinite(x[()])) and np.all(np.isfinite(y[()]))):
                    bad.append("%s: not finite" % name)
            elif not same(x[()], y[()]):
                if x.dtype.kind == "f":
                    d = np.nanmax(np.abs(x[()].astype(np.float64) - y[()].astype(np.float64)))
                    bad.append("%s: values differ (max |diff| %g)" % (name, d))
                else:
                    bad.append("%s: values differ" % name)
    if bad:
        print("stores differ:\n  " + "\n  ".join(bad))
        return 1
    print("stores equal: %d datasets compared array by array (%s: shape and finiteness only)" % (n, ", ".join(TIMES)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
