"""``build(case) -> Model``: from a validated case to the assembled, reduced model.

Order of work: laws -> distributed components (basis, length and material laws, tension) ->
point directions and coordinate numbering -> matching conditions -> component contributions ->
elimination (:func:`sdsm.assembly.constraints.eliminate`) -> stacked reduced matrices.
"""
from __future__ import annotations

import contextlib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from sdsm.assembly.actuators import control
from sdsm.assembly.constraints import check_conditions, eliminate
from sdsm.assembly.dofs import (
    DIRECTIONS, check_forces_targets, conditions, difference, number, point_directions,
)
from sdsm.assembly.guides import check_guides, guiding_ropes
from sdsm.assembly.model import Model, RunInfo, Stack
from sdsm.assembly.nominal import nominal_motions
from sdsm.assembly.planar import build_planar
from sdsm.assembly.plausibility import plausibility
from sdsm.assembly.rail import rail_law
from sdsm.assembly.reactions import (contacts, drives, end_moments, nominal_inertia,
                                     torque_drives)
from sdsm.assembly.slopes import pinned_beam_ends, with_physical_slopes
from sdsm.basis.hermite import beam_basis
from sdsm.basis.sine import sine_basis
from sdsm.blas import one_blas_thread
from sdsm.case.kinds import body_points, is_planar
from sdsm.case.locate import located
from sdsm.case.results import tangent_rope_ends
from sdsm.case.schema import (
    Affine as AffineSpec, BeamComponent, ConstantTension, Damper, ForceExcitation, GravityTension,
    Fixed, Join, MembraneComponent, PlateComponent, PlatePatchLoad, PlatePointLoad,
    PlatePointMass, PointMass, RailExcitation, RigidBody,
    RodComponent, RotationExcitation, Sheave, Spring,
    StringComponent, TimoshenkoBeamComponent, TorqueExcitation,
)
from sdsm.components import contribution as contrib
from sdsm.components.assumed import assumed_modes_basis
from sdsm.components.assumed_beam import assumed_modes_beam_basis
from sdsm.components.beam import Beam, with_boundary_layer
from sdsm.components.distributed import Distributed, Tension
from sdsm.components.plate import (
    EDGE_NAMES, Edge as PlateEdgeCondition, Plate, flexural_rigidity,
    patch_vector, point_vector,
)
from sdsm.components.timoshenko import TimoshenkoBeam
from sdsm.errors import BuildError, CaseError
from sdsm.laws import Affine, Law, make_law

GRAVITY_SIGN = {"down": 1.0, "up": -1.0, "horizontal": 0.0}


def signal(spec, laws: dict) -> Law:
    """A constant, a law name or an affine spec as a runtime law."""
    if isinstance(spec, (int, float)):
        return Affine(float(spec))
    if isinstance(spec, str):
        return laws[spec]  # the law itself: the rows of 0 + 1 x law (no per-step wrapper)
    return Affine(spec.offset, tuple((t.scale, laws[t.law]) for t in spec.terms))


def make_distributed(comp, laws: dict, gravity: float, masses: dict) -> Distributed:
    material = None
    if comp.material_speed == "zero":
        material = Affine(0.0)
    elif isinstance(comp.material_speed, AffineSpec):
        material = signal(comp.material_speed, laws)
    gx = gravity * GRAVITY_SIGN[comp.orientation]
    if comp.discretization == "assumed_modes":
        basis = (assumed_modes_beam_basis(comp.trials) if isinstance(comp, BeamComponent)
                 else assumed_modes_basis(comp.trials))
    elif isinstance(comp, BeamComponent):
        basis = beam_basis(comp.trials, 2 if comp.curvature_terms else 0)
    else:
        basis = sine_basis(comp.trials, comp.curvature_terms)
    common = dict(
        id=comp.id, basis=basis, length=signal(comp.length, laws),
        material=material, linear_density=comp.linear_density, damping=comp.damping, gx=gx,
        orientation_sign=-1.0 if comp.orientation == "up" else 1.0,
    )
    if isinstance(comp, RodComponent):
        return Distributed(kind="rod", axial_stiffness=comp.axial_stiffness, **common)
    t = comp.tension
    if t is None:
        tension = None
    elif isinstance(t, ConstantTension):
        tension = Tension("constant", t.value)
    elif isinstance(t, GravityTension):
        m = masses[t.end_mass] if isinstance(t.end_mass, str) else t.end_mass
        tension = Tension("end", t.end_force, m)
    else:
        tension = Tension("start", t.start_force)
    if isinstance(comp, BeamComponent):
        return Beam(kind="beam", tension=tension, bending_stiffness=comp.bending_stiffness,
                    lateral_load=comp.lateral_load, **common)
    return Distributed(kind="string", tension=tension, **common)


