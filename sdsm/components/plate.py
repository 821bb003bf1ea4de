"""Rectangular membranes and Kirchhoff plates by the new global spatial discretization method.

Wu and Zhu (2017), "A new global spatial discretization method for two-dimensional continuous
systems with general boundary conditions", J. Vib. Acoust. 140(1), 011006: the transverse
displacement ``w(x, y, t)`` of a plate ``0 <= x <= a``, ``0 <= y <= b`` is split into a 2-D
internal term and a 2-D boundary-induced term,

    w = w_I + w_B,     w_I = sum_{m,n} q_mn(t) sin(m pi xi) sin(n pi eta),
                       xi = x / a,  eta = y / b,

where the double sine series meets the homogeneous (simply supported) conditions ``w = 0``,
``w_nn = 0`` on every edge, and ``w_B`` is interpolated across the plate from 1-D boundary
functions on the edges:

    w_B = sum_e psi_e(eta) f_e(x) + sum_e psi_e(xi) g_e(y)  (edge terms)
        + sum_{e,e'} psi_e(xi) psi_e'(eta) c_ee'           (corner terms, counted once).

The interpolating functions are those of :mod:`sdsm.basis.sine` with curvature terms:
``psi = 1 - s, s`` carry the edge value of ``w``, ``C_0 - P C_0, C_1 - P C_1`` (cubics with
unit second derivative at one end, their sine projection removed) the edge value of the
normal curvature ``w_nn``. Each 1-D boundary function is itself split into a 1-D internal sine
series along the edge and 1-D boundary-induced terms in the same four functions, whose
coefficients are the corner coordinates (``w``, ``w_xx``, ``w_yy`` and ``w_xxyy`` at the
corners). All of this is exactly the tensor product of the 1-D basis in ``x`` (``4 + n_x``
functions ``X_i``) and in ``y`` (``4 + n_y`` functions ``Y_j``):

    w = sum_{i,j} c_ij(t) X_i(xi) Y_j(eta),

internal x internal giving ``w_I``, boundary x internal the edge functions, boundary x
boundary the corner coordinates. Why the curvature terms: the remainder that the sines expand
then has zero value and zero second derivative at the edges, its sine coefficients fall like
``j^-5`` and the series of every derivative up to the third (the bending moments and shear
forces) converges uniformly, as in 1-D.

Boundary conditions. Every one is a linear relation among the ``c_ij``; the extra boundary
coordinates are what lets each hold. With ``X_k`` the 1-D functions along an edge (``n`` the
normal, ``t`` the tangent), each condition is imposed in Galerkin form, ``int_edge (...)
X_k dt = 0`` for every ``k``, which is the pointwise condition because ``X``'' lies in the span
of ``X`` (``(C_e - P C_e)'' = N_e + sines``):

- simply supported: ``w = 0`` and ``M_n = -D (w_nn + nu w_tt) = 0``, i.e. ``w_nn = 0``;
- clamped: ``w = 0`` and ``w_n = 0``;
- free: ``M_n = 0`` and the effective shear force ``V_n = -D (w_nnn + (2 - nu) w_ntt) = 0``;
- beam (an Euler-Bernoulli edge beam of bending stiffness ``EI``, mass per length ``m_b`` and
  torsional stiffness ``GJ``, no rotary inertia): ``D (w_nn + nu w_tt) = GJ w_ttn`` (``M_n = 0``
  without torsion), a relation among the coordinates; its equation ``D (w_nnn + (2 - nu) w_ntt) = EI
  w_tttt + m_b w_tt`` is the natural condition of the energies below (it involves the
  acceleration, so it is not a relation among the coordinates).

The membrane (tension per length ``T``, second order) has edges ``fixed`` (``w = 0``) or
``free`` (``w_n = 0``) and the 1-D basis without the curvature terms. The relations are
eliminated by an orthonormal null-space basis ``c = T z`` (:attr:`Plate.reduction`).

Energies (Lagrange's equations give ``M z'' + K z = 0``):

    T = 1/2 int rho_h w_t^2 dA + 1/2 int_beam m_b w_t^2 ds,
    U = D/2 int [w_xx^2 + w_yy^2 + 2 nu w_xx w_yy + 2 (1 - nu) w_xy^2] dA
        + 1/2 int_beam (EI w_tt^2 + GJ w_tn^2) ds            (plate, D = E h^3 / 12 (1 - nu^2)),
    U = T/2 int (w_x^2 + w_y^2) dA                           (membrane).

Every term is a product of an x-integral and a y-integral, so ``M`` and ``K`` are sums of
Kronecker products ``kron(I_x^(p,q), I_y^(r,s))`` of the 1-D integrals
``int N_i^(p) N_k^(q) ds`` that :class:`sdsm.basis.sine.SineBasis` computes once: the plate
never integrates in 2-D, and its matrices are constant (nothing varies in time).

Assumed modes (``discretization='assumed_modes'``, for comparison): products ``phi_i(x)
chi_j(y)`` of the first ``n_x``, ``n_y`` modes of a beam (a string for the membrane) with the
edges' end conditions, an edge beam taken as a free end. They meet the beam's conditions
``w'' = w''' = 0`` at a free end, not the plate's: ``w_yy = 0`` on a free edge ``y = b``
makes the computed ``M_y = -D nu w_xx`` there, which does not vanish however many terms, and
the shear ``V_y`` converges neither. The beam modes come from the 1-D method with 60 sines and
those conditions imposed; their integrals are the 1-D ones projected, so the assembly is the
same.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np

from sdsm.basis.quadrature import SINE_DERIVATIVE, QuadratureBasis
from sdsm.blas import one_blas_thread

EDGE_NAMES = ("x0", "xa", "y0", "yb")
"""The edges: ``x = 0``, ``x = a``, ``y = 0``, ``y = b``."""
PLATE_EDGES = ("simply_supported", "clamped", "free", "beam")
MEMBRANE_EDGES = ("fixed", "free")
ASSUMED_MODES_FINE = 60
"""Sines of the 1-D method that computes the beam modes of the assumed-modes option (their
frequencies to ~1e-9 for the first 20 modes)."""
_RANK_TOL = 1e-10


class LidstoneBasis(QuadratureBasis):
    """Boundary-induced terms for the even end derivatives ``w, w'', ..., w^(2K)`` plus ``n``
    internal sines on ``s in [0, 1]`` (the 1-D basis of the plate, ``K = terms - 1``).

    The boundary-induced functions are the Lidstone polynomials ``L_k(s)`` (``L_0 = s``,
    ``L_k'' = L_(k-1)``, ``L_k(0) = L_k(1) = 0``: ``L_1 = (s^3 - s) / 6``, ``L_2 = (3 s^5 -
    10 s^3 + 7 s) / 360``) at the end ``s = 1`` and ``L_k(1 - s)`` at ``s = 0``, each with its
    L2 projection onto the ``n`` sines removed, as in :mod:`sdsm.basis.sine` (``terms = 2`` is
    that basis): the sines have zero even derivatives at both ends, so the projection changes
    no end quantity and keeps the mass matrix well conditioned. Why the fourth derivative
    (``terms = 3``): the remainder the sines expand then has zero ends up to its fourth
    derivative, its coefficients fall like ``j^-7`` instead of ``j^-5``, and the series of the
    third derivative (the shear force) converges like ``n^-3`` instead of ``n^-1``; the
    frequencies of a plate with a free edge converge like ``n^-9`` instead of ``n^-5``.
    Order: ``(w(0), w(1), w''(0), w''(1), w(0), w(1), sin 1, ..., sin n)``, the
    derivative coordinates scaled (``coordinate_scale``).
    """

    def __init__(self, n: int, terms: int = 3, quadrature: int | None = None):
        self.n, self.terms = int(n), int(terms)
        names = ("", "_curvature", "_d4", "_d6")[:self.terms]
        self.boundary_labels = tuple(f"{end}{name}" for name in names for end in ("start", "end"))
        self.n_boundary = 2 * self.terms
        self.size = self.n_boundary + self.n
        x, w = np.polynomial.legendre.leggauss(quadrature or 2 * self.n + 40)
        self.nodes, self.weights = 0.5 * (x + 1.0), 0.5 * w
        sines = np.sin(np.outer(self.nodes, np.pi * np.arange(1, self.n + 1)))
        self._projection = 2.0 * (sines * self.weights[:, None]).T @ self._polynomials(
            self.nodes, 0)
        # the projected functions are tiny (a unit fourth derivative costs a displacement of
        # order (pi n)^-4): scaled to unit L2 norm, as in sdsm.basis.hermite, their
        # coordinates are coordinate_scale x the end derivative and the matrices stay well
        # conditioned
        self.coordinate_scale = np.ones(self.size)
        values = self.evaluate(self.nodes, 0)
        self.coordinate_scale[2:self.n_boundary] = np.sqrt(
            self.weights @ values[:, 2:self.n_boundary] ** 2)
        self._table = np.stack([self.evaluate(self.nodes, d) for d in range(3)])

    @property
    def labels(self) -> tuple[str, ...]:
        return self.boundary_labels + tuple(f"sin{j}" for j in range(1, self.n + 1))

    def _polynomials(self, s: np.ndarray, d: int) -> np.ndarray:
        """``L_k(1 - s), L_k(s)`` for k < terms (d-th derivative), columns as the order."""
        cols = []
        for k in range(self.terms):
            poly = _lidstone(k).deriv(d) if d else _lidstone(k)
            cols += [(-1) ** d * poly(1.0 - s), poly(s)]
        return np.stack(cols, axis=1)

    def evaluate(self, xi, derivative: int = 0) -> np.ndarray:
        """Functions (their ``derivative``-th derivative, <= 3) at ``xi``: ``(len(xi), size)``."""
        xi = np.atleast_1d(np.asarray(xi, dtype=float))
        if not 0 <= derivative <= 3:
            raise ValueError("derivatives up to order 3 are available")
        k = np.pi * np.arange(1, self.n + 1)
        internal = (k**derivative) * SINE_DERIVATIVE[derivative](np.outer(xi, k))
        boundary = self._polynomials(xi, derivative)
        boundary[:, 2:] -= internal @ self._projection[:, 2:]
        boundary /= self.coordinate_scale[:self.n_boundary] if hasattr(
            self, "coordinate_scale") else 1.0
        return np.concatenate([boundary, internal], axis=1)


def _lidstone(k: int) -> np.polynomial.Polynomial:
    """The Lidstone polynomial ``L_k`` (class docstring)."""
    P = np.polynomial.Polynomial([0.0, 1.0])
    for _ in range(k):
        P = P.integ(2)
        P = P - np.polynomial.Polynomial([0.0, P(1.0)])
    return P


@lru_cache(maxsize=64)
def lidstone_basis(n: int, terms: int = 3) -> LidstoneBasis:
    """A shared, cached basis (:class:`LidstoneBasis`)."""
    return LidstoneBasis(n, terms)


@dataclass(frozen=True)
class Edge:
    """One edge's condition; ``beam``: bending stiffness ``EI`` [N m^2], mass per length
    ``linear_density`` [kg/m] and torsional stiffness ``GJ`` [N m^2] of the attached
    Euler-Bernoulli beam."""

    kind: str
    bending_stiffness: float = 0.0
    linear_density: float = 0.0
    torsional_stiffness: float = 0.0


class Direction:
    """The 1-D functions along one side (``x`` or ``y``), dimensionless on ``[0, 1]``:
    the 1-D SDSM basis itself, or (``phi``) combinations of it (the assumed modes)."""

    def __init__(self, basis, phi: np.ndarray | None = None):
        self.basis = basis
        self.phi = np.eye(basis.size) if phi is None else phi
        self.size = self.phi.shape[1]

    def integral(self, da: int, db: int) -> np.ndarray:
        """``int_0^1 F_i^(da) F_k^(db) ds``."""
        return self.phi.T @ self.basis.integral(0, da, db) @ self.phi

    def evaluate(self, s, d: int = 0) -> np.ndarray:
        """``(len(s), size)``: the ``d``-th s-derivative (d <= 3)."""
        return self.basis.evaluate(s, d) @ self.phi

    def labels(self) -> tuple[str, ...]:
        if self.phi.shape[0] == self.phi.shape[1] and np.array_equal(self.phi, np.eye(self.size)):
            return self.basis.labels
        return tuple(f"mode{j}" for j in range(1, self.size + 1))


def _end_rows(basis, kind: str, end: float, membrane: bool) -> list[np.ndarray]:
    """The 1-D conditions of a beam (or string) end used for the assumed modes."""
    if membrane:
        return [basis.evaluate(end, 0 if kind == "fixed" else 1)[0]]
    orders = {"simply_supported": (0, 2), "clamped": (0, 1), "free": (2, 3), "beam": (2, 3)}
    return [basis.evaluate(end, d)[0] for d in orders[kind]]


def _null_space(rows: list[np.ndarray], size: int) -> np.ndarray:
    """Orthonormal basis of ``{c : r . c = 0 for every row}``, rows normalised first (they
    mix derivatives of different orders, so their sizes differ by powers of ``pi n``)."""
    if not rows:
        return np.eye(size)
    A = np.array([r / np.linalg.norm(r) for r in rows if np.linalg.norm(r) > 0.0])
    with one_blas_thread():
        _, s, vh = np.linalg.svd(A)
    rank = int(np.sum(s > _RANK_TOL * s[0]))
    return vh[rank:].T


def assumed_modes_direction(kinds: tuple[str, str], n: int, membrane: bool) -> Direction:
    """The first ``n`` beam (string) modes with end conditions ``kinds`` at ``s = 0, 1``,
    mass-normalised, as combinations of the 1-D basis with :data:`ASSUMED_MODES_FINE` sines."""
    import scipy.linalg

    basis = lidstone_basis(ASSUMED_MODES_FINE, 2 if membrane else 3)
    rows = _end_rows(basis, kinds[0], 0.0, membrane) + _end_rows(basis, kinds[1], 1.0, membrane)
    T = _null_space(rows, basis.size)
    order = 1 if membrane else 2
    K = T.T @ basis.integral(0, order, order) @ T
    M = T.T @ basis.integral(0, 0, 0) @ T
    with one_blas_thread():
        _, vec = scipy.linalg.eigh(0.5 * (K + K.T), 0.5 * (M + M.T))
    if n > vec.shape[1]:
        raise ValueError(f"at most {vec.shape[1]} assumed modes per direction")
    return Direction(basis, T @ vec[:, :n])


@dataclass(frozen=True)
class Plate:
    """A rectangular Kirchhoff plate (``kind='plate'``) or membrane (``kind='membrane'``).

    Parameters: side lengths ``a`` (x), ``b`` (y) [m]; ``edges`` ``{name: Edge}`` for every
    name in :data:`EDGE_NAMES`; ``nx``, ``ny`` internal trial functions per direction (the
    assumed-modes option: modes per direction); ``stiffness`` the flexural rigidity
    ``D`` [N m] (plate) or the tension per length ``T`` [N/m] (membrane); ``mass_per_area``
    ``rho h`` [kg/m^2]; ``poisson`` ``nu`` [-]; ``discretization`` ``sdsm`` or
    ``assumed_modes``; ``natural``: impose the free edges' moment and shear conditions as
    relations among the coordinates (the method) or leave them to the energy (Ritz).
    """

    a: float
    b: float
    edges: dict
    nx: int
    ny: int
    stiffness: float
    mass_per_area: float
    poisson: float = 0.3
    kind: str = "plate"
    discretization: str = "sdsm"
    natural: bool = True
    boundary_terms: int = 0
    """Even end derivatives carried per end, ``w`` to ``w^(2 terms - 2)`` (:class:`LidstoneBasis`);
    0: 3 for the plate, 2 for the membrane."""
    id: str = "plate"
    directions: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        membrane = self.kind == "membrane"
        allowed = MEMBRANE_EDGES if membrane else PLATE_EDGES
        for name in EDGE_NAMES:
            if self.edges[name].kind not in allowed:
                raise ValueError(f"edge {name}: {self.edges[name].kind!r} is not one of "
                                 f"{', '.join(allowed)}")
        if self.discretization == "assumed_modes":
            dirs = (assumed_modes_direction((self.edges["x0"].kind, self.edges["xa"].kind),
                                            self.nx, membrane),
                    assumed_modes_direction((self.edges["y0"].kind, self.edges["yb"].kind),
                                            self.ny, membrane))
        else:
            terms = self.boundary_terms or (2 if membrane else 3)
            dirs = (Direction(lidstone_basis(self.nx, terms)),
                    Direction(lidstone_basis(self.ny, terms)))
        object.__setattr__(self, "directions", dirs)

    # -- geometry of the edges -------------------------------------------------------------
    def _edge(self, name: str):
        """``(normal direction 0 = x / 1 = y, end s = 0 / 1, normal length, tangent length)``."""
        normal = 0 if name in ("x0", "xa") else 1
        end = 1.0 if name in ("xa", "yb") else 0.0
        lengths = (self.a, self.b)
        return normal, end, lengths[normal], lengths[1 - normal]

    def _kron(self, normal: int, tangential: np.ndarray, across: np.ndarray) -> np.ndarray:
        """A 2-D operator from a tangential (along the edge) and a normal 1-D factor."""
        return np.kron(across, tangential) if normal == 0 else np.kron(tangential, across)

    @property
    def size(self) -> int:
        return self.directions[0].size * self.directions[1].size

    # -- matrices ----------------------------------------------------------------------------
    @cached_property
    def mass(self) -> np.ndarray:
        """Mass matrix on the coefficients ``c_ij`` (flattened row-major, ``i`` along x)."""
        X, Y = self.directions
        M = self.mass_per_area * self.a * self.b * np.kron(X.integral(0, 0), Y.integral(0, 0))
        for name, edge in self.edges.items():
            if edge.kind == "beam" and edge.linear_density:
                M = M + edge.linear_density * self._edge_energy(name, 0)
        return M

    def area_mass(self) -> np.ndarray:
        """``int N N^T dA``: the mass matrix of a unit mass per area (no edge beams)."""
        X, Y = self.directions
        return self.a * self.b * np.kron(X.integral(0, 0), Y.integral(0, 0))

    @cached_property
    def stiffness_matrix(self) -> np.ndarray:
        """Stiffness matrix on the coefficients ``c_ij``."""
        X, Y = self.directions
        a, b, s = self.a, self.b, self.stiffness
        I = {(p, q): (X.integral(p, q), Y.integral(p, q)) for p in range(3) for q in range(3)}
        if self.kind == "membrane":
            K = s * a * b * (np.kron(I[1, 1][0], I[0, 0][1]) / a**2
                             + np.kron(I[0, 0][0], I[1, 1][1]) / b**2)
            return K
        nu = self.poisson
        K = s * a * b * (np.kron(I[2, 2][0], I[0, 0][1]) / a**4
                         + np.kron(I[0, 0][0], I[2, 2][1]) / b**4
                         + nu * (np.kron(I[2, 0][0], I[0, 2][1])
                                 + np.kron(I[0, 2][0], I[2, 0][1])) / (a * b) ** 2
                         + 2.0 * (1.0 - nu) * np.kron(I[1, 1][0], I[1, 1][1]) / (a * b) ** 2)
        for name, edge in self.edges.items():
            if edge.kind == "beam" and edge.bending_stiffness:
                K = K + edge.bending_stiffness * self._edge_energy(name, 2)
            if edge.kind == "beam" and edge.torsional_stiffness:
                K = K + edge.torsional_stiffness * self._edge_twist(name)
        return K

    def _edge_twist(self, name: str) -> np.ndarray:
        """``int_edge w_tn w_tn dt``: the twist energy of an edge beam (``t`` the tangent,
        ``n`` the normal)."""
        normal, end, ln, lt = self._edge(name)
        along = self.directions[1 - normal]
        across = self.directions[normal].evaluate(end, 1)[0] / ln
        return self._kron(normal, along.integral(1, 1) / lt, np.outer(across, across))

    def _edge_energy(self, name: str, order: int) -> np.ndarray:
        """``int_edge w_t^(order) w_t^(order) dt`` as a matrix (``t`` the tangent)."""
        normal, end, _, length = self._edge(name)
        along = self.directions[1 - normal]
        across = self.directions[normal].evaluate(end)[0]
        return self._kron(normal, along.integral(order, order) / length ** (2 * order - 1),
                          np.outer(across, across))

    # -- boundary conditions -----------------------------------------------------------------
    def _rows(self, name: str) -> list[np.ndarray]:
        """The relations ``r . c = 0`` of edge ``name`` (module): for each condition, one row
        per tangential function ``X_k`` (Galerkin on the edge)."""
        normal, end, ln, lt = self._edge(name)
        along = self.directions[1 - normal]
        across = self.directions[normal]
        kind = self.edges[name].kind
        nu = self.poisson
        G0 = along.integral(0, 0) * lt  # int X_k X_i dt
        G2 = along.integral(0, 2) / lt  # int X_k X_i'' dt

        def normal_derivative(d):
            return across.evaluate(end, d)[0] / ln**d

        def condition(terms):
            """``sum (G, d)``: int X_k (sum_{i,j} c_ij G-part_i * normal d-th derivative_j)."""
            out = sum(self._kron(normal, G, np.outer(np.ones(1), normal_derivative(d)))
                      for G, d in terms)
            return list(out)

        w = [(G0, 0)]
        slope = [(G0, 1)]
        if self.kind == "membrane":
            if kind == "fixed":
                return condition(w)
            return condition(slope) if self.natural else []
        moment = [(G0, 2), (nu * G2, 0)]
        shear = [(G0, 3), ((2.0 - nu) * G2, 1)]
        if kind == "simply_supported":
            return condition(w) + condition([(G0, 2)])
        if kind == "clamped":
            return condition(w) + condition(slope)
        if not self.natural:
            return []
        if kind == "free":
            return condition(moment) + condition(shear)
        # a beam's torsion: D (w_nn + nu w_tt) = GJ w_ttn with n the outward normal, which
        # is -d/ds at the start edges
        g = self.edges[name].torsional_stiffness / self.stiffness
        if g:
            moment = moment + [(-g * (1.0 if end else -1.0) * G2, 1)]
        return condition(moment)

    def conditions(self) -> np.ndarray:
        """The boundary conditions as rows ``A c = 0``, each scaled to unit norm (they mix
        derivatives of different orders); none for the assumed modes, which meet theirs."""
        return self.condition_system()[0]

    def condition_system(self) -> tuple[np.ndarray, dict]:
        """``(A, {edge: b_e})``: the rows of :meth:`conditions` and, for every simply
        supported, clamped or fixed edge, the right-hand side ``b_e`` of a unit motion of that
        edge, ``A c = sum_e b_e u_e(t)`` (support motion ``w = u_e`` on edge ``e``): the rows
        ``int_edge X_k w dt = 0`` become ``= u_e int_edge X_k dt``; the other conditions
        (``w_nn = 0``, ``w_n = 0``) stay homogeneous for a rigid translation of the edge."""
        if self.discretization == "assumed_modes":
            return np.zeros((0, self.size)), {}
        rows, rhs = [], {}
        for name in EDGE_NAMES:
            edge_rows = self._rows(name)
            start = len(rows)
            rows += edge_rows
            if self.edges[name].kind in ("simply_supported", "clamped", "fixed"):
                b = np.zeros(len(edge_rows))
                b[: len(self._edge_integral(name))] = self._edge_integral(name)
                rhs[name] = (start, b)
        norms = np.array([np.linalg.norm(r) for r in rows])
        keep = norms > 0.0
        A = np.array([r / n for r, n in zip(rows, norms) if n > 0.0]).reshape(-1, self.size)
        out = {}
        for name, (start, b) in rhs.items():
            full = np.zeros(len(rows))
            full[start:start + b.size] = b
            out[name] = (full / np.where(keep, norms, 1.0))[keep]
        return A, out

    def _edge_integral(self, name: str) -> np.ndarray:
        """``int_edge X_k dt`` for the tangential functions ``X_k`` of edge ``name``."""
        normal, _, _, lt = self._edge(name)
        along = self.directions[1 - normal]
        s, w = np.polynomial.legendre.leggauss(2 * along.basis.size + 40)
        return lt * 0.5 * (w @ along.evaluate(0.5 * (s + 1.0)))

    @cached_property
    def reduction(self) -> np.ndarray:
        """``T`` with ``c = T z``: an orthonormal basis of the coefficients that meet every
        imposed boundary condition (:meth:`conditions`)."""
        return _null_space(list(self.conditions()), self.size)

    def reduced(self) -> tuple[np.ndarray, np.ndarray]:
        """``(T^T M T, T^T K T)`` on the independent coordinates ``z``."""
        T = self.reduction
        with one_blas_thread():
            M, K = T.T @ self.mass @ T, T.T @ self.stiffness_matrix @ T
        return 0.5 * (M + M.T), 0.5 * (K + K.T)

    def modes(self, count: int):
        """``(omega [rad/s], shapes (count, size) in the coefficients c, mass-normalised)``."""
        import scipy.linalg

        M, K = self.reduced()
        with one_blas_thread():
            w2, vec = scipy.linalg.eigh(K, M)
        count = min(count, w2.size)
        return np.sqrt(np.maximum(w2[:count], 0.0)), (self.reduction @ vec[:, :count]).T

    # -- fields ------------------------------------------------------------------------------
    def derivative(self, c: np.ndarray, x, y, dx: int = 0, dy: int = 0) -> np.ndarray:
        """``d^(dx+dy) w / dx^dx dy^dy`` of the coefficients ``c`` on the grid ``x`` x ``y``."""
        X, Y = self.directions
        C = np.asarray(c).reshape(X.size, Y.size)
        ex = X.evaluate(np.asarray(x, dtype=float) / self.a, dx) / self.a**dx
        ey = Y.evaluate(np.asarray(y, dtype=float) / self.b, dy) / self.b**dy
        return ex @ C @ ey.T

    def resultants(self, c: np.ndarray, x, y) -> dict:
        """Bending moments ``Mx, My, Mxy`` [N m/m] and shear forces ``Qx, Qy``, effective
        shears ``Vx, Vy`` [N/m] (Kirchhoff, per unit length) on the grid ``x`` x ``y``."""
        d = {(i, j): self.derivative(c, x, y, i, j)
             for i, j in ((2, 0), (0, 2), (1, 1), (3, 0), (1, 2), (2, 1), (0, 3))}
        D, nu = self.stiffness, self.poisson
        return {
            "Mx": -D * (d[2, 0] + nu * d[0, 2]), "My": -D * (d[0, 2] + nu * d[2, 0]),
            "Mxy": -D * (1.0 - nu) * d[1, 1],
            "Qx": -D * (d[3, 0] + d[1, 2]), "Qy": -D * (d[0, 3] + d[2, 1]),
            "Vx": -D * (d[3, 0] + (2.0 - nu) * d[1, 2]),
            "Vy": -D * (d[0, 3] + (2.0 - nu) * d[2, 1]),
        }

    @property
    def labels(self) -> tuple[str, ...]:
        X, Y = self.directions
        return tuple(f"{self.id}.{i}*{j}" for i in X.labels() for j in Y.labels())


def flexural_rigidity(E: float, h: float, nu: float) -> float:
    """``D = E h^3 / (12 (1 - nu^2))`` [N m]."""
    return E * h**3 / (12.0 * (1.0 - nu**2))


# -- loads, attachments and fields of a plate in a case ------------------------------------

def point_vector(plate: Plate, x: float, y: float) -> np.ndarray:
    """``N(x, y)``: the row with ``w(x, y) = N . c``; a point force ``F`` gives the load
    ``F N``, a point mass ``m`` the mass ``m N N^T``, a spring ``k`` the stiffness
    ``k N N^T``."""
    X, Y = plate.directions
    return np.kron(X.evaluate(x / plate.a)[0], Y.evaluate(y / plate.b)[0])


def patch_vector(plate: Plate, x: tuple[float, float], y: tuple[float, float]) -> np.ndarray:
    """``int_patch N dA`` over the rectangle ``x[0] <= x <= x[1]``, ``y[0] <= y <= y[1]``: the
    load of a unit uniform pressure there (the whole plate for the full sides). A product of
    1-D integrals, each by Gauss-Legendre on the sub-interval with enough nodes for the sines
    and polynomials of the basis."""
    X, Y = plate.directions

    def along(direction, lo, hi, length):
        n = 2 * direction.basis.size + 40
        s, w = np.polynomial.legendre.leggauss(n)
        lo, hi = lo / length, hi / length
        s = 0.5 * (hi - lo) * (s + 1.0) + lo
        return length * 0.5 * (hi - lo) * (w @ direction.evaluate(s))

    return np.kron(along(X, x[0], x[1], plate.a), along(Y, y[0], y[1], plate.b))


PLATE_FIELDS = ("displacement", "velocity", "Mx", "My", "Mxy", "Qx", "Qy")
MEMBRANE_FIELDS = ("displacement", "velocity")


EDGE_FIELDS = {"x0": ("Mx", "Mxy", "Vx"), "xa": ("Mx", "Mxy", "Vx"),
               "y0": ("My", "Mxy", "Vy"), "yb": ("My", "Mxy", "Vy")}
"""The resultants along each edge: normal moment, twisting moment, effective shear."""


def edge_fields(plate: Plate, q: np.ndarray, qdot: np.ndarray, x, y) -> dict:
    """``{edge: {field: (nt, n)}}`` along every edge, on the grid points ``y`` (edges
    ``x0``, ``xa``) or ``x`` (``y0``, ``yb``): ``displacement``, ``velocity`` and, for a
    plate, the normal moment (``Mx`` or ``My``), the twisting moment ``Mxy`` and the
    effective (Kirchhoff) shear ``Vx = -D (w_xxx + (2 - nu) w_xyy)`` or ``Vy`` [N/m], the
    edge load on a support or an edge beam (:func:`plate_fields` on the edge line)."""
    out = {}
    for name in EDGE_NAMES:
        at_x = name in ("x0", "xa")
        end = (plate.a if name == "xa" else 0.0) if at_x else (plate.b if name == "yb" else 0.0)
        f = plate_fields(plate, q, qdot, [end] if at_x else x, y if at_x else [end],
                         effective=True)
        line = {k: v[:, 0, :] if at_x else v[:, :, 0] for k, v in f.items()}
        keep = ("displacement", "velocity") + (() if plate.kind == "membrane"
                                               else EDGE_FIELDS[name])
        out[name] = {k: line[k] for k in keep}
    return out


def plate_fields(plate: Plate, q: np.ndarray, qdot: np.ndarray, x, y,
                 effective: bool = False) -> dict:
    """The grid fields over ``(nt, len(x), len(y))`` of the coefficients ``q``, ``qdot``
    ``(nt, size)``: ``displacement`` ``w``, ``velocity`` ``w_t`` and, for a plate, the bending
    moments ``Mx = -D (w_xx + nu w_yy)``, ``My = -D (w_yy + nu w_xx)``, ``Mxy = -D (1 - nu)
    w_xy`` [N m/m] and the shear forces ``Qx = -D (w_xxx + w_xyy)``, ``Qy = -D (w_yyy +
    w_xxy)`` [N/m] (:meth:`Plate.resultants`, the same sums, at every time at once); with
    ``effective`` also the effective shears ``Vx``, ``Vy``."""
    X, Y = plate.directions
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ex = [X.evaluate(x / plate.a, d) / plate.a**d for d in range(4)]
    ey = [Y.evaluate(y / plate.b, d) / plate.b**d for d in range(4)]
    shape = (np.shape(q)[0], X.size, Y.size)

    def field(C, i, j):
        return np.einsum("xi,tij,yj->txy", ex[i], C, ey[j], optimize=True)

    Q = np.asarray(q, dtype=float).reshape(shape)
    out = {"displacement": field(Q, 0, 0),
           "velocity": field(np.asarray(qdot, dtype=float).reshape(shape), 0, 0)}
    if plate.kind == "membrane":
        return out
    d = {k: field(Q, *k) for k in ((2, 0), (0, 2), (1, 1), (3, 0), (1, 2), (2, 1), (0, 3))}
    D, nu = plate.stiffness, plate.poisson
    out.update(Mx=-D * (d[2, 0] + nu * d[0, 2]), My=-D * (d[0, 2] + nu * d[2, 0]),
               Mxy=-D * (1.0 - nu) * d[1, 1], Qx=-D * (d[3, 0] + d[1, 2]),
               Qy=-D * (d[0, 3] + d[2, 1]))
    if effective:
        out.update(Vx=-D * (d[3, 0] + (2.0 - nu) * d[1, 2]),
                   Vy=-D * (d[0, 3] + (2.0 - nu) * d[2, 1]))
    return out


def grid_points(plate: Plate, output) -> tuple[np.ndarray, np.ndarray]:
    """``(x, y)``: the grid [m] of the plate's fields, ``output.grid[id]`` (``[nx, ny]`` or one
    number for both) or :data:`sdsm.case.schema.PLATE_GRID` points per direction, edges
    included (the first and last rows and columns are the fields along the edges)."""
    from sdsm.case.schema import PLATE_GRID

    n = output.grid.get(plate.id, PLATE_GRID) if output is not None else PLATE_GRID
    nx, ny = (n, n) if isinstance(n, int) else n
    return np.linspace(0.0, plate.a, int(nx)), np.linspace(0.0, plate.b, int(ny))
