"""Sheaves: the inertia of their nominal rotation, and the drive torque of a sheave whose
rotation is prescribed (a speed-controlled machine).

Nominal rotation. A sheave's coordinate ``phi`` is its rotation about the nominal rotation
(the rope speed over the radius), while the ropes' and bodies' nominal accelerations load their
own equations (``m (g - a)``, ``rho l (g - dv/dt)``). The sheave's equation needs the same:
``J (alpha_nom + phi'') = torques``, i.e. the load ``-J alpha_nom(t)`` on ``phi``
(:func:`nominal_inertia`), with ``alpha_nom = (down-going acceleration of the rope material at
a tangent point) / R`` from the first rope joined to the sheave (a rope at ``left`` with
``orientation: down`` pays out at its material speed: ``alpha_nom = dv/dt / R``; at ``right``
with the opposite sign). Without it a free sheave (a deflector, the pit sheave) would turn
with its ropes at no cost and the tensions on its two sides would not differ by
``J alpha_nom / R``. A torque-driven sheave carries it too: its ``torque`` is the machine's whole
torque on the sheave, ``J (alpha_nom + phi'') = tau + R (T_left - T_right)``, so the torque that
holds a trip (the ``drive_torque`` a prescribed rotation reports) keeps ``phi`` at zero up to the
ropes' vibration, and a torque that does not match it shows as the motion ``phi`` about the
nominal one (with constant rope lengths, the whole rigid-body motion, small).

Drive torque. With the matching conditions ``A Q = B lam(t)`` eliminated (``Q = R lam + T z``,
:mod:`sdsm.assembly.constraints`), the forces the conditions exert on the coordinates are the
residual ``r = M Q'' + G Q' + K Q - F`` of the unreduced equations. A variation ``dQ = R_k
dlam_k`` of the prescribed rotation ``lam_k = phi`` of a sheave satisfies every other condition
(joins, supports: ``A R_k = e_k``), so the only reaction doing work on it is the drive's: the
torque the drive applies to the sheave is

    tau_k = R_k^T (M Q'' + G Q' + K Q - F)

(``F`` holds ``-J alpha_nom``, so ``tau`` includes the inertia of the nominal rotation). At
rest this is ``R (T_right - T_left)`` (the rope tensions at the tangent points); under a
constant acceleration it adds ``J a / R`` and the ropes' and bodies' inertia. The rows
``R_k^T X T`` and ``R_k^T X R`` of every constant block are reduced once at build time, like
the system matrices.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdsm.case.schema import Join, RotationExcitation, Sheave
from sdsm.components.contribution import Contribution


@dataclass(frozen=True)
class Rows:
    """``row(c) = X0 + c @ X`` for the constant and coefficient blocks of one kind."""

    T0: np.ndarray
    T: np.ndarray
    L0: np.ndarray
    L: np.ndarray

    def combine(self, c: np.ndarray):
        if c.size == 0:
            return self.T0, self.L0
        return self.T0 + c @ self.T, self.L0 + c @ self.L


@dataclass(frozen=True)
class Drive:
    """Reaction rows of the prescribed rotation ``column`` (index into ``lam``) of a sheave."""

    sheave: str
    column: int
    M: Rows
    G: Rows
    K: Rows
    F0: float
    F: np.ndarray

    def torque(self, model, times, z, zd, zdd, lam) -> np.ndarray:
        """Drive torque [N m] at ``times`` from the independent coordinates and ``lam`` (the
        prescribed motions, rates and accelerations, shape ``(3, nt, n_lam)``)."""
        return _residual(self, model, times, z, zd, zdd, lam)


@dataclass(frozen=True)
class Contact:
    """Reaction rows of the lateral force a guide rope (its spans ``spans``) exerts on the
    conveyance ``body`` at its point ``point``: minus the residual of the spans' own equations
    at their far-end coordinates (see :func:`contacts`)."""

    body: str
    point: str
    spans: tuple
    M: Rows
    G: Rows
    K: Rows
    F0: float
    F: np.ndarray

    def force(self, model, times, z, zd, zdd, lam) -> np.ndarray:
        """Lateral force [N] on the conveyance at ``times`` (arguments as :meth:`Drive.torque`)."""
        return -_residual(self, model, times, z, zd, zdd, lam)


@dataclass(frozen=True)
class EndMoment:
    """Reaction rows of the bending moment at one end of a beam: the residual of the beam's
    own equations at its end-slope coordinate (see :func:`end_moments`)."""

    beam: object
    end: str
    physical: bool
    M: Rows
    G: Rows
    K: Rows
    F0: float
    F: np.ndarray

    def moment(self, model, times, z, zd, zdd, lam) -> np.ndarray:
        """Bending moment ``EI w_xx`` [N m] at the end at ``times`` (arguments as
        :meth:`Drive.torque`)."""
        r = _residual(self, model, times, z, zd, zdd, lam)
        lever = 1.0 if self.physical else self.beam.kinematics(np.asarray(times)).l
        return (1.0 if self.end == "end" else -1.0) * lever * r


def _residual(rows, model, times, z, zd, zdd, lam) -> np.ndarray:
    """``w^T (M Q'' + G Q' + K Q - F)`` of the reaction rows ``rows`` at ``times``."""
    out = np.empty(len(times))
    for i, t in enumerate(times):
        cM, cG, cK, cF = model.coefficients(float(t))
        value = -(rows.F0 + (cF @ rows.F if cF.size else 0.0))
        for kind, c, zz, ll in ((rows.M, cM, zdd, lam[2]), (rows.G, cG, zd, lam[1]),
                                (rows.K, cK, z, lam[0])):
            rt, rl = kind.combine(c)
            value += rt @ zz[i] + rl @ ll[i]
        out[i] = value
    return out


def drives(case, parts, reduction, prescribed_idx) -> tuple[Drive, ...]:
    """The :class:`Drive` of every sheave with a prescribed rotation."""
    sheaves = {c.id: c for c in case.components if isinstance(c, Sheave)}
    out = []
    for column, i in enumerate(prescribed_idx):
        exc = case.excitations[i]
        if not isinstance(exc, RotationExcitation):
            continue
        weights = {id(p): reduction.R[list(p.dofs), column] for p in parts}
        out.append(Drive(sheaves[exc.sheave].id, column, *_rows(parts, reduction, weights)))
    return tuple(out)


def contacts(ropes, parts, reduction, dofs) -> tuple[Contact, ...]:
    """The :class:`Contact` of every guide rope ``(spans, body, point)`` (from
    :func:`sdsm.assembly.guides.guiding_ropes`) whose spans have far-end coordinates.

    The spans' own equations (their blocks only) at their far-end coordinates ``q_e`` (lateral
    end displacement ``s q_e``, ``s = +-1``) have the residual ``r = M Q'' + G Q' + K Q - F``
    that the rest of the system balances: by virtual work ``s r`` is the lateral force on the
    rope's end, exerted by whatever holds it there (the rigid join to the conveyance, or the
    shoe spring and damper; the join between the two spans' ends is internal and cancels in the
    sum over both spans). The conveyance feels the opposite force. A span without an end
    coordinate (``discretization: assumed_modes``) gets no contact force."""
    out = []
    for spans, body, point in ropes:
        ends = [dofs.maps.get((f"{s}.end", "lateral"), {}) for s in spans]
        if any(len(e) != 1 for e in ends):
            continue
        weight = {i: c for e in ends for i, c in e.items()}
        weights = {id(p): np.array([weight.get(i, 0.0) for i in p.dofs]) for p in parts
                   if p.name in spans}
        out.append(Contact(body, point, tuple(spans), *_rows(parts, reduction, weights)))
    return tuple(out)


def end_moments(distributed, parts, reduction, beams) -> tuple[EndMoment, ...]:
    """The :class:`EndMoment` at both ends of every beam in ``beams`` (ids) that has end-slope
    coordinates.

    Why: the moment ``EI w''`` of the expansion at a clamped end converges slowly when the
    end's boundary layer is not in the span (a length that changes during the run, see
    :mod:`sdsm.basis.boundary_layer`), while the reaction at the slope coordinate converges
    with the square of the approximation error, as a finite-element code's support reactions
    do. The beam's own equations (its blocks only) at its end-slope coordinate ``s`` have the
    residual ``r = M Q'' + G Q' + K Q - F`` that the rest of the system (the clamp, the body
    of a ``slope_join``) balances; the clamped solution's weak form gives
    ``r = -M(0) dw_x(0)/ds`` at the start and ``r = M(l) dw_x(l)/ds`` at the end, where
    ``dw_x/ds`` is ``1 / l`` for the basis coordinate ``dw/dxi`` and 1 for a physical slope.
    Galerkin orthogonality makes the error of ``r`` the product of the solution's error and
    that of the span's best approximation of the slope function in the energy norm."""
    from sdsm.components.beam import Beam

    out = []
    for comp in distributed.values():
        labels = getattr(comp.basis, "boundary_labels", ())
        if comp.id not in beams or not isinstance(comp, Beam) or "start_slope" not in labels:
            continue
        for end, k in (("start", labels.index("start_slope")),
                       ("end", labels.index("end_slope"))):
            weights = {}
            for p in parts:
                if p.name == comp.id:
                    w = np.zeros(len(p.dofs))
                    w[k] = 1.0
                    weights[id(p)] = w
            out.append(EndMoment(comp, end, k in comp.physical_slopes,
                                 *_rows(parts, reduction, weights)))
    return tuple(out)


def torque_drives(case, signal, laws) -> tuple[tuple[str, object], ...]:
    """``((sheave id, law of its torque [N m]), ...)`` of the torque-driven sheaves, for their
    ``drive_torque`` output (the torque given)."""
    return tuple((e.sheave, signal(e.torque, laws)) for e in case.excitations
                 if getattr(e, "type", None) == "torque")


def nominal_inertia(case, sheave, dof: int, distributed: dict) -> Contribution | None:
    """The load ``-J alpha_nom(t)`` on the rotation ``dof`` of ``sheave`` (zero when frozen),
    or ``None`` when it has no rope."""
    nominal = _nominal(case, sheave, distributed)
    if nominal is None:
        return None
    factor, law = nominal
    scale = -sheave.inertia * factor

    def coefficients(t, frozen=False):
        value = 0.0 if frozen else scale * law.rows(t)[2]
        return [value]

    return Contribution(f"{sheave.id}.nominal_rotation", (dof,), F=(np.ones(1),),
                        coefficients=coefficients)



def _rows(parts, reduction, weights):
    """The rows ``w^T X T`` and ``w^T X R`` of every block, ``weights[id(part)]`` the weight
    ``w`` on the part's coordinates (zero for a part not in ``weights``: every part keeps its
    rows, so the rows line up with the model's coefficient vector)."""
    T, R = reduction.T, reduction.R
    nz, nl = T.shape[1], R.shape[1]
    kinds = []
    for kind in ("M", "G", "K"):
        T0, L0, Ts, Ls = np.zeros(nz), np.zeros(nl), [], []
        for p in parts:
            idx = list(p.dofs)
            rk, Tc, Rc = weights.get(id(p), np.zeros(len(idx))), T[idx], R[idx]
            for block in getattr(p, kind):
                row = rk @ block
                if p.coefficients is None:
                    T0 += row @ Tc
                    L0 += row @ Rc
                else:
                    Ts.append(row @ Tc)
                    Ls.append(row @ Rc)
        kinds.append(Rows(T0, np.array(Ts).reshape(len(Ts), nz), L0,
                          np.array(Ls).reshape(len(Ls), nl)))
    F0, F = 0.0, []
    for p in parts:
        rk = weights.get(id(p), np.zeros(len(p.dofs)))
        for vec in p.F:
            if p.coefficients is None:
                F0 += float(rk @ vec)
            else:
                F.append(float(rk @ vec))
    return (*kinds, F0, np.array(F))


def _nominal(case, sheave, distributed):
    """``(factor, law)`` of the nominal angular acceleration, from the first rope joined to a
    tangent point: ``alpha = side * orientation * dv/dt / R``."""
    for itf in case.interfaces:
        if not isinstance(itf, Join):
            continue
        for p, q in (itf.points, itf.points[::-1]):
            side = {f"{sheave.id}.left": 1.0, f"{sheave.id}.right": -1.0}.get(p)
            rope = distributed.get(q.partition(".")[0])
            if side is None or rope is None:
                continue
            law = rope.material if rope.material is not None else rope.length
            return side * rope.orientation_sign / sheave.radius, law
    return None
