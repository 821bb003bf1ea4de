"""SHA-256 digests of what a run reads and writes: input files, arrays, HDF5 datasets and the
root attributes of a file.

Every digest is of a canonical byte form, so that the digest of an array computed while
writing equals the digest of the dataset read back, however HDF5 stores it (chunked or not,
compressed or not, either byte order):

- a numeric array: ``"<dtype>|<shape>\\n"`` (little-endian dtype, e.g. ``<f8|(401, 12)``)
  followed by its values as little-endian bytes in C order;
- a string array: ``"str|<shape>\\n"`` followed by each element as 8-byte length and UTF-8;
- attributes: for each name in sorted order, the UTF-8 name, a NUL byte and the digest form
  of its value (a string as ``s`` + UTF-8).

A digest detects any change of the values (a flipped bit, an element rewritten) and of the
shape. It is not a signature: whoever rewrites data can rewrite the digest too.

>>> import numpy as np
>>> array_sha256(np.zeros(2)) == array_sha256(np.zeros(2, dtype=">f8"))
True
>>> array_sha256(np.zeros(2)) == array_sha256(np.zeros((1, 2)))
False
"""
from __future__ import annotations

import hashlib
import os
import stat

import numpy as np

READ_BYTES = 1 << 20
"""Bytes read at a time when hashing a file."""
ROWS_BYTES = 1 << 24
"""About how many bytes of a dataset are read at a time when hashing it."""


def file_sha256(path: str | os.PathLike) -> str:
    """Hex SHA-256 of the bytes of the regular file ``path`` (read in blocks).

    Raises
    ------
    OSError
        When the file cannot be read or is not a regular file (a FIFO or a device is never
        opened: reading it could block or never end).
    """
    st = os.stat(path)
    if not stat.S_ISREG(st.st_mode):
        raise OSError(f"{os.fspath(path)} is not a regular file")
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(READ_BYTES), b""):
            h.update(block)
    return h.hexdigest()


def _header(dtype: np.dtype, shape, strings: bool) -> bytes:
    kind = "str" if strings else np.dtype(dtype).newbyteorder("<").str
    return f"{kind}|{tuple(shape)}\n".encode("ascii")


def _update(h, values: np.ndarray, strings: bool) -> None:
    if strings:
        for item in values.reshape(-1):
            raw = item if isinstance(item, bytes) else str(item).encode("utf-8")
            h.update(len(raw).to_bytes(8, "little") + raw)
        return
    # the array's own buffer (contiguous, little-endian): no copy of the values
    h.update(np.ascontiguousarray(values, dtype=values.dtype.newbyteorder("<")))


def _is_strings(dtype: np.dtype) -> bool:
    return dtype.kind in "OUS"


def array_sha256(values) -> str:
    """Hex SHA-256 of an array's canonical form (module docstring)."""
    a = np.asarray(values)
    strings = _is_strings(a.dtype)
    h = hashlib.sha256(_header(a.dtype, a.shape, strings))
    _update(h, a, strings)
    return h.hexdigest()


class RowDigest:
    """The digest of a numeric array of ``shape`` given block by block of rows, in order (a
    writer filling a dataset in blocks digests what it writes, never reading it back)."""

    def __init__(self, dtype, shape):
        self.dtype = np.dtype(dtype)
        self._h = hashlib.sha256(_header(self.dtype, shape, False))

    def update(self, block) -> None:
        _update(self._h, np.asarray(block, dtype=self.dtype), False)

    def hexdigest(self) -> str:
        return self._h.hexdigest()