def make_timoshenko(comp, laws: dict) -> TimoshenkoBeam:
    """The rotating Timoshenko beam of a ``timoshenko_beam`` component."""
    return TimoshenkoBeam(
        id=comp.id, length=comp.length, linear_density=comp.linear_density,
        rotary_inertia=comp.rotary_inertia, axial_stiffness=comp.axial_stiffness,
        shear_stiffness=comp.shear_stiffness, bending_stiffness=comp.bending_stiffness,
        hub_radius=comp.hub_radius, speed=signal(comp.hub_speed, laws), trials=comp.trials,
        plane=comp.plane, discretization=comp.discretization)


def check_rotating_beams(rotating: dict, t_span) -> None:
    """Every rotating beam's matrices are finite, its mass and stiffness positive definite in
    floating point, and its hub speed stays below the critical speed of its linearized model
    over the run (sampled at 401 times): above it the linearization about steady rotation has
    no stable state to vibrate about (numpy only, for ``sdsm validate``)."""
    times = np.linspace(t_span[0], t_span[1], 401)
    for cid, beam in rotating.items():
        where = ("components", cid)
        values = (f"length {beam.length:g} m, linear_density {beam.linear_density:g} kg/m, "
                  f"rotary_inertia {beam.rotary_inertia:g} kg m, axial_stiffness "
                  f"{beam.axial_stiffness:g} N, shear_stiffness {beam.shear_stiffness:g} N, "
                  f"bending_stiffness {beam.bending_stiffness:g} N m^2, hub_radius "
                  f"{beam.hub_radius:g} m")
        with np.errstate(all="ignore"):
            blocks = [b for kind in beam.blocks() for b in kind]
        if not all(np.all(np.isfinite(b)) for b in blocks):
            raise BuildError(f"model coefficients out of floating-point range ({values})",
                             key=where)
        try:
            np.linalg.cholesky(beam.blocks()[0][0])
            critical = beam.critical_speed()
        except np.linalg.LinAlgError:
            raise BuildError("mass or stiffness matrix not positive definite in floating point: "
                             f"the values are out of range for one another ({values})",
                             key=where) from None
        with np.errstate(over="ignore"):
            speed = np.abs(np.asarray(beam.speed.rows(times)[0], dtype=float) + 0.0 * times)
        if not np.all(np.isfinite(speed)):
            raise BuildError("hub speed out of floating-point range during the run",
                             key=where + ("hub_speed",))
        if speed.max() >= critical:
            first = int(np.argmax(speed >= critical))
            raise BuildError(
                f"hub speed {speed[first]:.6g} rad/s at t = {times[first]:.6g} s reaches the "
                f"critical speed {critical:.6g} rad/s of the beam linearized about steady "
                "rotation (its stiffness K0 + Omega^2 K2 loses positive definiteness: the "
                "tension-shear or axial instability of sdsm.components.timoshenko); lower the "
                "speed or stiffen the beam", key=where + ("hub_speed",))


def make_plate(comp) -> Plate:
    """The :class:`~sdsm.components.plate.Plate` of a ``plate`` or ``membrane`` component."""
    common = dict(a=comp.length_x, b=comp.length_y, nx=comp.trials_x, ny=comp.trials_y,
                  discretization=comp.discretization, id=comp.id)
    if isinstance(comp, MembraneComponent):
        kinds = {name: getattr(comp.edges, name) for name in EDGE_NAMES}
        edges = {name: PlateEdgeCondition(k if isinstance(k, str) else k.condition)
                 for name, k in kinds.items()}
        return Plate(edges=edges, stiffness=comp.tension, mass_per_area=comp.mass_per_area,
                     kind="membrane", **common)
    edges = {}
    for name in EDGE_NAMES:
        edge = getattr(comp.edges, name)
        if isinstance(edge, str):
            edges[name] = PlateEdgeCondition(edge)
        elif edge.beam is not None:
            edges[name] = PlateEdgeCondition("beam", edge.beam.bending_stiffness,
                                             edge.beam.linear_density,
                                             edge.beam.torsional_stiffness)
        else:
            edges[name] = PlateEdgeCondition(edge.condition)
    nu = comp.poisson_ratio
    return Plate(edges=edges, stiffness=flexural_rigidity(comp.youngs_modulus, comp.thickness, nu),
                 mass_per_area=comp.density * comp.thickness, poisson=nu, **common)


