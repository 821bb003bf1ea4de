"""The case file format: one YAML document describes one system.

All quantities are SI (m, s, kg, N, rad). A case holds named motion laws, components (a union
discriminated by ``type``), interfaces that join component points, excitations, initial
conditions, solver and output settings. Models are frozen and forbid unknown keys; references
between parts are ids, checked by :meth:`Case._check_references`.

Points
------
A *point* names where something attaches: ``car`` for a lumped component (point mass, support)
and ``hoist.start`` / ``hoist.end`` for the two ends of a distributed component (``start`` is the
space-fixed end at ``x = 0``, ``end`` the far end at ``x = l(t)``). A rigid body ``car`` has
its centre of mass ``car`` and named attachment points ``car.top`` (see :class:`RigidBody`).
"""
from __future__ import annotations

import math

from typing import Annotated, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, model_validator
from pydantic_core import PydanticCustomError

from sdsm.case.kinds import split_point
from sdsm.case.results import Results, results_errors
from sdsm.laws.specs import Count, LawSpec, NotBool

SCHEMA_VERSION = 1
MAX_TRIALS = 400
MAX_BYTES = 2 * 1024**3
"""Default of ``output.max_bytes`` [bytes]: a run that fits a laptop."""
MAX_STEPS = 1_000_000
"""Default of ``solver.max_steps`` [-]."""

Id = Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_\-]*$", max_length=64)]
PointRef = Annotated[
    str,
    Field(
        pattern=r"^[A-Za-z_][A-Za-z0-9_\-]*(\.(start|end)|\.[A-Za-z_][A-Za-z0-9_\-]*)?$",
        description="A point: a lumped component id (`car`; for a rigid body its centre of "
        "mass), a distributed component end (`hoist.start` at x = 0, `hoist.end` at x = l), or "
        "a named attachment point of a rigid body (`car.top`).",
    ),
]
Direction = Literal["lateral", "axial"]
# Every number of a case is finite and never a boolean (YAML's `yes`/`on` are booleans).
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False), NotBool]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False), NotBool]
Finite = Annotated[float, Field(allow_inf_nan=False), NotBool]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, defer_build=True)


# --------------------------------------------------------------------------- signals
class LawTerm(_Model):
    """One term `scale * law(t)` of an affine combination."""

    law: Id = Field(description="Name of a law in `laws`.")
    scale: Finite = Field(1.0, description="Factor on the law [-].")


class Affine(_Model):
    """An affine combination `offset + sum(scale * law(t))` of named laws.

    A hoist rope length is `{offset: 5, terms: [{law: travel}]}`; a compensating rope below the
    car `{offset: 205, terms: [{law: travel, scale: -1}]}`.
    """

    offset: Finite = Field(0.0, description="Constant part [m] (or [N] for a force).")
    terms: tuple[LawTerm, ...] = Field((), description="Terms `scale * law(t)`.")


Signal = Annotated[
    Union[Finite, Id, Affine],
    Field(description="A constant, a law name, or an affine combination of laws."),
]


# --------------------------------------------------------------------------- tension
class ConstantTension(_Model):
    """A given tension, the same along the component and in time (a belt span, test problems)."""

    type: Literal["constant"] = Field(description="Tension model.")
    value: Positive = Field(description="Tension [N].")


class GravityTension(_Model):
    """Quasi-static tension of a rope carrying a mass at its far end (`x = l`).

    `P(x, t) = (m + rho (l - x)) (g_x - a) + F`, with `g_x` gravity along the rope's `x`
    (from `orientation`) and `a` the acceleration of the rope material (`dv/dt`).
    """

    type: Literal["gravity"] = Field(description="Tension model.")
    end_mass: Union[NonNegative, Id] = Field(
        0.0, description="Mass hanging at x = l [kg], or the id of the point mass (or rigid "
        "body) there."
    )
    end_force: Finite = Field(
        0.0, description="Extra pull at x = l [N] (a compensating rope, a tension weight)."
    )


class StartTension(_Model):
    """Quasi-static tension known at the space-fixed end (`x = 0`), e.g. a compensating rope
    measured up from the pit sheave: `P(x, t) = F0 - rho x (g_x - a)`."""

    type: Literal["gravity_from_start"] = Field(description="Tension model.")
    start_force: Positive = Field(description="Tension at x = 0 [N].")


Tension = Annotated[
    Union[ConstantTension, GravityTension, StartTension], Field(discriminator="type")
]


# --------------------------------------------------------------------------- rope sets
STEEL_ROPE_DENSITY = 0.36e4
"""Linear density of a steel wire rope per square of its nominal diameter [kg/m^3] (0.36 kg/m
per cm^2 of d^2), for the plausibility of a rope set's diameter.

Tables of approximate nominal length mass give ``rho / d^2`` of 0.34 to 0.36 kg/(m cm^2) for
six- and eight-strand ropes with a fibre core, the usual lift ropes (e.g. API Spec 9A / ISO 2408
Table C.1, class 6x7 fibre core: 34.5 kg/100 m at 10 mm, 88.3 kg/100 m at 16 mm; ISO 4344 and
the lift-rope catalogues, e.g. PFEIFER DRAKO "Steel Wire Ropes in Elevators", list 8x19 Seale
fibre-core lift ropes close to these), and about 0.40 with a steel core. A rope set whose
per-rope density differs from ``STEEL_ROPE_DENSITY d^2`` by more than :data:`ROPE_DENSITY_FACTOR`
is refused: the diameter or the density is then in the wrong unit (mm for m, g for kg) or
belongs to another rope (a total given as a per-rope value)."""
ROPE_DENSITY_FACTOR = 3.0
"""Largest ratio [-] between a rope set's per-rope density and ``STEEL_ROPE_DENSITY d^2``."""


class RopeSet(_Model):
    """A set of ``count`` identical ropes acting as one component (1:1 roping: all ropes
    between the same two points, equally tensioned).

    The model uses the set's totals: linear density, axial stiffness and bending stiffness
    ``count`` times the per-rope values (the ropes stretch together and bend independently, each
    about its own axis, so their ``EI`` add), and a minimum breaking load ``count`` times the
    per-rope one. Each rope carries ``1 / count`` of the component's tension, so its safety
    factor ``MBL_rope / (P_max / count)`` equals the set's ``MBL_set / P_max``; the result and
    the run summary report the per-rope tension and this factor. Give either the rope set or
    the component's own totals (`linear_density`, `axial_stiffness`, `bending_stiffness`), and
    the breaking load here or in `results.safety`, not both."""

    count: Count = Field(ge=1, le=100, description="Number of ropes in the set [-].")
    diameter: Positive = Field(
        description="Nominal diameter d of one rope [m] (checked against the per-rope density: "
        "a steel wire rope weighs about 0.36 kg/m per cm^2 of d^2, a factor 3 either way is "
        "accepted).")
    linear_density_per_rope: Positive = Field(description="Mass per unit length of one rope "
                                              "[kg/m].")
    axial_stiffness_per_rope: Positive | None = Field(
        None, description="Axial stiffness EA of one rope [N] (rods: required).")
    bending_stiffness_per_rope: Positive | None = Field(
        None, description="Bending stiffness EI of one rope [N m^2] (beams: required).")
    minimum_breaking_load_per_rope: Positive | None = Field(
        None, description="Minimum breaking load of one rope [N]; given, the safety factor per "
        "rope is reported (`results.safety` may add the required factor).")


def rope_set_totals(comp) -> dict[str, float]:
    """The totals of ``comp``'s rope set (``{}`` without one): ``linear_density``,
    ``axial_stiffness``, ``bending_stiffness``, ``minimum_breaking_load``, each ``count``
    times the per-rope value given."""
    rs = getattr(comp, "rope_set", None)
    if rs is None:
        return {}
    per = {"linear_density": rs.linear_density_per_rope,
           "axial_stiffness": rs.axial_stiffness_per_rope,
           "bending_stiffness": rs.bending_stiffness_per_rope,
           "minimum_breaking_load": rs.minimum_breaking_load_per_rope}
    return {k: rs.count * v for k, v in per.items() if v is not None}


class BoundaryLayer(_Model):
    """Boundary-layer terms for a tensioned beam (`sdsm.basis.boundary_layer`): the
    exponentials `exp(-K xi)` at the start and `exp(-K (1 - xi))` at the end, with
    `K = l sqrt(P_end / EI)` the end's layer rate (`kappa l`), added to the beam basis so the
    end bending moment (and the termination bending stress) is right with a few coordinates
    when `K` is large (hoist ropes: 1e2 to 1e4). The rates are fixed for the run: each end's
    `rates` spread over the range of `K(t)` the run covers. The end moments are also written
    as the reactions at the end-slope coordinates (`end_moment_start`, `end_moment_end`),
    within 1e-3 with 5 rates over a 37-fold range of `K` (a hoist's travel). The layer terms
    are stiff: integrate with `generalized_alpha` and `spectral_radius: 0`, so that the
    unresolved layer modes leave no ringing in the reactions."""

    rates: Count = Field(1, ge=1, le=6, description="Exponential terms per end [-]: 1 for a "
                         "constant length and tension, 3 or 4 when `K = l sqrt(P / EI)` "
                         "changes by up to a factor 2 during the run, 5 or 6 for a hoist's "
                         "travel (each term adds a coordinate at each end).")


