"""Nonlinear holonomic matching conditions and planar rigid bodies in large rotation.

When a matching condition is nonlinear in the coordinates (a rigid body in large rotation, a
point on a rotating hub) the component equations and the conditions form differential-algebraic
equations (Zhu and Ren, SDSM Part I, J. Vib. Acoust. 135(5), 2013: they reduce to ODEs only
when the conditions are linear, :mod:`sdsm.assembly.constraints`). With ``q`` every component's
coordinates, ``g(q, t) = 0`` the ``m`` scalar conditions and ``J = dg/dq`` their Jacobian,

    M q'' = Q(t, q, q') - J^T lam,        g(q, t) = 0,

``lam`` the multipliers (the reactions of the joints). This module states the system: ``M``,
``Q``, ``g``, ``J`` and the acceleration-level right side ``gamma`` of ``J q'' = gamma``
(``g`` differentiated twice in time). :mod:`sdsm.solve.dae` integrates it on the null space
of ``J``.

Planar rigid body
-----------------
Coordinates ``(x, y, theta)``: the centre of mass in the plane [m] and the rotation [rad],
exact for any angle (no small-rotation linearization). A point fixed on the body at ``s``
(body frame, from the centre of mass) is at

    r_P = r + A(theta) s,      A = [[cos, -sin], [sin, cos]],

so ``dr_P/dtheta = E A s`` (``E`` the rotation by +90 degrees) and
``r_P'' = r'' + E A s theta'' - A s theta'^2``. The mass matrix ``diag(m, m, I)`` (``I``
about the centre of mass) is constant in these coordinates and gravity ``g`` gives
``Q = (m g_x, m g_y, 0)``, potential ``-m g . r``.

Revolute joint
--------------
A point ``s_i`` of body ``i`` coincides with a point ``s_j`` of body ``j`` (or a fixed point
``p`` of the ground): two rows

    g = r_i + A_i s_i - r_j - A_j s_j,
    J = [I, E A_i s_i | -I, -E A_j s_j],
    gamma = A_i s_i theta_i'^2 - A_j s_j theta_j'^2.

The force the joint exerts on body ``i`` is ``-lam`` (on ``j``: ``+lam``) [N].

A ground point may move by a prescribed law (:class:`HubPoint`, a point on a hub turning by
``phi(t)``): the conditions then depend on time, ``g = r_i + A_i s_i - p(t)``, with
``g_t = -p'`` and ``gamma = A_i s_i theta_i'^2 + p''``.

Linear conditions
-----------------
``A q = b`` (rows of a linear interface among coordinates), ``J = A``, ``gamma = 0``: the
conditions the linear path eliminates once and for all, here for a model that mixes both
(and for the test that the two paths agree).

>>> import numpy as np
>>> bar = PlanarBody("bar", mass=2.0, inertia=2.0 / 12, points={"pivot": (-0.5, 0.0)})
>>> pin = Revolute("pin", ("bar", "pivot"), ("ground", (0.0, 0.0)))
>>> system = planar_system([bar], [pin], gravity=(0.0, -9.81))
>>> q = np.array([0.5, 0.0, 0.0])  # horizontal, pivot at the origin
>>> system.conditions(q, 0.0).tolist(), (system.jacobian(q, 0.0) + 0.0).tolist()
([0.0, 0.0], [[1.0, 0.0, 0.0], [0.0, 1.0, -0.5]])
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sdsm.errors import BuildError

GROUND = "ground"


@dataclass(frozen=True)
class PlanarBody:
    """A rigid body in the plane: ``mass`` [kg], ``inertia`` about its centre of mass
    [kg m^2], named ``points`` at body-frame offsets ``(s_x, s_y)`` [m] from it."""

    id: str
    mass: float
    inertia: float
    points: dict = field(default_factory=dict)
    key: tuple | None = None
    """The case key path of the body (for messages)."""


@dataclass(frozen=True)
class HubPoint:
    """A point of a hub turning by a prescribed angle: at ``centre + radius e^{i (phi(t) +
    phase)}`` [m] (complex plane ``x + i y``), ``angle`` a law whose ``evaluate(t)`` gives
    ``phi, phi', phi''`` [rad, rad/s, rad/s^2] as its first rows (:mod:`sdsm.laws`). As the
    ground side of a revolute joint it makes the conditions depend on time (rheonomic):
    ``g_t = -p'(t)`` and ``gamma`` gains ``p''(t)``."""

    centre: tuple
    radius: float
    angle: object
    phase: float = 0.0

    def motion(self, t: float) -> tuple[complex, complex, complex]:
        """``(p, p', p'')`` at ``t`` as complex numbers [m, m/s, m/s^2]."""
        phi, w, alpha = (float(v) for v in np.asarray(self.angle.evaluate(
            np.array([float(t)])), dtype=float)[:3, 0])
        arm = self.radius * np.exp(1j * (phi + self.phase))
        return (complex(*self.centre) + arm, 1j * w * arm, (1j * alpha - w * w) * arm)


