"""A linear time-invariant recurrence ``s_{k+1} = A s_k + W g_k`` run in compiled code.

A fixed-step integrator of a linear model whose matrices do not change (a constant length) has
one step map ``A`` for many steps; only the load ``b_k = W g_k`` changes. Instead of one Python
matrix-vector product a step, the recurrence is run in a basis where it decouples. First ``A``
is balanced, ``A = D A_b D^-1`` (``D`` diagonal, powers of two: exact). Then:

- **modal** (the usual case): ``A_b = V diag(lam) V^-1`` with ``cond(V) <=``
  :data:`MAX_CONDITION`; ``y = V^-1 D^-1 s`` obeys ``y_{k+1, j} = lam_j y_{k, j} + c_{k, j}``
  with ``c_k = V^-1 D^-1 W g_k``, independent components. ``A`` is real, so only one eigenvalue
  of each complex-conjugate pair is kept (the other component is its conjugate). The steps are
  cut into blocks (the output spacing): one real product of all loads with the blocks'
  weights ``lam^(b-1-j)`` gives every block's sum, and a first-order recurrence over the
  blocks (:func:`recurrence`, coefficient ``lam^b``) the states at the outputs, so no per-step
  work is left in Python. Round-off relative to the state's size is amplified by at most
  about ``cond(V)``;
- **Schur** (``V`` ill-conditioned or defective, as at ``rho_inf = 1`` or, for high modes,
  ``rho_inf = 0``): ``A_b = Q R Q^H`` (complex Schur form, ``Q`` unitary, ``R`` upper
  triangular); ``y = Q^H D^-1 s`` obeys ``y_{k+1, j} = R_jj y_{k, j} + (sum_{l > j} R_jl y_{k, l}
  + c_{k, j})``, so the components are found from the last to the first, each a first-order
  recurrence over all steps (:func:`recurrence`) whose input is known once the components
  after it are.
  Every transformation is unitary or exact, so round-off is amplified only as the recurrence
  itself amplifies it.

Either way the states agree with the step-by-step recurrence to round-off
(``tests/test_lti.py``: 1e-12 of the largest state over 3000 steps; in generalized-alpha runs
of the hanging rope 2e-13 to 1e-11 against the step-by-step integrator, where the step loop
gives 4e-14 to 1e-11).

The transforms and couplings use ``einsum``, not BLAS: BLAS products of these shapes
(``3n x 3n`` by ``3n x`` thousands of steps) are multi-threaded, and on a loaded machine the
threads wait for each other (measured 30 ms against 0.4 ms for one transform of 4096 steps,
50-180 ms against 2 ms for the couplings).
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

MAX_CONDITION = 1e3
"""Largest condition number of the (balanced) eigenvector matrix for the modal path."""
BLOCK = 32
"""Steps per block of the modal path (:func:`_blocked`)."""
SCAN = 64
"""Values per block of :func:`recurrence` (its Python iterations per level)."""


def recurrence(lam: np.ndarray, x: np.ndarray, y0: np.ndarray) -> np.ndarray:
    """``y_1 .. y_N`` (shape ``(q, N)``) of the independent first-order recurrences
    ``y_{k+1} = lam y_k + x_k`` (``lam``, ``y0`` of shape ``(q,)``, ``x`` of shape ``(q, N)``).

    Blocked so that no Python loop runs over the steps: the steps are cut into blocks of
    :data:`SCAN` (zero-padded at the end); ``SCAN`` vectorized updates over all blocks at once
    give each block's response from a zero start, the states entering the blocks obey the same
    kind of recurrence with ``lam^SCAN`` over the blocks (solved the same way, recursively), and
    each block adds its entering state times ``lam^(j+1)``. The work is two complex
    multiply-adds and two copies a value (about twice a compiled filter's time, without
    importing ``scipy.signal``), with ``SCAN`` Python iterations per level and ``log_SCAN(N)``
    levels. Every term is a product of powers of ``lam`` with the inputs, as in the plain
    recurrence, so no power of ``lam`` is ever inverted (no growth for ``|lam| <= 1``).

    >>> import numpy as np
    >>> lam, x = np.array([0.5 + 0.5j]), np.arange(1.0, 301.0)[None, :] * (1 + 0j)
    >>> y, plain = recurrence(lam, x, np.array([2.0 + 0j])), [2.0 + 0j]
    >>> for v in x[0]: plain.append(lam[0] * plain[-1] + v)
    >>> bool(np.allclose(y[0], plain[1:], rtol=1e-14, atol=0))
    True
    """
    q, N = x.shape
    lam = np.asarray(lam, dtype=complex)
    if N <= SCAN:
        out, y = np.empty((q, N), dtype=complex), np.asarray(y0, dtype=complex)
        for k in range(N):
            y = lam * y + x[:, k]
            out[:, k] = y
        return out
    blocks = -(-N // SCAN)
    # (SCAN, q, blocks): the j-th value of every block is one contiguous slab
    flat = np.zeros((q, blocks * SCAN), dtype=complex)
    flat[:, :N] = x
    local = np.ascontiguousarray(flat.reshape(q, blocks, SCAN).transpose(2, 0, 1))
    column = lam[:, None]
    for j in range(1, SCAN):
        local[j] += column * local[j - 1]
    powers = _powers(lam, SCAN)                                  # lam^0 .. lam^SCAN
    after = recurrence(powers[:, SCAN], local[-1], y0)           # states leaving the blocks
    entering = np.concatenate([np.asarray(y0, dtype=complex)[:, None], after[:, :-1]], axis=1)
    local += powers.T[1:, :, None] * entering[None, :, :]
    return local.transpose(1, 2, 0).reshape(q, blocks * SCAN)[:, :N]


def _times(P: np.ndarray, X: np.ndarray) -> np.ndarray:
    """``P @ X`` for a complex ``P`` and a real ``X`` (two real, single-threaded products)."""
    out = np.einsum("ij,jk->ik", P.real, X) * (1.0 + 0.0j)
    out.imag = np.einsum("ij,jk->ik", P.imag, X)
    return out


def _powers(lam, count):
    """``lam^e`` for ``e = 0 .. count``, shape ``(q, count + 1)`` (running products)."""
    out = np.empty((lam.size, count + 1), dtype=complex)
    out[:, 0] = 1.0
    out[:, 1:] = lam[:, None]
    return np.cumprod(out, axis=1)


def _partials(lam, P, g, starts, lengths):
    """``sum_{j < L} lam^(L-1-j) P g[start + j]`` for each ``(start, L)``, shape ``(q, R)``."""
    width = int(lengths.max()) if lengths.size else 0
    if width == 0:
        return np.zeros((lam.size, lengths.size), dtype=complex)
    j = np.arange(width)
    inside = j < lengths[:, None]                                  # (R, width)
    # where() and not a product with the mask: a non-finite load after the row must not leak
    index = np.minimum(starts[:, None] + j, g.shape[0] - 1)
    window = np.where(inside[:, :, None], g[index], 0.0)           # (R, width, p)
    powers = _powers(lam, width)
    weights = powers[:, np.where(inside, lengths[:, None] - 1 - j, 0)] * inside
    terms = np.einsum("qp,rjp->qrj", P.real, window) * (1.0 + 0.0j)
    terms.imag = np.einsum("qp,rjp->qrj", P.imag, window)
    return np.einsum("qrj,qrj->qr", terms, weights)


def _blocked(lam, P, g, y0, rows):
    """``y_r`` (shape ``(q, len(rows))``) of the independent recurrences ``y_{k+1} = lam y_k +
    P g_k`` (``q`` components, ``g`` of shape ``(N, p)``) at the increasing step counts
    ``rows``. From the first row on, the steps are cut into blocks of ``b`` steps (the rows'
    spacing when it is regular, as for output rows, else :data:`BLOCK`): the blocks' sums
    ``sum_j lam^(b-1-j) P g_(kb+j)`` are one real product of the loads with the ``(q, b p)``
    weights, the recurrence over blocks (``y <- lam^b y + block sum``) one vectorized
    :func:`recurrence` on ``N / b`` values; the first row and rows inside a block add partial
    sums. No per-step work in Python, about ``4 q p`` flops a step."""
    (q, p), N = P.shape, g.shape[0]
    o = int(rows[0])
    gaps = np.diff(rows[:-1])
    b = int(gaps[0]) if gaps.size and gaps[0] > 0 and np.all(gaps == gaps[0]) else BLOCK
    K = (N - o) // b
    first = _powers(lam, o)[:, o] * y0 + _partials(lam, P, g, np.array([0]), np.array([o]))[:, 0]
    Y = np.empty((q, K + 1), dtype=complex)
    Y[:, 0] = first
    if K:
        powers = _powers(lam, b)
        F = powers[:, b - 1 - np.arange(b), None] * P[:, None, :]    # (q, b, p)
        sums = _times(F.reshape(q, b * p), g[o: o + K * b].reshape(K, b * p).T)
        step = powers[:, b]
        Y[:, 1:] = recurrence(step, sums, first)
    block = (rows - o) // b
    off = rows - o - block * b                                        # 0 <= off < b
    out = Y[:, block]
    late = off > 0
    if np.any(late):
        start = o + block[late] * b
        out[:, late] = (_powers(lam, b)[:, off[late]] * out[:, late]
                        + _partials(lam, P, g, start, off[late]))
    return out


class StepFilter:
    """The decoupling of one step map ``A`` (``m x m``, real), computed once; :meth:`run` runs
    the recurrence over many steps. ``modal`` tells which path it takes."""

    def __init__(self, A: np.ndarray):
        A = np.array(A, dtype=float)
        balanced, (scale, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
        self.A, self.scale = A, np.asarray(scale, dtype=float)
        lam, V = np.linalg.eig(balanced)
        self.condition = float(np.linalg.cond(V))
        self.modal = self.condition <= MAX_CONDITION
        if self.modal:
            # one of each conjugate pair (weight 2 on the way back) and the real eigenvalues
            keep = lam.imag >= 0.0
            self.lam, self.V = lam[keep], V[:, keep]
            self.Vinv = np.linalg.inv(V)[keep]
            self.weight = np.where(lam[keep].imag > 0.0, 2.0, 1.0)
        else:
            self.R, self.Q = scipy.linalg.schur(balanced, output="complex")

    def matches(self, A: np.ndarray) -> bool:
        """Whether this is the filter of ``A``: the same map to round-off (``|A - A_0| <= 1e-14
        max|A_0|``; the step maps of successive chunks differ by the round-off of their step
        sizes, which the step loop also takes as equal within a chunk)."""
        return (A.shape == self.A.shape
                and np.max(np.abs(A - self.A)) <= 1e-14 * np.max(np.abs(self.A)))

    def run(self, s0: np.ndarray, W: np.ndarray, g: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """The states ``s_r`` at the step counts ``rows`` (``0 <= r <= N``; shape
        ``(len(rows), m)``) of ``s_{k+1} = A s_k + W g[k]`` from ``s_0 = s0``, for the load
        factors ``W`` (``m x p``) and ``g`` (``N x p``)."""
        rows = np.asarray(rows, dtype=int)
        x0 = (s0 / self.scale)[:, None]
        Ws = W / self.scale[:, None]
        if self.modal:
            Y = _blocked(self.lam, self.Vinv @ Ws, g, _times(self.Vinv, x0)[:, 0], rows)
            back = self.V * self.weight
        else:
            QH = self.Q.conj().T
            loads = np.ascontiguousarray(g.T)
            Y = self._coupled(_times(QH @ Ws, loads), _times(QH, x0)[:, 0])[:, rows]
            back = self.Q
        return np.einsum("ij,jk->ki", back, Y).real * self.scale

    def _coupled(self, c, y0):
        """``Y[:, k]`` of the triangular recurrence ``y_{k+1} = R y_k + c_k``, last component
        first."""
        R, (m, N) = self.R, c.shape
        Y = np.empty((m, N + 1), dtype=complex)
        Y[:, 0] = y0
        for j in range(m - 1, -1, -1):
            x = c[j] if j == m - 1 else c[j] + np.einsum("l,lk->k", R[j, j + 1:],
                                                         Y[j + 1:, :N])
            lam = R[j, j]
            Y[j, 1:] = recurrence(np.array([lam]), x[None, :], y0[j:j + 1])[0]
        return Y


__all__ = ["MAX_CONDITION", "StepFilter", "recurrence"]