class Termination(_Model):
    """Wire data for the bending stress at a beam rope's terminations
    (`sdsm.post.termination`): `sigma_b = E_w (delta / 2) M / EI` in an outer wire, the wires
    bending with the rope's curvature `M / EI` (Reuleaux's `E_w delta / D` at curvature
    `2 / D`); written per end with its rainflow table."""

    wire_diameter: Positive = Field(description="Diameter delta of the rope's outer wires [m] "
                                    "(e.g. 0.6e-3 to 1.0e-3 for 10-16 mm elevator ropes).")
    wire_modulus: Positive = Field(1.96e11, description="Young's modulus E_w of the wire steel "
                                   "[Pa] (default 196 GPa, Feyrer).")


# --------------------------------------------------------------------------- components
class _Distributed(_Model):
    id: Id = Field(description="Unique component id.")
    description: str = Field("", description="Free text.")
    length: Union[Positive, Affine] = Field(
        description="Length l(t) [m]: a constant or an affine combination of laws."
    )
    material_speed: Union[Literal["length_rate", "zero"], Affine] = Field(
        "length_rate",
        description="Speed v(t) [m/s] of the material through x = 0: `length_rate` (far end "
        "attached to the material, v = dl/dt), `zero` (stationary material, a guide rope), or "
        "the rate of an affine combination of position laws (a belt).",
    )
    linear_density: Positive | None = Field(
        None, description="Mass per unit length rho [kg/m]; required unless `rope_set` gives "
        "it.")
    rope_set: RopeSet | None = Field(
        None, description="The component as a set of identical ropes (per-rope values; the "
        "model uses the totals): give it instead of the totals.")
    damping: NonNegative = Field(
        0.0, description="Distributed viscous damping c [N s/m^2] on the material velocity."
    )
    trials: Count = Field(
        10, ge=1, le=MAX_TRIALS, description="Number of internal trial functions [-]."
    )
    curvature_terms: bool = Field(
        True,
        description="Add boundary-induced terms for the end curvatures (d2w/dxi2 at each end) "
        "to the end-displacement terms, so the series and its slope (end forces) converge "
        "fast; false keeps only the linear end-displacement terms.",
    )
    boundary_layer: BoundaryLayer | None = Field(
        None, description="Beams only: add boundary-layer terms exp(-kappa x) at both ends, "
        "kappa = sqrt(P / EI) [1/m], for an end bending moment within 1e-3 at any kappa l; "
        "omitted: none.")
    orientation: Literal["down", "up", "horizontal"] = Field(
        "down", description="Direction of increasing x: sets gravity along x (g, -g, 0)."
    )
    discretization: Literal["sdsm", "assumed_modes"] = Field(
        "sdsm",
        description="`sdsm`: boundary-induced terms plus internal sines (end forces converge); "
        "`assumed_modes` (for comparison): trial functions of a reference configuration alone, "
        "`trials` of them, no boundary-induced terms; strings and rods: sin((2j - 1) pi xi / 2) "
        "(fixed start, free end), whose end slope, hence end force, is zero for any number of "
        "terms; beams: the clamped-free beam modes (cos b cosh b = -1), whose end bending "
        "moment and shear force are zero for any number of terms. The start is then fixed "
        "(clamped for a beam) and the end displacement (and slope) are sums over the terms.",
    )

    @model_validator(mode="after")
    def _rope_set_totals(self):
        """Fill the totals a rope set gives (``count`` times the per-rope values) into the
        fields left out, so every reader of the component sees the model's totals; a total
        given besides the set is kept as given (and refused by :func:`rope_set_errors`, which
        tells them apart by ``model_fields_set``)."""
        for key, value in rope_set_totals(self).items():
            if key in type(self).model_fields and getattr(self, key) is None:
                object.__setattr__(self, key, value)
        return self


class StringComponent(_Distributed):
    """A taut string (lateral motion; the tension carries the load)."""

    type: Literal["string"] = Field(description="Component type.")
    tension: Tension = Field(description="How the tension P(x, t) is obtained.")


class RodComponent(_Distributed):
    """An elastic rod (axial motion; static stretch included, axial force `EA u_x`)."""

    type: Literal["rod"] = Field(description="Component type.")
    axial_stiffness: Positive | None = Field(
        None, description="Axial stiffness EA [N]; required unless `rope_set` gives it.")


class BeamComponent(_Distributed):
    """A tensioned Euler-Bernoulli beam (lateral motion with bending stiffness `EI`): an
    elevator rope with small bending stiffness, or a stiff member. Same kinematics and tension
    models as the string; field equation `rho D2w/Dt2 - (P w_x)_x + (EI w_xx)_xx + c Dw/Dt = q`.

    End conditions are interfaces on its end points: pinned = `{type: fixed, point: b.end}`,
    clamped = `fixed` plus `{type: fixed_slope, point: b.end}`, free = nothing, attached to a
    point mass or support = `join` (lateral displacement; a join between two beam ends is a
    hinge: the slopes stay independent). Its generalized coordinates are the
    end displacements, the end slopes `dw/dxi = l w_x` [m] (the physical slope `w_x` [-] at an
    end with a `slope_join`), the end values of `d2w/dxi2` and
    `d4w/dxi4` (scaled, see `sdsm.basis.hermite`) and the internal trial functions
    `phi_j = sin(j pi xi) - j/(j+2) sin((j+2) pi xi)` (zero end values, slopes and even
    derivatives; `initial: coordinates` gives their amplitudes). Outputs:
    displacement, velocity, slope, bending moment `EI w_xx`, shear force `-EI w_xxx`, tension.
    """

    type: Literal["beam"] = Field(description="Component type.")
    bending_stiffness: Positive | None = Field(
        None, description="Bending stiffness EI [N m^2]; required unless `rope_set` gives it.")
    tension: Tension | None = Field(
        None, description="How the tension P(x, t) is obtained; omitted: no tension (P = 0)."
    )
    lateral_load: Finite = Field(
        0.0, description="Uniform lateral load q [N/m] along the beam, constant in time."
    )
    termination: Termination | None = Field(
        None, description="Wire data: write the wire bending stress [Pa] at both ends and its "
        "rainflow tables (needs bending_moment among the output fields).")
    curvature_terms: bool = Field(
        True,
        description="Add boundary-induced terms for the end values of d2w/dxi2 and d4w/dxi4 to "
        "the end-displacement and end-slope terms, so the bending moment and shear force "
        "converge uniformly and fast; false keeps only the displacement and slope terms (then "
        "every shape function has zero curvature at the ends).",
    )


class PointMass(_Model):
    """A point mass (car, counterweight). Has a coordinate in each direction something
    attaches to it. Its axial coordinate is measured downward from its nominal position."""

    type: Literal["point_mass"] = Field(description="Component type.")
    id: Id = Field(description="Unique component id.")
    description: str = Field("", description="Free text.")
    mass: Positive = Field(description="Mass [kg].")


class RigidBody(_Model):
    """A planar rigid body (car, counterweight, conveyance): two translations of its centre of
    mass and a rotation in the lateral-axial plane, with named attachment points.

    A point ``body.name`` sits at ``points[name] = [e_lat, e_ax]`` from the centre of mass
    (lateral; axial positive downward); the bare id ``body`` is the centre of mass. Rotations
    are small, so every matching condition stays linear: with the rotation ``theta`` positive
    when it turns the lateral axis towards the axial (downward) axis, a point moves
    ``u_lat - theta e_ax`` laterally and ``u_ax + theta e_lat`` axially. The body has a
    coordinate in each direction something acts on one of its points in, and a rotation when
    one of those attachments has a lever arm (a lateral one with ``e_ax != 0`` or an axial one
    with ``e_lat != 0``). Its axial coordinate is measured downward from its nominal position,
    as for a point mass."""

    type: Literal["rigid_body"] = Field(description="Component type.")
    id: Id = Field(description="Unique component id.")
    description: str = Field("", description="Free text.")
    mass: Positive = Field(description="Mass [kg].")
    inertia: Positive = Field(
        description="Moment of inertia about the centre of mass for rotation in the "
        "lateral-axial plane [kg m^2]."
    )
    points: dict[Id, tuple[Finite, Finite]] = Field(
        {}, description="Named attachment points: [lateral offset, axial offset] [m] from the "
        "centre of mass (axial positive downward), e.g. `{top: [0, -1.5], bottom: [0, 1.5]}`."
    )


class Support(_Model):
    """A point fixed in space, or moving as an excitation of type `motion` prescribes."""

    type: Literal["support"] = Field(description="Component type.")
    id: Id = Field(description="Unique component id.")
    description: str = Field("", description="Free text.")


