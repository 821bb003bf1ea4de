"""The per-step work of a reduced model, fused: one coefficient vector, one matrix product.

Every time-dependent part of the reduced system is a short linear combination of constant
matrices (:class:`sdsm.assembly.model.Stack`) with scalar factors from the components. Per
right-hand-side evaluation the :class:`Kernel`

1. evaluates all scalar factors once into one vector ``c = [1, c_1, ..., c_m]``
   (:meth:`Kernel.table`: each contribution's one coefficient function and each law's
   ``rows`` at that instant, in plain floats; the same call on an array of times gives the
   table of a chunk of steps, :func:`sdsm.solve.batched.coefficient_table`);
2. forms the residual ``r = f - G z' - K z`` (couplings to the prescribed motions included) as
   one product ``r = H (c[ri] * e[ci])`` with a preassembled ``H = [-K_a | -G_a | -X R_a | F_a]``
   (side by side, zero blocks dropped) and the extended state ``e = [z, z', lam, lam', lam'', 1]``;
3. solves ``M z'' = r``:

   - ``M`` constant: its Cholesky factor is computed once (``dpotrs`` per step);
   - ``M = M_0 + c M_1`` (one varying factor, e.g. one rope's ``rho l``): with ``S = M(c_ref)``
     ``= L L^T`` and ``L^-1 M_1 L^-T = V D V^T``, ``M(c)^-1 = W diag(1 / (1 + (c - c_ref) d))
     W^T``, ``W = L^-T V``, two matrix-vector products (computed once: a Cholesky factor and a
     symmetric eigendecomposition);
   - otherwise: ``M = [1, c] @ [M_0; M_a]`` and one LAPACK ``dposv``.

The matrices themselves, ``M = [1, c] @ [M_0; M_a]`` and likewise ``G``, ``K`` and ``f``, are
formed by :meth:`Kernel.combine` from a coefficient vector or a table of them (what
:meth:`sdsm.assembly.model.Model.matrices` returns); the fused products above are the same sums
restricted to what a step needs.
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import eigh, solve_triangular
from scipy.linalg.lapack import dposv, dpotrf, dpotrs

from sdsm.errors import PhysicsError


class Kernel:
    """The fused per-step evaluation of ``model`` (see the module docstring)."""

    def __init__(self, model):
        n, nl = model.n, model.reduction.R.shape[1]
        self.n, self.nl = n, nl
        self.laws = tuple(model.prescribed)
        if len(model.coefficient_sizes) != len(model.coefficient_fns):
            raise ValueError("Model.coefficient_sizes must give (nM, nG, nK, nF) for each of "
                             "its coefficient_fns")
        # (coefficient function, (nM, nG, nK, nF)) per time-dependent part
        self.parts = tuple(zip(model.coefficient_fns, model.coefficient_sizes))
        self.size = sum(sum(sizes) for _, sizes in self.parts)
        # position in c (after the leading 1) of the a-th coefficient of each kind, and the
        # slice of c each part fills
        pos = {k: [] for k in "MGKF"}
        slots = []
        at = 1
        for fn, sizes in self.parts:
            slots.append((fn, at, at + sum(sizes)))
            for kind, count in zip("MGKF", sizes):
                pos[kind].extend(range(at, at + count))
                at += count
        self._slots = tuple((fn, lo, hi) for fn, lo, hi in slots if hi > lo)
        self._fns = tuple(fn for fn, _, _ in self._slots)
        self.pos = {k: np.array([0] + v, dtype=np.intp) for k, v in pos.items()}
        # one buffer [e, c_1, ..., c_m]: the last entry of e (the 1) is also c[0], so one
        # assignment per step writes the prescribed rows and every factor
        ne = 3 * n + 3 * nl + 1
        self._w = np.zeros(ne + self.size)
        self.e, self.c = self._w[:ne], self._w[ne - 1:]
        self.e[-1] = 1.0
        self._residual_operator(model)
        self._wri = self.ri + (ne - 1)   # c[ri] as positions in the buffer
        self._flat = {k: np.concatenate([getattr(model, k).X0.reshape(1, -1),
                                         getattr(model, k).X.reshape(-1, n * n)])
                      for k in "MGK"}
        self._f_operator(model)
        self._pos_all = np.concatenate([self.pos[k] for k in "MGK"])
        self._flat_all = np.concatenate([self._flat[k] for k in "MGK"])
        self._scale = {}
        # indicators of the M, G and K entries of _pos_all (the weights of one step system)
        self._kinds = tuple(np.concatenate([np.full(self.pos[j].size, float(j == k))
                                            for j in "MGK"]) for k in "MGK")
        self._mass(model)

    # ------------------------------------------------------------------ assembly (once)
    def _residual_operator(self, model):
        """``H``, ``ri``, ``ci`` with ``f - M a - G z' - K z = H (c[ri] * e[ci])``; the first-order
        right-hand side uses the columns without ``M a`` (``a = 0`` there)."""
        n, nl = self.n, self.nl
        z, v, acc = np.arange(n), n + np.arange(n), 2 * n + np.arange(n)
        lam = [3 * n + k * nl + np.arange(nl) for k in range(3)]
        one = np.array([3 * n + 3 * nl])
        blocks, ri, ci = [], [], []

        def add(block, coefficient, state):
            if block.size and np.any(block):
                blocks.append(block)
                ri.append(np.full(block.shape[1], coefficient, dtype=np.intp))
                ci.append(state)

        for kind, state, lam_k in (("K", z, lam[0]), ("G", v, lam[1]), ("M", acc, lam[2])):
            stack, p = getattr(model, kind), self.pos[kind]
            mats = [stack.X0] + list(stack.X)
            coupling = [stack.XR0] + list(stack.XR)
            for a in range(len(mats)):
                add(-mats[a], p[a], state)
                add(-coupling[a], p[a], lam_k)
        add(model.F0[:, None], 0, one)
        for a in range(model.F.shape[0]):
            add(model.F[a][:, None], self.pos["F"][a + 1], one)
        if blocks:
            H, ri, ci = np.hstack(blocks), np.concatenate(ri), np.concatenate(ci)
        else:
            H, ri, ci = np.zeros((n, 0)), np.zeros(0, np.intp), np.zeros(0, np.intp)
        self.Ha, self.ria, self.cia = np.ascontiguousarray(H), ri, ci
        keep = (ci < 2 * n) | (ci >= 3 * n)
        self.H, self.ri, self.ci = np.ascontiguousarray(H[:, keep]), ri[keep], ci[keep]

    def _f_operator(self, model):
        """``f`` alone (for :meth:`matrices`): the F and coupling columns of ``H``."""
        keep = self.ci >= 3 * self.n
        self.Hf, self.rf, self.cf = (np.ascontiguousarray(self.H[:, keep]), self.ri[keep],
                                     self.ci[keep])

    def _mass(self, model):
        M = model.M
        self.mode, t0 = "general", model.t_span[0]
        count = M.X.shape[0]
        if count == 0:
            factor, info = dpotrf(M.X0, lower=1)
            # a failed factor is reported by the first solve (the matrices stay available,
            # e.g. to say along which coordinate M is not positive)
            self.mode, self.factor, self._factor_info = "constant", factor, info
        elif count == 1:
            self.fill(t0)
            c_ref = float(self.c[self.pos["M"][1]])
            S = M.X0 + c_ref * M.X[0]
            L, info = dpotrf(S, lower=1, clean=1)
            if info == 0:
                Li_M1 = solve_triangular(L, M.X[0], lower=True)
                C = solve_triangular(L, Li_M1.T, lower=True)
                d, V = eigh(0.5 * (C + C.T))
                self.W = np.ascontiguousarray(solve_triangular(L.T, V, lower=False))
                self.WT = np.ascontiguousarray(self.W.T)
                self.d, self.c_ref = d, c_ref
                self.d_lo, self.d_hi = float(d.min()), float(d.max())
                self.mode, self.iM = "pencil", int(self.pos["M"][1])
                self.WTH = np.ascontiguousarray(self.WT @ self.H)

    # ------------------------------------------------------------------ coefficients
    def table(self, t, frozen: bool = False):
        """``(C, L)`` at ``t``: ``C = [1, c_1, ..., c_m]`` the coefficient vector, shape
        ``(1 + size,)``, and ``L = [lam, lam', lam'']`` the prescribed rows, shape ``(3 nl,)``
        (rates zero when ``frozen``); for a 1-d array of ``T`` times the table of them, shapes
        ``(T, 1 + size)`` and ``(T, 3 nl)``. Each part's coefficient function and each law's
        rows are called once, with the instant (plain floats: the per-step path, :meth:`fill`)
        or with the array (elementwise: row ``k`` equals the vector at ``t[k]``)."""
        if isinstance(t, float):
            values = np.array(self._instant(t, frozen))
            k = 3 * self.nl
            return values[k:], values[:k]
        t = np.asarray(t, dtype=float).reshape(-1)
        C = np.empty((1 + self.size, t.size))
        L = np.empty((3, self.nl, t.size))
        C[0] = 1.0
        try:
            for fn, lo, hi in self._slots:
                C[lo:hi] = fn(t, frozen)
            for j, law in enumerate(self.laws):
                rows = law.rows(t)
                L[0, j] = rows[0]
                L[1, j] = 0.0 if frozen else rows[1]
                L[2, j] = 0.0 if frozen else rows[2]
        except ArithmeticError as exc:  # e.g. l**2 of an absurd length: a float overflow
            raise PhysicsError.out_of_range(float(t[0]), exc) from None
        return np.ascontiguousarray(C.T), np.ascontiguousarray(L.reshape(-1, t.size).T)

    def _instant(self, t: float, frozen: bool) -> list:
        """``[lam, lam', lam'', 1, c_1, ..., c_m]`` at the instant ``t`` in plain floats (the
        tail of the step buffer from ``e[3n]`` on)."""
        values = [1.0]
        try:
            for fn in self._fns:
                values.extend(fn(t, frozen))
            rows = [law.rows(t) for law in self.laws]
        except ArithmeticError as exc:  # e.g. l**2 of an absurd length: a float overflow
            raise PhysicsError.out_of_range(t, exc) from None
        if not rows:
            return values
        lam = [r[0] for r in rows]
        if frozen:
            return lam + [0.0] * (2 * len(rows)) + values
        return lam + [r[1] for r in rows] + [r[2] for r in rows] + values

    def combine(self, C: np.ndarray, L: np.ndarray):
        """``(M, G, K, f)`` of the coefficient vectors ``C`` and prescribed rows ``L`` of
        :meth:`table` (one instant, or leading axes of a table): :meth:`stacks` and
        :meth:`loads`."""
        return (*self.stacks(C), self.loads(C, L))

    def stacks(self, C: np.ndarray):
        """``(M, G, K)``: ``X = C[pos_X] @ [X_0; X_a]`` for each (leading axes of ``C`` kept)."""
        shape, n = C.shape[:-1], self.n
        return tuple((C[..., self.pos[k]] @ self._flat[k]).reshape(shape + (n, n)) for k in "MGK")

    def step_matrices(self, C: np.ndarray, wm, wg, wk) -> np.ndarray:
        """``wm M + wg G + wk K`` at the coefficient vectors ``C`` (leading axes kept; the
        weights scalars or arrays of the leading shape): the weights applied to the
        coefficients, then one product with the three stacks together (a third of the products
        of forming each matrix)."""
        joined = self.__dict__.get("_joined")
        if joined is None:
            joined = self._joined = (
                np.concatenate([self.pos[k] for k in "MGK"]),
                np.concatenate([self._flat[k] for k in "MGK"]),
                [np.concatenate([np.full(self.pos[j].size, float(j == k)) for j in "MGK"])
                 for k in "MGK"])
        pos, flat, kinds = joined
        w = [np.asarray(x, dtype=float)[..., None] for x in (wm, wg, wk)]
        scale = w[0] * kinds[0] + w[1] * kinds[1] + w[2] * kinds[2]
        n = self.n
        return ((C[..., pos] * scale) @ flat).reshape(C.shape[:-1] + (n, n))

    def loads(self, C: np.ndarray, L: np.ndarray) -> np.ndarray:
        """``f = T^T F - MR lam'' - GR lam' - KR lam``: the load and coupling columns of the
        residual operator at ``C``, ``L``."""
        e = np.zeros(C.shape[:-1] + (self.e.size,))
        e[..., 3 * self.n: 3 * self.n + L.shape[-1]] = L
        e[..., -1] = 1.0
        return (C[..., self.rf] * e[..., self.cf]) @ self.Hf.T

    # ------------------------------------------------------------------ per step
    def fill(self, t: float) -> np.ndarray:
        """Evaluate every scalar factor at ``t`` into ``self.c`` (and the prescribed motions
        into ``self.e``): :meth:`table` into the step buffer; returns ``self.c``."""
        self._w[3 * self.n:] = self._instant(float(t), False)
        return self.c

    def residual(self, t: float, y: np.ndarray) -> np.ndarray:
        """``f - G z' - K z`` at ``t`` for ``y = [z, z']`` (after :meth:`fill`)."""
        e = self.e
        e[: 2 * self.n] = y
        return self.H @ (self.c[self.ri] * e[self.ci])

    def solve(self, t: float, r: np.ndarray) -> np.ndarray:
        """``M(t)^-1 r`` (after :meth:`fill`)."""
        if self.mode == "pencil":
            delta = self.c[self.iM] - self.c_ref
            if 1.0 + delta * self.d_lo <= 0.0 or 1.0 + delta * self.d_hi <= 0.0:
                raise PhysicsError(f"mass matrix not positive definite at t = {t:.6g} s",
                                   time=t)
            return self.W @ ((self.WT @ r) / (1.0 + delta * self.d))
        if self.mode == "constant":
            x, info = dpotrs(self.factor, r, lower=1)
            info = info or self._factor_info
        else:
            M = (self.c[self.pos["M"]] @ self._flat["M"]).reshape(self.n, self.n)
            _, x, info = dposv(M, r)
        if info != 0:
            raise PhysicsError(f"mass matrix not positive definite at t = {t:.6g} s "
                               f"(LAPACK info {info})", time=t)
        return x

    def accelerations(self, C: np.ndarray, L: np.ndarray, y: np.ndarray,
                      loads: np.ndarray) -> np.ndarray | None:
        """``M^-1 (f - G z' - K z + loads)`` at a table of times, shape ``(T, n)``: ``C`` and
        ``L`` the coefficient vectors and prescribed rows of each time
        (:func:`sdsm.solve.batched.coefficient_table`), ``y = [z, z']`` and ``loads`` one row
        per time. The residuals are one product with the operator of :meth:`residual`, the
        mass solves those of :meth:`solve` stacked; None when a mass matrix is not positive
        definite (the caller goes time by time to name the first)."""
        n, nl = self.n, self.nl
        ne = 3 * n + 3 * nl + 1
        w = np.zeros((C.shape[0], ne - 1 + C.shape[1]))
        w[:, :2 * n] = y
        w[:, 3 * n:3 * n + 3 * nl] = L
        w[:, ne - 1:] = C
        r = (w[:, self._wri] * w[:, self.ci]) @ self.H.T + loads
        if self.mode == "pencil":
            scale = 1.0 + (C[:, self.iM] - self.c_ref)[:, None] * self.d
            if np.any(scale <= 0.0):
                return None
            return ((r @ self.W) / scale) @ self.WT
        if self.mode == "constant":
            x, info = dpotrs(self.factor, r.T, lower=1)
            return x.T if info == 0 and self._factor_info == 0 else None
        M = (C[:, self.pos["M"]] @ self._flat["M"]).reshape(-1, n, n)
        try:
            low = np.linalg.cholesky(M)
        except np.linalg.LinAlgError:
            return None
        half = np.linalg.solve(low, r[:, :, None])
        return np.linalg.solve(np.swapaxes(low, 1, 2), half)[:, :, 0]

    def acceleration(self, t: float, y: np.ndarray, load=None) -> np.ndarray:
        """``z'' = M^-1 (f - G z' - K z + load)`` at ``t`` for ``y = [z, z']`` (``load``: a
        constant force vector on the coordinates, e.g. a controller's held inputs)."""
        t = float(t)
        self.fill(t)
        r = self.residual(t, y)
        return self.solve(t, r if load is None else r + load)

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """``y' = [z', M^-1 (f - G z' - K z)]``."""
        t, n = float(t), self.n
        if self.mode != "pencil":
            self.fill(t)
            return np.concatenate((y[n:], self.solve(t, self.residual(t, y))))
        self.fill(t)
        w = self._w
        w[: 2 * n] = y
        delta = self.c[self.iM] - self.c_ref
        if 1.0 + delta * self.d_lo <= 0.0 or 1.0 + delta * self.d_hi <= 0.0:
            raise PhysicsError(f"mass matrix not positive definite at t = {t:.6g} s", time=t)
        q = self.WTH @ (w[self._wri] * w[self.ci])
        return np.concatenate((y[n:], self.W @ (q / (1.0 + delta * self.d))))

    def matrices(self, t: float, frozen: bool = False):
        """``(M, G, K, f)`` at ``t`` (:meth:`combine` of :meth:`table`)."""
        return self.combine(*self.table(float(t), frozen))

    def structural(self, t: float, wm: float, wg: float, wk: float, state: np.ndarray):
        """``(A, r)`` of one implicit structural step at ``t``: ``A = wm M + wg G + wk K`` and
        ``r = f - M a - G v - K d`` for ``state = [d, v, a]`` (see
        :class:`sdsm.solve.generalized_alpha.FixedAlpha`)."""
        c, n = self.fill(t), self.n
        scale = self._scale.get((wm, wg, wk))
        if scale is None:
            mm, mg, mk = self._kinds
            scale = wm * mm + wg * mg + wk * mk
            if len(self._scale) < 16:  # fixed steps reuse their weights; adaptive ones do not
                self._scale[(wm, wg, wk)] = scale
        A = ((c[self._pos_all] * scale) @ self._flat_all).reshape(n, n)
        self.e[: 3 * n] = state
        return A, self.Ha @ (c[self.ria] * self.e[self.cia])