def _plate_parts(comp, plate: Plate, own: tuple, laws: dict) -> list:
    """The contributions of one plate or membrane on its coefficients ``own``: its mass and
    stiffness (with the edge beams), its damping, point masses and grounded springs ``m N N^T``,
    ``k N N^T`` (``N`` the row of ``w`` at the point, :func:`point_vector`) and one load per
    entry of ``loads`` (``F N`` or ``p int N dA``, times the load's signal)."""
    M, G, K = [plate.mass], [], [plate.stiffness_matrix]
    if comp.damping:
        G.append(comp.damping * plate.area_mass())
    for item in comp.attachments:
        n = point_vector(plate, item.x, item.y)
        if isinstance(item, PlatePointMass):
            M.append(item.mass * np.outer(n, n))
        else:
            K.append(item.stiffness * np.outer(n, n))
            if item.damping:
                G.append(item.damping * np.outer(n, n))
    parts = [contrib.Contribution(plate.id, own, M=(sum(M),), G=(sum(G),) if G else (),
                                  K=(sum(K),))]
    for k, load in enumerate(comp.loads):
        if isinstance(load, PlatePointLoad):
            vec, value = point_vector(plate, load.x, load.y), load.force
        elif isinstance(load, PlatePatchLoad):
            vec, value = patch_vector(plate, load.x, load.y), load.pressure
        else:
            vec = patch_vector(plate, (0.0, plate.a), (0.0, plate.b))
            value = load.pressure
        parts.append(_plate_load(f"{plate.id}.loads[{k}]", own, vec, signal(value, laws)))
    return parts


ADJACENT = {"x0": ("y0", "yb"), "xa": ("y0", "yb"), "y0": ("x0", "xa"), "yb": ("x0", "xa")}


def _check_corners(comp, plate: Plate) -> None:
    """A moving edge translates as a whole, so an adjacent edge that is held must move the
    same way (they share the corner); a free adjacent edge follows."""
    def motion(name):
        return getattr(getattr(comp.edges, name), "motion", None)

    for name in EDGE_NAMES:
        if motion(name) is None:
            continue
        for other in ADJACENT[name]:
            if plate.edges[other].kind in ("free", "beam") or motion(other) == motion(name):
                continue
            raise BuildError(
                f"edge {name} moves (its support motion) but the adjacent edge {other} is "
                f"{plate.edges[other].kind.replace('_', ' ')} and "
                f"{'held still' if motion(other) is None else 'moves otherwise'}: they share a "
                f"corner; give {other} the same motion, or make it free",
                key=("components", comp.id, "edges", name, "motion"))


def _plate_load(name: str, own: tuple, vec: np.ndarray, law) -> contrib.Contribution:
    """A load ``vec law(t)`` on a plate's coefficients (as :func:`contrib.force`)."""

    def coefficients(t, frozen=False):
        return [law.rows(t)[0]]

    return contrib.Contribution(name, own, F=(vec,), coefficients=coefficients)


