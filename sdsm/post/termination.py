"""Bending stress of a beam rope's wires at its terminations (the car hitch, the top).

A wire rope bends as a bundle of wires each bending about its own axis with the rope's
curvature ``M / EI`` (the rope's ``EI`` is the sum of the wires' ``E I_w``), so the largest
bending stress in an outer wire is that of a wire of diameter ``delta`` bent to the rope's
curvature,

    sigma_b = E_w (delta / 2) M / EI,

the form of Reuleaux's formula ``sigma_b = E_w delta / D`` for a rope bent over a sheave of
diameter ``D`` (curvature ``2 / D``) that wire-rope fatigue standards and Feyrer (Wire Ropes,
2nd ed., 2015, §3.3) use. It is independent of the number of ropes of a set: every rope of a
set bends with the same curvature. The stress at each end (``xi = 0`` and ``xi = 1``) is
written per output time with its rainflow table (ASTM E1049, :mod:`sdsm.post.rainflow`), when
the beam's ``termination`` gives the wire data and its bending moment is among the output
fields. The end moments are the reactions at the beam's end-slope coordinates
(:func:`sdsm.assembly.reactions.end_moments`), whose error is the square of the expansion's
in the energy norm; with ``boundary_layer`` they are within 1e-3 at any ``kappa l`` from 1 to
1e4, with the length varying (:mod:`sdsm.basis.boundary_layer`).
"""
from __future__ import annotations

import numpy as np

from sdsm.post.tree import Array, Group

ENDS = (("start", 0.0), ("end", 1.0))


def termination_beams(case) -> list:
    """The beams of ``case`` whose ``termination`` gives the wire data."""
    return [c for c in case.components
            if c.type == "beam" and getattr(c, "termination", None) is not None]


class TerminationPass:
    """The bending moment at both ends, collected in blocks of output times: the reactions at
    the end-slope coordinates (``end_moment_start``, ``end_moment_end``, see
    :func:`sdsm.assembly.reactions.end_moments`) when the block has them, else the moment
    field on ``grid`` (which holds the ends) at the ends."""

    def __init__(self, grid: np.ndarray, nt: int):
        from sdsm.post.channels import grid_weights

        self.weights = [grid_weights(np.asarray(grid, dtype=float), xi) for _, xi in ENDS]
        self.moments = [np.empty(nt) for _ in ENDS]
        self.source = "bending_moment"

    def update(self, start: int, v: np.ndarray, ends=None) -> None:
        """Rows ``start:start + len(v)`` of the bending-moment field [N m], or of the end
        moments ``ends = (start, end)`` [N m] when given."""
        from sdsm.post.channels import at_weights

        b = start + v.shape[0]
        if ends is not None:
            self.source = "end_moment (reaction at the end-slope coordinate)"
            for out, m in zip(self.moments, ends):
                out[start:b] = m
            return
        for out, (k, w) in zip(self.moments, self.weights):
            out[start:b] = at_weights(v[:, k:k + 2], w)


def bending_stress(moment, *, wire_diameter: float, wire_modulus: float,
                   bending_stiffness: float):
    """``sigma_b = E_w (delta / 2) M / EI`` [Pa] (see the module docstring)."""
    return wire_modulus * 0.5 * wire_diameter * np.asarray(moment) / bending_stiffness


def termination_group(comp, tp: TerminationPass) -> Group:
    """``components/<beam>/termination``: the wire bending stress at each end over time, its
    extremes and its rainflow table."""
    from sdsm.post.rainflow import rainflow

    spec = comp.termination
    arrays, groups, attrs = [], [], [("wire_diameter", float(spec.wire_diameter)),
                                     ("wire_modulus", float(spec.wire_modulus)),
                                     ("formula", "sigma_b = E_w (delta / 2) M / EI"),
                                     ("moment_source", tp.source)]
    for (name, xi), moment in zip(ENDS, tp.moments):
        sigma = bending_stress(moment, wire_diameter=spec.wire_diameter,
                               wire_modulus=spec.wire_modulus,
                               bending_stiffness=comp.bending_stiffness)
        arrays.append(Array(f"bending_stress_{name}", sigma, "Pa", f"bending stress of an "
                            f"outer wire at the {name} (xi = {xi:g}): E_w (delta / 2) M / EI"))
        attrs.append((f"max_abs_bending_stress_{name}", float(np.abs(sigma).max())))
        table = rainflow(sigma)
        cols = [Array("cycle", np.arange(table.shape[0]), "1",
                      "cycle index (dimension scale of the table)", series=False, scale="cycle")]
        for col, (key, units, text) in enumerate((
                ("range", "Pa", "bending stress range of the cycle"),
                ("mean", "Pa", "mean bending stress of the cycle"),
                ("count", "1", "1 for a full cycle, 0.5 for a half cycle"))):
            cols.append(Array(key, table[:, col], units, text, series=False, dims=("cycle",)))
        groups.append(Group(f"rainflow_{name}", arrays=tuple(cols), attrs=(("xi", xi),)))
    return Group(f"components/{comp.id}/termination", arrays=tuple(arrays), attrs=tuple(attrs),
                 groups=tuple(groups))
