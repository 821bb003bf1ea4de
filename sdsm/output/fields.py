"""Grid fields of a result file, stored or reconstructed, and the named channels over both.

A file written with ``output.store: coordinates`` stores each distributed component's
generalized coordinates ``q`` and their rates ``qdot`` instead of its grid fields; the group
attribute ``reconstructed_fields`` names the fields left out. They are reconstructed here with
the code that writes them in a ``fields`` file: the model is built again from the case text
stored in the file (``case_text``; input files relative to the directory of ``case_path``),
and the component's :meth:`~sdsm.components.distributed.Distributed.fields` is evaluated at the
stored times from the stored ``q`` and ``qdot``, on the stored grid ``xi``. A reconstructed
field equals the stored one of a ``fields`` file to round-off (the same products in another
blocking).

For a ``fields`` file everything is read as stored. :func:`read_channel`,
:func:`list_channels` and :func:`channel_units` are those of :mod:`sdsm.post.channels`,
extended to reconstructed grid fields; ``sdsm export`` and ``sdsm plot`` read through them.
Reconstruction runs in blocks of output times, so memory stays bounded by one block and what
is returned.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from sdsm.post.heap import retained_heap

BLOCK_VALUES = 2_000_000
"""About how many field values a block of reconstruction holds."""


class _Rebuilt:
    """The model of a file, built once from its case text (what reconstruction needs)."""

    def __init__(self, f):
        from sdsm.assembly.build import build
        from sdsm.case import case_from_text

        text = f.attrs["case_text"]
        text = text.decode() if isinstance(text, bytes) else str(text)
        path = f.attrs.get("case_path", "")
        path = path.decode() if isinstance(path, bytes) else str(path)
        base = Path(path).parent if path else Path(os.getcwd())
        doc = case_from_text(text, base_dir=base)
        self.components = {c.id: c for c, _ in build(doc).components}


def reconstructed(group) -> list[str]:
    """The grid fields of the component ``group`` (an open h5py group) that the file leaves
    to the reader (empty for a ``fields`` file)."""
    names = group.attrs.get("reconstructed_fields")
    if names is None:
        return []
    return [n.decode() if isinstance(n, bytes) else str(n) for n in np.atleast_1d(names)]


def _blocks(nt: int, width: int):
    step = max(1, BLOCK_VALUES // max(width, 1))
    for start in range(0, nt, step):
        yield start, min(nt, start + step)


def _rows(f, component: str, name: str, start: int, stop: int, xi, model) -> np.ndarray:
    g = f[f"components/{component}"]
    if name == "x":
        return xi[None, :] * g["length"][start:stop][:, None]
    comp = model.components[component]
    time = f["time"][start:stop]
    values = comp.fields(time, g["q"][start:stop], g["qdot"][start:stop], xi)
    return np.asarray(values[name], dtype=float)


def read_field(path, component: str, name: str, *, columns=None) -> np.ndarray:
    """The grid field ``name`` (``displacement``, ``tension``, ``x``, ...) of ``component``
    at every output time, ``(nt, ng)``; with ``columns`` (grid indices) only those columns.

    Stored fields are read; a field of a ``coordinates`` file is reconstructed (module
    docstring).

    Raises
    ------
    KeyError
        No such component or field in the file.
    """
    import h5py

    with h5py.File(path, "r") as f:
        return _read_field(f, component, name, columns, None)


def _read_field(f, component, name, columns, model) -> np.ndarray:
    g = f[f"components/{component}"]
    if name in g:
        ds = g[name]
        return ds[:] if columns is None else ds[:, sorted(columns)]
    if name not in reconstructed(g):
        raise KeyError(f"no field {name!r} of component {component!r} in {f.filename}")
    model = model or _Rebuilt(f)
    xi = g["xi"][:]
    if columns is not None:
        xi = xi[sorted(columns)]
    nt = f["time"].shape[0]
    out = np.empty((nt, xi.size))
    with retained_heap(nt * xi.size, BLOCK_VALUES):
        for start, stop in _blocks(nt, max(xi.size, g["q"].shape[1])):
            out[start:stop] = _rows(f, component, name, start, stop, xi, model)
    return out


def field_envelope(path, component: str, name: str) -> tuple[np.ndarray, np.ndarray]:
    """``(min, max)`` over time of the grid field at each grid point, read or reconstructed
    in blocks of output times (what ``sdsm plot`` draws)."""
    import h5py

    with h5py.File(path, "r") as f:
        ng = f[f"components/{component}/xi"].shape[0] if f"components/{component}" in f else 0
        lo, hi = np.full(ng, np.inf), np.full(ng, -np.inf)
        for _, _, v in field_blocks(f, component, name):
            lo, hi = np.minimum(lo, v.min(axis=0)), np.maximum(hi, v.max(axis=0))
        return lo, hi


def field_blocks(f, component: str, name: str):
    """The grid field ``name`` of ``component`` of the open result file ``f`` in blocks of
    output times: yields ``(start, stop, values)`` with ``values`` the rows ``start:stop``,
    ``(stop - start, ng)``, read or reconstructed (module docstring), so a reader of the
    whole history holds one block at a time.

    Raises
    ------
    KeyError
        No such component or field in the file.
    """
    g = f[f"components/{component}"]
    nt, ng = f["time"].shape[0], g["xi"].shape[0]
    stored = name in g
    if not stored and name not in reconstructed(g):
        raise KeyError(f"no field {name!r} of component {component!r} in {f.filename}")
    model = None if stored else _Rebuilt(f)
    xi = g["xi"][:]
    for start, stop in _blocks(nt, ng if stored else max(ng, g["q"].shape[1])):
        yield start, stop, (g[name][start:stop] if stored
                            else _rows(f, component, name, start, stop, xi, model))


def has_field(group, name: str) -> bool:
    """Whether the component ``group`` has the grid field ``name``, stored or reconstructed."""
    return name in group or name in reconstructed(group)


# --------------------------------------------------------------------------- channels
def _catalog(f) -> dict:
    """:func:`sdsm.post.channels.catalog` with the reconstructed grid fields as
    ``("reconstructed", (component, field))``."""
    from sdsm.post.channels import catalog

    out = catalog(f)
    for comp, group in f.get("components", {}).items():
        for name in reconstructed(group):
            out[f"{comp}.{name}@"] = ("reconstructed", (comp, name))
    return out


def list_channels(path) -> list[str]:
    """The channel names of a result file, sorted (:func:`sdsm.post.channels.list_channels`,
    with the reconstructed grid fields)."""
    import h5py

    from sdsm.post.channels import channel_names

    with h5py.File(path, "r") as f:
        return channel_names(_catalog(f))


def read_channels(path, names) -> dict[str, np.ndarray]:
    """Several channels, ``{name: (nt,) array}`` (:func:`sdsm.post.channels.read_channel`;
    a grid field of a ``coordinates`` file is reconstructed at the two grid points around the
    position and combined as for a stored one, so the values are those of a ``fields``
    file).

    Raises
    ------
    ChannelError
        A channel that is not in the file (the message lists the valid ones).
    """
    import h5py

    from sdsm.post.channels import (ChannelError, at_weights, channel_names, grid_position,
                                    grid_weights)
    from sdsm.post.channels import read_channel as read_stored

    out = {}
    model = None
    with h5py.File(path, "r") as f:
        entries = _catalog(f)
        for name in names:
            base, at, where = name.partition("@")
            entry = entries.get(base + "@") if at else None
            xi = grid_position(where) if at else None
            if entry is None or entry[0] != "reconstructed" or xi is None:
                continue
            comp, field = entry[1]
            j, w = grid_weights(f[f"components/{comp}/xi"][:], xi)
            model = model or _Rebuilt(f)
            cols = _read_field(f, comp, field, [j, j + 1], model)
            out[name] = at_weights(cols, w)
        valid = channel_names(entries)
    for name in names:
        if name not in out:
            try:
                out[name] = read_stored(path, name)
            except ChannelError:
                raise ChannelError(f"no channel {name!r} in {path}; valid channels: "
                                   f"{', '.join(valid)} (grid fields also @<xi>, "
                                   "0 <= xi <= 1)") from None
    return {n: out[n] for n in names}


def read_channel(path, name: str) -> np.ndarray:
    """One channel (:func:`read_channels`)."""
    return read_channels(path, [name])[name]


def channel_units(path, names) -> dict[str, str]:
    """``{channel: units}``: the ``units`` attribute of the dataset behind each channel, for a
    reconstructed grid field the units its dataset has in a ``fields`` file."""
    import h5py

    from sdsm.output.hdf5 import field_units

    out = {}
    with h5py.File(path, "r") as f:
        entries = _catalog(f)
        for name in names:
            base, at, _ = name.partition("@")
            kind, src = entries[base + "@" if at else base]
            if kind == "reconstructed":
                out[name] = field_units(src[1])
                continue
            units = f[src if isinstance(src, str) else src[0]].attrs.get("units", "")
            out[name] = units.decode() if isinstance(units, bytes) else str(units)
    return out


__all__ = ["channel_units", "field_blocks", "field_envelope", "has_field", "list_channels",
           "read_channel", "read_channels", "read_field", "reconstructed"]