def _with_plates(case, dofs, rows, laws):
    """Plates and membranes (constant matrices, no points shared with other components): their
    coefficients ``c_ij`` appended to the coordinates after every other component's, their
    boundary conditions appended to the matching conditions (so the elimination makes every
    one hold), and their contributions. Returns ``(dofs, rows, parts, plates, motions)``,
    ``plates`` the ``(Plate, slice)`` pairs, ``motions`` the laws of the edges' support
    motions: the prescribed motions after the excitations', a moving edge's rows carrying
    ``(column, b)`` (:meth:`~sdsm.components.plate.Plate.condition_system`) as their source."""
    comps = [(i, c) for i, c in enumerate(case.components)
             if isinstance(c, (PlateComponent, MembraneComponent))]
    if not comps:
        return dofs, rows, [], (), ()
    labels, slices, parts, plates = list(dofs.labels), dict(dofs.slices), [], []
    motions, specs = [], {}
    for i, comp in comps:
        plate = make_plate(comp)
        start = len(labels)
        labels += plate.labels
        slices[plate.id] = slice(start, len(labels))
        own = tuple(range(start, len(labels)))
        A, rhs = plate.condition_system()
        # edge -> column of its support motion among the prescribed motions; edges given the
        # same motion share one (their rows meet at the corners and must agree there)
        moving = {}
        for name in EDGE_NAMES:
            edge = getattr(comp.edges, name, None)
            if getattr(edge, "motion", None) is not None:
                if edge.motion not in specs:
                    specs[edge.motion] = len(motions)
                    motions.append(signal(edge.motion, laws))
                moving[name] = specs[edge.motion]
        _check_corners(comp, plate)
        for r, row in enumerate(A):
            source = next(((col, rhs[e][r]) for e, col in moving.items() if rhs[e][r] != 0.0),
                          None)
            rows.append(({start + j: v for j, v in enumerate(row) if v != 0.0}, source,
                         ("components", comp.id, "edges")))
        parts += _plate_parts(comp, plate, own, laws)
        plates.append((plate, slices[plate.id]))
    return (replace(dofs, labels=tuple(labels), slices=slices), rows, parts, tuple(plates),
            tuple(motions))


def _breakpoints(laws: dict, t_span) -> tuple[float, ...]:
    """Times inside the run where a law's jerk (or a higher derivative) jumps: the integrator
    restarts there instead of stepping across (merged when closer than 1e-9 of the span)."""
    t0, t1 = t_span
    tol = 1e-9 * (t1 - t0)
    out: list[float] = []
    for b in sorted({b for law in laws.values() for b in law.breakpoints}):
        if t0 + tol < b < t1 - tol and (not out or b - out[-1] > tol):
            out.append(float(b))
    return tuple(out)


def _law(name: str, spec, base_dir) -> Law:
    """:func:`make_law`, a table's error keyed by the law's ``file`` (so it is located)."""
    try:
        return make_law(spec, base_dir)
    except CaseError as exc:
        if exc.key is not None:
            raise
        raise CaseError(str(exc), key=("laws", name, "file")) from None


def _check_domains(laws: dict, t_span) -> None:
    for name, law in laws.items():
        lo, hi = law.domain
        if lo > t_span[0] or hi < t_span[1]:
            raise BuildError(f"defined on [{lo:g}, {hi:g}] s but the run spans "
                             f"[{t_span[0]:g}, {t_span[1]:g}] s", key=("laws", name))


def check_results_targets(case, dofs) -> None:
    """``results.ride`` needs the car's speed: its axial coordinate or ``speed_from``."""
    ride = case.results.ride
    if ride is None or ride.speed_from is not None:
        return
    if (ride.car, "axial") not in dofs.index:
        raise BuildError(f"car '{ride.car}' has no axial coordinate, so its speed "
                         "is unknown: give results.ride.speed_from (the hoist rope whose length "
                         "rate is the car speed)", key=("results", "ride"))


@dataclass(frozen=True)
class Checked:
    """What :func:`check_build` leaves: the distributed components with their slices (enough
    for :func:`sdsm.solve.timeline.check_configuration`), the time span, the solver and the
    plausibility warnings (:func:`sdsm.assembly.plausibility.plausibility`)."""

    components: tuple
    t_span: tuple[float, float]
    meta: RunInfo
    warnings: tuple = ()


def _document(case, base_dir):
    """``(document or None, case, base_dir)`` of a :class:`~sdsm.case.CaseDocument` or a case."""
    if hasattr(case, "case"):
        return case, case.case, case.base_dir
    return None, case, base_dir


