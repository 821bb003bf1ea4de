"""The rotating planar Timoshenko beam clamped to a hub, linearized about steady rotation.

Formulation (after Fan, Zhu and Zhu, *Dynamic analysis of a rotating planar Timoshenko beam
using an accurate global spatial discretization method*): a beam of length ``L`` is clamped at
radius ``R`` to a hub turning at the prescribed angular speed ``Omega(t)`` about the axis
``e3``. In the frame turning with the hub (``e1`` radial along the undeformed beam, ``e2`` in
the plane of rotation) the configuration is described by three fields of the arc length ``s``
of the undeformed beam: the **slope angle** ``theta`` of the cross-section, the **axial strain**
``eps`` and the **shear strain** ``gamma``. The centre line follows by integration (Reissner's
kinematics),

    X(s) = int_0^s [(1 + eps) cos(theta) - gamma sin(theta)] ds',
    W(s) = int_0^s [(1 + eps) sin(theta) + gamma cos(theta)] ds',

so no displacement is differentiated and no shear locking can arise (the shear strain is a
field of its own, not ``w' - theta``). ``W`` is in the plane of rotation (``e2``,
``plane: chordwise``, the Fan-Zhu-Zhu beam) or along the hub axis (``e3``, ``plane:
flapwise``). The energies are

    U = 1/2 int (EA eps^2 + kGA gamma^2 + EI theta'^2) ds,
    T = 1/2 int rho A |v|^2 ds + T_rot,
    v = X' e1 + W' e_W + Omega e3 x ((R + X) e1 + W e_W)         (' = d/dt here),
    T_rot = 1/2 int rho I (Omega + dtheta/dt)^2 ds                         (chordwise),
    T_rot = 1/2 int rho I [dtheta/dt^2 + Omega^2 (I_c/I + sin^2 theta)] ds  (flapwise),

``rho I`` the rotary inertia of the section about the bending axis [kg m] (flapwise, the
spin of the section about the hub axis resolves on its principal axes; the other second moment
``I_c`` only adds a constant).

Boundary conditions. Six are needed to choose trial functions for three fields; four are
known in advance: the clamp ``theta(0) = 0`` and, at the free tip, no axial force, no shear
force and no moment, ``eps(L) = 0``, ``gamma(L) = 0``, ``theta'(L) = 0``. The root strains
``eps(0)`` and ``gamma(0)`` (the root axial and shear forces over the stiffnesses) cannot be
determined in advance. Each field is expanded like an SDSM rope (:class:`SineBasis` with
curvature terms, ``xi = s / L``),

    f(xi) = f(0) (1 - xi) + f(1) xi + f''(0) N_2(xi) + f''(1) N_3(xi)
            + sum_j q_j sin(j pi xi),

with the boundary values as generalized coordinates (boundary-induced terms) and internal sines
that vanish, with their second derivatives, at both ends. The known Dirichlet conditions remove
one coordinate each (``theta(0)``, ``eps(1)``, ``gamma(1)``); the undetermined ``eps(0)``,
``gamma(0)``, the tip slope ``theta(1)`` and the end curvatures stay coordinates, and the
moment-free tip ``theta'(L) = 0`` is natural (it comes out of the variational equations). The
remainder the sines expand is smooth with zero value and curvature at the ends, so its
coefficients fall like ``j^-5`` and the fields and their first derivatives (the forces and
their gradients) converge uniformly. ``discretization: assumed_modes`` instead uses trial
functions of a reference configuration alone: ``sin((2j - 1) pi xi / 2)`` for ``theta`` and
``cos((2j - 1) pi xi / 2)`` for ``eps`` and ``gamma`` (the modes of the clamped-free beam and
rod); they satisfy the four known conditions but also ``eps'(0) = gamma'(0) = 0``, which is
wrong wherever the root strain gradient is not zero, so the strain derivatives at the root are
not found (the inaccuracy the seed paper reports).

Linearization. With ``theta``, ``gamma`` and the perturbation of ``eps`` small, ``X`` and
``W`` are expanded to second order (``X = s + X1 + X2``, ``X1 = int eps``,
``X2 = -int (theta^2/2 + gamma theta)``, ``W = W1 + W2``, ``W1 = int (theta + gamma)``,
``W2 = int eps theta``) and the Lagrangian to second order about the undeformed beam. The
centrifugal work on ``X2`` gives the centrifugal (geometric) stiffness with the axial force of
steady rotation

    N(s) = Omega^2 n(s),     n(s) = rho A [R (L - s) + (L^2 - s^2) / 2]       [kg m],

and the field equations become, with ``xi = s / L`` and the maps ``q -> f(xi)`` of each field
(``E``, ``Th``, ``Ga``; ``Thx = d Th / ds``; ``X = L int_0^xi E``, ``Y = L int_0^xi (Th + Ga)``,
every integral ``int_0^1 ... L dxi``),

    M = rho A int (X^T X + Y^T Y) + rho I int Th^T Th
    G = Omega 2 rho A int (Y^T X - X^T Y)                                   (chordwise)
    K = int (EA E^T E + kGA Ga^T Ga + EI Thx^T Thx)
        + Omega^2 [ int n ((Th + Ga)^T (Th + Ga) - Ga^T Ga)        (centrifugal stiffening)
                    - rho A int X^T X                              (axial softening)
                    - rho A int Y^T Y   (chordwise: in-plane softening)
                    - rho I int Th^T Th (flapwise: rotary-inertia softening) ]
        + alpha [ rho A int (Y^T X - X^T Y) + int n (E^T Th + Th^T E) ]    (chordwise)
    F = Omega^2 int n E^T                                          (centrifugal load)
        - alpha [ rho A int (R + s) Y^T + rho I int Th^T ]          (chordwise, Euler load)

``alpha = dOmega/dt``. So the model is ``M q'' + G q' + K q = F`` with four constant matrices
and the factors ``1, Omega, Omega^2, alpha`` (:meth:`TimoshenkoBeam.coefficients`).

What the linearization keeps: the Coriolis coupling of axial and in-plane motion (``G``), the
centrifugal stiffening of the transverse motion by ``N(s)`` (with the ``-n gamma^2`` part the
exact kinematics gives a sheared section), the in-plane (chordwise) softening
``-rho A Omega^2 W^2``, the rotary-inertia softening of flapwise bending
``-rho I Omega^2 theta^2``, the axial softening ``-rho A Omega^2 X1^2`` and, for a varying
speed, the Euler (tangential) load and its second-order terms. What it leaves out: the steady
stretch in the geometry of the perturbation (terms of relative order
``eps_s = N / EA ~ rho Omega^2 L^2 / E``): ``N(s)`` is taken on the undeformed beam, as in the
classical rotating-beam equations. The free vibration about steady rotation at ``Omega`` solves
``(lambda^2 M + lambda G + K(Omega)) x = 0`` (:mod:`sdsm.solve.modal`); its Euler-Bernoulli
limit (``kGA -> inf``, ``rho I -> 0``, ``EA -> inf``) is ``(EI w'')'' - (N w')' + rho A w'' =
0``, plus ``- rho A Omega^2 w`` chordwise. The steady (static) solution ``K q = F`` is the
stretch of steady rotation, whose axial strain and force are those of the linear rotating rod
``EA u'' + rho A Omega^2 (R + s + u) = 0``.

Stability: ``K(Omega) = K_0 + Omega^2 K_2`` loses positive definiteness at the first
``Omega_c^2 = min mu > 0`` with ``K_0 x = -mu K_2 x`` (at constant speed the system is
gyroscopic and conservative, so one negative stiffness eigenvalue makes it unstable, by
Thomson-Tait-Chetaev): :meth:`TimoshenkoBeam.critical_speed`. Two mechanisms set it. The
axial softening has the form of the axial kinetic energy, so a shear-stiff beam diverges when
``Omega`` reaches the first axial frequency ``(pi / 2) sqrt(EA / rho A) / L`` (the linear
rotating rod). With a real section's shear stiffness the tension-shear instability comes first:
the prestress term ``n (theta^2 + 2 theta gamma)`` is indefinite in ``(theta, gamma)``, and
eliminating ``gamma`` pointwise leaves ``Omega^2 n (1 - Omega^2 n / kGA) theta^2``, so the beam
loses stability when the root axial force ``Omega^2 n(0)`` approaches ``kGA`` (exactly there
for ``EI -> 0``; the Haringx-type behaviour of Reissner's kinematics under tension). Both lie
at strains of tens of per cent for a metal, far beyond its elastic range; a case is refused
when its hub speed reaches ``Omega_c`` (:func:`sdsm.assembly.build.check_rotating_beams`).

As a case component (``type: timoshenko_beam``) the beam stands alone: the hub plane carries
no gravity, the root follows the prescribed hub, nothing joins its points. ``sdsm modes``
solves the gyroscopic eigenproblem at the speed of the instant (``--along`` over the speed law:
the chordwise Coriolis coupling makes bending and axial frequencies veer, flapwise they cross);
``sdsm run`` integrates this linearized model (the response of a slow spin-up, the Euler load
included) and writes ``rotating_beams/<id>/`` with the fields of :meth:`TimoshenkoBeam.fields`.
The nonlinear (large-motion) transient of a spin-up is not implemented.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np

from sdsm.basis.sine import sine_basis

PLANES = ("chordwise", "flapwise")
OUTPUT_FIELDS = ("slope_angle", "curvature", "curvature_gradient", "axial_strain",
                 "axial_strain_gradient", "shear_strain", "shear_strain_gradient", "axial_force",
                 "shear_force", "bending_moment", "axial_displacement", "transverse_displacement")
"""The fields of :meth:`TimoshenkoBeam.fields`, in its order (``rotating_beams/<id>/`` of a
result, study metrics ``rotating_beams.<id>.<field>``)."""
FIELDS = ("theta", "eps", "gamma")
# the known Dirichlet condition of each field: the coordinate it removes (SineBasis order)
PINNED = {"theta": 0, "eps": 1, "gamma": 1}


class _AssumedModes:
    """``n`` trial functions of a reference configuration for one field: ``sin(k xi)``
    (``theta``) or ``cos(k xi)`` (``eps``, ``gamma``), ``k = (2j - 1) pi / 2``."""

    def __init__(self, n: int, sine: bool):
        self.n, self.sine = int(n), bool(sine)
        self.labels = tuple(f"mode{j}" for j in range(1, self.n + 1))

    def evaluate(self, xi, derivative: int = 0) -> np.ndarray:
        xi = np.atleast_1d(np.asarray(xi, dtype=float))
        k = 0.5 * np.pi * (2.0 * np.arange(1, self.n + 1) - 1.0)
        shift = derivative + (0 if self.sine else 1)
        return k**derivative * np.sin(np.outer(xi, k) + 0.5 * np.pi * shift)


class _Sdsm:
    """One field of the SDSM expansion: :class:`SineBasis` (curvature terms) without the
    coordinate of its known Dirichlet condition."""

    def __init__(self, n: int, pinned: int):
        self.basis = sine_basis(n, True)
        self.keep = [i for i in range(self.basis.size) if i != pinned]
        self.labels = tuple(self.basis.labels[i] for i in self.keep)

    def evaluate(self, xi, derivative: int = 0) -> np.ndarray:
        return self.basis.evaluate(xi, derivative)[:, self.keep]


@dataclass(frozen=True)
class TimoshenkoBeam:
    """A rotating Timoshenko beam clamped at ``hub_radius`` to a hub turning at
    ``speed(t)`` [rad/s] (a law: ``rows(t) -> (Omega, alpha, ...)``); linearized about steady
    rotation (module docstring). Coordinates: the ``theta`` coordinates, then ``eps``, then
    ``gamma`` (:attr:`labels`)."""

    id: str
    length: float
    linear_density: float
    rotary_inertia: float
    axial_stiffness: float
    shear_stiffness: float
    bending_stiffness: float
    hub_radius: float
    speed: object
    trials: int = 12
    plane: str = "chordwise"
    discretization: str = "sdsm"
    quadrature: int | None = field(default=None, compare=False)

    # ------------------------------------------------------------------ discretization
    @cached_property
    def _fields(self) -> dict:
        if self.discretization == "assumed_modes":
            return {f: _AssumedModes(self.trials, f == "theta") for f in FIELDS}
        return {f: _Sdsm(self.trials, PINNED[f]) for f in FIELDS}

    @property
    def labels(self) -> tuple[str, ...]:
        """``theta.end``, ``theta.sin1``, ..., ``eps.start``, ..., ``gamma.sin<n>``."""
        return tuple(f"{f}.{lab}" for f in FIELDS for lab in self._fields[f].labels)

    @property
    def size(self) -> int:
        return len(self.labels)

    @property
    def slices(self) -> dict:
        """The coordinates of each field in :attr:`labels`."""
        out, start = {}, 0
        for f in FIELDS:
            n = len(self._fields[f].labels)
            out[f] = slice(start, start + n)
            start += n
        return out

    def maps(self, xi, derivative: int = 0) -> dict:
        """``{field: (len(xi), size)}``: ``q -> d^k f / dxi^k`` at ``xi``."""
        xi = np.atleast_1d(np.asarray(xi, dtype=float))
        return self._embed({f: self._fields[f].evaluate(xi, derivative) for f in FIELDS})

    def integral_maps(self, xi) -> dict:
        """``{field: (len(xi), size)}``: ``q -> int_0^xi f dxi'`` at ``xi`` (Gauss-Legendre on
        each ``[0, xi_i]`` with ``trials + 24`` nodes, exact to round-off for the basis
        functions: polynomials of degree 3 and sines up to ``sin(n pi xi)``)."""
        xi = np.atleast_1d(np.asarray(xi, dtype=float))
        t, w = np.polynomial.legendre.leggauss(self.trials + 24)
        t, w = 0.5 * (t + 1.0), 0.5 * w
        points = (xi[:, None] * t[None, :]).ravel()
        local = {}
        for f in FIELDS:
            v = self._fields[f].evaluate(points).reshape(xi.size, t.size, -1)
            local[f] = xi[:, None] * np.einsum("m,imk->ik", w, v)
        return self._embed(local)

    def _embed(self, local: dict) -> dict:
        out = {}
        for f, sl in self.slices.items():
            m = np.zeros((local[f].shape[0], self.size))
            m[:, sl] = local[f]
            out[f] = m
        return out

    @property
    def _nodes(self) -> int:
        return self.quadrature or 2 * self.trials + 40

    @cached_property
    def _tables(self) -> dict:
        """Gauss nodes and weights on [0, 1] and the maps there: ``Th``, ``E``, ``Ga``,
        ``Thx`` (= d theta / ds), ``X`` and ``Y`` [m per coordinate]."""
        xi, w, Th, E, Ga, Thxi, iE, iW = _unit_tables(self.discretization, self.trials,
                                                      self._nodes)
        L = self.length
        return dict(xi=xi, w=w, Th=Th, E=E, Ga=Ga, Thx=Thxi / L, X=L * iE, Y=L * iW)

    def _gram(self, a, b, weight=None) -> np.ndarray:
        """``int_0^L weight a^T b ds`` of two node tables."""
        tb = self._tables
        wq = tb["w"] * self.length * (1.0 if weight is None else weight)
        return np.einsum("q,qi,qk->ik", wq, a, b)

    def centrifugal_force(self, s) -> np.ndarray:
        """``n(s) = rho A [R (L - s) + (L^2 - s^2) / 2]`` [kg m]: the axial force of steady
        rotation per ``Omega^2``."""
        s, L, R = np.asarray(s, dtype=float), self.length, self.hub_radius
        return self.linear_density * (R * (L - s) + 0.5 * (L * L - s * s))

    # ------------------------------------------------------------------ matrices
    @cached_property
    def _blocks(self):
        tb, g = self._tables, self._gram
        rho, rhoI, L = self.linear_density, self.rotary_inertia, self.length
        Th, E, Ga, Thx, X, Y = (tb[k] for k in ("Th", "E", "Ga", "Thx", "X", "Y"))
        n = self.centrifugal_force(tb["xi"] * L)
        M0 = rho * (g(X, X) + g(Y, Y)) + rhoI * g(Th, Th)
        K0 = (self.axial_stiffness * g(E, E) + self.shear_stiffness * g(Ga, Ga)
              + self.bending_stiffness * g(Thx, Thx))
        W = Th + Ga
        K2 = g(W, W, n) - g(Ga, Ga, n) - rho * g(X, X)
        F2 = (tb["w"] * L * n) @ E
        if self.plane == "flapwise":
            K2 = K2 - rhoI * g(Th, Th)
            return (M0,), (), (K0, K2), (F2,)
        K2 = K2 - rho * g(Y, Y)
        YX = g(Y, X)
        S = rho * (YX - YX.T)
        ETh = g(E, Th, n)
        K1 = S + ETh + ETh.T
        F1 = -(tb["w"] * L * rho * (self.hub_radius + tb["xi"] * L)) @ Y - (
            tb["w"] * L * rhoI) @ Th
        return (M0,), (2.0 * S,), (K0, K2, K1), (F2, F1)

    def mass_parts(self) -> dict:
        """The three parts of the mass matrix ``M`` (kinetic energy ``q'^T M q' / 2``):
        ``axial`` ``rho A int X^T X``, ``transverse`` ``rho A int Y^T Y``, ``rotary``
        ``rho I int Th^T Th`` (the axial share of a mode, for veering)."""
        tb, g = self._tables, self._gram
        return {"axial": self.linear_density * g(tb["X"], tb["X"]),
                "transverse": self.linear_density * g(tb["Y"], tb["Y"]),
                "rotary": self.rotary_inertia * g(tb["Th"], tb["Th"])}

    def blocks(self):
        """The constant matrices ``(M, G, K, F)`` in the order of :meth:`coefficients`."""
        return self._blocks

    def coefficients(self, t, frozen: bool = False):
        """Factors of :meth:`blocks` at ``t`` (a float or an array of times):
        ``[1 | Omega | 1, Omega^2, alpha | Omega^2, alpha]`` (chordwise) or
        ``[1 | | 1, Omega^2 | Omega^2]`` (flapwise). ``frozen``: the steady rotation at the
        speed of ``t`` (``alpha = 0``)."""
        rows = self.speed.rows(t)
        om = rows[0] + 0.0 * np.asarray(t, dtype=float)
        al = 0.0 * om if frozen else rows[1] + 0.0 * om
        one = 1.0 + 0.0 * om
        om2 = om * om
        if self.plane == "flapwise":
            return [one, one, om2, om2]
        return [one, om, one, om2, al, om2, al]

    def matrices(self, omega: float, alpha: float = 0.0):
        """``(M, G, K, F)`` at the speed ``omega`` [rad/s] and angular acceleration
        ``alpha`` [rad/s^2]."""
        M, G, K, F = self._blocks
        n = self.size
        if self.plane == "flapwise":
            return M[0], np.zeros((n, n)), K[0] + omega**2 * K[1], omega**2 * F[0]
        return (M[0], omega * G[0], K[0] + omega**2 * K[1] + alpha * K[2],
                omega**2 * F[0] + alpha * F[1])

    def critical_speed(self) -> float:
        """The lowest hub speed ``Omega_c`` [rad/s] at which ``K_0 + Omega^2 K_2`` stops being
        positive definite (``inf`` if it never does): the linearized beam is unstable at and
        above it. ``mu = 1 / Omega^2`` are the eigenvalues of ``-K_2 x = mu K_0 x``, the
        largest giving the lowest speed (numpy only: ``sdsm validate`` runs it)."""
        K0, K2 = self._blocks[2][0], self._blocks[2][1]
        low = np.linalg.cholesky(0.5 * (K0 + K0.T))
        half = np.linalg.solve(low, -0.5 * (K2 + K2.T))
        mu = np.linalg.eigvalsh(np.linalg.solve(low, half.T))
        top = float(mu[-1])
        return float(np.sqrt(1.0 / top)) if top > 0.0 else float("inf")

    # ------------------------------------------------------------------ recovery
    def fields(self, q, xi) -> dict:
        """Fields along the beam at ``xi`` from coordinates ``q`` of shape ``(..., size)``:
        arrays ``(..., len(xi))``: ``slope_angle`` theta [rad], ``curvature`` d theta / ds
        [1/m], ``curvature_gradient`` d^2 theta / ds^2 [1/m^2], ``axial_strain`` eps [-],
        ``axial_strain_gradient`` d eps / ds [1/m],
        ``shear_strain`` gamma [-], ``shear_strain_gradient`` d gamma / ds [1/m],
        ``axial_force`` EA eps [N], ``shear_force`` kGA gamma [N], ``bending_moment``
        EI d theta / ds [N m], and the linearized centre-line displacements
        ``axial_displacement`` X1 [m], ``transverse_displacement`` W1 [m]."""
        q = np.asarray(q, dtype=float)
        v, d, i = self.maps(xi), self.maps(xi, 1), self.integral_maps(xi)
        L = self.length

        def at(m):
            return q @ m.T

        th, eps, gam = at(v["theta"]), at(v["eps"]), at(v["gamma"])
        curv = at(d["theta"]) / L
        return {
            "slope_angle": th, "curvature": curv,
            "curvature_gradient": at(self.maps(xi, 2)["theta"]) / (L * L),
            "axial_strain": eps, "axial_strain_gradient": at(d["eps"]) / L,
            "shear_strain": gam, "shear_strain_gradient": at(d["gamma"]) / L,
            "axial_force": self.axial_stiffness * eps,
            "shear_force": self.shear_stiffness * gam,
            "bending_moment": self.bending_stiffness * curv,
            "axial_displacement": L * at(i["eps"]),
            "transverse_displacement": L * at(i["theta"] + i["gamma"]),
        }


@lru_cache(maxsize=32)
def _unit_tables(discretization: str, trials: int, nodes: int):
    """The dimensionless node tables of a discretization, shared by every beam that uses it
    (read-only arrays): Gauss nodes and weights on [0, 1], the maps of ``theta``, ``eps``,
    ``gamma``, ``d theta / dxi``, ``int_0^xi eps`` and ``int_0^xi (theta + gamma)``."""
    shape = TimoshenkoBeam("unit", 1.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0, None, trials=trials,
                           discretization=discretization)
    x, w = np.polynomial.legendre.leggauss(nodes)
    xi, w = 0.5 * (x + 1.0), 0.5 * w
    v, d, i = shape.maps(xi), shape.maps(xi, 1), shape.integral_maps(xi)
    out = (xi, w, v["theta"], v["eps"], v["gamma"], d["theta"], i["eps"],
           i["theta"] + i["gamma"])
    for a in out:
        a.flags.writeable = False
    return out


__all__ = ["FIELDS", "OUTPUT_FIELDS", "PLANES", "TimoshenkoBeam"]
