"""Mode shapes in physical coordinates: the displacement along every rope and beam against
``x`` [m], and every body's displacements and rotations.

A mode of :func:`sdsm.solve.modal.modes` is a shape ``x`` of the independent coordinates
``z``; its shape in every component's generalized coordinates is ``Q = T x``
(``Reduction.expand(x, 0)``: the prescribed motions ``lam`` are zero, a mode is a free
vibration about the static state at the time, and ``Modes.shapes`` holds exactly this). From
``Q``:

- a distributed component (string, rod, beam) has the displacement
  ``w(xi) = sum_k N_k(xi) Q_k`` on a grid of ``xi`` in ``[0, 1]``, evaluated by the
  component's own field recovery (:meth:`sdsm.components.distributed.Distributed.fields`, the
  one of a run, so a beam end with a physical slope coordinate is mapped back the same way),
  against the position ``x = xi l(t)`` [m]: the distance along the component from its start
  (``xi = 0``, the space-fixed end) at the time of the modes, as ``/components/<id>/x`` of a
  run. ``w`` is lateral for strings and beams, axial for rods;
- a body (point mass, rigid body, sheave) has its coordinate per direction: the lateral and
  axial displacement [m] of its centre of mass, a rotation [rad].

A complex shape (a travelling wave: the transport or damping, ``transport='full'``) gives a
complex ``w``; its real and imaginary parts are the shape at two instants a quarter period
apart. The scale is that of ``Modes.shapes`` (``x^H M x = 1`` in ``z``): arbitrary, the same
for all components and bodies of one mode, so their relative sizes are physical.

The participation of each holder (a distributed component, a body coordinate) is its share of
the mode's kinetic energy (:func:`sdsm.solve.resonance.energy_shares`): a mode of the car on
its guide shoes has most of it in ``car.lateral``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdsm.assembly.model import Model
from sdsm.errors import InputError

MAX_POINTS = 10001
"""Most grid points along a component (as ``output.grid_points``)."""


@dataclass(frozen=True)
class ComponentShape:
    """The mode shapes of one distributed component on its grid."""

    id: str
    kind: str
    """``string``, ``rod`` or ``beam``."""
    direction: str
    """``lateral`` or ``axial``: the direction of ``displacement``."""
    length: float
    """``l(t)`` [m] at the time of the modes."""
    xi: np.ndarray
    """``(ng,)`` grid in ``[0, 1]``."""
    x: np.ndarray
    """``(ng,)`` positions ``x = xi l(t)`` [m] from the start."""
    displacement: np.ndarray
    """``(count, ng)`` [m]: each mode's displacement on the grid (complex for a travelling
    wave)."""


@dataclass(frozen=True)
class PlateShape:
    """The mode shapes of one plate or membrane on its ``x`` x ``y`` grid: ``fields`` maps
    ``displacement`` [m] (and for a plate ``Mx``, ``My``, ``Mxy`` [N m/m], ``Qx``, ``Qy``
    [N/m], :func:`sdsm.components.plate.plate_fields`) to ``(count, nx, ny)`` arrays, in the
    scale of the shapes (complex for a travelling wave)."""

    id: str
    kind: str
    x: np.ndarray
    y: np.ndarray
    fields: dict


@dataclass(frozen=True)
class BodyShape:
    """The mode shapes of one body: per direction (``lateral``, ``axial``, ``rotation``) a
    ``(count,)`` array, [m] for the translations, [rad] for a rotation."""

    name: str
    values: dict
    units: dict


@dataclass(frozen=True)
class ModeShapes:
    """Physical mode shapes of a :class:`sdsm.solve.modal.Modes` (see the module)."""

    time: float
    frequency: np.ndarray
    """``(count,)`` [Hz]."""
    components: tuple[ComponentShape, ...]
    bodies: tuple[BodyShape, ...]
    holders: tuple[str, ...]
    """Who holds kinetic energy: distributed component ids, then ``<body>.<direction>``."""
    energy_share: np.ndarray
    """``(count, len(holders))`` [-]: each mode's kinetic-energy share per holder (rows sum
    to 1)."""
    labels: tuple[str, ...]
    """Each mode's label by where its kinetic energy lies (``hoist n=2``, ``car lateral``)."""
    plates: tuple[PlateShape, ...] = ()

    @property
    def count(self) -> int:
        return int(np.size(self.frequency))