def _prepare(case, base_dir):
    """Every step of :func:`build` before the elimination (the checks included)."""
    base_dir = Path.cwd() if base_dir is None else Path(base_dir)
    t_span = (case.solver.start_time, case.solver.end_time)
    laws = {name: _law(name, spec, base_dir) for name, spec in case.laws.items()}
    _check_domains(laws, t_span)
    masses = {c.id: c.mass for c in case.components if isinstance(c, (PointMass, RigidBody))}
    distributed = {c.id: make_distributed(c, laws, case.gravity, masses)
                   for c in case.components if isinstance(c, (StringComponent, RodComponent, BeamComponent))}
    for c in case.components:  # the layer rates follow the run's range of kappa l
        if isinstance(c, BeamComponent) and c.boundary_layer is not None:
            distributed[c.id] = with_boundary_layer(distributed[c.id], t_span,
                                                    c.boundary_layer.rates)
    distributed = with_physical_slopes(case, distributed)
    rotating = {c.id: make_timoshenko(c, laws) for c in case.components
                if isinstance(c, TimoshenkoBeamComponent)}
    check_rotating_beams(rotating, t_span)
    dirs = point_directions(case, distributed)
    dofs = number(case, distributed, dirs, rotating)
    check_forces_targets(case, dofs)
    check_results_targets(case, dofs)
    rows, prescribed_idx = conditions(case, dofs, dirs)
    dofs, rows, plate_parts, plates, motions = _with_plates(case, dofs, list(rows), laws)
    check_sheaves(case, distributed, t_span)
    check_guides(case, distributed, t_span)
    nominal = nominal_motions(case, distributed, dofs, t_span)
    parts = _contributions(case, distributed, dofs, laws, nominal, rotating) + plate_parts

    n_q = len(dofs.labels)
    A = np.zeros((len(rows), n_q))
    B = np.zeros((len(rows), len(prescribed_idx) + len(motions)))
    for r, (coeffs, k, _) in enumerate(rows):
        for j, value in coeffs.items():
            A[r, j] += value
        if isinstance(k, tuple):  # a plate edge's support motion: (column among them, b)
            B[r, len(prescribed_idx) + k[0]] = k[1]
        elif k is not None:
            B[r, k] = 1.0
    prescribed = tuple(_prescribed_law(case.excitations[i], laws, base_dir, t_span,
                                       ("excitations", i)) for i in prescribed_idx) + motions
    return (case, t_span, laws, distributed, dofs, rows, prescribed_idx, prescribed, nominal,
            parts, A, B, rotating, plates)


def check_build(case, base_dir: Path | None = None) -> Checked:
    """The errors :func:`build` would raise, without assembling (numpy only, no scipy: what
    ``sdsm validate`` needs); the matching conditions are checked by
    :func:`sdsm.assembly.constraints.check_conditions`. A case of planar bodies is built
    whole (:func:`sdsm.assembly.planar.build_planar`, numpy only: its joints checked at the
    start), leaving no distributed components."""
    doc, case, base_dir = _document(case, base_dir)
    if is_planar(case):
        with located(doc):
            system = build_planar(case)
        return Checked((), system.t_span, RunInfo(solver=case.solver), ())
    with located(doc):
        case, t_span, _, distributed, dofs, rows, _, _, _, _, A, B, _, _ = _prepare(case,
                                                                                    base_dir)
        free = check_conditions(A, B, [name for _, _, name in rows])
        control(case, dofs, free)  # an actuator must act on a free motion
    return Checked(tuple((distributed[c], dofs.slices[c]) for c in distributed), t_span,
                   RunInfo(solver=case.solver), plausibility(case, distributed, t_span))


def build(case, base_dir: Path | None = None) -> Model:
    """Assemble the reduced model of a validated :class:`~sdsm.case.schema.Case`.

    ``case`` may also be a :class:`~sdsm.case.CaseDocument` (its ``base_dir`` is then used for
    tabulated laws). Raises :class:`~sdsm.errors.BuildError` naming the key path of the case
    element (and, for a document read from a file, the file and line: see
    :mod:`sdsm.case.locate`). The model's ``warnings`` are the case's plausibility warnings
    (:func:`sdsm.assembly.plausibility.plausibility`: implausible magnitudes, a stiff model
    under an explicit method).

    A case of planar bodies and revolute joints (:func:`sdsm.case.kinds.is_planar`) gives
    instead its :class:`~sdsm.assembly.nonlinear.NonlinearSystem`
    (:func:`sdsm.assembly.planar.build_planar`), integrated on the DAE path.
    """
    doc, case, base_dir = _document(case, base_dir)
    with located(doc):
        if is_planar(case):
            return build_planar(case)
        return _build(case, base_dir)