class Spring(_Model):
    """A linear spring between two points (or a point and the ground) in one direction."""

    type: Literal["spring"] = Field(description="Component type.")
    id: Id = Field(description="Unique component id.")
    stiffness: Positive = Field(description="Stiffness [N/m].")
    direction: Direction = Field(description="Direction it acts in.")
    ends: tuple[PointRef, Union[PointRef, Literal["ground"]]] = Field(
        description="The two points it connects; the second may be `ground`."
    )


class Damper(_Model):
    """A linear viscous damper between two points (or a point and the ground)."""

    type: Literal["damper"] = Field(description="Component type.")
    id: Id = Field(description="Unique component id.")
    damping: Positive = Field(description="Damping coefficient [N s/m].")
    direction: Direction = Field(description="Direction it acts in.")
    ends: tuple[PointRef, Union[PointRef, Literal["ground"]]] = Field(
        description="The two points it connects; the second may be `ground`."
    )


class Sheave(_Model):
    """A sheave (traction sheave, deflector, compensating or tension sheave) the ropes pass over
    without slip. Its coordinate ``phi`` [rad] is the rotation about its nominal rotation (the
    rope speed over the radius); optionally its axle translates axially (a tension sheave
    carrying a tension weight).

    Points: ``sheave.left`` and ``sheave.right`` are the tangent points where the ropes leave it;
    their axial (downward) displacements are ``u_axle + R phi`` and ``u_axle - R phi``: a
    positive ``phi`` moves the left tangent point down and the right one up. Join a rope's
    space-fixed end (``hoist.start``) to one of them; the rope's orientation turns the downward
    displacement into its own axial displacement (a rope hanging down from the left side pays
    out ``R phi``, one on the right is drawn in). The bare id ``sheave`` is the axle: it has an
    axial coordinate (positive down) only when something attaches to it (a tension weight joined
    to it, a spring); otherwise the axle is fixed in space. The ropes over a sheave must keep
    their total length over the run (checked at build time).

    Drive: an excitation ``{type: rotation, sheave: id, angle: ...}`` prescribes ``phi`` (a motor
    holding the nominal speed: ``angle: 0``); ``{type: torque, sheave: id, torque: ...}`` is the
    machine's whole torque [N m] on the sheave (``J (alpha_nom + phi'') = torque + R (T_left -
    T_right)``: the torque that holds the trip keeps ``phi`` at zero, any other moves ``phi``
    about the nominal rotation); without either the sheave turns freely. Every sheave carries
    the inertia of its nominal rotation (``J alpha_nom``, ``alpha_nom`` the acceleration of the
    rope material at its tangent points over the radius), so the ropes on its two sides differ
    by ``J alpha_nom / R`` when it turns freely. A driven sheave reports its drive torque over
    the run (``bodies/<id>/rotation/drive_torque`` [N m]: the torque a prescribed rotation
    needs, nominal rotation included, or the torque given)."""

    type: Literal["sheave"] = Field(description="Component type.")
    id: Id = Field(description="Unique component id.")
    description: str = Field("", description="Free text.")
    radius: Positive = Field(description="Radius R at the rope centre line [m].")
    inertia: Positive = Field(description="Rotational inertia about the axle [kg m^2].")
    mass: NonNegative = Field(
        0.0, description="Mass of the axle translation [kg] (sheave plus frame), used only when "
        "the axle moves (something attaches to the bare id)."
    )


class TimoshenkoBeamComponent(_Model):
    """A planar Timoshenko beam clamped at radius `hub_radius` to a hub turning at the
    prescribed angular speed `hub_speed` (a helicopter or turbine blade, a robot arm), for
    modal analysis and response linearized about steady rotation (`sdsm.components.timoshenko`:
    the slope angle, axial strain and shear strain are the fields, so there is no shear
    locking; boundary-induced terms carry the root strains, which cannot be prescribed, and
    internal sines the rest). `plane: chordwise` vibrates in the plane of rotation (Coriolis
    coupling with the axial motion, in-plane softening), `flapwise` out of it (centrifugal
    stiffening, rotary-inertia softening). The beam stands alone: its root follows the hub, its
    tip is free, and it has no points to join. Generalized coordinates (`<id>.theta.end`,
    `<id>.eps.start`, `<id>.gamma.sin3`, ...): the tip slope angle [rad], the root strains [-],
    the end curvatures of each field and the internal sine amplitudes."""

    type: Literal["timoshenko_beam"] = Field(description="Component type.")
    id: Id = Field(description="Unique component id.")
    description: str = Field("", description="Free text.")
    length: Positive = Field(description="Length L of the undeformed beam [m].")
    hub_radius: NonNegative = Field(
        0.0, description="Radius R of the hub at the clamped root [m].")
    hub_speed: Signal = Field(
        description="Angular speed Omega(t) of the hub [rad/s]: a constant, a law name or an "
        "affine combination of laws (the law's value is the speed, its rate the angular "
        "acceleration [rad/s^2], e.g. a `ramp` from rest for a spin-up).")
    plane: Literal["flapwise", "chordwise"] = Field(
        "chordwise", description="Plane of vibration: `chordwise` (in the plane of rotation) or "
        "`flapwise` (out of it, along the hub axis).")
    linear_density: Positive = Field(description="Mass per unit length rho A [kg/m].")
    rotary_inertia: Positive = Field(
        description="Rotary inertia of the section per unit length rho I about its bending axis "
        "[kg m]; > 0 (without it a rotation of the section balanced by shear, theta = -gamma, "
        "would have no mass).")
    axial_stiffness: Positive = Field(description="Axial stiffness EA [N].")
    shear_stiffness: Positive = Field(
        description="Shear stiffness kGA [N] (shear coefficient times shear modulus times area).")
    bending_stiffness: Positive = Field(description="Bending stiffness EI [N m^2].")
    trials: Count = Field(
        12, ge=1, le=MAX_TRIALS, description="Number of internal sines per field [-].")
    discretization: Literal["sdsm", "assumed_modes"] = Field(
        "sdsm", description="`sdsm`: boundary-induced terms plus internal sines (strains and "
        "their gradients converge uniformly); `assumed_modes` (for comparison): `trials` modes "
        "of the clamped-free rod and beam per field, which force a zero root strain gradient, "
        "so the strain gradients near the root are wrong.")


# --------------------------------------------------------------------------- plates
MAX_PLATE_TRIALS = 60
"""Largest number of internal trial functions per direction of a plate or membrane [-]: the
coordinates are ``(6 + n_x)(6 + n_y)`` (dense matrices; 60 x 60 gives 4356 of them, which the
method needs for nothing: 12 x 12 already gives the first six frequencies to ~1e-8)."""

PlateCondition = Literal["simply_supported", "clamped", "free"]


class EdgeBeam(_Model):
    """An Euler-Bernoulli beam along a free plate edge, bending with the edge and (with a
    torsional stiffness) resisting its twist ``w_tn``; no rotary inertia."""

    bending_stiffness: Positive = Field(description="Bending stiffness EI of the beam [N m^2].")
    linear_density: NonNegative = Field(description="Mass per length of the beam [kg/m].")
    torsional_stiffness: NonNegative = Field(
        0.0, description="Torsional stiffness GJ of the beam [N m^2] (0: the edge moment "
        "vanishes; else the plate's edge moment balances GJ times the edge's rate of twist).")


class PlateEdge(_Model):
    """An edge given as a mapping: its condition and an optional edge beam (on a free edge)."""

    condition: PlateCondition = Field(
        "free", description="`simply_supported` (w = 0, M_n = 0), `clamped` (w = 0, w_n = 0) or "
        "`free` (M_n = 0, V_n = 0; with a beam: the beam carries the edge shear).")
    beam: EdgeBeam | None = Field(None, description="Edge beam along the edge (free edges only).")
    motion: Signal | None = Field(
        None, description="Support motion: the prescribed transverse displacement of the whole "
        "edge [m] over time (simply supported or clamped edges; w = motion on the edge).")

    @model_validator(mode="after")
    def _beam_on_free_edge(self):
        if self.beam is not None and self.condition != "free":
            raise PydanticCustomError(
                "edge_beam", "an edge beam on a {condition} edge would be ignored (the edge "
                "does not move): give condition: free, or leave the beam out",
                {"condition": self.condition.replace("_", " ")})
        if self.motion is not None and self.condition == "free":
            raise PydanticCustomError(
                "edge_motion", "a free edge has no support to move: give condition: "
                "simply_supported or clamped with the motion, or leave the motion out", {})
        return self


PlateEdgeSpec = Union[PlateCondition, PlateEdge]


class PlateEdges(_Model):
    """The four edges of a rectangle: ``x0`` (x = 0), ``xa`` (x = a), ``y0`` (y = 0), ``yb``
    (y = b)."""

    x0: PlateEdgeSpec = Field(description="Edge x = 0: a condition or {condition, beam}.")
    xa: PlateEdgeSpec = Field(description="Edge x = a: a condition or {condition, beam}.")
    y0: PlateEdgeSpec = Field(description="Edge y = 0: a condition or {condition, beam}.")
    yb: PlateEdgeSpec = Field(description="Edge y = b: a condition or {condition, beam}.")