def grid_sizes(model: Model, points: int | dict | None = None) -> dict[str, int]:
    """The number of grid points along each distributed component: ``points`` (one number for
    all, or ``{id: number}`` over the case's), else the case's ``output.grid`` and
    ``output.grid_points`` (the grid of a run's fields). Raises :class:`InputError` for fewer
    than 2 or more than :data:`MAX_POINTS`."""
    output = model.meta.output
    default = int(getattr(output, "grid_points", 51)) if output is not None else 51
    per = dict(getattr(output, "grid", {}) or {}) if output is not None else {}
    if isinstance(points, dict):
        per.update(points)
    elif points is not None:
        default, per = int(points), {}
    sizes = {comp.id: int(per.get(comp.id, default)) for comp, _ in model.components}
    for name, n in sizes.items():
        if not 2 <= n <= MAX_POINTS:
            raise InputError(f"mode shape grid of {name}: {n} points (expected 2 to "
                             f"{MAX_POINTS})")
    return sizes


def mode_shapes(model: Model, modes, points: int | dict | None = None) -> ModeShapes:
    """The physical mode shapes of ``modes`` (:func:`sdsm.solve.modal.modes` of ``model``) on
    ``points`` grid points along each distributed component (:func:`grid_sizes`)."""
    from sdsm.solve.resonance import energy_shares

    t = float(modes.time)
    Q = np.atleast_2d(np.asarray(modes.shapes))
    count = Q.shape[0]
    times = np.full(count, t)
    sizes = grid_sizes(model, points)
    comps = []
    for comp, sl in model.components:
        xi = np.linspace(0.0, 1.0, sizes[comp.id])
        q = Q[:, sl]
        w = _displacement(comp, times, q.real, xi)
        if np.iscomplexobj(q):
            w = w + 1j * _displacement(comp, times, q.imag, xi)
        length = float(np.atleast_1d(comp.kinematics(np.array([t]), frozen=True).l)[0])
        comps.append(ComponentShape(id=comp.id, kind=comp.kind, direction=comp.direction,
                                    length=length, xi=xi, x=xi * length, displacement=w))
    bodies = []
    for name, dofs, _ in model.bodies:
        values = {direction: Q[:, i].copy() for direction, i in dofs.items()}
        units = {direction: "rad" if direction == "rotation" else "m" for direction in dofs}
        bodies.append(BodyShape(name=name, values=values, units=units))
    holders, shares, labels = energy_shares(model, t, Q)
    return ModeShapes(time=t, frequency=np.asarray(modes.frequency, dtype=float),
                      components=tuple(comps), bodies=tuple(bodies), holders=holders,
                      energy_share=shares, labels=labels, plates=_plate_shapes(model, Q))


def _plate_shapes(model: Model, Q: np.ndarray) -> tuple[PlateShape, ...]:
    """Every plate's mode fields on its output grid (that of a run's fields)."""
    from sdsm.components.plate import grid_points, plate_fields

    out = []
    for plate, sl in model.plates:
        x, y = grid_points(plate, model.meta.output)
        q = Q[:, sl]
        parts = [plate_fields(plate, q.real, np.zeros(q.shape), x, y)]
        if np.iscomplexobj(q):
            parts.append(plate_fields(plate, q.imag, np.zeros(q.shape), x, y))
        fields = {name: parts[0][name] + (1j * parts[1][name] if len(parts) > 1 else 0.0)
                  for name in parts[0] if name != "velocity"}
        out.append(PlateShape(id=plate.id, kind=plate.kind, x=x, y=y, fields=fields))
    return tuple(out)


def _displacement(comp, times, q: np.ndarray, xi: np.ndarray) -> np.ndarray:
    """``(count, ng)`` displacement of the real coordinates ``q`` ``(count, size)`` (one row
    per mode, all at the time of the modes) by the component's field recovery."""
    q = np.ascontiguousarray(q, dtype=float)
    return np.asarray(comp.fields(times, q, np.zeros_like(q), xi)["displacement"], dtype=float)


__all__ = ["BodyShape", "ComponentShape", "ModeShapes", "PlateShape", "grid_sizes",
           "mode_shapes"]
