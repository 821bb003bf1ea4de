"""From a validated case of planar bodies and revolute joints to its
:class:`~sdsm.assembly.nonlinear.NonlinearSystem` (the DAE path).

The bodies' coordinates ``(x, y, theta)`` follow the order of ``components``; each revolute
joint gives two rows of conditions, named by its key path ``interfaces.<id or index>``;
gravity ``g`` acts along -y. The start configuration is the bodies' ``position`` and
``angle`` (and velocities) as given: :func:`check_start` refuses it when the joints do not
hold there (numpy only, so ``sdsm validate`` says so too).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from sdsm.assembly.model import RunInfo
from sdsm.assembly.nonlinear import GROUND, PlanarBody, Revolute, planar_system
from sdsm.case.kinds import kind, split_point
from sdsm.errors import BuildError, key_text

START_TOL = 1e-6
"""Largest residual of the joints at the given start, relative to the length scale (the
largest point offset or ground point, at least 1 m) [-]: beyond it the conditions are not met
and the case is refused; below it the start is projected onto them."""


@dataclass(frozen=True)
class PlanarStart:
    """The start configuration the case gives: ``q0``, ``qd0`` on the system's coordinates."""

    q0: np.ndarray
    qd0: np.ndarray


def joint_key(i: int, itf) -> tuple:
    """The key path of interface ``i`` (by id when it has one, as messages name list items)."""
    return ("interfaces", itf.id if itf.id is not None else i)


def joint_name(i: int, itf) -> str:
    """The joint's name in the result: its id, else ``revolute_<index>``."""
    return itf.id if itf.id is not None else f"revolute_{i}"


def build_planar(case):
    """The :class:`NonlinearSystem` of ``case`` with its ``start`` (:class:`PlanarStart`),
    checked by :func:`check_start`."""
    bodies, q0, qd0 = [], [], []
    for comp in case.components:
        if kind(comp) != "planar_body":
            continue
        bodies.append(PlanarBody(comp.id, comp.mass, comp.inertia,
                                 {k: tuple(v) for k, v in comp.points.items()},
                                 key=("components", comp.id)))
        q0 += [comp.position[0], comp.position[1], comp.angle]
        qd0 += [comp.velocity[0], comp.velocity[1], comp.angular_velocity]
    joints = []
    for i, itf in enumerate(case.interfaces):
        if kind(itf) != "revolute":
            continue
        sides = []
        for ref in itf.points:
            if ref == "ground":
                sides.append((GROUND, tuple(itf.at)))
            else:
                sides.append(split_point(ref))
        joints.append(Revolute(joint_name(i, itf), sides[0], sides[1], key=joint_key(i, itf)))
    s = case.solver
    system = planar_system(bodies, joints, gravity=(0.0, -case.gravity), name=case.name,
                           t_span=(s.start_time, s.end_time),
                           meta=RunInfo(solver=s, output=case.output, n_full=3 * len(bodies)))
    start = PlanarStart(np.array(q0, dtype=float), np.array(qd0, dtype=float))
    check_start(system, s.start_time, start.q0)
    return replace(system, start=start)


def length_scale(system) -> float:
    """The largest body-point offset or ground point of the joints [m], at least 1."""
    kin = system.kin
    sizes = [float(np.abs(kin.sx).max(initial=0.0)), float(np.abs(kin.sy).max(initial=0.0)),
             float(np.abs(kin.ground).max()) if kin.ground.size else 0.0]
    return max([1.0] + sizes)


def check_start(system, t0: float, q0) -> None:
    """Refuse a start where the conditions do not hold.

    Raises
    ------
    BuildError
        When a residual exceeds :data:`START_TOL` of the length scale: the message names every
        violated joint with its residual [m]; the key is the first one's.

    Examples
    --------
    >>> bar = PlanarBody("bar", 1.0, 0.1, {"pivot": (-0.5, 0.0)})
    >>> pin = Revolute("pin", ("bar", "pivot"), (GROUND, (0.0, 0.0)), key=("interfaces", "pin"))
    >>> system = planar_system([bar], [pin])
    >>> check_start(system, 0.0, [0.5, 0.0, 0.0])
    >>> check_start(system, 0.0, [0.5, 0.02, 0.0])
    Traceback (most recent call last):
    ...
    sdsm.errors.BuildError: interfaces.pin: the matching conditions cannot be satisfied at the start (t = 0 s, more than 1e-06 m off): interfaces.pin (residual 0.02 m); give body positions and angles that meet the joints
    """
    if system.m == 0:
        return
    g = system.conditions(np.asarray(q0, dtype=float), t0)
    limit = START_TOL * length_scale(system)
    bad = np.nonzero(np.abs(g) > limit)[0]
    if not bad.size:
        return
    worst: dict = {}
    for i in bad:
        name = system.row_names[i]
        worst[name] = max(worst.get(name, 0.0), abs(float(g[i])))
    parts = [f"{key_text(k) if isinstance(k, tuple) else k} (residual {v:.3g} m)"
             for k, v in worst.items()]
    first = next(iter(worst))
    raise BuildError(f"the matching conditions cannot be satisfied at the start (t = {t0:g} s, "
                     f"more than {limit:.3g} m off): {', '.join(parts)}; give body positions "
                     "and angles that meet the joints",
                     key=first if isinstance(first, tuple) else None)


__all__ = ["PlanarStart", "START_TOL", "build_planar", "check_start", "joint_key",
           "joint_name", "length_scale"]
