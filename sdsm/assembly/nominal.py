"""Nominal (rigid) axial motion of the bodies.

Axial coordinates are vibrations about a nominal motion: a rod's material moves rigidly with
speed ``v(t)``, so its far end (and the car hung there) travels with the length ``l(t)``. A point
mass (or a rigid body, through any of its points) inherits the nominal motion of the rod ends it is connected to axially (directly, or through
joins, springs and dampers); its weight and the inertia of that motion load its axial coordinate
(``m (g - a_nominal)``). Points connected axially must share one nominal motion (up to a
constant offset), or the connection would be stretched by the trip itself.
"""
from __future__ import annotations

import numpy as np

from sdsm.case.kinds import body_points
from sdsm.case.schema import Damper, Join, Spring, Support
from sdsm.errors import BuildError
from sdsm.laws import Affine


def _axial_edges(case, dofs):
    """Axial connections between points; a rigid body's points stand for the body (its centre
    of mass follows the rope end it hangs on; small rotations do not move it nominally)."""
    body = {p: b for p, (b, _, _) in body_points(case).items()}

    def node(p):
        return body.get(p, p)

    for i, itf in enumerate(case.interfaces):
        if isinstance(itf, Join) and all((p, "axial") in dofs.maps for p in itf.points):
            if itf.directions is None or "axial" in itf.directions:
                yield tuple(node(p) for p in itf.points), f"interfaces[{i}]"
    for comp in case.components:
        if isinstance(comp, (Spring, Damper)) and comp.direction == "axial" and "ground" not in comp.ends:
            yield tuple(node(p) for p in comp.ends), f"components.{comp.id}"


def nominal_motions(case, distributed: dict, dofs, t_span) -> dict:
    """``{point mass or rigid body id: law of its nominal downward position, or None if
    stationary}``."""
    parent: dict[str, str] = {}

    def find(p):
        while parent.setdefault(p, p) != p:
            p = parent[p]
        return p

    edges = list(_axial_edges(case, dofs))
    for (a, b), _ in edges:
        parent[find(a)] = find(b)
    sources: dict[str, list] = {}
    for cid, d in distributed.items():
        if d.kind != "rod":
            continue
        for end in ("start", "end"):
            point = f"{cid}.{end}"
            if point not in parent:
                continue
            law = None
            if end == "end":
                if d.material is not None:
                    raise BuildError("its end is joined axially, so its material must move "
                                     "with it (material_speed: length_rate)",
                                     key=("components", cid, "material_speed"))
                law = Affine(0.0, ((d.orientation_sign, d.length),))
            sources.setdefault(find(point), []).append((point, law))
    for comp in case.components:
        if isinstance(comp, Support) and comp.id in parent:
            sources.setdefault(find(comp.id), []).append((comp.id, None))
    times = np.linspace(t_span[0], t_span[1], 401)
    out = {}
    for root, found in sources.items():
        ref_point, ref = found[0]
        v_ref = ref.evaluate(times)[1] if ref is not None else 0.0 * times
        for point, law in found[1:]:
            v = law.evaluate(times)[1] if law is not None else 0.0 * times
            scale = 1.0 + np.abs(v_ref).max() + np.abs(v).max()
            if np.abs(v - v_ref).max() > 1e-9 * scale:
                raise BuildError(f"points '{ref_point}' and '{point}' are connected axially but "
                                 "move differently during the run (their nominal speeds differ)",
                                 key=("components", point.partition(".")[0]))
        for p in parent:
            if find(p) == root and "." not in p:
                out[p] = ref
    return out