class MembraneEdge(_Model):
    """A membrane edge given as a mapping: its condition and an optional support motion."""

    condition: Literal["fixed", "free"] = Field(
        "fixed", description="`fixed` (w = 0, or w = motion) or `free` (w_n = 0).")
    motion: Signal | None = Field(
        None, description="Support motion: the prescribed transverse displacement of the whole "
        "edge [m] over time (fixed edges only).")

    @model_validator(mode="after")
    def _motion_on_fixed_edge(self):
        if self.motion is not None and self.condition == "free":
            raise PydanticCustomError(
                "edge_motion", "a free edge has no support to move: give condition: fixed "
                "with the motion, or leave the motion out", {})
        return self


MembraneEdgeSpec = Union[Literal["fixed", "free"], MembraneEdge]


class MembraneEdges(_Model):
    """The four edges of a membrane: ``fixed`` (w = 0) or ``free`` (w_n = 0), or a mapping
    ``{condition, motion}``."""

    x0: MembraneEdgeSpec = Field(description="Edge x = 0.")
    xa: MembraneEdgeSpec = Field(description="Edge x = a.")
    y0: MembraneEdgeSpec = Field(description="Edge y = 0.")
    yb: MembraneEdgeSpec = Field(description="Edge y = b.")


class PlatePointMass(_Model):
    """A point mass attached at ``(x, y)`` of a plate or membrane (moving with ``w`` there)."""

    type: Literal["point_mass"] = Field(description="Attachment type.")
    x: Finite = Field(description="Position along x, in [0, a] [m].")
    y: Finite = Field(description="Position along y, in [0, b] [m].")
    mass: Positive = Field(description="Mass [kg].")


class PlateSpring(_Model):
    """A spring (with an optional dashpot) from ``(x, y)`` of a plate or membrane to the
    ground, acting on ``w`` there (a mount, an elastic stop)."""

    type: Literal["spring"] = Field(description="Attachment type.")
    x: Finite = Field(description="Position along x, in [0, a] [m].")
    y: Finite = Field(description="Position along y, in [0, b] [m].")
    stiffness: Positive = Field(description="Stiffness k [N/m].")
    damping: NonNegative = Field(0.0, description="Dashpot c in parallel [N s/m].")


PlateAttachment = Annotated[Union[PlatePointMass, PlateSpring], Field(discriminator="type")]


class PlatePointLoad(_Model):
    """A transverse point force ``F(t)`` at ``(x, y)`` (positive along ``w``)."""

    type: Literal["point"] = Field(description="Load type.")
    x: Finite = Field(description="Position along x, in [0, a] [m].")
    y: Finite = Field(description="Position along y, in [0, b] [m].")
    force: Signal = Field(description="Force F [N] over time.")


class PlateUniformLoad(_Model):
    """A uniform transverse pressure ``p(t)`` over the whole plate (positive along ``w``)."""

    type: Literal["uniform"] = Field(description="Load type.")
    pressure: Signal = Field(description="Pressure p [Pa] over time.")


class PlatePatchLoad(_Model):
    """A uniform transverse pressure ``p(t)`` on the rectangle ``x[0] <= x <= x[1]``,
    ``y[0] <= y <= y[1]`` (positive along ``w``)."""

    type: Literal["patch"] = Field(description="Load type.")
    x: tuple[Finite, Finite] = Field(description="Extent along x, [x0, x1] in [0, a] [m].")
    y: tuple[Finite, Finite] = Field(description="Extent along y, [y0, y1] in [0, b] [m].")
    pressure: Signal = Field(description="Pressure p [Pa] over time.")


PlateLoad = Annotated[Union[PlatePointLoad, PlateUniformLoad, PlatePatchLoad],
                      Field(discriminator="type")]


class _Rectangle(_Model):
    id: Id = Field(description="Unique component id.")
    description: str = Field("", description="Free text.")
    length_x: Positive = Field(description="Side a along x [m].")
    length_y: Positive = Field(description="Side b along y [m].")
    damping: NonNegative = Field(0.0, description="Viscous damping per area c [N s/m^3] on the "
                                 "transverse velocity (a load -c w_t per area).")
    attachments: tuple[PlateAttachment, ...] = Field(
        (), description="Point masses and grounded springs at points (x, y) of the surface.")
    loads: tuple[PlateLoad, ...] = Field(
        (), description="Transverse loads: point forces, uniform or patch pressures, each with "
        "a signal (a constant or a law) as its time history.")
    trials_x: Count = Field(8, ge=1, le=MAX_PLATE_TRIALS,
                            description="Internal trial functions (sines) along x [-].")
    trials_y: Count = Field(8, ge=1, le=MAX_PLATE_TRIALS,
                            description="Internal trial functions (sines) along y [-].")
    discretization: Literal["sdsm", "assumed_modes"] = Field(
        "sdsm", description="`sdsm`: the new global spatial discretization method (2-D sines, "
        "1-D boundary functions with their own boundary-induced terms, corner coordinates: "
        "moments and shear forces converge uniformly); `assumed_modes` (for comparison): "
        "products of `trials_x` x `trials_y` beam (string) modes, whose free-edge moment and "
        "shear do not converge.")


class PlateComponent(_Rectangle):
    """A rectangular Kirchhoff plate ``0 <= x <= a, 0 <= y <= b`` (transverse motion ``w``;
    flexural rigidity ``D = E h^3 / (12 (1 - nu^2))``, mass per area ``rho h``), each edge
    simply supported, clamped, free, or free with an edge beam (`sdsm.components.plate`). It has
    no points: nothing attaches to it in this version."""

    type: Literal["plate"] = Field(description="Component type.")
    thickness: Positive = Field(description="Thickness h [m].")
    youngs_modulus: Positive = Field(description="Young's modulus E [Pa].")
    poisson_ratio: Finite = Field(gt=-1.0, lt=0.5, description="Poisson ratio nu [-], in "
                                  "(-1, 0.5).")
    density: Positive = Field(description="Density rho [kg/m^3] (mass per area rho h).")
    edges: PlateEdges = Field(description="Edge conditions.")


class MembraneComponent(_Rectangle):
    """A rectangular membrane under uniform tension per length ``T`` (transverse motion ``w``,
    ``rho_A w_tt = T lap w``), each edge fixed or free (`sdsm.components.plate`)."""

    type: Literal["membrane"] = Field(description="Component type.")
    tension: Positive = Field(description="Tension per length T [N/m].")
    mass_per_area: Positive = Field(description="Mass per area [kg/m^2].")
    edges: MembraneEdges = Field(description="Edge conditions.")


SHEAVE_POINTS = ("left", "right")

class PlanarBodyComponent(_Model):
    """A rigid body in large planar motion (a pendulum, a link of a mechanism): its centre of
    mass at ``(x, y)`` and its rotation ``theta``, exact for any angle, in the vertical plane
    of ``x`` (horizontal) and ``y`` (up; gravity `g` acts along -y). A point ``body.name`` sits
    at ``points[name] = [s_x, s_y]`` in the body frame, i.e. at
    ``(x, y) + R(theta) (s_x, s_y)``; the bare id is the centre of mass. Planar bodies are
    joined by `revolute` interfaces (nonlinear matching conditions: the DAE path, method
    `dae_RK45`) and form a case of their own (no ropes, springs or excitations yet)."""

    type: Literal["planar_body"] = Field(description="Component type.")
    id: Id = Field(description="Unique component id.")
    description: str = Field("", description="Free text.")
    mass: Positive = Field(description="Mass [kg].")
    inertia: Positive = Field(description="Rotational inertia about the centre of mass "
                                          "[kg m^2].")
    position: tuple[Finite, Finite] = Field(
        description="Centre of mass (x, y) at solver.start_time [m]; the joints must hold there "
        "(to 1e-6 of the largest point offset, at least 1 m), the start is then projected onto "
        "them.")
    angle: Finite = Field(0.0, description="Rotation theta at solver.start_time [rad], "
                                           "counterclockwise from the body frame.")
    velocity: tuple[Finite, Finite] = Field(
        (0.0, 0.0), description="Velocity of the centre of mass at the start [m/s] (projected "
        "onto the joints).")
    angular_velocity: Finite = Field(0.0, description="Rate of theta at the start [rad/s].")
    points: dict[Id, tuple[Finite, Finite]] = Field(
        {}, description="Named points [s_x, s_y] in the body frame, from the centre of mass "
        "[m].")


Component = Annotated[
    Union[StringComponent, RodComponent, BeamComponent, PointMass, RigidBody, Support, Spring,
          Damper, Sheave, TimoshenkoBeamComponent, PlanarBodyComponent, PlateComponent,
          MembraneComponent],
    Field(discriminator="type"),
]