def dataset_sha256(ds, each=None) -> str:
    """Hex SHA-256 of an HDF5 dataset's values, read in blocks of rows: equal to
    :func:`array_sha256` of ``ds[()]``. ``each(block)`` is called with every block read (a
    reader checking the values reads them once)."""
    import h5py

    strings = h5py.check_string_dtype(ds.dtype) is not None or _is_strings(ds.dtype)
    if ds.shape is None:  # a null dataspace holds no values
        return hashlib.sha256(b"null\n").hexdigest()
    h = hashlib.sha256(_header(ds.dtype, ds.shape, strings))
    if ds.ndim == 0:
        block = np.asarray(ds[()])
        _update(h, block, strings)
        if each is not None:
            each(block)
        return h.hexdigest()
    row = max(1, int(np.prod(ds.shape[1:], dtype=np.int64)) * max(1, ds.dtype.itemsize))
    step = max(1, ROWS_BYTES // row)
    for start in range(0, ds.shape[0], step):
        block = np.asarray(ds[start:start + step])
        _update(h, block, strings)
        if each is not None:
            each(block)
    return h.hexdigest()


def attrs_sha256(attrs, skip=()) -> str:
    """Hex SHA-256 of a mapping of attributes (name -> str, bytes, number or array), names in
    ``skip`` left out."""
    h = hashlib.sha256()
    for name in sorted(k for k in attrs.keys() if k not in skip):
        value = attrs[name]
        h.update(name.encode("utf-8") + b"\0")
        if isinstance(value, str):
            h.update(b"s" + value.encode("utf-8", "surrogatepass") + b"\0")
        elif isinstance(value, bytes):
            h.update(b"b" + value + b"\0")
        else:
            h.update(array_sha256(value).encode("ascii"))
    return h.hexdigest()


DATASET_ATTR = "sha256"
"""Attribute of every dataset: the digest of its values."""
CONTENTS_ATTR = "contents_sha256"
"""Root attribute: the digest of the list of datasets and their digests (a dataset removed,
added or renamed changes it)."""
ATTRIBUTES_ATTR = "attributes_sha256"
"""Root attribute: the digest of the root attributes but itself and ``complete`` (which is
written after it, last)."""
UNSEALED = (ATTRIBUTES_ATTR, "complete")


def walk(f) -> list[tuple[str, str, object]]:
    """``(name, kind, item)`` of every link in the open HDF5 file ``f``, sorted by name, without
    following any but hard links: ``kind`` is ``group`` or ``dataset`` (``item`` the object),
    ``soft`` or ``external`` (``item`` the link; its target is never opened) or ``other``. A
    group reached twice (hard links) is listed under each name and entered once."""
    import h5py

    root = f["/"]
    entries, seen, stack = [], {root.id}, [("", root)]
    while stack:
        prefix, group = stack.pop()
        for key in sorted(group.keys()):
            name = f"{prefix}/{key}" if prefix else key
            link = group.get(key, getlink=True)
            if isinstance(link, h5py.SoftLink):
                entries.append((name, "soft", link))
            elif isinstance(link, h5py.ExternalLink):
                entries.append((name, "external", link))
            elif not isinstance(link, h5py.HardLink):
                entries.append((name, "other", link))
            else:
                obj = group[key]
                if isinstance(obj, h5py.Group):
                    entries.append((name, "group", obj))
                    if obj.id not in seen:
                        seen.add(obj.id)
                        stack.append((name, obj))
                elif isinstance(obj, h5py.Dataset):
                    entries.append((name, "dataset", obj))
                else:
                    entries.append((name, "other", obj))
    return sorted(entries, key=lambda entry: entry[0])


def datasets(f) -> list:
    """``(name, dataset)`` of every name of a dataset in the open file ``f`` reached through
    hard links, sorted by name (:func:`walk`)."""
    return [(name, obj) for name, kind, obj in walk(f) if kind == "dataset"]


def _contents(lines) -> str:
    return hashlib.sha256("".join(f"{n}\0{d}\n" for n, d in lines).encode("utf-8")).hexdigest()


def _listing(f, digest_of) -> list[tuple[str, str]]:
    """``(name, digest)`` of every dataset name and ``(name, kind)`` of every other link: what
    ``contents_sha256`` covers (a link added, removed or renamed changes it)."""
    known: dict = {}
    lines = []
    for name, kind, obj in walk(f):
        if kind != "dataset":
            lines.append((name, kind))
            continue
        if obj.id not in known:  # a dataset under several names is digested once
            known[obj.id] = digest_of(name, obj)
        lines.append((name, known[obj.id]))
    return lines


def _set(obj, name: str, value) -> None:
    obj.attrs[name] = value


def seal(f, digests: dict | None = None, put=_set, attrs=None) -> None:
    """Give every dataset of the open, writable file ``f`` its digest attribute (``digests``:
    ``{name: digest}`` already known from the arrays written; the others are read back) and
    the root the contents and attributes digests. Called last before ``complete``.
    ``put(obj, name, value)`` sets an attribute (a writer's faster equivalent of
    ``obj.attrs[name] = value``), ``attrs`` is what reads the root attributes back (default
    ``f.attrs``)."""
    digests = dict(digests or {})

    def digest_of(name, ds):
        digest = digests.get(name) or dataset_sha256(ds)
        put(ds, DATASET_ATTR, digest)
        return digest

    put(f, CONTENTS_ATTR, _contents(_listing(f, digest_of)))
    put(f, ATTRIBUTES_ATTR, attrs_sha256(f.attrs if attrs is None else attrs, UNSEALED))


class _Mismatch(Exception):
    pass


def verify(f, each=None) -> str:
    """Why the open file ``f`` does not match its digests (:func:`seal`), '' when it does: the
    first dataset whose values changed or that has no digest, then the set of links, then the
    root attributes. ``each(name, block)`` sees every block of values read."""
    def digest_of(name, ds):
        stored = _text(ds.attrs.get(DATASET_ATTR))
        if not stored:
            raise _Mismatch(f"/{name} has no sha256 attribute (not written by this sdsm, or "
                            "edited)")
        seen = None if each is None else (lambda block: each(name, block))
        if dataset_sha256(ds, seen) != stored:
            raise _Mismatch(f"/{name}: its data do not match its sha256 (changed after "
                            "writing)")
        return stored

    try:
        lines = _listing(f, digest_of)
    except _Mismatch as exc:
        return str(exc)
    contents = _text(f.attrs.get(CONTENTS_ATTR))
    if not contents:
        return f"no {CONTENTS_ATTR} attribute (not written by this sdsm, or edited)"
    if _contents(lines) != contents:
        return (f"the datasets are not those written ({CONTENTS_ATTR}: a dataset or link "
                "removed, added or renamed)")
    stored = _text(f.attrs.get(ATTRIBUTES_ATTR))
    if not stored:
        return f"no {ATTRIBUTES_ATTR} attribute (not written by this sdsm, or edited)"
    if attrs_sha256(f.attrs, UNSEALED) != stored:
        return f"the root attributes do not match {ATTRIBUTES_ATTR} (changed after writing)"
    return ""


def _text(value) -> str:
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    return value if isinstance(value, str) else ""


__all__ = ["RowDigest", "array_sha256", "attrs_sha256", "dataset_sha256", "datasets",
           "file_sha256", "seal", "verify", "walk"]
