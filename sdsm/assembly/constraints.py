"""Elimination of the linear matching conditions (README, The method §6).

Interfaces and supports give linear relations among the generalized coordinates,

    A Q = B lam(t),

with ``lam(t)`` the vector of prescribed motions (a support moving with the building, a rail
profile; zero rows for fixed points and joins). :func:`eliminate` finds every solution as

    Q = R lam(t) + T z,

``T`` an orthonormal basis of the null space of ``A`` (from a QR decomposition of ``A^T`` with
column pivoting, which also finds the rank when conditions are redundant) and ``R lam`` the
minimum-norm particular solution. Substituting into ``M Q'' + G Q' + K Q = F`` and projecting
onto ``T`` (virtual displacements ``dQ = T dz``) gives the reduced ODE on ``z``:

    T^T M T z'' + T^T G T z' + T^T K T z = T^T (F - M R lam'' - G R lam' - K R lam).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdsm.errors import BuildError, key_text


@dataclass(frozen=True)
class Reduction:
    """``Q = R lam + T z``: ``T`` is ``(n_Q, n_z)``, ``R`` is ``(n_Q, n_lam)``."""

    T: np.ndarray
    R: np.ndarray

    def expand(self, z: np.ndarray, lam: np.ndarray) -> np.ndarray:
        """Full coordinates from independent ones; ``z`` ``(..., n_z)``, ``lam`` ``(..., n_lam)``."""
        return z @ self.T.T + lam @ self.R.T


def eliminate(A: np.ndarray, B: np.ndarray, row_names=(), tol: float = 1e-10) -> Reduction:
    """Solve the matching conditions ``A Q = B lam`` for all ``lam``.

    Parameters
    ----------
    A : (n_c, n_Q) array
        One row per scalar condition.
    B : (n_c, n_lam) array
        How the prescribed motions enter each condition.
    row_names : sequence of str or key path
        The interface each row comes from (a key path such as ``('interfaces', 3)``), used to
        name conflicting conditions; the error's key is the first of them.

    Returns
    -------
    Reduction
        ``T`` (orthonormal null-space basis) and ``R`` (minimum-norm particular solution map).

    Raises
    ------
    BuildError
        When redundant conditions contradict each other, or no coordinate is left free.

    Examples
    --------
    Three coordinates, ``Q0 = lam`` (a moving support) and ``Q1 = Q0`` (a join), given twice:

    >>> import numpy as np
    >>> A = np.array([[1., 0, 0], [-1, 1, 0], [-1, 1, 0]])
    >>> B = np.array([[1.], [0], [0]])
    >>> red = eliminate(A, B)
    >>> red.T.shape, np.round(red.R.ravel(), 12).tolist()
    ((3, 1), [1.0, 1.0, 0.0])
    >>> np.round(np.abs(red.T.ravel()), 12).tolist()
    [0.0, 0.0, 1.0]
    """
    import scipy.linalg  # here, not at import: `sdsm validate` checks without it

    n_q = A.shape[1]
    if A.shape[0] == 0:
        return Reduction(np.eye(n_q), np.zeros((n_q, B.shape[1])))
    q, r, _ = scipy.linalg.qr(A.T, pivoting=True)
    diag = np.abs(np.diag(r))
    rank = int(np.sum(diag > tol * max(diag[0], 1.0))) if diag.size else 0
    T = q[:, rank:]
    return Reduction(T, _particular(A, B, row_names, tol, T.shape[1]))


def check_conditions(A: np.ndarray, B: np.ndarray, row_names=(), tol: float = 1e-10) -> np.ndarray:
    """The errors of :func:`eliminate` without scipy (numpy only, for ``sdsm validate``): the
    rank from the singular values instead of pivoted QR. Returns an orthonormal basis of the
    null space of ``A`` (columns; the free motions, what checks on ``T`` need)."""
    if A.shape[0] == 0:
        return np.eye(A.shape[1])
    _, s, vh = np.linalg.svd(A)
    rank = int(np.sum(s > tol * max(s[0], 1.0))) if s.size else 0
    _particular(A, B, row_names, tol, A.shape[1] - rank)
    return vh[rank:].T


def _particular(A, B, row_names, tol, free: int) -> np.ndarray:
    """``R`` (minimum-norm particular solution map), raising when no coordinate is ``free``
    or conditions contradict each other."""
    if free == 0:
        raise BuildError("the system has no free coordinate: every coordinate is fixed or "
                         "prescribed by the interfaces and supports")
    R = np.linalg.pinv(A, rcond=tol) @ B
    residual = np.abs(A @ R - B).max(axis=1) if B.size else np.zeros(A.shape[0])
    bad = np.nonzero(residual > 1e-8 * max(1.0, np.abs(B).max(initial=0.0)))[0]
    if bad.size:
        keys = list(dict.fromkeys(row_names[i] for i in bad if i < len(row_names)))
        names = [key_text(k) if isinstance(k, tuple) else str(k) for k in keys] or ["?"]
        first = keys[0] if keys and isinstance(keys[0], tuple) else None
        raise BuildError("contradictory matching conditions (redundant conditions that prescribe "
                         f"different motions): {', '.join(names)}", key=first)
    return R
