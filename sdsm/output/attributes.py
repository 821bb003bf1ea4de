"""HDF5 attributes written through HDF5's attribute API (:mod:`h5py.h5a`) with the datatypes
and dataspaces made once per process.

A small result file has well over a hundred attributes (every dataset's ``units``,
``description`` and ``sha256``, the root's provenance and solver statistics), and h5py's
``obj.attrs[name] = value`` spends most of each call choosing and building a datatype and a
dataspace for the value. :func:`put` gives a string, an integer or a float the attribute
h5py gives it (a scalar of the same datatype: variable-length UTF-8 for a string, the
value's own numeric type for a number; ``tests/test_output_attributes.py`` compares them) at
about a third of the cost; every other value (a bool, a list, an array) is written by h5py.
"""
from __future__ import annotations

import functools

import numpy as np


@functools.lru_cache(maxsize=None)
def _string_types():
    import h5py
    from h5py import h5a, h5s, h5t

    dtype = h5py.string_dtype()
    # the file type (logical) and the memory type h5py writes a str attribute with
    return dtype, h5t.py_create(dtype, logical=True), h5t.py_create(dtype), \
        h5s.create(h5s.SCALAR), h5a


@functools.lru_cache(maxsize=None)
def _numeric_type(dtype: np.dtype):
    from h5py import h5t

    return h5t.py_create(dtype)


def put(obj, name: str, value) -> None:
    """Set the attribute ``name`` of the h5py object ``obj`` (a file, group or dataset) to
    ``value``, replacing one of that name, as ``obj.attrs[name] = value`` does."""
    dtype, file_type, memory_type, scalar, h5a = _string_types()
    if isinstance(value, str):
        data = np.array(value, dtype=dtype)
    elif isinstance(value, (int, float, np.integer, np.floating)) \
            and not isinstance(value, (bool, np.bool_)):
        data = np.asarray(value)
        file_type = memory_type = _numeric_type(data.dtype)
    else:
        obj.attrs[name] = value
        return
    key = name.encode("utf-8")
    if h5a.exists(obj.id, key):
        h5a.delete(obj.id, key)
    attr = h5a.create(obj.id, key, file_type, scalar)
    try:
        attr.write(data, mtype=memory_type)
    except BaseException:
        attr.close()
        h5a.delete(obj.id, key)
        raise
    attr.close()


def put_all(obj, items) -> None:
    """:func:`put` every ``(name, value)`` of ``items`` (a mapping or pairs), in order."""
    for name, value in (items.items() if hasattr(items, "items") else items):
        put(obj, name, value)


def get(obj, name: str):
    """The attribute ``name`` of ``obj`` as ``obj.attrs[name]`` reads it (a scalar string or
    number read through :mod:`h5py.h5a` directly, anything else by h5py)."""
    dtype, _, memory_type, _, h5a = _string_types()
    from h5py import h5t

    attr = h5a.open(obj.id, name.encode("utf-8"))
    if attr.shape == ():
        kind = attr.get_type()
        cls = kind.get_class()
        if cls == h5t.STRING and kind.is_variable_str() and kind.get_cset() == h5t.CSET_UTF8:
            out = np.zeros((), dtype=dtype)
            attr.read(out, mtype=memory_type)
            return out[()].decode("utf-8", "surrogateescape")
        if cls in (h5t.INTEGER, h5t.FLOAT):
            out = np.zeros((), dtype=attr.dtype)
            attr.read(out, mtype=_numeric_type(out.dtype))
            return out[()]
    return obj.attrs[name]


class Reader:
    """The attributes of ``obj`` as a read-only mapping of what :func:`get` reads (for
    :func:`sdsm.digest.attrs_sha256`, which reads every root attribute back)."""

    def __init__(self, obj):
        self.obj = obj

    def keys(self):
        return self.obj.attrs.keys()

    def __getitem__(self, name: str):
        return get(self.obj, name)


__all__ = ["Reader", "get", "put", "put_all"]