def _build(case, base_dir) -> Model:
    (case, t_span, laws, distributed, dofs, rows, prescribed_idx, prescribed, nominal, parts,
     A, B, rotating, plates) = _prepare(case, base_dir)
    n_q = len(dofs.labels)
    # one BLAS thread for a plate's dense factorisations (a few hundred wide, where threads
    # only contend: the QR of the conditions took 20x longer with two on a loaded machine)
    with one_blas_thread() if plates else contextlib.nullcontext():
        reduction = eliminate(A, B, [name for _, _, name in rows])
        stacks = _stacks(parts, reduction)
    components = tuple((distributed[c], dofs.slices[c]) for c in distributed)
    bodies = tuple(
        (c.id, {d: dofs.index[(c.id, d)] for d in DIRECTIONS + ("rotation",)
                if (c.id, d) in dofs.index},
         nominal.get(c.id))
        for c in case.components if isinstance(c, (PointMass, RigidBody, Sheave))
    )
    return Model(
        name=case.name, labels=dofs.labels, reduction=reduction, **stacks,
        coefficient_fns=tuple(p.coefficients for p in parts if p.coefficients is not None),
        coefficient_sizes=tuple(p.sizes for p in parts if p.coefficients is not None),
        rotating=tuple((beam, dofs.slices[cid]) for cid, beam in rotating.items()),
        prescribed=prescribed, components=components, bodies=bodies, t_span=t_span,
        plates=plates,
        warnings=plausibility(case, distributed, t_span),
        meta=RunInfo(solver=case.solver, output=case.output, initial=case.initial,
                     modes=case.modes, n_full=n_q, breakpoints=_breakpoints(laws, t_span),
                     control=control(case, dofs, reduction.T),
                     pinned_beam_ends=pinned_beam_ends(case),
                     drives=drives(case, parts, reduction, prescribed_idx),
                     contacts=contacts(guiding_ropes(case, distributed), parts, reduction,
                                       dofs),
                     end_moments=end_moments(distributed, parts, reduction,
                                             layered_beams(case)),
                     torque_drives=torque_drives(case, signal, laws)),
    )


def layered_beams(case) -> set[str]:
    """Ids of the beams whose end moments are recovered from the reactions: those with
    ``boundary_layer`` or ``termination``."""
    return {c.id for c in case.components if isinstance(c, BeamComponent)
            and (c.boundary_layer is not None or c.termination is not None)}


def _contributions(case, distributed, dofs, laws, nominal, rotating):
    parts = []
    for comp in case.components:
        where = ("components", comp.id)
        if comp.id in rotating:
            sl, beam = dofs.slices[comp.id], rotating[comp.id]
            M, G, K, F = beam.blocks()
            parts.append(contrib.Contribution(comp.id, tuple(range(sl.start, sl.stop)), M=M, G=G,
                                              K=K, F=F, coefficients=beam.coefficients))
        elif comp.id in distributed:
            sl = dofs.slices[comp.id]
            parts.append(contrib.distributed(distributed[comp.id], tuple(range(sl.start, sl.stop))))
        elif isinstance(comp, PointMass):
            own = tuple(range(dofs.slices[comp.id].start, dofs.slices[comp.id].stop))
            if not own:
                raise BuildError(f"nothing is attached to point mass '{comp.id}'", key=where)
            parts.append(contrib.point_mass(comp.id, own, comp.mass))
            if (comp.id, "axial") in dofs.index:
                parts.append(contrib.weight(comp.id, dofs.index[(comp.id, "axial")], comp.mass,
                                            case.gravity, nominal.get(comp.id)))
        elif isinstance(comp, RigidBody):
            sl = dofs.slices[comp.id]
            own = tuple(range(sl.start, sl.stop))
            if not own:
                raise BuildError(f"nothing is attached to rigid body '{comp.id}'", key=where)
            kinds = tuple(dofs.labels[i].rsplit(".", 1)[1] for i in own)
            parts.append(contrib.rigid_body(comp.id, own, kinds, comp.mass, comp.inertia))
            if (comp.id, "axial") in dofs.index:
                parts.append(contrib.weight(comp.id, dofs.index[(comp.id, "axial")], comp.mass,
                                            case.gravity, nominal.get(comp.id)))
            if (comp.id, "rotation") in dofs.index:
                levers, ends = _hung_ropes(case, distributed, comp, nominal)
                if levers:
                    parts.append(contrib.pendulum(f"{comp.id}.rotation", dofs.index[
                        (comp.id, "rotation")], levers, ends))
        elif isinstance(comp, Sheave):
            sl = dofs.slices[comp.id]
            own = tuple(range(sl.start, sl.stop))
            kinds = tuple(dofs.labels[i].rsplit(".", 1)[1] for i in own)
            parts.append(contrib.rigid_body(comp.id, own, kinds, comp.mass, comp.inertia))
            inertia = nominal_inertia(case, comp, dofs.index[(comp.id, "rotation")], distributed)
            if inertia is not None:
                parts.append(inertia)
            if (comp.id, "axial") in dofs.index and comp.mass > 0.0:
                parts.append(contrib.weight(comp.id, dofs.index[(comp.id, "axial")], comp.mass,
                                            case.gravity, nominal.get(comp.id)))
        elif isinstance(comp, (Spring, Damper)):
            a, b = (None if p == "ground" else dofs.map(p, comp.direction, where + ("ends",))
                    for p in comp.ends)
            e = difference(a or {}, b)
            if isinstance(comp, Spring):
                parts.append(contrib.spring_on(comp.id, comp.stiffness, e))
            else:
                parts.append(contrib.damper_on(comp.id, comp.damping, e))
    for i, exc in enumerate(case.excitations):
        if isinstance(exc, ForceExcitation):
            parts.append(contrib.force(f"excitations[{i}]", dofs.index[(exc.point, exc.direction)],
                                       signal(exc.force, laws)))
        elif isinstance(exc, TorqueExcitation):
            parts.append(contrib.force(f"excitations[{i}]", dofs.index[(exc.sheave, "rotation")],
                                       signal(exc.torque, laws)))
    return parts


