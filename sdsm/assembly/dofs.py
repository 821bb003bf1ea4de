"""Generalized coordinates: which points have which directions, and their numbering.

A distributed component's coordinates are its basis coefficients (the two end displacements,
then the internal terms) in its one direction (string, beam: lateral, rod: axial). A beam's end
slope coordinates (``dw/dxi``) are indexed as ``(end point, "slope")`` for ``fixed_slope``. A point mass or
support gets one coordinate in each direction something acts on it in. Axial coordinates are
measured downward; the end coordinate of a rod oriented `up` enters with sign -1.

The displacement of a point in a direction is a *linear combination of coordinates*,
``Dofs.maps[(point, direction)] = {coordinate index: coefficient}``: a distributed end is
``{i: sign}``, a point mass ``{i: 1}``. A planar rigid body (``rigid_body``) has coordinates
``lateral`` and ``axial`` (of its centre of mass) and ``rotation`` ``theta``, those in use;
``theta`` is positive when it turns the lateral axis towards the axial (downward) axis. For
small rotations an attachment point at offset ``(e_lat, e_ax)`` from the centre of mass
(``e_ax`` positive downward) moves

    lateral:  u_lat - e_ax theta,        axial:  u_ax + e_lat theta,

so a point above the centre of mass (``e_ax = -h``) moves ``u_lat + h theta``.

A sheave ``s`` has the coordinate ``rotation`` ``phi`` (about its nominal rotation) and, when
something attaches to its bare id, ``axial`` (its axle, downward). Its tangent points map to

    s.left:  u_axle + R phi,        s.right:  u_axle - R phi       (axial, downward),

so a rope whose start is joined there moves ``+-R phi`` at ``x = 0`` in the downward sense; the
rope's own orientation sign turns it into its axial displacement (a rope hanging down from the
left side pays out ``R phi``). A string or rod with ``discretization: assumed_modes`` has no end
coordinates: its end points map to ``sum_j phi_j(end) q_j`` (zero at the start; a beam's end
slopes likewise to ``sum_j phi_j'(end) q_j``). A join is the
row ``map_a - map_b = 0``, a fixed point ``map_a = 0``, and a spring or damper of rate ``k``
acts on ``e = map_a - map_b`` with the matrix ``k e e^T``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from sdsm.assembly.slopes import rotating_bodies, slope_rows
from sdsm.case.kinds import body_points
from sdsm.case.schema import (
    SHEAVE_POINTS, Damper, Fixed, FixedSlope, ForceExcitation, Join, MotionExcitation, PointMass,
    RailExcitation, RigidBody, RotationExcitation, Sheave, Spring, Support, TorqueExcitation,
    split_point,
)
from sdsm.errors import BuildError

DIRECTIONS = ("lateral", "axial")


@dataclass(frozen=True)
class Dofs:
    """``index[(point, direction)]`` -> coordinate, ``labels[i]`` its name, ``sign`` of the
    coordinate relative to the global direction (down for axial), ``slices[component]``, and
    ``maps[(point, direction)]`` -> ``{coordinate: coefficient}``, the point's displacement as
    a linear combination of coordinates (see the module docstring)."""

    index: dict
    labels: tuple[str, ...]
    sign: dict
    slices: dict
    maps: dict = field(default_factory=dict)

    def get(self, point: str, direction: str, where: tuple) -> int:
        """The coordinate of ``point`` in ``direction``; ``where`` is the key path of the case
        element asking (named by the error when there is none)."""
        try:
            return self.index[(point, direction)]
        except KeyError:
            raise BuildError(f"point '{point}' has no {direction} coordinate",
                             key=where) from None

    def map(self, point: str, direction: str, where: tuple) -> dict:
        """``{coordinate: coefficient}`` of the displacement of ``point`` in ``direction``."""
        try:
            return self.maps[(point, direction)]
        except KeyError:
            raise BuildError(f"point '{point}' has no {direction} coordinate",
                             key=where) from None


def difference(a: dict, b: dict | None = None) -> dict:
    """``a - b`` of two linear combinations ``{coordinate: coefficient}``."""
    out = dict(a)
    for i, c in (b or {}).items():
        out[i] = out.get(i, 0.0) - c
    return out


def _name(itf, i: int) -> tuple:
    """The key path of interface ``i`` (by its id when it has one)."""
    return ("interfaces", itf.id or i)


def point_directions(case, distributed: dict) -> dict[str, set]:
    """Directions of every point: distributed ends from their kind, lumped points from what
    acts on them (joins to distributed ends, springs, dampers, excitations, and joins between
    lumped points, resolved to a fixed point)."""
    dirs: dict[str, set] = {}
    for comp in case.components:
        if comp.id in distributed:
            for end in ("start", "end"):
                dirs[f"{comp.id}.{end}"] = {distributed[comp.id].direction}
        elif isinstance(comp, (PointMass, Support, Sheave)):
            dirs[comp.id] = set()
        if isinstance(comp, Sheave):  # tangent points: axial, like a rope end
            for side in SHEAVE_POINTS:
                dirs[f"{comp.id}.{side}"] = {"axial"}
    bodies = body_points(case)
    for point in bodies:
        dirs[point] = set()
    lumped = {c.id for c in case.components
              if isinstance(c, (PointMass, Support, Sheave))} | set(bodies)
    for itf in case.interfaces:  # a held sheave axle
        if isinstance(itf, Fixed) and itf.point in dirs and itf.point in lumped \
                and isinstance(_by_id(case, itf.point), Sheave):
            dirs[itf.point] |= set(itf.directions) & {"axial"}
    for itf in case.interfaces:  # a held body point counts: its offset may need the rotation
        if isinstance(itf, Fixed) and itf.point in bodies:
            dirs[itf.point] |= set(itf.directions)
    for comp in case.components:
        if isinstance(comp, (Spring, Damper)):
            for ref in comp.ends:
                if ref in lumped:
                    dirs[ref].add(comp.direction)
    for exc in case.excitations:
        if isinstance(exc, (RotationExcitation, TorqueExcitation)):
            continue
        target = exc.support if isinstance(exc, (MotionExcitation, RailExcitation)) else exc.point
        dirs[target].add(exc.direction)
    for act in case.actuators:  # a force input gives its points its direction
        for ref in (act.point, act.reaction):
            if ref in lumped and act.direction in DIRECTIONS:
                dirs[ref].add(act.direction)
    joins = [itf for itf in case.interfaces if isinstance(itf, Join)]
    sheaves = {c.id for c in case.components if isinstance(c, Sheave)}
    for itf in joins:  # a sheave axle moves axially with what is joined to it
        if itf.directions is None and sheaves & set(itf.points):
            for p in itf.points:
                if p in lumped:
                    dirs[p].add("axial")
    changed = True
    while changed:
        changed = False
        for itf in joins:
            a, b = itf.points
            shared = set(itf.directions) if itf.directions else dirs[a] & dirs[b] or (
                dirs[a] | dirs[b] if (a in lumped) != (b in lumped) else set())
            for p in (a, b):
                if p in lumped and not shared <= dirs[p]:
                    dirs[p] |= shared
                    changed = True
        for point, (body, _, _) in bodies.items():  # a body moves in its points' directions
            if point != body and not dirs[point] <= dirs[body]:
                dirs[body] |= dirs[point]
                changed = True
    return dirs


def number(case, distributed: dict, dirs: dict, standalone: dict | None = None) -> Dofs:
    """Number the coordinates in component order, and map every point onto them.
    ``standalone``: ``{id: component with labels}`` of components without points (a rotating
    Timoshenko beam), whose coordinates are ``<id>.<label>``."""
    standalone = standalone or {}
    index, labels, sign, slices, assumed = {}, [], {}, {}, {}
    bodies = body_points(case)
    turning = rotating_bodies(case)
    for comp in case.components:
        start = len(labels)
        if comp.id in distributed:
            d = distributed[comp.id]
            s = d.orientation_sign if d.direction == "axial" else 1.0
            if getattr(d.basis, "assumed_modes", False):
                _number_assumed(comp.id, d, s, labels, sign, assumed)
                slices[comp.id] = slice(start, len(labels))
                continue
            for k, lab in enumerate(d.basis.labels):
                if k < 2:
                    index[(f"{comp.id}.{lab}", d.direction)] = len(labels)
                    sign[len(labels)] = s
                elif lab in ("start_slope", "end_slope"):  # beam end slopes dw/dxi
                    index[(f"{comp.id}.{lab[:-6]}", "slope")] = len(labels)
                    sign[len(labels)] = 1.0
                labels.append(f"{comp.id}.{lab}")
        elif comp.id in standalone:
            for lab in standalone[comp.id].labels:
                sign[len(labels)] = 1.0
                labels.append(f"{comp.id}.{lab}")
        elif isinstance(comp, RigidBody):
            _number_body(comp, bodies, dirs, index, labels, sign,
                         comp.id in turning or _turned(case, comp.id))
        elif isinstance(comp, Sheave):
            for direction in ("rotation", "axial"):
                if direction == "rotation" or direction in dirs[comp.id]:
                    index[(comp.id, direction)] = len(labels)
                    sign[len(labels)] = 1.0
                    labels.append(f"{comp.id}.{direction}")
        elif comp.id in dirs:
            for direction in DIRECTIONS:
                if direction in dirs[comp.id]:
                    index[(comp.id, direction)] = len(labels)
                    sign[len(labels)] = 1.0
                    labels.append(f"{comp.id}.{direction}")
        slices[comp.id] = slice(start, len(labels))
    maps = {key: {i: sign[i]} for key, i in index.items()}
    maps.update(assumed)
    for point, (body, e_lat, e_ax) in bodies.items():
        rot = index.get((body, "rotation"))
        for direction, lever in (("lateral", -e_ax), ("axial", e_lat)):
            if (body, direction) in index:
                m = {index[(body, direction)]: 1.0}
                if rot is not None and lever != 0.0:
                    m[rot] = lever
                maps[(point, direction)] = m
    for comp in case.components:
        if isinstance(comp, Sheave):  # tangent points: u_axle +- R phi (down)
            axle = index.get((comp.id, "axial"))
            for side, s in zip(SHEAVE_POINTS, (1.0, -1.0)):
                m = {index[(comp.id, "rotation")]: s * comp.radius}
                if axle is not None:
                    m[axle] = 1.0
                maps[(f"{comp.id}.{side}", "axial")] = m
    return Dofs(index, tuple(labels), sign, slices, maps)


def _by_id(case, cid: str):
    return next((c for c in case.components if c.id == cid), None)


def _number_assumed(cid, d, s, labels, sign, maps) -> None:
    """Assumed modes: no end coordinates; the end displacements are the combinations
    ``sum_j phi_j(end) q_j`` (zero at the start)."""
    first = len(labels)
    for lab in d.basis.labels:
        sign[len(labels)] = 1.0
        labels.append(f"{cid}.{lab}")
    for end, values in zip(("start", "end"), d.basis.end_values()):
        maps[(f"{cid}.{end}", d.direction)] = {
            first + j: s * float(v) for j, v in enumerate(values) if abs(v) > 1e-14}
    if hasattr(d.basis, "end_slopes"):  # a beam: end slopes dw/dxi = sum phi_j'(end) q_j
        for end, values in zip(("start", "end"), d.basis.end_slopes()):
            maps[(f"{cid}.{end}", "slope")] = {
                first + j: float(v) for j, v in enumerate(values) if abs(v) > 1e-12}


def _turned(case, body: str) -> bool:
    """Whether a `rotation` actuator (a moment) acts on the rigid body ``body``."""
    return any(act.direction == "rotation" and split_point(ref)[0] == body
               for act in case.actuators for ref in (act.point, act.reaction) if ref)


def _number_body(comp, bodies: dict, dirs: dict, index, labels, sign, turning=False) -> None:
    """A rigid body's coordinates: lateral, axial (of the centre of mass) and rotation, those
    in use; the rotation is in use when an attachment acts through a lever arm or a beam
    slope follows it, or a moment actuator
    acts on the body (``turning``)."""
    own = dirs[comp.id]
    rotation = turning or any(
        ("lateral" in dirs[p] and e_ax != 0.0) or ("axial" in dirs[p] and e_lat != 0.0)
        for p, (body, e_lat, e_ax) in bodies.items() if body == comp.id
    )
    for direction in DIRECTIONS + ("rotation",):
        if direction in own or (direction == "rotation" and rotation):
            index[(comp.id, direction)] = len(labels)
            sign[len(labels)] = 1.0
            labels.append(f"{comp.id}.{direction}")


def conditions(case, dofs: Dofs, dirs: dict):
    """The matching conditions as rows ``(coefficients {dof: value}, prescribed index or None,
    name)``, and the list of prescribed signals (one per moving support direction)."""
    rows, prescribed = [], []
    for i, itf in enumerate(case.interfaces):
        name = _name(itf, i)
        if isinstance(itf, Join):
            a, b = itf.points
            shared = set(itf.directions) if itf.directions else dirs[a] & dirs[b]
            if not shared:
                raise BuildError(f"points '{a}' and '{b}' share no direction "
                                 f"({a}: {sorted(dirs[a]) or 'none'}, {b}: {sorted(dirs[b]) or 'none'})",
                                 key=name)
            for d in sorted(shared):
                ma, mb = dofs.map(a, d, name + ("points",)), dofs.map(b, d, name + ("points",))
                rows.append((difference(ma, mb), None, name))
        elif isinstance(itf, Fixed):
            held = [d for d in itf.directions if (itf.point, d) in dofs.maps]
            if not held and split_point(itf.point)[1] is not None:
                raise BuildError(f"point '{itf.point}' has none of the directions "
                                 f"{list(itf.directions)}", key=name + ("directions",))
            for d in held:
                if dofs.maps[(itf.point, d)]:  # an assumed-modes start is fixed already
                    rows.append((dict(dofs.maps[(itf.point, d)]), None, name))
        elif isinstance(itf, FixedSlope):
            slope = dofs.map(itf.point, "slope", name + ("point",))
            if slope:  # an assumed-modes beam start is clamped already
                rows.append((dict(slope), None, name))
    rows += slope_rows(case, dofs)
    motions = {}
    for i, exc in enumerate(case.excitations):
        if isinstance(exc, (MotionExcitation, RailExcitation)):
            key = (exc.support, exc.direction)
            if key in motions:
                raise BuildError(f"support '{exc.support}' already has a {exc.direction} "
                                 f"motion (excitations[{motions[key]}])",
                                 key=("excitations", i, "support"))
            motions[key] = i
        elif isinstance(exc, RotationExcitation):
            rows.append(({dofs.index[(exc.sheave, "rotation")]: 1.0}, len(prescribed),
                         ("excitations", i)))
            prescribed.append(i)
    for comp in case.components:
        if isinstance(comp, Support):
            for d in DIRECTIONS:
                if (comp.id, d) in dofs.index:
                    k = None
                    if (comp.id, d) in motions:
                        k = len(prescribed)
                        prescribed.append(motions[(comp.id, d)])
                    rows.append(({dofs.index[(comp.id, d)]: 1.0}, k, ("components", comp.id)))
    return rows, prescribed


def check_forces_targets(case, dofs: Dofs) -> None:
    for i, exc in enumerate(case.excitations):
        if isinstance(exc, ForceExcitation):
            dofs.get(exc.point, exc.direction, ("excitations", i, "point"))
        elif isinstance(exc, TorqueExcitation):
            dofs.get(exc.sheave, "rotation", ("excitations", i, "sheave"))