# --------------------------------------------------------------------------- interfaces
class Join(_Model):
    """Matching condition: two points move together (displacements equal) in the directions
    both have, or in `directions` when given."""

    type: Literal["join"] = Field(description="Interface type.")
    id: Id | None = Field(None, description="Optional name, used in messages.")
    points: tuple[PointRef, PointRef] = Field(description="The two points joined.")
    directions: tuple[Direction, ...] | None = Field(
        None, description="Directions joined; default: those both points have."
    )


class Fixed(_Model):
    """A point held at zero displacement in the given directions."""

    type: Literal["fixed"] = Field(description="Interface type.")
    id: Id | None = Field(None, description="Optional name, used in messages.")
    point: PointRef = Field(description="The point held.")
    directions: tuple[Direction, ...] = Field(
        ("lateral", "axial"), min_length=1, description="Directions held."
    )


class FixedSlope(_Model):
    """A beam end held at zero slope (`w_x = 0`). Together with `fixed` on the same point it
    clamps the end; alone it is a sliding clamp (the end may move, but not turn)."""

    type: Literal["fixed_slope"] = Field(description="Interface type.")
    id: Id | None = Field(None, description="Optional name, used in messages.")
    point: PointRef = Field(description="The beam end held (`beam.start` or `beam.end`).")


class SlopeJoin(_Model):
    """A beam end whose slope follows the rotation of a rigid body (a rope hitch clamped into
    the car turns with the car): `w_x = -theta` for a beam with `orientation: down` (its x runs
    down, along the axial direction), `w_x = +theta` for `up`. Together with a lateral `join`
    of the same beam end to the body point it clamps the beam into the body; the slope
    coordinate of that end is then the physical slope `w_x` [-] (see `sdsm.components.beam`)."""

    type: Literal["slope_join"] = Field(description="Interface type.")
    id: Id | None = Field(None, description="Optional name, used in messages.")
    point: PointRef = Field(description="The beam end (`hoist.end` or `hoist.start`).")
    body: PointRef = Field(
        description="The rigid body point the beam end is clamped into (`car.hitch`), or the "
        "body id; the slope follows that body's rotation [rad]."
    )


class Revolute(_Model):
    """A revolute joint: two points of planar bodies coincide (two nonlinear conditions, the
    bodies turn freely about the joint), or a planar body point and a fixed point `at` of the
    ground (`points: [bar.pivot, ground]`). Its reaction, the force on the first body [N], is
    written with the result."""

    type: Literal["revolute"] = Field(description="Interface type.")
    id: Id | None = Field(None, description="Optional name, used in messages and the result.")
    points: tuple[PointRef, Union[PointRef, Literal["ground"]]] = Field(
        description="The two points joined: planar body points (`crank.tip`, or the body id for "
        "its centre of mass), the second may be `ground`.")
    at: tuple[Finite, Finite] | None = Field(
        None, description="The ground point (x, y) [m], with `ground` as the second point.")


Interface = Annotated[Union[Join, Fixed, FixedSlope, SlopeJoin, Revolute],
                      Field(discriminator="type")]


# --------------------------------------------------------------------------- excitations
class MotionExcitation(_Model):
    """Prescribed displacement of a support in one direction (building sway, rail profile)."""

    type: Literal["motion"] = Field(description="Excitation type.")
    support: Id = Field(description="Id of a `support` component.")
    direction: Direction = Field(description="Direction of the motion.")
    displacement: Signal = Field(description="Displacement [m] of the support over time.")


class ForceExcitation(_Model):
    """A force on a point mass (or on a rigid body, at its centre of mass) in one direction."""

    type: Literal["force"] = Field(description="Excitation type.")
    point: Id = Field(description="Id of a point mass or rigid body.")
    direction: Direction = Field(description="Direction of the force.")
    force: Signal = Field(description="Force [N] over time.")


class RotationExcitation(_Model):
    """Prescribed rotation ``phi`` of a sheave about its nominal rotation (a speed-controlled
    traction machine: `angle: 0` holds the nominal speed exactly)."""

    type: Literal["rotation"] = Field(description="Excitation type.")
    sheave: Id = Field(description="Id of a `sheave` component.")
    angle: Signal = Field(description="Rotation phi [rad] over time.")


class TorqueExcitation(_Model):
    """The drive torque on a sheave (positive turning it the way ``phi`` is positive: the left
    tangent point down): the machine's whole torque, nominal rotation included."""

    type: Literal["torque"] = Field(description="Excitation type.")
    sheave: Id = Field(description="Id of a `sheave` component.")
    torque: Signal = Field(description="Torque [N m] over time.")


class HarmonicProfile(_Model):
    """A rail profile `r(s) = amplitude sin(2 pi s / wavelength + phase)` along the rail."""

    type: Literal["harmonic"] = Field(description="Profile type.")
    amplitude: Finite = Field(description="Amplitude [m].")
    wavelength: Positive = Field(description="Wavelength along the rail [m].")
    phase: Finite = Field(0.0, description="Phase at s = 0 [rad].")


class TabulatedProfile(_Model):
    """A rail profile `r(s)` sampled along the rail (a measured rail straightness), read from a
    CSV file of (position [m], value [m]) rows and interpolated by a quintic spline. The shoe
    must stay within the tabulated positions during the run (checked at build time)."""

    type: Literal["tabulated"] = Field(description="Profile type.")
    file: str = Field(description="CSV file path, relative to the case file's directory.")
    position_column: Count = Field(0, ge=0, description="Zero-based column of the position [m].")
    value_column: Count = Field(1, ge=0, description="Zero-based column of the value [m].")
    skip_header: Count | None = Field(
        None, ge=0, description="Leading lines to skip [-]; default: skip non-numeric lines."
    )
    scale: Finite = Field(1.0, description="Factor applied to the values [-].")


RailProfile = Annotated[Union[HarmonicProfile, TabulatedProfile], Field(discriminator="type")]


class RailExcitation(_Model):
    """A guide-rail irregularity as a function of position along the rail, seen by a guide
    shoe moving with the car: the support (the shoe's rail end) is displaced by `r(s(t))`,
    `s(t) = offset + position(t)` the shoe's nominal position along the rail, so its rate is
    `r'(s) s'(t)` and its acceleration `r''(s) s'^2 + r'(s) s''` (a car at constant speed `v`
    over a harmonic profile of wavelength `L` sees the frequency `v / L`)."""

    type: Literal["rail"] = Field(description="Excitation type.")
    support: Id = Field(description="Id of the `support` component at the shoe's rail end.")
    direction: Direction = Field("lateral", description="Direction of the irregularity.")
    position: Signal = Field(
        description="Nominal position of the car along the rail [m] over time (e.g. the travel "
        "law), in the direction the profile's s increases."
    )
    offset: Finite = Field(
        0.0, description="Position of this shoe along the rail when `position` is 0 [m] (a "
        "shoe 3 m further along the rail than another has 3 m more)."
    )
    profile: RailProfile = Field(description="The rail profile r(s) [m].")


Excitation = Annotated[
    Union[MotionExcitation, ForceExcitation, RotationExcitation, TorqueExcitation,
          RailExcitation],
    Field(discriminator="type"),
]


# --------------------------------------------------------------------------- initial state
class StaticInitial(_Model):
    """Start at rest in static equilibrium: `K z = f` of the configuration at the start time
    under gravity, the tensions and the supports' positions, with every rate and acceleration
    zero (no inertial load of a support's or a length's acceleration at the start)."""

    type: Literal["static"] = Field(description="Initial state type.")


class QuasiStaticInitial(_Model):
    """Start at rest with `K z = f(t0)` of the equations of motion at the start time: the
    static loads plus the inertial and transport loads of the supports' and the lengths' rates
    and accelerations at t0 (an excitation that starts with a non-zero acceleration bends the
    rope from the start)."""

    type: Literal["quasi_static"] = Field(description="Initial state type.")


class RestInitial(_Model):
    """Start with all displacements and velocities zero."""

    type: Literal["rest"] = Field(description="Initial state type.")


class CoordinatesInitial(_Model):
    """Start at rest with given amplitudes of the internal trial functions (e.g.
    `w0 = sum a_j sin(j pi xi)` for a string); all other coordinates zero."""

    type: Literal["coordinates"] = Field(description="Initial state type.")
    internal: dict[Id, tuple[Finite, ...]] = Field(
        description="Per distributed component, amplitudes [m] of its first trial functions."
    )


Initial = Annotated[
    Union[StaticInitial, QuasiStaticInitial, RestInitial, CoordinatesInitial],
    Field(discriminator="type")
]


