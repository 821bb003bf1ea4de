"""Comparing two result files dataset by dataset, byte for byte (timestamps aside)."""
from __future__ import annotations

import h5py
import numpy as np

# the digest of the root attributes covers the timestamps, so it differs with them
TIMESTAMPS = {"created", "solver_wall_time", "attributes_sha256"}
RESUME_COUNTS = ("solver_nfev", "solver_njev", "solver_nlu")
SCALE_ATTRS = {"DIMENSION_LIST", "REFERENCE_LIST", "CLASS", "NAME"}  # HDF5 object references


def _attrs(obj, ignore=()) -> dict:
    return {k: v for k, v in obj.attrs.items() if k not in TIMESTAMPS | SCALE_ATTRS | set(ignore)}


def _same(x, y) -> bool:
    """Equal values; NaN equals NaN (an attribute such as a time that never came)."""
    x, y = np.asarray(x), np.asarray(y)
    if x.dtype.kind in "fc" and y.dtype.kind in "fc":
        return np.array_equal(x, y, equal_nan=True)
    return np.array_equal(x, y)


def assert_same_datasets(a, b, ignore=()) -> int:
    """Every dataset byte for byte and every attribute but the timestamps (and ``ignore``)
    equal; returns the number of datasets compared."""
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        names = []
        fa.visit(names.append)
        other = []
        fb.visit(other.append)
        assert names == other
        attrs_a, attrs_b = _attrs(fa, ignore), _attrs(fb, ignore)
        assert attrs_a.keys() == attrs_b.keys()
        for key in attrs_a:
            assert _same(attrs_a[key], attrs_b[key]), key
        count = 0
        for name in names:
            x, y = fa[name], fb[name]
            assert type(x) is type(y), name
            xa, ya = _attrs(x), _attrs(y)
            assert xa.keys() == ya.keys(), name
            for key in xa:
                assert _same(xa[key], ya[key]), (name, key)
            if isinstance(x, h5py.Dataset):
                assert x.dtype == y.dtype and x.shape == y.shape, name
                if x.dtype.kind == "O":  # variable-length strings: the values, not pointers
                    assert x[()].tolist() == y[()].tolist(), name
                else:
                    assert x[()].tobytes() == y[()].tobytes(), name
                assert [d.label for d in x.dims] == [d.label for d in y.dims], name
                count += 1
    return count
