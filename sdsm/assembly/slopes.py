"""Beam end slopes that follow a rigid body's rotation (``slope_join``).

A beam end clamped into a body turns with it. With the body rotation ``theta`` (positive
turning the lateral axis towards the axial, downward, axis) a material line of the body along
the axial direction has lateral displacement ``u - e_ax theta``, so its slope with respect to
the axial coordinate is ``-theta``. A beam with ``orientation: down`` has ``x`` along the axial
direction (``w_x = -theta``); ``up`` has ``x`` against it (``w_x = +theta``). The end's slope
coordinate is then the physical slope ``S = w_x`` (see :mod:`sdsm.components.physical_slope`),
and the matching condition is the constant row ``S + s theta = 0`` with ``s = +1`` (down) or
``-1`` (up).
"""
from __future__ import annotations

from dataclasses import replace

from sdsm.case.kinds import body_points
from sdsm.case.schema import SlopeJoin, split_point
from sdsm.errors import BuildError

SLOPE_INDEX = {"start": 2, "end": 3}
"""Basis index of the slope coordinate of each beam end (:class:`sdsm.basis.hermite.BeamBasis`)."""


def _name(itf, i: int) -> tuple:
    return ("interfaces", itf.id or i)


def slope_joins(case):
    """``[(interface key path, beam component, end, body id)]`` of every ``slope_join``."""
    by_id = {c.id: c for c in case.components}
    out = []
    for i, itf in enumerate(case.interfaces):
        if isinstance(itf, SlopeJoin):
            beam, end = split_point(itf.point)
            out.append((_name(itf, i), by_id[beam], end, split_point(itf.body)[0]))
    return out


def with_physical_slopes(case, distributed: dict) -> dict:
    """The distributed components with the slope-joined beam ends switched to physical slope
    coordinates; raises :class:`BuildError` for ends that cannot follow a rotation."""
    ends: dict[str, set] = {}
    for name, comp, end, body in slope_joins(case):
        where = f"beam end '{comp.id}.{end}'"
        if comp.discretization == "assumed_modes":
            raise BuildError(f"{where} cannot follow the rotation of '{body}' with "
                             "discretization assumed_modes (its end slope is a sum over the "
                             "trial functions in units of dw/dxi); use discretization sdsm",
                             key=name)
        if comp.orientation == "horizontal":
            raise BuildError(f"{where} has orientation horizontal: a slope joined to a body "
                             "rotation needs the beam along the axial direction (down or up)",
                             key=name)
        if end in ends.get(comp.id, set()):
            raise BuildError(f"{where} already follows a body rotation", key=name)
        ends.setdefault(comp.id, set()).add(end)
    out = dict(distributed)
    for cid, chosen in ends.items():
        out[cid] = replace(out[cid], physical_slopes=tuple(sorted(SLOPE_INDEX[e] for e in chosen)))
    return out


def rotating_bodies(case) -> set:
    """Ids of the rigid bodies a beam slope follows (they need a rotation coordinate)."""
    return {body for _, _, _, body in slope_joins(case)}


def slope_rows(case, dofs) -> list:
    """Matching rows ``({coordinate: coefficient}, None, name)``: ``S + s theta = 0``."""
    rows = []
    for name, comp, end, body in slope_joins(case):
        s = -1.0 if comp.orientation == "up" else 1.0
        slope = dofs.get(f"{comp.id}.{end}", "slope", name + ("point",))
        rows.append(({slope: 1.0, dofs.get(body, "rotation", name + ("body",)): s}, None, name))
    return rows


def pinned_beam_ends(case) -> tuple:
    """``((body id, body point, beam end, |e_ax|), ...)``: beam ends joined laterally to a
    rigid body point with their slope free (no ``slope_join``), for the modal analysis to name
    when such a pin leaves the body's rotation unrestrained."""
    from sdsm.case.schema import BeamComponent, Join

    bodies = body_points(case)
    beams = {c.id for c in case.components if isinstance(c, BeamComponent)}
    clamped = {itf.point for itf in case.interfaces if isinstance(itf, SlopeJoin)}
    out = []
    for itf in case.interfaces:
        if not isinstance(itf, Join) or (itf.directions and "lateral" not in itf.directions):
            continue
        for p, q in (itf.points, itf.points[::-1]):
            if split_point(p)[0] in beams and q in bodies and p not in clamped:
                body, _, e_ax = bodies[q]
                out.append((body, q, p, abs(e_ax)))
    return tuple(out)