# --------------------------------------------------------------------------- settings
class Solver(_Model):
    """Time integration settings (scipy.integrate.solve_ivp)."""

    start_time: Finite = Field(0.0, description="Start time [s].")
    end_time: Finite = Field(description="End time [s]; must exceed start_time.")
    output_step: Positive = Field(description="Time between output samples [s].")
    method: Literal[
        "RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA", "GA", "generalized_alpha",
        "dae_RK45"
    ] = Field(
        "DOP853",
        description="Integrator; Radau, BDF and LSODA are implicit and get the analytic Jacobian; "
        "GA is generalized-alpha (Chung and Hulbert 1993) with a local error estimate and "
        "adaptive steps (second order; rtol and atol bound the error of the run; high-mode "
        "damping set by spectral_radius); generalized_alpha is the same scheme with fixed steps "
        "(rtol and atol unused); dae_RK45 is Dormand-Prince 5(4) on the equations reduced to the "
        "null space of the matching conditions, projected back onto them after every step (the "
        "method of planar bodies and joints; on linear models plain Dormand-Prince).",
    )
    rtol: Annotated[float, Field(gt=0, lt=1), NotBool] = Field(
        1e-8, description="Relative tolerance [-]."
    )
    atol: Positive = Field(
        1e-10, description="Absolute tolerance [m, m/s] on the independent coordinates."
    )
    max_step: Positive | None = Field(
        None,
        description="Largest step [s]; default unlimited (GA: as for the scipy methods). For "
        "generalized_alpha it sets the fixed step: each output interval is divided into the "
        "fewest equal steps not larger than max_step (default: one step per output_step).",
    )
    spectral_radius: Annotated[float, Field(ge=0, le=1, allow_inf_nan=False), NotBool] = Field(
        0.9,
        description="GA and generalized_alpha only: spectral radius at infinity rho_inf [-]; "
        "1 = no numerical dissipation (trapezoidal rule), 0 = the highest modes are annihilated "
        "in a few steps. Low modes stay second-order accurate for any value.",
    )
    max_steps: Annotated[Count, Field(ge=1)] = Field(
        MAX_STEPS,
        description="Most integrator steps of the run [-]: a generalized_alpha run needing more "
        "is refused before it starts; an adaptive method that reaches it stops with a physics "
        "error saying when (a stiff model under an explicit method, a run of 10^12 s). Raise "
        "it for a long run.",
    )


GridCount = Annotated[Count, Field(ge=2, le=10001)]
PLATE_GRID = 21
"""Default grid points per direction of a plate or membrane's fields [-]."""
MAX_PLATE_GRID = 1001
PlateGridCount = Annotated[Count, Field(ge=2, le=MAX_PLATE_GRID)]


def plate_grid(output: "Output", comp) -> tuple[int, int]:
    """``(nx, ny)``: the grid points of the fields of the plate or membrane ``comp``."""
    n = output.grid.get(comp.id, (PLATE_GRID, PLATE_GRID))
    return (int(n), int(n)) if isinstance(n, int) else (int(n[0]), int(n[1]))


FieldName = Literal["displacement", "velocity", "slope", "tension", "bending_moment",
                    "shear_force", "coordinates"]


class Output(_Model):
    """What is written to the HDF5 result."""

    path: str | None = Field(
        None, description="Result file; relative paths are relative to the working directory. "
        "Default `outputs/<name>.h5`."
    )
    grid_points: Count = Field(
        51, ge=2, le=10001, description="Evaluation points along each distributed component [-]."
    )
    grid: dict[Id, Union[GridCount, tuple[PlateGridCount, PlateGridCount]]] = Field(
        {}, description="Evaluation points [-] for individual components (by id), overriding "
        "grid_points; for a plate or membrane `[nx, ny]` (or one number for both; default "
        f"{PLATE_GRID} x {PLATE_GRID})."
    )
    fields: tuple[FieldName, ...] | None = Field(
        None, description="Grid fields written for each distributed component (default: all it "
        "has); lengths, rates and body motions are always written."
    )
    store: Literal["fields", "coordinates"] = Field(
        "fields", description="What the result stores of each distributed component: `fields` "
        "the grid fields (`output.fields`) at every output time, `coordinates` only its "
        "generalized coordinates `q` [m] and their rates `qdot` [m/s] (with the lengths, "
        "body motions and engineering results, which are always stored). The grid fields "
        "of a `coordinates` file are reconstructed when read (`sdsm export`, `sdsm plot`, "
        "`sdsm.output.fields.read_field`), with the same code that writes them; the file is "
        "about `ng / (2 nq)` times smaller and written faster."
    )
    max_bytes: Annotated[Count, Field(ge=1)] = Field(
        MAX_BYTES,
        description="Largest result a run may write, and hold in memory [bytes] (default 2 GiB, "
        "2147483648). `validate` and `run` estimate both from the case (output times x values "
        "per time) and refuse a case over the limit, naming the keys that drive it; raise it "
        "(e.g. `max_bytes: 2e10`) for a larger run.",
    )


class Modes(_Model):
    """Modal analysis settings."""

    count: Count = Field(6, ge=1, le=1000, description="Number of natural frequencies reported.")


# --------------------------------------------------------------------------- actuators
ActuatorDirection = Literal["lateral", "axial", "rotation"]


class Actuator(_Model):
    """A force (or moment) input whose value the user's code supplies at run time, through the
    step-by-step API (``sdsm.Simulation``, ``sim.step(dt, inputs={id: value})``), held constant
    over each step (zero-order hold). Run without a controller (``sdsm run``, ``sdsm.run``) its
    value is zero. It enters the model as the load ``b u(t)`` on the point's generalized
    coordinates (through the same map as a spring on that point), reduced by the matching
    conditions like any point load. Positive along the direction: lateral, axial downward,
    rotation turning the lateral axis towards the axial one."""

    id: Id = Field(description="Unique actuator id: the name of its input in `sim.step`.")
    description: str = Field("", description="Free text.")
    point: PointRef = Field(
        description="Where it acts: a point mass, a rigid body's centre of mass (`car`) or "
        "attachment point (`car.top_shoe`), or a distributed component end (`hoist.end`, in "
        "that component's direction); for `rotation` a rigid body or a sheave (a moment acts "
        "on the whole body, so any of its points names it); a sheave's tangent points "
        "(`drive.left`) take `axial`."
    )
    direction: ActuatorDirection = Field(
        description="Direction of the force [N] (`lateral`, `axial`) or of the moment [N m] "
        "(`rotation`)."
    )
    reaction: PointRef | None = Field(
        None, description="Point that takes the equal and opposite force (an actuator between "
        "the car and a guide-rail support, or between two bodies); default: the ground (the "
        "reaction is not modelled)."
    )


# --------------------------------------------------------------------------- the case
class Case(_Model):
    """One system: laws, components, interfaces, excitations, initial state and settings."""

    schema_version: Literal[1] = Field(SCHEMA_VERSION, description="Case format version.")
    name: Id = Field(description="Case name (used for the default output file).")
    description: str = Field("", description="What the case is and where its values come from.")
    gravity: NonNegative = Field(9.81, description="Gravitational acceleration g [m/s^2].")
    laws: dict[Id, LawSpec] = Field({}, description="Named motion laws.")
    components: tuple[Component, ...] = Field(min_length=1, description="The components.")
    interfaces: tuple[Interface, ...] = Field((), description="Matching conditions.")
    excitations: tuple[Excitation, ...] = Field((), description="Prescribed motions and forces.")
    actuators: tuple[Actuator, ...] = Field(
        (), description="Force inputs supplied at run time by a controller (zero without one)."
    )
    initial: Initial = Field(StaticInitial(type="static"), description="Initial state.")
    solver: Solver = Field(description="Time integration settings.")
    output: Output = Field(Output(), description="Output settings.")
    modes: Modes = Field(Modes(), description="Modal analysis settings.")
    results: Results = Field(Results(), description="Engineering checks written with the "
                             "result: traction, rope safety, fatigue tables, ride quality.")

    @model_validator(mode="after")
    def _check_references(self) -> "Case":
        for path, message in reference_errors(self):
            raise PydanticCustomError("reference", message, {"path": path})
        if self.solver.end_time <= self.solver.start_time:
            raise PydanticCustomError(
                "reference",
                "must exceed solver.start_time ({start})",
                {"path": ("solver", "end_time"), "start": self.solver.start_time},
            )
        return self


DISTRIBUTED = (StringComponent, RodComponent, BeamComponent)
LUMPED_POINTS = (PointMass, Support)


