"""The DAE path: nonlinear matching conditions integrated on the null space of their Jacobian.

The system (:class:`sdsm.assembly.nonlinear.NonlinearSystem`)

    M q'' = Q(t, q, q') - J^T lam,     g(q, t) = 0,     J = dg/dq,

is an index-3 DAE. Differentiated twice, the conditions give ``J q'' = gamma`` (velocity
level: ``J q' + g_t = 0``). The null-space method (Kamiya and Yamashita; Kamiya, Sawada and
Furusawa, the null space matrix of the constraint Jacobian applied to four-bar linkages)
eliminates ``lam`` and the dependent velocities: with ``N`` an orthonormal basis of the null
space of ``J`` (``J N = 0``, ``n - r`` columns for a Jacobian of rank ``r``) every admissible
velocity is ``q' = N v + w_1`` (``w_1`` the minimum-norm solution of ``J w_1 = -g_t``) and
every admissible acceleration ``q'' = N v' + w`` (``J w = gamma``, ``w`` of minimum norm).
Projecting the equations of motion onto ``N`` (virtual displacements ``dq = N dv``, on which
``J^T lam`` does no work) gives the reduced equations on the independent velocities ``v``,

    N^T M N v' = N^T (Q - M w),

so ``q'' = w + N (N^T M N)^-1 N^T (Q - M w)``, unique even when conditions are redundant
(``J`` with more rows than its rank, a parallelogram linkage with a third crank); the
multipliers ``lam`` are then the minimum-norm solution of ``J^T lam = Q - M q''`` (redundant
joints share the reaction; rigid-body mechanics alone cannot split it).

``N`` comes from a QR decomposition of ``J^T`` with column pivoting, ``J^T P = [Q_1 Q_2] R``:
``N = Q_2``, the rank ``r`` from the diagonal of ``R`` (the same rank decision as the linear
elimination, :func:`sdsm.assembly.constraints.eliminate`), defined whatever the redundancy.
A QR decomposition taken at each configuration gives *a* basis of the null space, its columns
free up to an orthogonal transformation; Kamiya's point is that ``N`` must be continuous along
the motion. The rule here: the new basis is rotated onto the previous one,
``N = Q_2 W`` with ``W`` the orthogonal factor of ``Q_2^T N_prev`` (the orthogonal Procrustes
solution, ``W = U V^T`` from the SVD ``Q_2^T N_prev = U S V^T``), which for one degree of
freedom is the sign choice ``N^T N_prev > 0``. The accelerations above do not depend on the
choice of basis (``N (N^T M N)^-1 N^T`` is invariant); the continuity matters for the
independent velocities ``v = N^T q'`` reported and for the detection of a singular
configuration (below).

Integration and drift
---------------------
:class:`ProjectedRK45` integrates ``y = [q, q']``, ``y' = [q', q''(t, q, q')]`` by the
Dormand-Prince 5(4) pair (scipy's ``RK45`` tableau, the same local error control) and after
every accepted step projects the state back onto the constraint manifold (coordinate
projection; Eich, SIAM J. Numer. Anal. 30, 1993; Hairer, Lubich and Wanner, Geometric
Numerical Integration, sec. IV.4): Gauss-Newton on ``g(q, t) = 0`` with minimum-norm
corrections ``dq = -J^+ g`` (the dependent coordinates follow the independent motion) until
``|g| <= residual_tol``, then ``q' <- q' - J^+ (J q' + g_t)``. The drift removed is of the
order of the step's local error, so the projection keeps the order of the scheme; the
conditions hold to ``residual_tol`` at every step and at every output time (the dense output,
a quintic Hermite interpolant of ``q, q', q''`` at the ends of the step, is projected too).
The Gauss-Newton iterations keep the factors of ``J`` at the step's end while the residual
falls at least tenfold per iteration (the chord method), and the stage evaluations inside a
step keep the rank ``r`` decided at its projected start: off the manifold by the drift, a
redundant condition is dependent only up to the drift, which the diagonal of ``R`` could count
as an independent one.

Singular configurations
-----------------------
A configuration where ``J`` loses rank (a four-bar linkage at a toggle position, a
parallelogram whose cranks line up with the coupler) leaves ``q''`` undefined. The run stops
with :class:`~sdsm.errors.PhysicsError` naming the time and the bodies when the rank of ``J``
changes, when the ratio of the smallest to the largest retained diagonal of ``R`` falls below
``singular_tol``, or when the motion passes through a rank loss between two steps: the sign of
``det [J_s; N^T]`` (``J_s`` the ``r`` rows the pivoted QR chose at the start, ``N`` the
continuous basis) changes there (the test of a bifurcation point in continuation methods,
Allgower and Georg, Introduction to Numerical Continuation Methods, sec. 8.1); the zero is
located by bisection on the dense output and the full ``J`` checked there (a sign change that
only the chosen rows see, with ``J`` of full rank, re-chooses the rows and goes on).
The bodies named are those of the joints with the largest weight in the left singular vector
of the vanishing singular value.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from sdsm.assembly.planar import check_start, length_scale
from sdsm.errors import BuildError, Interrupted, PhysicsError, key_text

RANK_TOL = 1e-10
"""Relative size of a diagonal of ``R`` below which a condition counts as redundant [-]."""
SINGULAR_TOL = 1e-8
"""Smallest ratio of the retained diagonals of ``R`` before a configuration is singular [-]."""


def _rank(diag: np.ndarray, tol: float = RANK_TOL) -> int:
    diag = np.abs(diag)
    return int(np.count_nonzero(diag > tol * max(diag[0], 1.0))) if diag.size else 0


_LAPACK: dict = {}


def _lapack(name: str):
    """A LAPACK routine of scipy, called directly: scipy.linalg's checks cost as much as the
    factorizations of these small matrices, done at every evaluation (scipy imported on first
    use, so loading a case never imports it)."""
    if not _LAPACK:
        from scipy.linalg import lapack

        _LAPACK.update(dgeqp3=lapack.dgeqp3, dorgqr=lapack.dorgqr, dtrtrs=lapack.dtrtrs,
                       dposv=lapack.dposv)
    return _LAPACK[name]


@dataclass
class Factor:
    """The pivoted QR factors of ``J^T`` at one configuration: ``J^T[:, piv] = Qf R``,
    rank ``r``; ``N = Qf[:, r:]`` (not yet aligned), ``R11`` the leading ``r x r`` block."""

    Qf: np.ndarray
    R: np.ndarray
    piv: np.ndarray
    rank: int
    R11: np.ndarray | None = None
    rows: np.ndarray | None = None
    J: np.ndarray | None = None
    """The Jacobian factored."""

    @classmethod
    def of(cls, J: np.ndarray, rank: int | None = None) -> "Factor":
        """The factors of ``J^T``; ``rank``: the rank decided at a configuration on the
        conditions (module doc), else from the diagonal of ``R``."""
        n, m = J.shape[1], J.shape[0]
        if m == 0:
            return cls(np.eye(n), np.zeros((n, 0)), np.zeros(0, dtype=int), 0)
        qr, jpvt, tau, _, info = _lapack("dgeqp3")(J.T)
        k = min(n, m)
        full = np.zeros((n, n), order="F")
        full[:, :k] = qr[:, :k]
        Qf = _lapack("dorgqr")(full, tau, overwrite_a=1)[0]
        R = qr[:k]  # below the diagonal: the reflectors, never read (upper-triangular solves)
        piv = jpvt - 1
        r = _rank(R.diagonal()) if rank is None else rank
        return cls(Qf, R, piv, r, np.asfortranarray(R[:r, :r]), piv[:r], J)

    @property
    def null(self) -> np.ndarray:
        return self.Qf[:, self.rank:]

    @property
    def ratio(self) -> float:
        """``|R_rr| / |R_11|``: how far the retained conditions are from a rank loss."""
        if self.rank == 0:
            return 1.0
        d = np.abs(self.R.diagonal())
        return float(d[self.rank - 1] / d[0])

    def min_norm(self, c: np.ndarray) -> np.ndarray:
        """The minimum-norm ``w`` with ``J w = c`` for a consistent ``c`` (the first ``r``
        pivoted rows fix it: ``w = Q_1 R_11^-T c[piv[:r]]``)."""
        r = self.rank
        if r == 0:
            return np.zeros(self.Qf.shape[0])
        y, _ = _lapack("dtrtrs")(self.R11, c[self.rows], lower=0, trans=1)
        return self.Qf[:, :r] @ y


def align(N: np.ndarray, previous: np.ndarray | None) -> np.ndarray:
    """``N W`` with ``W`` orthogonal, closest to ``previous`` (the continuity rule of the
    module doc: the orthogonal Procrustes rotation of ``N`` onto ``previous``).

    >>> N = np.array([[0.6], [-0.8]])
    >>> align(N, np.array([[-0.5], [0.86]])).ravel().tolist()
    [-0.6, 0.8]
    """
    if previous is None or previous.shape != N.shape or N.shape[1] == 0:
        return N
    if N.shape[1] == 1:  # one degree of freedom: W = sign(N^T N_prev)
        return -N if float(N[:, 0] @ previous[:, 0]) < 0.0 else N
    u, _, vt = np.linalg.svd(N.T @ previous)
    return N @ (u @ vt)


def accelerations(system, t: float, q: np.ndarray, qd: np.ndarray, load=None,
                  factor: Factor | None = None, rank: int | None = None):
    """``(q'', factor)``: the accelerations of the reduced equations (module doc) and the QR
    factors of ``J^T`` they used (``factor``: those already taken at this ``q``; ``rank``: the
    rank to use, :meth:`Factor.of`)."""
    J, gamma = system.velocity_terms(q, qd, t)
    F = Factor.of(J, rank) if factor is None else factor
    Q = system.applied(t, q, qd)
    if load is not None:
        Q = Q + load
    w = F.min_norm(gamma)
    N = F.null
    diagonal = system.mass_diagonal
    NtM = N.T * diagonal if diagonal is not None else N.T @ system.M
    A = NtM @ N
    b = N.T @ Q - NtM @ w
    k = A.shape[0]
    if k == 1 and A[0, 0] > 0.0:
        return w + N[:, 0] * (float(b[0]) / float(A[0, 0])), F
    if k == 0:
        return w, F
    _, v, info = _lapack("dposv")(A, b)
    if info != 0:  # N^T M N is positive definite for a positive definite M
        raise PhysicsError(f"reduced mass matrix not positive definite at t = {t:.6g} s",
                           time=t)
    return w + N @ v, F


def multipliers(system, t: float, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray):
    """``lam``, the minimum-norm solution of ``J^T lam = Q - M q''`` [N for joints]."""
    J = system.jacobian(q, t)
    if J.shape[0] == 0:
        return np.zeros(0)
    b = system.applied(t, q, qd) - system.M @ qdd
    return np.linalg.lstsq(J.T, b, rcond=RANK_TOL)[0]


def residual_tol(system) -> float:
    """The tolerance [m] the conditions are projected to: ``1e-12`` times the largest joint
    offset (at least 1 m), far below the ``1e-9`` the issue asks and above round-off."""
    return 1e-12 * length_scale(system)


def project(system, t: float, q: np.ndarray, qd: np.ndarray, tol: float | None = None,
            iterations: int = 20):
    """``(q, q', steps)`` on the manifold: Gauss-Newton ``q <- q - J^+ g`` until
    ``max |g| <= tol``, then the velocities onto ``J q' + g_t = 0`` (module doc).

    Raises PhysicsError when Gauss-Newton does not converge (the conditions cannot be met near
    ``q``: a singular or unreachable configuration)."""
    return _project(system, t, q, qd, tol, iterations)[:3]


def _project(system, t, q, qd, tol=None, iterations=20, factor=None):
    """:func:`project`, with the residual before it and the factors of ``J^T`` after it.

    ``factor``: those of ``J^T`` at the given ``q`` when already taken (the last stage of the
    step). The iterations keep one factorization while the residual falls tenfold or more
    each time (the chord method; the drift of a step is small, so it converges in two or three)
    and take a new one when it does not."""
    q, qd = np.array(q, dtype=float), np.array(qd, dtype=float)
    if system.m == 0:
        return q, qd, 0, 0.0, None
    tol = residual_tol(system) if tol is None else tol
    first = previous = None
    F = factor
    for k in range(iterations):
        g = system.conditions(q, t)
        size = float(np.abs(g).max())
        first = size if first is None else first
        if size <= tol:
            break
        if F is None or (previous is not None and size > 0.1 * previous):
            F = Factor.of(system.jacobian(q, t))
        previous = size
        q -= F.min_norm(g)
    else:
        worst = int(np.argmax(np.abs(g)))
        raise PhysicsError(f"the matching conditions cannot be met at t = {t:.6g} s (residual "
                           f"{np.abs(g).max():.3g} of {_row_name(system, worst)} after "
                           f"{iterations} projections)", time=t)
    J = system.jacobian(q, t)
    F = Factor.of(J)
    qd -= F.min_norm(J @ qd + system.rate(q, t))
    return q, qd, k, first, F


def _row_name(system, row: int) -> str:
    name = system.row_names[row]
    return f"'{key_text(name) if isinstance(name, tuple) else name}'"


def consistent_start(system, t0: float, q0, qd0):
    """The start ``(q, q')`` on the manifold, from the configuration given: refused by
    :func:`sdsm.assembly.planar.check_start` (a BuildError naming every violated joint and its
    residual [m]) when the conditions do not hold there, else projected (:func:`project`)."""
    q0, qd0 = np.asarray(q0, dtype=float), np.asarray(qd0, dtype=float)
    if system.m == 0:
        return q0, qd0
    check_start(system, t0, q0)
    q, qd, _ = project(system, t0, q0, qd0)
    return q, qd


def singular_error(system, t: float, q: np.ndarray, why: str) -> PhysicsError:
    """The error of a singular configuration at ``t``: the bodies of the joints that carry
    the vanishing singular value of ``J``."""
    J = system.jacobian(q, t)
    u, s, _ = np.linalg.svd(J)
    r = max(1, min(_rank(np.sqrt(np.abs(np.linalg.eigvalsh(J @ J.T)))[::-1]), len(s)))
    weight = np.abs(u[:, min(r, len(s)) - 1])
    rows = np.nonzero(weight >= 0.2 * weight.max())[0]
    bodies = sorted({b for i in rows for b in system.row_bodies[i]})
    joints = list(dict.fromkeys(_row_name(system, i) for i in rows))
    exc = PhysicsError(f"singular configuration at t = {t:.6g} s ({why}): the conditions of "
                       f"{', '.join(joints)} lose rank; bodies {', '.join(bodies) or '-'}",
                       time=t, component=bodies[0] if bodies else None)
    exc.bodies = tuple(bodies)
    return exc


# --------------------------------------------------------------------------- integrator
class _Linear:
    """A linear :class:`~sdsm.assembly.model.Model` seen as a system without conditions: its
    independent coordinates ``z`` are the coordinates, ``z''`` from its kernel."""

    m = 0

    def __init__(self, model, load):
        self.model, self.n, self.load = model, model.n, load

    def acceleration(self, t, y):
        return self.model.kernel.acceleration(t, y, self.load)


class _Nonlinear:
    def __init__(self, system, load):
        self.system, self.n, self.m = system, system.n, system.m
        self.load = None if load is None else np.asarray(load, dtype=float)
        self.factors = 0

    rank = None
    """The rank decided at the last projected configuration: the stage evaluations of a step,
    slightly off the conditions, keep it (a redundant condition there is dependent only to
    the drift, which a rank decided from ``R`` alone could count as independent)."""

    def acceleration(self, t, y, factor=None):
        n = self.n
        self.factors += factor is None
        acc, self.last = accelerations(self.system, t, y[:n], y[n:], self.load, factor,
                                       self.rank)
        return acc


@dataclass
class _Watch:
    """What the singular-configuration test carries from step to step."""

    rank: int
    rows: np.ndarray
    N: np.ndarray
    sign: float
    drift: float = 0.0
    residual: float = 0.0
    projections: int = 0
    ratio_min: float = 1.0
    history: list = field(default_factory=list)


def _hermite(s: np.ndarray, h: float, y0, f0, y1, f1, n):
    """Quintic Hermite interpolant of ``q`` (values, rates, accelerations at the two ends) and
    its derivative, at ``s = (t - t0) / h`` in ``[0, 1]``; returns ``(q, q')`` ``(k, n)``."""
    s = np.asarray(s, dtype=float)[:, None]
    s2, s3, s4, s5 = s ** 2, s ** 3, s ** 4, s ** 5
    q0, v0, a0 = y0[:n], f0[:n], f0[n:]
    q1, v1, a1 = y1[:n], f1[:n], f1[n:]
    h00 = 1 - 10 * s3 + 15 * s4 - 6 * s5
    h10 = s - 6 * s3 + 8 * s4 - 3 * s5
    h20 = 0.5 * (s2 - 3 * s3 + 3 * s4 - s5)
    h01 = 10 * s3 - 15 * s4 + 6 * s5
    h11 = -4 * s3 + 7 * s4 - 3 * s5
    h21 = 0.5 * (s3 - 2 * s4 + s5)
    d00 = -30 * s2 + 60 * s3 - 30 * s4
    d10 = 1 - 18 * s2 + 32 * s3 - 15 * s4
    d20 = 0.5 * (2 * s - 9 * s2 + 12 * s3 - 5 * s4)
    d11 = -12 * s2 + 28 * s3 - 15 * s4
    d21 = 0.5 * (3 * s2 - 8 * s3 + 5 * s4)
    q = h00 * q0 + h10 * h * v0 + h20 * h * h * a0 + h01 * q1 + h11 * h * v1 + h21 * h * h * a1
    v = (d00 * (q0 - q1) / h + d10 * v0 + d20 * h * a0 + d11 * v1 + d21 * h * a1)
    return q, v


class ProjectedRK45:
    """``dae_RK45``: the Dormand-Prince 5(4) pair on ``y = [q, q']`` with the null-space
    accelerations and the coordinate projection after every step (module doc); the integrator
    contract of :mod:`sdsm.solve.integrators`, items 1-6.

    ``model`` is a :class:`~sdsm.assembly.nonlinear.NonlinearSystem` (``y`` is then
    ``[q, q']`` on every coordinate: the null space changes along the motion, so no fixed
    subset of coordinates is independent) or a linear :class:`~sdsm.assembly.model.Model`
    (no conditions left: ``y = [z, z']`` and the scheme is plain Dormand-Prince).
    """

    SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0

    def __init__(self, model, settings, t0: float, y0, t_bound: float, *, grid=None,
                 span=None, first_step: float | None = None, load=None):
        import scipy.integrate

        tab = scipy.integrate.RK45
        self.A, self.B, self.C, self.E = tab.A, tab.B, tab.C, tab.E
        nonlinear = hasattr(model, "jacobian")
        self.dyn = _Nonlinear(model, load) if nonlinear else _Linear(model, load)
        self.system = model if nonlinear else None
        n = self.dyn.n
        self.n = n
        self.rtol, self.atol = float(settings.rtol), float(settings.atol)
        self.max_step = np.inf if settings.max_step is None else float(settings.max_step)
        self.t = self.t_old = float(t0)
        self.t_bound = float(t_bound)
        y = np.array(y0, dtype=float)[: 2 * n]
        self.nfev = self.njev = self.nlu = self.nsteps = 0
        self.watch = None
        if self.system is not None:
            self.tol = residual_tol(model)
            q, qd, _ = project(model, self.t, y[:n], y[n:], self.tol)
            y = np.concatenate([q, qd])
            F = Factor.of(model.jacobian(q, self.t))
            self.watch = _Watch(F.rank, np.sort(F.piv[:F.rank]), F.null, 0.0,
                                ratio_min=F.ratio)
            self.dyn.rank = F.rank
            self.watch.sign = self._sign(q, F.null)
        self.y = y
        self.f = self._fun(self.t, y)
        self.y_old, self.f_old = y, self.f
        self.status = "running" if self.t < self.t_bound else "finished"
        self.h_abs = (min(first_step, self.max_step) if first_step is not None
                      else self._initial_step())

    # the right-hand side -------------------------------------------------------------
    def _fun(self, t, y, factor=None):
        self.nfev += 1
        acc = (self.dyn.acceleration(t, y) if factor is None
               else self.dyn.acceleration(t, y, factor))
        return np.concatenate([y[self.n:], acc])

    def _norm(self, x):
        return float(np.sqrt(np.mean(x * x))) if x.size else 0.0

    def _initial_step(self) -> float:
        """Hairer, Norsett and Wanner's starting step (Solving ODEs I, sec. II.4)."""
        span = self.t_bound - self.t
        if span <= 0:
            return 0.0
        scale = self.atol + np.abs(self.y) * self.rtol
        d0, d1 = self._norm(self.y / scale), self._norm(self.f / scale)
        h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
        h0 = min(h0, span)
        f1 = self._fun(self.t + h0, self.y + h0 * self.f)
        d2 = self._norm((f1 - self.f) / scale) / h0
        h1 = (max(1e-6, h0 * 1e-3) if d1 <= 1e-15 and d2 <= 1e-15
              else (0.01 / max(d1, d2)) ** (1 / 5))
        return min(100 * h0, h1, self.max_step, span)

    # contract item 2 -----------------------------------------------------------------
    def step(self) -> str | None:
        if self.status != "running":
            raise RuntimeError("step() of a finished or failed integrator")
        t, y, f = self.t, self.y, self.f
        h_abs = min(self.h_abs, self.max_step)
        min_step = 10 * np.abs(np.nextafter(t, np.inf) - t)
        rejected = False
        K = np.empty((7, y.size))
        while True:
            if h_abs < min_step:
                self.status = "failed"
                return f"step size {h_abs:.3g} s fell below the smallest step at t = {t:.6g} s"
            t_new = min(t + h_abs, self.t_bound)
            h = t_new - t
            K[0] = f
            for s in range(1, 6):
                K[s] = self._fun(t + self.C[s] * h, y + h * (K[:s].T @ self.A[s, :s]))
            y_new = y + h * (K[:6].T @ self.B)
            K[6] = self._fun(t_new, y_new)
            scale = self.atol + np.maximum(np.abs(y), np.abs(y_new)) * self.rtol
            err = self._norm(h * (K.T @ self.E) / scale)
            if err < 1.0:
                factor = (self.MAX_FACTOR if err == 0 else
                          min(self.MAX_FACTOR, self.SAFETY * err ** -0.2))
                if rejected:
                    factor = min(1.0, factor)
                h_next = h_abs * factor
                break
            h_abs *= max(self.MIN_FACTOR, self.SAFETY * err ** -0.2)
            rejected = True
        f_new = K[6]
        if self.system is not None:
            n = self.n
            q, qd, k, drift, F = _project(self.system, t_new, y_new[:n], y_new[n:], self.tol,
                                          factor=self.dyn.last)
            self.watch.drift = max(self.watch.drift, drift)
            self.watch.projections += k
            y_new = np.concatenate([q, qd])
            self.dyn.factors += 1
            f_new = self._fun(t_new, y_new, F)
        self.t_old, self.y_old, self.f_old = t, y, f
        self.t, self.y, self.f = t_new, y_new, f_new
        self.h_abs = h_next
        self.nsteps += 1
        if self.system is not None:
            self.nlu = self.dyn.factors
            self._check_singular()
        if self.t >= self.t_bound:
            self.status = "finished"
        return None

    # contract item 5 -----------------------------------------------------------------
    def values(self, times) -> np.ndarray:
        """``[q; q']`` ``(2 n, k)`` at ``times`` in ``[t_old, t]``: the quintic Hermite
        interpolant, projected onto the conditions (module doc)."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        h = self.t - self.t_old
        if times.size == 0:
            return np.zeros((2 * self.n, 0))
        if h == 0:
            return np.repeat(self.y[:, None], times.size, axis=1)
        q, v = _hermite((times - self.t_old) / h, h, self.y_old, self.f_old, self.y, self.f,
                        self.n)
        out = np.hstack([q, v])
        for i, s in enumerate(times):
            if s == self.t:
                out[i] = self.y
            elif self.system is not None:
                qq, vv, _ = project(self.system, float(s), q[i], v[i], self.tol)
                out[i] = np.concatenate([qq, vv])
        if self.system is not None and out.shape[0]:
            n = self.n
            res = max(float(np.abs(self.system.conditions(row[:n], float(s))).max(initial=0.0))
                      for row, s in zip(out, times))
            self.watch.residual = max(self.watch.residual, res)
        return out.T

    # contract item 4 -----------------------------------------------------------------
    @property
    def state(self) -> np.ndarray:
        return np.array(self.y)

    # singular configurations ---------------------------------------------------------
    def _sign(self, q, N, J=None) -> float:
        J = (self.system.jacobian(q, self.t) if J is None else J)[self.watch.rows]
        return float(np.sign(np.linalg.det(np.vstack([J, N.T])))) if J.size else 1.0

    def _check_singular(self) -> None:
        w, system, n = self.watch, self.system, self.n
        q = self.y[:n]
        F = self.dyn.last  # the factors at the projected configuration
        w.ratio_min = min(w.ratio_min, F.ratio)
        if F.rank != w.rank:
            raise singular_error(system, self.t, q, f"the conditions' rank changed from "
                                 f"{w.rank} to {F.rank}")
        if F.ratio < SINGULAR_TOL:
            raise singular_error(system, self.t, q, f"conditioning {F.ratio:.3g} below "
                                 f"{SINGULAR_TOL:g}")
        N = align(F.null, w.N)
        sign = self._sign(q, N, F.J)
        if sign != w.sign and w.rank > 0:
            t_star, q_star = self._crossing(w)
            s = np.linalg.svd(system.jacobian(q_star, t_star), compute_uv=False)
            if s.size and s[min(w.rank, s.size) - 1] < 1e-6 * s[0]:
                raise singular_error(system, t_star, q_star, "the motion passes through a "
                                     "rank loss of the conditions")
            w.rows = np.sort(F.piv[:F.rank])  # only the chosen rows were singular
            sign = self._sign(q, N)
        w.N, w.sign = N, sign

    def _crossing(self, w):
        """The time and configuration inside the last step where ``det [J_s; N^T]`` vanishes
        (bisection on the dense output, 50 halvings; a point where the rank itself drops
        ends the search there)."""
        a, b = self.t_old, self.t
        q = self.y[:self.n]
        N_prev = w.N
        for _ in range(50):
            c = 0.5 * (a + b)
            q = self.values([c])[: self.n, 0]
            F = Factor.of(self.system.jacobian(q, c))
            if F.rank != w.rank:
                return c, q
            N = align(F.null, N_prev)
            if self._sign(q, N) == w.sign:
                a, N_prev = c, N
            else:
                b = c
        return 0.5 * (a + b), q

    def statistics(self) -> dict:
        """Solver statistics of the conditions: largest residual before projection
        (``drift_max``) and at the output times (``residual_max``) [m], Gauss-Newton
        projections, the smallest conditioning ratio met (``conditioning_min``) and the rank."""
        w = self.watch
        if w is None:
            return {}
        return dict(drift_max=w.drift, residual_max=w.residual, projections=w.projections,
                    conditioning_min=w.ratio_min, rank=w.rank, n_conditions=self.system.m,
                    n_independent=self.n - w.rank)



# --------------------------------------------------------------------------- a whole run
@dataclass(frozen=True)
class DaeResult:
    """A run of a :class:`~sdsm.assembly.nonlinear.NonlinearSystem` ``model`` at the output
    ``time`` [s]: every coordinate ``z = q`` ``(nt, n)`` [m, rad] and its rate ``zdot = q'``
    (on the DAE path the state is all of ``q``: no fixed subset is independent), the solver
    statistics (those of :meth:`ProjectedRK45.statistics` included). Derived at the same times:
    the accelerations ``qdd``, the multipliers ``lam`` ``(nt, m)`` [N] (the force of joint
    ``k`` on its first body is ``-lam[:, 2k:2k+2]``), the largest condition residual
    ``residual`` ``(nt,)`` [m] and the energy ``energy`` ``(nt,)`` [J].

    The interface of :class:`sdsm.solve.result.Result` the writer reads: ``coordinates()``,
    ``fields()`` (none: no distributed components), ``bodies()`` and ``series()`` (the joint
    forces and the conditions' residual and energy, ``/mechanism`` of the result file)."""

    model: object
    time: np.ndarray
    z: np.ndarray
    zdot: np.ndarray
    stats: dict = field(default_factory=dict)
    inputs: tuple = ()

    @property
    def system(self):
        return self.model

    @property
    def q(self) -> np.ndarray:
        return self.z

    @property
    def qd(self) -> np.ndarray:
        return self.zdot

    @functools.cached_property
    def _derived(self):
        system, n = self.model, self.model.n
        nt = self.time.size
        qdd, lam = np.empty((nt, n)), np.empty((nt, system.m))
        residual, energy = np.empty(nt), np.empty(nt)
        for k, t in enumerate(self.time.tolist()):
            q, qd = self.z[k], self.zdot[k]
            qdd[k] = accelerations(system, t, q, qd)[0]
            lam[k] = multipliers(system, t, q, qd, qdd[k])
            g = system.conditions(q, t)
            residual[k] = float(np.abs(g).max()) if g.size else 0.0
            energy[k] = system.energy(q, qd)
        return qdd, lam, residual, energy

    @property
    def qdd(self) -> np.ndarray:
        return self._derived[0]

    @property
    def lam(self) -> np.ndarray:
        return self._derived[1]

    @property
    def residual(self) -> np.ndarray:
        return self._derived[2]

    @property
    def energy(self) -> np.ndarray:
        return self._derived[3]

    def coordinates(self):
        """``(q, q', q'')`` ``(nt, n)`` each."""
        return self.z, self.zdot, self.qdd

    def fields(self, xi, coordinates=None) -> dict:
        """No distributed components on the DAE path yet: ``{}``."""
        return {}

    def end_moments(self, coordinates=None) -> dict:
        """No beams with end-slope coordinates on the DAE path: ``{}``."""
        return {}

    def plate_fields(self, grids: dict, coordinates=None) -> dict:
        """No plates or membranes on the DAE path: ``{}``."""
        return {}

    def bodies(self, coordinates=None) -> dict:
        """Per planar body: ``x`` and ``y`` (its centre of mass: ``position`` [m],
        ``velocity``, ``acceleration``) and ``rotation`` (``angle`` theta [rad],
        counterclockwise, exact for any angle; ``velocity``, ``acceleration``)."""
        q, qd, qdd = coordinates if coordinates is not None else self.coordinates()
        out = {}
        for i, body in enumerate(self.model.bodies):
            c = 3 * i
            out[body.id] = {
                axis: {"position" if axis != "rotation" else "angle": q[:, c + j],
                       "velocity": qd[:, c + j], "acceleration": qdd[:, c + j]}
                for j, axis in enumerate(("x", "y", "rotation"))}
        return out

    def series(self) -> tuple:
        """``(path, values, units, description)`` of the time series beyond the bodies':
        per joint its force on the first body, the conditions' largest residual and the
        energy."""
        out = []
        for k, joint in enumerate(self.model.joints):
            out.append((f"mechanism/joints/{joint.name}/force", -self.lam[:, 2 * k: 2 * k + 2],
                        "N", f"force (x, y) the joint '{joint.name}' exerts on its first body "
                        f"'{joint.first[0]}' (the second gets the opposite; redundant joints "
                        "share a reaction, the minimum-norm one)"))
        out.append(("mechanism/residual", self.residual, "m",
                    "largest |g| of the matching conditions at the output time (projected "
                    "onto them)"))
        out.append(("mechanism/energy", self.energy, "J",
                    "kinetic plus potential energy of gravity and the linear springs"))
        return tuple(out)


__all__ = ["DaeResult", "Factor", "ProjectedRK45", "accelerations", "align",
           "consistent_start", "multipliers", "project", "residual_tol", "singular_error"]
