"""Named channels of a result HDF5 file (layout: README "Output file layout").

Channel names::

    time                              /time [s]
    <body>.<quantity>.<direction>     /bodies/<body>/<direction>/<quantity>, e.g.
                                      car.acceleration.lateral, car.displacement.axial,
                                      car.nominal_velocity.axial
    <body>.total_acceleration.axial   nominal_acceleration + acceleration (positive down)
    <component>.<series>              /components/<component>/<series> of shape (nt,), e.g.
                                      hoist.length, hoist.length_rate, hoist.material_speed,
                                      hoist.tension_min, hoist.tension_max,
                                      hoist.safety_factor, hoist.tension_max_per_rope
                                      (a rope set)
    <sheave>.tension_left, <sheave>.tension_right, <sheave>.traction_ratio,
    <sheave>.traction_margin          /traction/<sheave>/... (with results.traction)
    <component>.<field>@top           grid field at xi = 0 (the space-fixed end x = 0)
    <component>.<field>@end           grid field at xi = 1 (the far end x = l(t))
    <component>.<field>@<xi>          grid field at 0 <= xi <= 1, linear in xi between grid
                                      points, e.g. hoist.tension@0.5
    <beam>.<field>@<top|end|xi>       /rotating_beams/<beam>/<field> of a timoshenko_beam at
                                      xi = s / L (top: the clamped root, end: the free tip),
                                      e.g. blade.bending_moment@top, blade.shear_strain@0.5
    inputs.<actuator>                 /inputs/<actuator> [N or N*m] (files of a stepped run,
                                      sdsm.Simulation): the input applied from each output
                                      time to the next

Every channel is a ``(nt,)`` array on ``/time``. Grid fields are the ``(nt, ng)`` datasets
(``tension``, ``displacement``, ``velocity``, ``slope``, ``x``, ...).
"""
from __future__ import annotations

import math

import numpy as np

from sdsm.errors import ChannelError

_POSITIONS = {"top": 0.0, "end": 1.0}




def catalog(f) -> dict:
    """``{name: (kind, dataset path or paths)}`` of the plain and grid channels of file ``f``
    (dimension scales and subgroups are not channels)."""
    import h5py

    if "time" not in f:
        raise ChannelError(f"{f.filename} is not a run result (no /time dataset)")
    nt = f["time"].shape[0]
    out = {"time": ("series", "time")}
    for body, group in f.get("bodies", {}).items():
        for direction, sub in group.items():
            for quantity, ds in sub.items():
                if isinstance(ds, h5py.Dataset) and not ds.is_scale:
                    out[f"{body}.{quantity}.{direction}"] = ("series", ds.name)
            if direction == "axial" and {"acceleration", "nominal_acceleration"} <= set(sub):
                out[f"{body}.total_acceleration.axial"] = (
                    "sum", (sub["nominal_acceleration"].name, sub["acceleration"].name))
    for comp, group in f.get("components", {}).items():
        ng = group["xi"].shape[0] if "xi" in group else None
        for name, ds in group.items():
            if not isinstance(ds, h5py.Dataset) or ds.is_scale:
                continue
            if ds.shape == (nt,):
                out[f"{comp}.{name}"] = ("series", ds.name)
            elif ng is not None and name not in ("q", "qdot") and ds.shape == (nt, ng):
                out[f"{comp}.{name}@"] = ("grid", ds.name)
    for beam, group in f.get("rotating_beams", {}).items():  # grid fields only (s is static)
        ng = group["xi"].shape[0]
        for name, ds in group.items():
            if isinstance(ds, h5py.Dataset) and not ds.is_scale and name != "q" \
                    and ds.shape == (nt, ng):
                out[f"{beam}.{name}@"] = ("grid", ds.name)
    for actuator, ds in f.get("inputs", {}).items():
        if isinstance(ds, h5py.Dataset) and not ds.is_scale and ds.shape == (nt,):
            out[f"inputs.{actuator}"] = ("series", ds.name)
    for sheave, group in f.get("traction", {}).items():
        for name in ("tension_left", "tension_right", "ratio", "margin"):
            key = f"traction_{name}" if name in ("ratio", "margin") else name
            out[f"{sheave}.{key}"] = ("series", group[name].name)
    return out


