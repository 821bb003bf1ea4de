"""What post-processing returns: a small typed tree of named arrays with units, for the output
layer to write (:mod:`sdsm.output.hdf5`); post-processing itself never opens a file for
writing.

A :class:`Group` is a path below the file root, its attributes (in order), its arrays and its
subgroups. An :class:`Array` is a named array with ``units`` and ``description``; ``series``
marks a time series (first axis the output times: stored chunked and compressed), ``scale``
makes it a dimension scale of that name, and ``dims`` names, per axis, the scale of the same
group attached to it (``None``: none).

>>> import numpy as np
>>> g = Group("ride/car", arrays=(Array("max_jerk", np.float64(0.4), "m/s^3", "largest |jerk|",
...                                     series=False),), attrs=(("lowpass", 10.0),))
>>> [a.name for a in g.arrays], g.attr_dict()
(['max_jerk'], {'lowpass': 10.0})
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Array:
    """A named array with ``units`` and ``description`` (see the module docstring)."""

    name: str
    values: np.ndarray
    units: str
    description: str
    series: bool = True
    scale: str | None = None
    dims: tuple[str | None, ...] = ()


@dataclass(frozen=True)
class Group:
    """A group at ``path`` (below the root, ``/``-separated): ordered ``attrs`` as
    ``(name, value)`` pairs, its ``arrays`` and its ``groups`` (paths relative to it)."""

    path: str
    arrays: tuple[Array, ...] = ()
    attrs: tuple[tuple[str, Any], ...] = ()
    groups: tuple["Group", ...] = ()

    def attr_dict(self) -> dict[str, Any]:
        """The attributes as a dict (in order)."""
        return dict(self.attrs)


def nan_if_none(value) -> float:
    """``value`` as a float, nan for None (an optional number stored as an attribute)."""
    return float("nan") if value is None else float(value)


__all__ = ["Array", "Group", "nan_if_none"]