def _prescribed_law(exc, laws, base_dir, t_span, where):
    """The law of a prescribed motion: a signal, or a rail profile seen at the shoe."""
    if isinstance(exc, RailExcitation):
        return rail_law(exc, signal(exc.position, laws), base_dir, t_span, where)
    return signal(exc.angle if isinstance(exc, RotationExcitation) else exc.displacement, laws)


def sheave_ropes(case, sheave_id: str) -> list[tuple[str, str]]:
    """``[(rope id, its end at the sheave)]`` of the distributed components joined to the
    tangent points of the sheave ``sheave_id`` (both sides, in the order of the joins)."""
    return [(rope, end) for _, rope, end in tangent_rope_ends(case, sheave_id)]


def check_sheaves(case, distributed: dict, t_span) -> None:
    """Every sheave has something attached to its tangent points, and the ropes over it keep
    their total length during the run (sampled at 401 times): no slip, no rope created."""
    used = {p for itf in case.interfaces for p in
            (itf.points if isinstance(itf, Join) else (itf.point,))}
    used |= {p for c in case.components if isinstance(c, (Spring, Damper)) for p in c.ends}
    times = np.linspace(t_span[0], t_span[1], 401)
    for comp in case.components:
        if not isinstance(comp, Sheave):
            continue
        where = ("components", comp.id)
        if not used & {f"{comp.id}.left", f"{comp.id}.right"}:
            raise BuildError(f"nothing is attached to sheave '{comp.id}' (join rope "
                             f"ends to '{comp.id}.left' / '{comp.id}.right')", key=where)
        ropes = sheave_ropes(case, comp.id)
        if len(ropes) < 2:
            continue
        lengths = [distributed[r].length.evaluate(times)[0] for r, _ in ropes]
        total = np.sum(lengths, axis=0)
        change = float(total.max() - total.min())
        scale = max(float(np.abs(l).max()) for l in lengths)
        if change > 1e-9 * scale:
            names = " + ".join(f"'{r}'" for r, _ in ropes)
            i, j = int(np.argmin(total)), int(np.argmax(total))
            raise BuildError(
                f"inconsistent total rope length around a sheave '{comp.id}': "
                f"{names} = {total[0]:.6g} m at t = {times[0]:g} s but ranges over "
                f"[{total[i]:.6g}, {total[j]:.6g}] m during the run (it must stay constant: "
                "the ropes pass over the sheave without slip)", key=where)


