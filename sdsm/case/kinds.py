"""What a component or interface of a case is, told by its ``type`` tag, and the names of its
points.

The modules that walk a validated case's graph (:mod:`sdsm.case.rope_graph`,
:mod:`sdsm.case.results`, :mod:`sdsm.case.stalled`) are also called from inside the schema's own
validation, so they must not import :mod:`sdsm.case.schema`: they read the discriminator that
the schema gives every component and interface (``type``) instead of its class.

>>> split_point("hoist.end"), split_point("car")
(('hoist', 'end'), ('car', None))
"""
from __future__ import annotations

DISTRIBUTED_TYPES = frozenset({"string", "rod", "beam"})
BODY_TYPES = frozenset({"point_mass", "rigid_body"})
PLANAR_TYPES = frozenset({"planar_body", "revolute"})
"""Planar bodies in large rotation and their joints (the DAE path)."""


def kind(item) -> str | None:
    """The ``type`` tag of a component or interface (None for anything else, e.g. None)."""
    return getattr(item, "type", None)


def is_distributed(item) -> bool:
    """A string, rod or beam."""
    return kind(item) in DISTRIBUTED_TYPES


def is_body(item) -> bool:
    """A point mass or rigid body (what carries mass at a point)."""
    return kind(item) in BODY_TYPES


def is_planar(case) -> bool:
    """A case of planar bodies and revolute joints (built by
    :func:`sdsm.assembly.planar.build_planar`, integrated on the DAE path)."""
    return any(kind(c) in PLANAR_TYPES for c in tuple(case.components) + tuple(case.interfaces))


def split_point(ref: str) -> tuple[str, str | None]:
    """``'hoist.end' -> ('hoist', 'end')``, ``'car.top' -> ('car', 'top')``,
    ``'car' -> ('car', None)``."""
    name, dot, end = ref.partition(".")
    return name, (end if dot else None)


def body_points(case) -> dict:
    """``{point: (rigid body id, e_lat, e_ax)}`` for every rigid body point, the bare id being
    the centre of mass."""
    out = {}
    for comp in case.components:
        if kind(comp) == "rigid_body":
            out[comp.id] = (comp.id, 0.0, 0.0)
            for name, (e_lat, e_ax) in comp.points.items():
                out[f"{comp.id}.{name}"] = (comp.id, float(e_lat), float(e_ax))
    return out


__all__ = ["BODY_TYPES", "DISTRIBUTED_TYPES", "PLANAR_TYPES", "body_points", "is_body",
           "is_distributed", "is_planar", "kind", "split_point"]