def channel_names(catalog: dict) -> list[str]:
    """The channel names of a :func:`catalog`, sorted (grid fields as ``@top`` and ``@end``)."""
    names = []
    for name, (kind, _) in catalog.items():
        names += [name + "top", name + "end"] if name.endswith("@") else [name]
    return sorted(names)


def list_channels(path) -> list[str]:
    """The channel names of a result file, sorted (grid fields as ``@top`` and ``@end``; any
    ``@<xi>`` with ``0 <= xi <= 1`` is valid too)."""
    import h5py

    with h5py.File(path, "r") as f:
        return channel_names(catalog(f))


def grid_position(where: str) -> float | None:
    """The ``xi`` of a channel's position after ``@`` (``top``, ``end`` or a number in
    ``[0, 1]``), None when it is none of these."""
    if where in _POSITIONS:
        return _POSITIONS[where]
    try:
        xi = float(where)
    except ValueError:
        return None
    return xi if math.isfinite(xi) and 0.0 <= xi <= 1.0 else None


def grid_weights(grid: np.ndarray, xi: float) -> tuple[int, float]:
    """``(j, w)``: a field at ``xi`` is ``(1 - w) F[:, j] + w F[:, j + 1]``, linear between
    the two neighbouring grid points."""
    j = int(np.clip(np.searchsorted(grid, xi, side="right") - 1, 0, grid.size - 2))
    return j, float((xi - grid[j]) / (grid[j + 1] - grid[j]))


def at_weights(cols: np.ndarray, w: float) -> np.ndarray:
    """Columns ``(F[:, j], F[:, j + 1])`` (shape ``(nt, 2)``) combined with the weight ``w`` of
    :func:`grid_weights`."""
    if w == 0.0 or w == 1.0:  # on a grid point: its values as they are
        return cols[:, int(w)]
    return (1.0 - w) * cols[:, 0] + w * cols[:, 1]


def _grid_value(group, dataset, xi: float) -> np.ndarray:
    """Field ``dataset`` (nt, ng) at ``xi``, linear between the two neighbouring grid points."""
    j, w = grid_weights(group["xi"][:], xi)
    return at_weights(dataset[:, j:j + 2], w)


def read_channel(path, name: str) -> np.ndarray:
    """One channel of a result file.

    Parameters
    ----------
    path : path
        Result HDF5 file (``sdsm run`` / ``sdsm.write``).
    name : str
        Channel name (module docstring; :func:`list_channels`).

    Returns
    -------
    ndarray
        ``(nt,)`` values at ``/time`` in the dataset's units (SI).

    Raises
    ------
    ChannelError
        The channel is not in the file; the message lists the valid names.
    """
    import h5py

    with h5py.File(path, "r") as f:
        entries = catalog(f)
        base, at, where = name.partition("@")
        entry = entries.get(base + "@" if at else base)
        if entry is not None and entry[0] == "grid" and at:
            xi = grid_position(where)
            if xi is not None:
                ds = f[entry[1]]
                return _grid_value(ds.parent, ds, xi)
        elif entry is not None and not at:
            kind, src = entry
            return f[src][:] if kind == "series" else f[src[0]][:] + f[src[1]][:]
        raise ChannelError(f"no channel {name!r} in {path}; valid channels: "
                           f"{', '.join(channel_names(entries))} (grid fields also @<xi>, "
                           f"0 <= xi <= 1)")


def read_channels(path, names) -> dict[str, np.ndarray]:
    """Several channels, ``{name: (nt,) array}`` (see :func:`read_channel`)."""
    return {name: read_channel(path, name) for name in names}
