"""Units of the generalized coordinates of a model, one per coordinate.

The coordinates are of three kinds: displacements [m] (rope end displacements, trial-function
amplitudes, body and axle translations, and a beam's end slope ``dw/dxi`` and curvature terms,
which are derivatives with respect to the dimensionless ``xi`` and so lengths too), rotations
[rad] (a rigid body's ``theta``, a sheave's ``phi``, a rotating Timoshenko beam's slope-angle
coordinates ``theta.*``) and dimensionless values [1] (physical end slopes ``w_x`` of a beam
end that follows a body rotation, ``slope_join``; a rotating Timoshenko beam's strain
coordinates ``eps.*``, ``gamma.*``). Datasets over the coordinates (``q``, mode
shapes) carry the list as the attribute ``coordinate_units`` and the dataset
``coordinate_units`` along the ``coordinate`` dimension; their ``units`` attribute is the
common unit, or ``mixed`` when they differ.
"""
from __future__ import annotations

MIXED = "mixed"


def coordinate_units(model) -> tuple[str, ...]:
    """The unit of each of ``model.labels``: ``m``, ``rad`` or ``1``."""
    units = ["m"] * len(model.labels)
    for _, directions, _ in model.bodies:
        if "rotation" in directions:
            units[directions["rotation"]] = "rad"
    for comp, sl in model.components:
        for k in getattr(comp, "physical_slopes", ()):
            units[sl.start + k] = "1"
    for beam, sl in getattr(model, "rotating", ()):  # slope angle [rad], strains [1]
        for k, label in enumerate(beam.labels):
            units[sl.start + k] = "rad" if label.startswith("theta.") else "1"
    return tuple(units)


def common_unit(units) -> str:
    """The unit shared by all ``units``, else ``mixed`` (``m`` for none)."""
    found = set(units)
    return found.pop() if len(found) == 1 else (MIXED if found else "m")


def rate_unit(unit: str) -> str:
    """The unit of the time rate of a coordinate in ``unit`` (``m`` -> ``m/s``, ``1`` ->
    ``1/s``)."""
    return f"{unit}/s"