def _hung_ropes(case, distributed, body, nominal) -> tuple[tuple, tuple]:
    """The axial pulls on the points of the rigid body ``body`` that stiffen (or soften) its
    rotation: ``(levers, ends)`` for :func:`contrib.pendulum`.

    - Tensioned lateral components (strings, beams) joined directly to a body point: a rope
      whose ``x`` runs down (``orientation: down``) pulls its ``end`` (``x = l``) up and its
      ``start`` down; the downward force on the body is ``F = -s P(l)`` at an end and
      ``+s P(0)`` at a start (``s = 1`` down, ``-1`` up), and the lever is ``F / P`` times the
      point's axial offset.
    - Except the far end (``x = l``) of a span of stationary material (``material_speed:
      zero``, a guide rope): the conveyance slides along that rope, whose material passes the
      guide point and is held at the rope's anchors, so the rope exerts only its lateral force
      there and no axial pull; its tension continues into the next span (or the rope beyond),
      not into the body. Counting it would give a guide rope joined rigidly through its upper
      span's end alone (the two spans joined to each other) the pendulum stiffness
      ``-e_ax P``, which joining both span ends to the body cancels (the two spans' pulls are
      equal and opposite); left out, the two ways of writing the same joint give the same
      model (:mod:`sdsm.reference.guided`).
    - A body whose only axial attachment is one rod end: the rod carries the quasi-static
      ``m (g - a_nominal)`` upward at that point (a column below makes it an inverted
      pendulum). With several axial attachments the split of the weight is not known and this
      term is left out.
    """
    offsets = {p: e_ax for p, (b, _, e_ax) in body_points(case).items() if b == body.id}
    orientation = {c.id: getattr(c, "orientation", None) for c in case.components}
    stationary = {c.id for c in case.components if getattr(c, "material_speed", None) == "zero"}
    levers, ends, axial = [], [], []
    for itf in case.interfaces:
        if not isinstance(itf, Join):
            continue
        for p, q in (itf.points, itf.points[::-1]):
            if p not in offsets:
                continue
            name, _, end = q.partition(".")
            comp = distributed.get(name)
            if comp is not None and comp.kind == "rod" or comp is None and (
                    itf.directions is None or "axial" in itf.directions):
                axial.append((p, comp))
            if (itf.directions and "lateral" not in itf.directions) or comp is None \
                    or comp.kind == "rod" or getattr(comp, "tension", None) is None \
                    or orientation[name] not in ("down", "up"):
                continue
            if end == "end" and name in stationary:
                continue
            s = 1.0 if orientation[name] == "down" else -1.0
            side = -s if end == "end" else s
            if offsets[p] != 0.0:
                levers.append(side * offsets[p])
                ends.append((comp, 1.0 if end == "end" else 0.0))
    springs = [c for c in case.components if isinstance(c, (Spring, Damper))
               and c.direction == "axial" and any(e in offsets for e in c.ends)]
    held = [i for i in case.interfaces if isinstance(i, Fixed) and i.point in offsets
            and "axial" in i.directions]
    if len(axial) == 1 and axial[0][1] is not None and not springs and not held:
        p = axial[0][0]
        if offsets[p] != 0.0:
            levers.append(-offsets[p])
            ends.append(contrib.support_pull(body.mass, case.gravity, nominal.get(body.id)))
    return tuple(levers), tuple(ends)


def _stacks(parts, reduction) -> dict:
    """Reduce every block once: ``T_c^T X T_c`` and ``T_c^T X R_c`` on the component's rows."""
    T, R = reduction.T, reduction.R
    nz, nl = T.shape[1], R.shape[1]
    out = {}
    for kind in ("M", "G", "K"):
        X0, XR0, X, XR = np.zeros((nz, nz)), np.zeros((nz, nl)), [], []
        for p in parts:
            Tc, Rc = T[list(p.dofs)], R[list(p.dofs)]
            for block in getattr(p, kind):
                red, red_r = Tc.T @ block @ Tc, Tc.T @ block @ Rc
                if p.coefficients is None:
                    X0 += red
                    XR0 += red_r
                else:
                    X.append(red)
                    XR.append(red_r)
        out[kind] = Stack(X0, _array(X, (nz, nz)), XR0, _array(XR, (nz, nl)))
    F0, F = np.zeros(nz), []
    for p in parts:
        Tc = T[list(p.dofs)]
        for vec in p.F:
            if p.coefficients is None:
                F0 += Tc.T @ vec
            else:
                F.append(Tc.T @ vec)
    out["F0"], out["F"] = F0, _array(F, (nz,))
    return out


def _array(items: list, shape: tuple) -> np.ndarray:
    return np.array(items) if items else np.zeros((0,) + shape)