def reference_errors(case: Case):
    """Yield ``(key_path, message)`` for each id reference that does not resolve."""
    by_id: dict[str, object] = {}
    for i, comp in enumerate(case.components):
        if comp.id in by_id:
            yield ("components", i, "id"), f"duplicate component id '{comp.id}'"
        by_id[comp.id] = comp

    def point_error(ref: str) -> str | None:
        name, _, end = ref.partition(".")
        comp = by_id.get(name)
        if comp is None:
            return f"unknown point '{ref}': no component '{name}' (known: {_known(by_id)})"
        if isinstance(comp, RigidBody):
            if end and end not in comp.points:
                known = ", ".join(sorted(comp.points)) or "none defined"
                return (f"unknown point '{ref}': rigid body '{name}' has no point '{end}' "
                        f"(known points: {known})")
            return None
        if isinstance(comp, Sheave):
            if end and end not in SHEAVE_POINTS:
                return (f"unknown point '{ref}': sheave '{name}' has the points '{name}.left', "
                        f"'{name}.right' (tangent points) and '{name}' (the axle)")
            return None
        if isinstance(comp, DISTRIBUTED) and not end:
            return f"'{ref}' is a {comp.type}: name an end, '{name}.start' or '{name}.end'"
        if isinstance(comp, DISTRIBUTED) and end not in ("start", "end"):
            return ("must be a point: a component id, or an id with .start or .end (a letter "
                    f"or _, then letters, digits, _ or -), got '{ref}'")
        if isinstance(comp, LUMPED_POINTS) and end:
            return f"'{ref}': a {comp.type} has no ends, write '{name}'"
        if isinstance(comp, PlanarBodyComponent):
            return (f"'{ref}' is a point of the planar body '{name}': planar bodies are joined "
                    "by `revolute` interfaces")
        if not isinstance(comp, DISTRIBUTED + LUMPED_POINTS):
            return f"'{ref}' is a {comp.type}, not a point"
        return None

    def law_errors(signal, path):
        terms = ()
        if isinstance(signal, str):
            terms = ((signal, path),)
        elif isinstance(signal, Affine):
            terms = ((t.law, path + ("terms", k, "law")) for k, t in enumerate(signal.terms))
        for name, p in terms:
            if name not in case.laws:
                known = ", ".join(sorted(case.laws)) or "none defined"
                yield p, f"unknown law '{name}' (known: {known})"

    for i, comp in enumerate(case.components):
        base = ("components", i)
        if isinstance(comp, TimoshenkoBeamComponent):
            yield from law_errors(comp.hub_speed, base + ("hub_speed",))
        if isinstance(comp, DISTRIBUTED):
            yield from rope_set_errors(comp, base)
            yield from boundary_layer_errors(comp, base)
            yield from law_errors(comp.length, base + ("length",))
            if isinstance(comp.material_speed, Affine):
                yield from law_errors(comp.material_speed, base + ("material_speed",))
            tension = getattr(comp, "tension", None)
            if isinstance(tension, GravityTension) and isinstance(tension.end_mass, str):
                target = by_id.get(tension.end_mass)
                if not isinstance(target, (PointMass, RigidBody)):
                    yield base + ("tension", "end_mass"), (
                        f"'{tension.end_mass}' is not a point mass id"
                    )
                elif not _hangs_at(case, by_id, f"{comp.id}.end", tension.end_mass):
                    body = tension.end_mass
                    yield base + ("tension", "end_mass"), (
                        f"'{body}' (components.{body}) is named as the mass at the end of "
                        f"'{comp.id}' but is not joined to '{comp.id}.end': join them in "
                        f"interfaces ({{type: join, points: [{comp.id}.end, {body}]}}) or give "
                        "the end mass in kg"
                    )
        if isinstance(comp, (PlateComponent, MembraneComponent)):
            yield from plate_errors(comp, base)
            for k, load in enumerate(comp.loads):
                key = "force" if isinstance(load, PlatePointLoad) else "pressure"
                yield from law_errors(getattr(load, key), base + ("loads", k, key))
            for name in ("x0", "xa", "y0", "yb"):
                edge = getattr(comp.edges, name)
                if isinstance(edge, (PlateEdge, MembraneEdge)) and edge.motion is not None:
                    yield from law_errors(edge.motion, base + ("edges", name, "motion"))
        if isinstance(comp, (Spring, Damper)):
            for k, ref in enumerate(comp.ends):
                if ref != "ground" and (msg := point_error(ref)):
                    yield base + ("ends", k), msg
    for i, itf in enumerate(case.interfaces):
        if isinstance(itf, Revolute):
            continue  # planar_errors
        refs = itf.points if isinstance(itf, Join) else (itf.point,)
        for k, ref in enumerate(refs):
            if msg := point_error(ref):
                key = ("points", k) if isinstance(itf, Join) else ("point",)
                yield ("interfaces", i) + key, msg
            elif isinstance(itf, (FixedSlope, SlopeJoin)) and not isinstance(
                    by_id.get(split_point(ref)[0]), BeamComponent):
                yield ("interfaces", i, "point"), f"'{ref}' is not a beam end: only beams have slopes"
        if isinstance(itf, SlopeJoin):
            if msg := point_error(itf.body):
                yield ("interfaces", i, "body"), msg
            elif not isinstance(by_id.get(split_point(itf.body)[0]), RigidBody):
                yield ("interfaces", i, "body"), (
                    f"'{itf.body}' is not a rigid body point: a beam slope follows the rotation "
                    "of a rigid_body")
    for i, exc in enumerate(case.excitations):
        base = ("excitations", i)
        if isinstance(exc, (MotionExcitation, RailExcitation)):
            if not isinstance(by_id.get(exc.support), Support):
                yield base + ("support",), f"'{exc.support}' is not a support id"
            key = "displacement" if isinstance(exc, MotionExcitation) else "position"
            yield from law_errors(getattr(exc, key), base + (key,))
        elif isinstance(exc, (RotationExcitation, TorqueExcitation)):
            if not isinstance(by_id.get(exc.sheave), Sheave):
                yield base + ("sheave",), f"'{exc.sheave}' is not a sheave id"
            key = "angle" if isinstance(exc, RotationExcitation) else "torque"
            yield from law_errors(getattr(exc, key), base + (key,))
            for j, other in enumerate(case.excitations[:i]):
                if isinstance(other, (RotationExcitation, TorqueExcitation)) \
                        and other.sheave == exc.sheave and "rotation" in (other.type, exc.type):
                    kinds = {other.type, exc.type}
                    what = ("is driven both by a prescribed rotation and by a torque "
                            f"(excitations[{j}]): give one of them" if kinds == {"rotation",
                                                                                "torque"}
                            else f"already has a prescribed rotation (excitations[{j}])")
                    yield base + ("sheave",), f"sheave '{exc.sheave}' {what}"
                    break
        else:
            if not isinstance(by_id.get(exc.point), (PointMass, RigidBody)):
                yield base + ("point",), f"'{exc.point}' is not a point mass id"
            yield from law_errors(exc.force, base + ("force",))
    yield from planar_errors(case, by_id)
    yield from actuator_errors(case, by_id, point_error)
    for name, n in case.output.grid.items():
        comp = by_id.get(name)
        if isinstance(comp, (PlateComponent, MembraneComponent)):
            if isinstance(n, int) and n > MAX_PLATE_GRID:
                yield ("output", "grid", name), (f"{n} points per direction for {comp.type} "
                                                 f"'{name}' (at most {MAX_PLATE_GRID})")
        elif not isinstance(comp, DISTRIBUTED):
            yield ("output", "grid", name), (f"'{name}' is not a distributed component, plate "
                                             "or membrane")
        elif not isinstance(n, int):
            yield ("output", "grid", name), (f"'{name}' is a {comp.type}: give one number of "
                                             "grid points, not [nx, ny]")
    yield from results_errors(case, by_id)
    if isinstance(case.initial, CoordinatesInitial):
        for name, amps in case.initial.internal.items():
            comp = by_id.get(name)
            if not isinstance(comp, DISTRIBUTED):
                yield ("initial", "internal", name), f"'{name}' is not a distributed component"
            elif len(amps) > comp.trials:
                yield ("initial", "internal", name), (
                    f"{len(amps)} amplitudes given but '{name}' has {comp.trials} trials"
                )


def planar_errors(case: Case, by_id: dict):
    """``(key_path, message)`` for a case with planar bodies or revolute joints: every
    revolute point a point of a planar body (or `ground` with `at`), nothing else in the case
    (no ropes, springs, excitations or actuators yet) and the method `dae_RK45`."""
    bodies = [c for c in case.components if isinstance(c, PlanarBodyComponent)]
    joints = [(i, itf) for i, itf in enumerate(case.interfaces) if isinstance(itf, Revolute)]
    if not bodies and not joints:
        return
    for i, comp in enumerate(case.components):
        if not isinstance(comp, PlanarBodyComponent):
            yield ("components", i), (
                f"a {comp.type} in a case of planar bodies: a planar mechanism (planar_body, "
                "revolute) cannot be mixed with other components yet")
    for i, itf in enumerate(case.interfaces):
        if not isinstance(itf, Revolute):
            yield ("interfaces", i), (f"a {itf.type} interface in a case of planar bodies: "
                                      "planar bodies are joined by `revolute` interfaces")
    for i, itf in joints:
        for k, ref in enumerate(itf.points):
            if ref == "ground":
                if k == 0:
                    yield ("interfaces", i, "points", 0), (
                        "`ground` goes second: name the planar body point first")
                continue
            name, end = split_point(ref)
            comp = by_id.get(name)
            if not isinstance(comp, PlanarBodyComponent):
                what = "no component" if comp is None else f"a {comp.type}"
                yield ("interfaces", i, "points", k), (
                    f"'{ref}': '{name}' is {what}, not a planar body")
            elif end is not None and end not in comp.points:
                known = ", ".join(sorted(comp.points)) or "none defined"
                yield ("interfaces", i, "points", k), (
                    f"unknown point '{ref}': planar body '{name}' has no point '{end}' "
                    f"(known points: {known})")
        grounded = itf.points[1] == "ground"
        if grounded and itf.at is None:
            yield ("interfaces", i, "at"), "required with `ground`: the ground point [x, y] [m]"
        if not grounded and itf.at is not None:
            yield ("interfaces", i, "at"), "only with `ground` as the second point"
        if split_point(itf.points[0])[0] == split_point(itf.points[1])[0]:
            yield ("interfaces", i, "points"), "joins a body to itself"
    for key in ("excitations", "actuators"):
        if getattr(case, key):
            yield (key,), f"not supported with planar bodies yet: leave {key} out"
    if "initial" in case.model_fields_set:
        yield ("initial",), ("planar bodies start from their own position, angle and "
                             "velocities: leave initial out")
    if case.solver.method != "dae_RK45":
        yield ("solver", "method"), (
            f"planar bodies need dae_RK45 (the null-space method with projection onto the "
            f"joints), not {case.solver.method}")


