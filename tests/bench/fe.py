"""Finite-element baseline for the benchmarks: a string or rod discretized by linear elements
with consistent mass on the same mapped domain ``xi = x / l(t) in [0, 1]`` as sdsm, with the
same Eulerian moving-domain terms.

The Galerkin projection is the one of :mod:`sdsm.components.distributed` with the sine basis
replaced by hat functions ``N_i`` on ``n_el`` equal elements:

    M = sum_a cM_a I(M_TERMS[a]),  G = sum_a cG_a I(G_TERMS[a]),  K = sum_a cK_a I(K_TERMS[a])

where the scalar coefficients ``cM, cG, cK`` are taken from the sdsm component itself
(``Distributed.coefficients(t)``), so both discretizations see exactly the same physics, and
``I(p; a, b) = int xi^p N_i^(a) N_k^(b) dxi``. The terms with a second derivative (``b = 2``),
which hat functions do not have, are integrated by parts:

    int xi^p N_i N_k'' = [xi^p N_i N_k']_0^1 - p int xi^(p-1) N_i N_k' - int xi^p N_i' N_k'.

Everything is tridiagonal: matrices are kept in banded form, the mass solve is a banded Cholesky
(``solveh_banded``), the matrix-vector products are banded, eigenvalues come from sparse
shift-invert ``eigsh``. End attachments (a point mass with springs and dampers to ground at the
end node) are added to the last node; the start node is fixed or follows a prescribed law.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg

from sdsm.components.distributed import G_TERMS, K_TERMS, M_TERMS

_GX, _GW = np.polynomial.legendre.leggauss(3)
_GX, _GW = 0.5 * (_GX + 1.0), 0.5 * _GW


def _integrals(n_el: int):
    """``{(p, a, b): (3, N+1) bands}`` (upper, main, lower, diagonal-ordered) of
    ``int xi^p N_i^(a) N_k^(b)`` over ``[0, 1]`` for a, b in {0, 1}, p in {0, 1, 2}, and the
    by-parts forms of b = 2; assembled element by element with 3-point Gauss (exact here)."""
    n = n_el + 1
    he = 1.0 / n_el
    x = (np.arange(n_el)[:, None] + _GX[None, :]) * he          # (n_el, 3) Gauss points
    shape = [np.stack([1.0 - _GX, _GX]),                          # (2, 3): N, per local node
             np.stack([-np.ones(3), np.ones(3)]) / he]            # N'
    out = {}
    for p in range(3):
        w = _GW[None, :] * he * x**p                              # (n_el, 3)
        for a in range(2):
            for b in range(2):
                loc = np.einsum("iq,eq,jq->eij", shape[a], w, shape[b])   # (n_el, 2, 2)
                ab = np.zeros((3, n))
                ab[1, :-1] += loc[:, 0, 0]
                ab[1, 1:] += loc[:, 1, 1]
                ab[0, 1:] = loc[:, 0, 1]                          # A[e, e+1]
                ab[2, :-1] = loc[:, 1, 0]                         # A[e+1, e]
                out[(p, a, b)] = ab
    for p in range(3):
        B = np.zeros((3, n))
        B[2, -2] += -1.0 / he                                     # xi = 1: row N, cols N-1, N
        B[1, -1] += 1.0 / he
        if p == 0:                                                # xi = 0: only p = 0 survives
            B[1, 0] -= -1.0 / he
            B[0, 1] -= 1.0 / he
        first = p * out[(p - 1, 0, 1)] if p > 0 else 0.0
        out[(p, 0, 2)] = B - first - out[(p, 1, 1)]
    return out


def _restrict(ab: np.ndarray, lo: int, hi: int):
    """Band of the rows/columns ``lo..hi-1`` and the column of node 0 in those rows."""
    sub = ab[:, lo:hi].copy()
    sub[0, 0] = 0.0                                               # upper entry left of lo
    sub[2, -1] = 0.0                                              # lower entry below hi-1
    coupling = np.zeros(hi - lo)
    if lo == 1:
        coupling[0] = ab[2, 0]                                    # A[1, 0]
    return sub, coupling


def band_matvec(ab: np.ndarray, x: np.ndarray) -> np.ndarray:
    y = ab[1] * x
    y[:-1] += ab[0, 1:] * x[1:]
    y[1:] += ab[2, :-1] * x[:-1]
    return y


class FEComponent:
    """Linear-element model of one sdsm string or rod ``comp`` with ``n_el`` elements.

    ``start``: ``'fixed'`` or ``'prescribed'`` (displacement ``law.evaluate(t)[:3]``);
    ``end``: ``'fixed'`` or ``'free'`` (carrying ``end_mass``, ``end_spring``, ``end_damper``
    to ground). The unknowns are the free nodal displacements.
    """

    def __init__(self, comp, n_el: int, *, start="fixed", end="free", end_mass=0.0,
                 end_spring=0.0, end_damper=0.0, law=None):
        self.comp, self.n_el, self.law = comp, int(n_el), law
        ints = _integrals(self.n_el)
        n = self.n_el + 1
        lo = 1
        hi = n if end == "free" else n - 1
        self.free = np.arange(lo, hi)
        self.start = start
        self.nodes = np.linspace(0.0, 1.0, n)
        self.n = self.free.size

        def restrict(keys):
            parts = [_restrict(ints[k], lo, hi) for k in keys]
            return np.stack([b for b, _ in parts]), np.stack([c for _, c in parts])
        self.Mb, self.Mc = restrict(M_TERMS)
        self.Gb, self.Gc = restrict(G_TERMS)
        self.Kb, self.Kc = restrict(K_TERMS)
        self.extra = np.zeros((3, self.n))                   # end mass, damper, spring
        if end == "free":
            self.extra[:, -1] = (end_mass, end_damper, end_spring)
        self.load = np.zeros(self.n)
        if comp.kind == "rod":                               # int N_i, for the rod's weight
            w = np.full(n, 1.0 / self.n_el)
            w[[0, -1]] *= 0.5
            self.load = w[self.free]

    def matrices(self, t: float, frozen: bool = False):
        """Banded ``(M, G, K)`` (``(3, n)`` each) and the load ``f`` at ``t``."""
        # the plain-float per-step path sdsm's kernel uses, for a like-for-like cost
        c = np.array(self.comp.coefficients(float(t), frozen))
        cM, cG, cK, cF = c[:1], c[1:4], c[4:11], c[11:]
        M = np.tensordot(cM, self.Mb, 1)
        G = np.tensordot(cG, self.Gb, 1)
        K = np.tensordot(cK, self.Kb, 1)
        M[1] += self.extra[0]
        G[1] += self.extra[1]
        K[1] += self.extra[2]
        f = cF[0] * self.load if cF.size else np.zeros(self.n)
        if self.start == "prescribed":
            lam = np.array(self.law.rows(float(t))[:3], dtype=float)
            if frozen:
                lam[1:] = 0.0
            f = f - (cM @ self.Mc) * lam[2] - (cG @ self.Gc) * lam[1] - (cK @ self.Kc) * lam[0]
        return M, G, K, f

    def sparse(self, ab: np.ndarray):
        return scipy.sparse.diags([ab[2, :-1], ab[1], ab[0, 1:]], [-1, 0, 1], format="csc")

    def omega(self, count: int, t: float = 0.0) -> np.ndarray:
        """Lowest ``count`` natural frequencies [rad/s] of the frozen system at ``t``."""
        M, _, K, _ = self.matrices(t, frozen=True)
        Ks, Ms = self.sparse(K), self.sparse(M)
        Ks = 0.5 * (Ks + Ks.T)
        if self.n <= 60:
            w2 = scipy.linalg.eigh(Ks.toarray(), Ms.toarray(), eigvals_only=True)[:count]
        else:
            w2 = np.sort(scipy.sparse.linalg.eigsh(Ks, k=count, M=Ms, sigma=0.0,
                                                   return_eigenvectors=False))
        return np.sqrt(w2)

    def static(self, t: float) -> np.ndarray:
        _, _, K, f = self.matrices(t)
        return scipy.linalg.solve_banded((1, 1), K, f)

    def first_order(self):
        """``y' = fun(t, y)`` with ``y = [d, d']`` (banded solves)."""
        n = self.n

        def fun(t, y):
            M, G, K, f = self.matrices(t)
            rhs = f - band_matvec(G, y[n:]) - band_matvec(K, y[:n])
            upper = M[:2].copy()
            acc = scipy.linalg.solveh_banded(upper, rhs, check_finite=False)
            return np.concatenate([y[n:], acc])

        return fun

    def end_displacement(self, d: np.ndarray) -> np.ndarray:
        """Displacement of the end node (the last unknown) along the rows of ``d``."""
        return d[..., -1]

    def field(self, d: np.ndarray, xi: np.ndarray, t: float) -> np.ndarray:
        """Displacement on ``xi`` from the free nodal values ``d`` (linear interpolation)."""
        full = np.zeros(self.n_el + 1)
        full[self.free] = d
        if self.start == "prescribed":
            full[0] = self.law.evaluate(t)[0]
        return np.interp(xi, self.nodes, full)


def integrate(fun, times, y0, method="DOP853", rtol=1e-8, atol=1e-10):
    """``y`` at ``times`` by scipy's ``solve_ivp`` (the same integrator classes sdsm uses);
    returns ``(y (nt, ny), nfev)``."""
    from scipy.integrate import solve_ivp

    sol = solve_ivp(fun, (times[0], times[-1]), y0, method=method, t_eval=times, rtol=rtol,
                    atol=atol)
    if sol.status != 0:
        raise RuntimeError(f"FE integration failed: {sol.message}")
    return sol.y.T, sol.nfev


class FEBeam:
    """Hermite cubic elements (``w``, ``w_x`` per node) for the static clamped tensioned beam
    ``EI w'''' - P w'' = q`` on ``[0, l]``: the classical stiffness ``EI int N'' N''`` plus the
    geometric stiffness ``P int N' N'`` and the consistent load ``q int N``.

    End moment and shear come two ways: from the element's own interpolant at the end
    (``EI w''(0)``, ``-EI w'''(0)``, which converge slowly) and from the support reactions of
    the assembled equations (``K u - f`` at the clamped degrees of freedom, which is how FE
    codes report end forces and which is far more accurate)."""

    def __init__(self, length, bending_stiffness, tension, load, n_el):
        self.l, self.ei, self.p, self.q, self.n_el = length, bending_stiffness, tension, load, n_el
        h = length / n_el
        kb = bending_stiffness / h**3 * np.array([
            [12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
            [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
        kg = tension / (30 * h) * np.array([
            [36, 3 * h, -36, 3 * h], [3 * h, 4 * h * h, -3 * h, -h * h],
            [-36, -3 * h, 36, -3 * h], [3 * h, -h * h, -3 * h, 4 * h * h]])
        fe = load * h * np.array([0.5, h / 12, 0.5, -h / 12])
        nd = 2 * (n_el + 1)
        self.K_full = scipy.sparse.lil_matrix((nd, nd))
        f = np.zeros(nd)
        for e in range(n_el):
            idx = slice(2 * e, 2 * e + 4)
            self.K_full[idx, idx] += kb + kg
            f[idx] += fe
        self.K_full = self.K_full.tocsr()
        self.f, self.h, self.n = f, h, nd - 4

    def solve(self):
        """Nodal ``u`` (all dofs, ends clamped) by a sparse solve of the interior dofs."""
        inner = np.arange(2, self.n + 2)
        Kii = self.K_full[inner][:, inner].tocsc()
        u = np.zeros(self.n + 4)
        u[inner] = scipy.sparse.linalg.spsolve(Kii, self.f[inner])
        return u

    def end_forces(self, u):
        """``{'interpolant': (M(0), V(0)), 'reaction': (M(0), V(0))}`` at ``x = 0``."""
        h, ei = self.h, self.ei
        w2, t2 = u[2], u[3]
        m_el = ei * (6.0 / h**2 * w2 - 2.0 / h * t2)
        v_el = -ei * (-12.0 / h**3 * w2 + 6.0 / h**2 * t2)
        r = self.K_full[:2] @ u - self.f[:2]
        # K u - f at the clamped end is minus the support's force and moment on the beam:
        # V(0) = -r_w, M(0) = -r_theta (both checked against the exact P = 0 solution)
        return {"interpolant": (m_el, v_el), "reaction": (-r[1], -r[0])}