@dataclass(frozen=True)
class Revolute:
    """A revolute joint between ``(body, point)`` and ``(body, point)``; the second may be
    ``("ground", (x, y))``, a fixed point [m], or ``("ground", HubPoint(...))``, a point moving
    by a prescribed law."""

    name: str
    first: tuple
    second: tuple
    key: tuple | None = None


@dataclass(frozen=True)
class LinearCondition:
    """``A q = b``: ``A`` ``(rows, n)`` on the system's coordinates, ``b`` ``(rows,)``."""

    name: str
    A: np.ndarray
    b: np.ndarray
    key: tuple | None = None


@dataclass(frozen=True)
class LinearForces:
    """``Q = F - K q - C q'`` on the coordinates (springs and dampers along coordinates,
    constant loads); potential ``q^T K q / 2 - F^T q``."""

    K: np.ndarray
    C: np.ndarray
    F: np.ndarray


def _rot(theta):
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class _Ref:
    """One side of a revolute joint, resolved: the body's first coordinate (None: ground) and
    the body-frame offset (ground: the fixed point)."""

    col: int | None
    s: np.ndarray
    body: str


@dataclass(frozen=True)
class NonlinearSystem:
    """``M q'' = Q(t, q, q') - J^T lam``, ``g(q, t) = 0`` (module doc).

    ``labels`` name the coordinates (``bar.x``, ``bar.y``, ``bar.theta``); ``row_names`` and
    ``row_bodies`` give, per scalar condition, the joint (key path or name) it belongs to and
    the bodies it binds (for the messages of a condition that cannot be met or a singular
    configuration).
    """

    name: str
    labels: tuple
    M: np.ndarray
    bodies: tuple
    joints: tuple
    linear: tuple = ()
    gravity: tuple = (0.0, 0.0)
    forces: LinearForces | None = None
    row_names: tuple = ()
    row_bodies: tuple = ()
    refs: tuple = ()
    weight: np.ndarray | None = None
    """Gravity on the coordinates, ``(m g_x, m g_y, 0)`` per body [N]."""
    kin: object = None
    """The joints as arrays (:class:`_Kinematics`), built by :func:`planar_system`."""
    t_span: tuple = (0.0, 1.0)
    meta: object = None
    """Run settings (:class:`sdsm.assembly.model.RunInfo`), when built from a case."""
    start: object = None
    """The start configuration a case gives (:class:`sdsm.assembly.planar.PlanarStart`)."""
    warnings: tuple = ()
    """Plausibility warnings (none yet for planar bodies)."""
    moving: tuple = ()
    """``(joint, sign, HubPoint)`` of the joints to a moving ground point (rheonomic)."""
    mass_diagonal: np.ndarray | None = None
    """The diagonal of ``M`` when ``M`` is diagonal (planar bodies: ``m, m, I`` each)."""

    @property
    def components(self) -> tuple:
        """Distributed components (none on the DAE path yet; what the writer and the
        configuration check iterate)."""
        return ()

    @property
    def rotating(self) -> tuple:
        """Rotating Timoshenko beams (none on the DAE path)."""
        return ()

    @property
    def plates(self) -> tuple:
        """Plates and membranes (none on the DAE path)."""
        return ()

    @property
    def n(self) -> int:
        """Coordinates (all of them: the independent velocities change along the motion)."""
        return self.M.shape[0]

    @property
    def m(self) -> int:
        """Scalar conditions (redundant ones included)."""
        return len(self.row_names)

    def _sides(self, q):
        """Every joint side's ``A s`` at ``q`` as complex numbers ``a_x + i a_y`` ``(k,)``
        (``A(theta) s = exp(i theta) (s_x + i s_y)``: one exponential for the rotation)."""
        k = self.kin
        return np.exp(1j * q[k.theta]) * k.sc

    def conditions(self, q: np.ndarray, t: float) -> np.ndarray:
        """``g(q, t)`` ``(m,)`` [m for joints, the units of ``b`` for linear rows]."""
        k = self.kin
        pos = k.S @ (self._sides(q) + q[k.cols] + 1j * q[k.cols + 1]) - k.ground_c
        if self.moving:
            pos = pos + self._moving(t, 0)
        g = np.empty(self.m)
        r = 2 * len(self.refs)
        g[0:r:2] = pos.real
        g[1:r:2] = pos.imag
        for lc in self.linear:
            rows = lc.A.shape[0]
            g[r: r + rows] = lc.A @ q - lc.b
            r += rows
        return g

    def jacobian(self, q: np.ndarray, t: float) -> np.ndarray:
        """``J = dg/dq`` ``(m, n)``."""
        return self._jacobian(self._sides(q))

    def _jacobian(self, a):
        # the translational entries and the linear rows are constant (kin.J0); only the
        # theta columns, d(A s)/dtheta = E A s = (-a_y, a_x), change with q
        k = self.kin
        J = k.J0.copy()
        flat = J.reshape(-1)
        signed = k.sign * a
        flat[k.at_x] = -signed.imag
        flat[k.at_y] = signed.real
        return J

    def velocity_terms(self, q: np.ndarray, qd: np.ndarray, t: float):
        """``(J, gamma)`` together (one evaluation of the joint sides)."""
        k = self.kin
        a = self._sides(q)
        w = qd[k.theta]
        acc = k.S @ (a * (w * w))
        if self.moving:
            acc = acc - self._moving(t, 2)
        g = np.zeros(self.m)
        r = 2 * len(self.refs)
        g[0:r:2] = acc.real
        g[1:r:2] = acc.imag
        return self._jacobian(a), g

    def rate(self, q: np.ndarray, t: float) -> np.ndarray:
        """``dg/dt`` at fixed ``q``: zero but for the joints to a moving ground point."""
        out = np.zeros(self.m)
        if self.moving:
            v = self._moving(t, 1)
            r = 2 * len(self.refs)
            out[0:r:2], out[1:r:2] = v.real, v.imag
        return out

    def _moving(self, t: float, order: int) -> np.ndarray:
        """Per joint, ``sign d^order p / dt^order`` of its moving ground points (complex):
        what they add to ``g`` (order 0), ``g_t`` (1) and ``-gamma`` (2)."""
        out = np.zeros(len(self.refs), dtype=complex)
        for joint, sign, hub in self.moving:
            out[joint] += sign * hub.motion(t)[order]
        return out

    def gamma(self, q: np.ndarray, qd: np.ndarray, t: float) -> np.ndarray:
        """``gamma`` of ``J q'' = gamma`` (``-J' q'``, module doc)."""
        return self.velocity_terms(q, qd, t)[1]

    def applied(self, t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """``Q(t, q, q')`` [N, N m]: gravity on every body and the linear forces."""
        if self.forces is None:
            return self.weight.copy()
        return self.weight + self.forces.F - self.forces.K @ q - self.forces.C @ qd

    def energy(self, q: np.ndarray, qd: np.ndarray) -> float:
        """Kinetic plus potential energy [J] (gravity and the linear springs; dampers and
        time-varying loads do work, so it is conserved only without them)."""
        E = 0.5 * qd @ self.M @ qd - self.weight @ q
        if self.forces is not None:
            E += 0.5 * q @ self.forces.K @ q - self.forces.F @ q
        return float(E)

    def point(self, q: np.ndarray, body: str, name: str) -> np.ndarray:
        """Position [m] of the point ``name`` of ``body`` at ``q``."""
        i = [b.id for b in self.bodies].index(body)
        s = np.asarray(self.bodies[i].points[name], dtype=float)
        return q[3 * i: 3 * i + 2] + _rot(q[3 * i + 2]) @ s


@dataclass(frozen=True)
class _Kinematics:
    """The body sides of every joint as arrays: side ``k`` is on the body whose ``x`` is
    coordinate ``cols[k]`` (``theta[k] = cols[k] + 2``), at offset ``(sx[k], sy[k])``, with
    ``sign[k]`` (+1 first, -1 second) in joint ``rows[k] / 2``; ``S`` ``(joints, sides)`` sums
    the sides of each joint and ``ground`` ``(joints, 2)`` holds the fixed points. ``J0`` is
    the constant part of the Jacobian (the translational entries and the linear rows);
    ``at_x``, ``at_y`` are the flat indices of the theta entries of each side's two rows."""

    cols: np.ndarray
    theta: np.ndarray
    sx: np.ndarray
    sy: np.ndarray
    sign: np.ndarray
    rows: np.ndarray
    S: np.ndarray
    ground: np.ndarray
    J0: np.ndarray
    at_x: np.ndarray
    at_y: np.ndarray
    sc: np.ndarray
    """The offsets as complex numbers ``s_x + i s_y``."""
    ground_c: np.ndarray
    """The fixed points as complex numbers."""

    @property
    def s(self) -> np.ndarray:
        """The offsets ``(k, 2)`` [m]."""
        return np.column_stack([self.sx, self.sy])


def _kinematics(refs, n: int, linear=()) -> _Kinematics:
    cols, s, sign, rows = [], [], [], []
    ground = np.zeros((len(refs), 2))
    for j, pair in enumerate(refs):
        for sg, ref in zip((1.0, -1.0), pair):
            if ref.col is None:
                ground[j] -= sg * ref.s
                continue
            cols.append(ref.col)
            s.append(ref.s)
            sign.append(sg)
            rows.append(2 * j)
    S = np.zeros((len(refs), len(cols)))
    for k, (row, sg) in enumerate(zip(rows, sign)):
        S[row // 2, k] = sg
    cols, rows = np.array(cols, dtype=int), np.array(rows, dtype=int)
    sign = np.array(sign, dtype=float)
    s = np.array(s, dtype=float).reshape(-1, 2)
    m = 2 * len(refs) + sum(np.atleast_2d(lc.A).shape[0] for lc in linear)
    J0 = np.zeros((m, n))
    np.add.at(J0, (rows, cols), sign)
    np.add.at(J0, (rows + 1, cols + 1), sign)
    r = 2 * len(refs)
    for lc in linear:
        A = np.atleast_2d(lc.A)
        J0[r: r + A.shape[0]] = A
        r += A.shape[0]
    return _Kinematics(cols, cols + 2, s[:, 0].copy(), s[:, 1].copy(), sign, rows, S, ground,
                       J0, rows * n + cols + 2, (rows + 1) * n + cols + 2,
                       s[:, 0] + 1j * s[:, 1], ground[:, 0] + 1j * ground[:, 1])


def planar_system(bodies, joints, *, gravity=(0.0, 0.0), linear=(), forces=None,
                  name: str = "planar", t_span=(0.0, 1.0), meta=None) -> NonlinearSystem:
    """The :class:`NonlinearSystem` of planar ``bodies`` (coordinates ``(x, y, theta)`` each,
    in order) joined by revolute ``joints``, with ``linear`` conditions and ``forces`` on the
    same coordinates.

    Raises
    ------
    BuildError
        A joint naming a body or point that does not exist, or a body joined to itself.
    """
    bodies = tuple(bodies)
    index = {b.id: 3 * i for i, b in enumerate(bodies)}
    labels = tuple(f"{b.id}.{c}" for b in bodies for c in ("x", "y", "theta"))
    M = np.diag([v for b in bodies for v in (b.mass, b.mass, b.inertia)]).astype(float)
    refs, row_names, row_bodies, moving = [], [], [], []
    for joint in joints:
        pair = []
        for side in (joint.first, joint.second):
            body, point = side
            if body == GROUND:
                if isinstance(point, HubPoint):
                    moving.append((len(refs), 1.0 if not pair else -1.0, point))
                    point = (0.0, 0.0)
                pair.append(_Ref(None, np.asarray(point, dtype=float), GROUND))
                continue
            if body not in index:
                raise BuildError(f"joint '{joint.name}' names body '{body}', which is not a "
                                 "planar body", key=joint.key)
            spec = next(b for b in bodies if b.id == body)
            if point is None:
                s = (0.0, 0.0)
            elif point in spec.points:
                s = spec.points[point]
            else:
                raise BuildError(f"joint '{joint.name}' names point '{body}.{point}'; body "
                                 f"'{body}' has points {sorted(spec.points) or 'none'}",
                                 key=joint.key)
            pair.append(_Ref(index[body], np.asarray(s, dtype=float), body))
        if pair[0].body == pair[1].body:
            raise BuildError(f"joint '{joint.name}' joins body '{pair[0].body}' to itself",
                             key=joint.key)
        refs.append(tuple(pair))
        names = tuple(r.body for r in pair if r.body != GROUND)
        row_names += [joint.key or joint.name] * 2
        row_bodies += [names] * 2
    for lc in linear:
        rows = np.atleast_2d(lc.A).shape[0]
        row_names += [lc.key or lc.name] * rows
        row_bodies += [()] * rows
    return NonlinearSystem(name=name, labels=labels, M=M, bodies=bodies, joints=tuple(joints),
                           linear=tuple(linear), gravity=tuple(map(float, gravity)),
                           forces=forces, row_names=tuple(row_names),
                           row_bodies=tuple(row_bodies), refs=tuple(refs),
                           kin=_kinematics(refs, M.shape[0], linear), weight=np.array(
                               [v for b in bodies for v in (b.mass * float(gravity[0]),
                                                            b.mass * float(gravity[1]), 0.0)]),
                           t_span=tuple(t_span), meta=meta, moving=tuple(moving),
                           mass_diagonal=np.diag(M).copy())


__all__ = ["GROUND", "HubPoint", "LinearCondition", "LinearForces", "NonlinearSystem", "PlanarBody",
           "Revolute", "planar_system"]