def plate_errors(comp, base: tuple):
    """Yield ``(key_path, message)`` for the points and patches of a plate or membrane that
    lie outside its rectangle ``[0, a] x [0, b]`` (or patches of no extent)."""
    sides = {"x": comp.length_x, "y": comp.length_y}
    for group in ("attachments", "loads"):
        for k, item in enumerate(getattr(comp, group)):
            for key, side in sides.items():
                value = getattr(item, key, None)
                where = base + (group, k, key)
                if isinstance(value, tuple):
                    lo, hi = value
                    if not 0.0 <= lo < hi <= side:
                        yield where, (f"patch [{lo:g}, {hi:g}] m must satisfy 0 <= start < end "
                                      f"<= {side:g} m (the plate's length_{key})")
                elif value is not None and not 0.0 <= value <= side:
                    yield where, (f"{key} = {value:g} m lies outside the {comp.type} (0 to "
                                  f"{side:g} m, its length_{key})")


_NEEDS = {"string": ("linear_density",), "rod": ("linear_density", "axial_stiffness"),
          "beam": ("linear_density", "bending_stiffness")}
_WHAT = {"linear_density": "the linear density [kg/m]", "axial_stiffness": "the axial stiffness "
         "EA [N]", "bending_stiffness": "the bending stiffness EI [N m^2]"}


def boundary_layer_errors(comp, base: tuple):
    """Yield ``(key_path, message)`` when ``boundary_layer`` is asked for where it has no
    meaning: a component without bending stiffness, assumed modes, or a beam without
    tension (no layer: ``kappa = 0``)."""
    if comp.boundary_layer is None:
        return
    key = base + ("boundary_layer",)
    if comp.type != "beam":
        yield key, (f"a boundary-layer basis needs bending stiffness, and a {comp.type} has "
                    "none: give it to a beam (type: beam, bending_stiffness EI [N m^2])")
    elif comp.discretization != "sdsm":
        yield key, "a boundary-layer basis is a part of discretization: sdsm, not assumed_modes"
    elif not comp.curvature_terms:
        yield key, ("a boundary-layer basis needs the end-curvature terms (the outer, "
                    "string-like part converges slowly without them): leave curvature_terms "
                    "true")
    elif comp.tension is None:
        yield key, ("a beam without tension has no boundary layer (kappa = sqrt(P / EI) = 0): "
                    "give a tension or leave boundary_layer out")


def rope_set_errors(comp, base: tuple):
    """Yield ``(key_path, message)`` for a distributed component's totals and rope set: each
    total the component type needs given exactly once (as the total or per rope in
    ``rope_set``), no per-rope value the type does not use, and a diameter that fits the
    per-rope density within :data:`ROPE_DENSITY_FACTOR` (:data:`STEEL_ROPE_DENSITY`)."""
    rs = comp.rope_set
    needs = _NEEDS[comp.type]
    for key in needs:
        per = f"{key}_per_rope"
        if rs is None:
            if getattr(comp, key) is None:
                yield base + (key,), f"required key missing (or give rope_set with {per})"
        elif key in comp.model_fields_set:
            yield base + ("rope_set",), (f"gives {key} per rope besides the component's "
                                         f"{key}: give the total or the rope set, not both")
        elif getattr(rs, per) is None:
            yield base + ("rope_set", per), (f"required key missing: a {comp.type} needs "
                                             f"{_WHAT[key]} of one rope")
    if rs is None:
        return
    for key in ("axial_stiffness", "bending_stiffness"):
        per = f"{key}_per_rope"
        if key not in needs and getattr(rs, per) is not None:
            yield base + ("rope_set", per), (f"a {comp.type} does not use {_WHAT[key]}: "
                                             f"leave {per} out")
    d, rho = rs.diameter, rs.linear_density_per_rope
    typical = STEEL_ROPE_DENSITY * d * d
    # in logarithms: d^2 of a tiny positive diameter underflows, a ratio of extremes overflows
    log_ratio = math.log(rho) - math.log(STEEL_ROPE_DENSITY) - 2.0 * math.log(d)
    if abs(log_ratio) > math.log(ROPE_DENSITY_FACTOR):
        factor = math.exp(min(abs(log_ratio), 700.0))
        which = (f"{factor:.3g} times that of" if log_ratio > 0.0
                 else f"1/{factor:.3g} of that of")
        yield base + ("rope_set", "diameter"), (
            f"disagrees with linear_density_per_rope = {rho:g} kg/m by more than a factor "
            f"{ROPE_DENSITY_FACTOR:g}: the density is {which} a steel wire rope of this "
            f"diameter (about {typical:.3g} kg/m, 0.36 kg/m per cm^2 of d^2); check the units "
            "(d in m, density per rope in kg/m)")


def _hangs_at(case: Case, by_id: dict, end: str, body: str) -> bool:
    """Whether the body ``body`` is joined to the rope end ``end``: through joins and springs,
    directly or through other lumped components (a hitch mass, a sheave on the car), but not
    through another distributed component (whose far end carries its own load)."""
    def node(ref: str) -> str:
        name = ref.partition(".")[0]
        return ref if isinstance(by_id.get(name), DISTRIBUTED) else name

    links: dict[str, set[str]] = {}
    pairs = [itf.points for itf in case.interfaces if isinstance(itf, Join)]
    pairs += [c.ends for c in case.components if isinstance(c, Spring) and "ground" not in c.ends]
    for a, b in pairs:
        links.setdefault(node(a), set()).add(node(b))
        links.setdefault(node(b), set()).add(node(a))
    seen, todo = {end}, [end]
    while todo:
        here = todo.pop()
        if here == body:
            return True
        if here != end and "." in here:  # another rope's end: its load is its own
            continue
        for there in links.get(here, ()):
            if there not in seen:
                seen.add(there)
                todo.append(there)
    return False


def actuator_errors(case: Case, by_id: dict, point_error):
    """``(key_path, message)`` for each actuator whose id repeats or whose points do not fit
    its direction (see :class:`Actuator`)."""
    seen: set[str] = set()
    for i, act in enumerate(case.actuators):
        base = ("actuators", i)
        if act.id in seen:
            yield base + ("id",), f"duplicate actuator id '{act.id}'"
        seen.add(act.id)
        for key in ("point", "reaction"):
            ref = getattr(act, key)
            if ref is None:
                continue
            msg = point_error(ref) or _actuator_point_error(by_id, ref, act.direction, key)
            if msg:
                yield base + (key,), msg


def _actuator_point_error(by_id: dict, ref: str, direction: str, key: str) -> str | None:
    name, end = split_point(ref)
    comp = by_id[name]
    if isinstance(comp, Support) and key == "point":
        return (f"'{ref}' is a support (its motion is prescribed): an actuator acts on a body "
                "or rope end, and may name the support as its reaction")
    if direction == "rotation":
        if not isinstance(comp, (RigidBody, Sheave, Support)):
            return (f"'{ref}' is a {comp.type}: a `rotation` actuator (a moment) acts on a "
                    "rigid body or a sheave")
        return None
    if isinstance(comp, Sheave) and (end is None or direction != "axial"):
        return (f"'{ref}': a sheave takes a `rotation` actuator (a torque, on '{name}') or an "
                f"`axial` one at its tangent points '{name}.left', '{name}.right'")
    if isinstance(comp, DISTRIBUTED):
        own = "axial" if isinstance(comp, RodComponent) else "lateral"
        if direction != own:
            return f"'{ref}' is an end of the {comp.type} '{name}', which moves {own} only"
    return None


def _known(by_id: dict) -> str:
    names = sorted(by_id)
    return ", ".join(names[:12]) + (", ..." if len(names) > 12 else "")
