"""Generalized coordinates: which points have which directions, and their numbering.

A distributed component's coordinates are its basis coefficients (the two end displacements,
then the internal terms) in its one direction (string, beam: lateral, rod: axial). A beam's end
slope coordinates (``dw/dxi``) are indexed as ``(end point, "slope")`` for ``fixed_slope``. A point mass or
support gets one coordinate in each direction something acts on it in. Axial coordinates are
measured downward; the end coordinate of a rod oriented `up` enters with sign -1.
"""
from __future__ import annotations

from dataclasses import dataclass

from sdsm.case.schema import (
    Damper, Fixed, FixedSlope, ForceExcitation, Join, MotionExcitation, PointMass, Spring, Support,
    split_point,
)
from sdsm.errors import BuildError

DIRECTIONS = ("lateral", "axial")


@dataclass(frozen=True)
class Dofs:
    """``index[(point, direction)]`` -> coordinate, ``labels[i]`` its name, ``sign`` of the
    coordinate relative to the global direction (down for axial), ``slices[component]``."""

    index: dict
    labels: tuple[str, ...]
    sign: dict
    slices: dict

    def get(self, point: str, direction: str, where: str) -> int:
        try:
            return self.index[(point, direction)]
        except KeyError:
            raise BuildError(f"{where}: point '{point}' has no {direction} coordinate") from None


def _name(itf, i: int) -> str:
    return f"interfaces.{itf.id}" if itf.id else f"interfaces[{i}]"


def point_directions(case, distributed: dict) -> dict[str, set]:
    """Directions of every point: distributed ends from their kind, lumped points from what
    acts on them (joins to distributed ends, springs, dampers, excitations, and joins between
    lumped points, resolved to a fixed point)."""
    dirs: dict[str, set] = {}
    for comp in case.components:
        if comp.id in distributed:
            for end in ("start", "end"):
                dirs[f"{comp.id}.{end}"] = {distributed[comp.id].direction}
        elif isinstance(comp, (PointMass, Support)):
            dirs[comp.id] = set()
    lumped = {c.id for c in case.components if isinstance(c, (PointMass, Support))}
    for comp in case.components:
        if isinstance(comp, (Spring, Damper)):
            for ref in comp.ends:
                if ref in lumped:
                    dirs[ref].add(comp.direction)
    for exc in case.excitations:
        target = exc.support if isinstance(exc, MotionExcitation) else exc.point
        dirs[target].add(exc.direction)
    joins = [itf for itf in case.interfaces if isinstance(itf, Join)]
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
    return dirs


def number(case, distributed: dict, dirs: dict) -> Dofs:
    """Number the coordinates in component order."""
    index, labels, sign, slices = {}, [], {}, {}
    for comp in case.components:
        start = len(labels)
        if comp.id in distributed:
            d = distributed[comp.id]
            s = d.orientation_sign if d.direction == "axial" else 1.0
            for k, lab in enumerate(d.basis.labels):
                if k < 2:
                    index[(f"{comp.id}.{lab}", d.direction)] = len(labels)
                    sign[len(labels)] = s
                elif lab in ("start_slope", "end_slope"):  # beam end slopes dw/dxi
                    index[(f"{comp.id}.{lab[:-6]}", "slope")] = len(labels)
                    sign[len(labels)] = 1.0
                labels.append(f"{comp.id}.{lab}")
        elif comp.id in dirs:
            for direction in DIRECTIONS:
                if direction in dirs[comp.id]:
                    index[(comp.id, direction)] = len(labels)
                    sign[len(labels)] = 1.0
                    labels.append(f"{comp.id}.{direction}")
        slices[comp.id] = slice(start, len(labels))
    return Dofs(index, tuple(labels), sign, slices)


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
                raise BuildError(f"{name}: points '{a}' and '{b}' share no direction "
                                 f"({a}: {sorted(dirs[a]) or 'none'}, {b}: {sorted(dirs[b]) or 'none'})")
            for d in sorted(shared):
                ia, ib = dofs.get(a, d, name), dofs.get(b, d, name)
                rows.append(({ia: dofs.sign[ia], ib: -dofs.sign[ib]}, None, name))
        elif isinstance(itf, Fixed):
            held = [d for d in itf.directions if (itf.point, d) in dofs.index]
            if not held and split_point(itf.point)[1] is not None:
                raise BuildError(f"{name}: point '{itf.point}' has none of the directions "
                                 f"{list(itf.directions)}")
            for d in held:
                rows.append(({dofs.index[(itf.point, d)]: 1.0}, None, name))
        elif isinstance(itf, FixedSlope):
            rows.append(({dofs.get(itf.point, "slope", name): 1.0}, None, name))
    motions = {}
    for i, exc in enumerate(case.excitations):
        if isinstance(exc, MotionExcitation):
            key = (exc.support, exc.direction)
            if key in motions:
                raise BuildError(f"excitations[{i}]: support '{exc.support}' already has a "
                                 f"{exc.direction} motion (excitations[{motions[key]}])")
            motions[key] = i
    for comp in case.components:
        if isinstance(comp, Support):
            for d in DIRECTIONS:
                if (comp.id, d) in dofs.index:
                    k = None
                    if (comp.id, d) in motions:
                        k = len(prescribed)
                        prescribed.append(motions[(comp.id, d)])
                    rows.append(({dofs.index[(comp.id, d)]: 1.0}, k, f"components.{comp.id}"))
    return rows, prescribed


def check_forces_targets(case, dofs: Dofs) -> None:
    for i, exc in enumerate(case.excitations):
        if isinstance(exc, ForceExcitation):
            dofs.get(exc.point, exc.direction, f"excitations[{i}]")
