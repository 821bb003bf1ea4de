"""Faults injected into a run for the failure tests: a right-hand side or a generalized-alpha
load that turns NaN after a given time (standing in for a blow-up)."""
from __future__ import annotations

import numpy as np

from sdsm.solve import batched
from sdsm.assembly import model as assembled


def poison_rhs_after(monkeypatch, t0: float) -> None:
    """The first-order right-hand side is NaN for ``t > t0`` (an ODE integrator then fails)."""
    real = assembled.first_order

    def poisoned(model):
        fun, jac = real(model)
        return (lambda t, y: fun(t, y) * (np.nan if t > t0 else 1.0)), jac

    monkeypatch.setattr(assembled, "first_order", poisoned)


def poison_alpha_loads_after(monkeypatch, t0: float) -> None:
    """The generalized-alpha step maps of a chunk (:func:`sdsm.solve.batched._maps_of`) carry a
    NaN load at intermediate times ``> t0``: in the last column of each step's map, or in the
    per-step loads ``g`` of a shared map (run by the time-invariant filter)."""
    real = batched._maps_of

    def poisoned(kernel, C, L, ts, hs, constants, steady, work=None, load=None):
        T, B = real(kernel, C, L, ts, hs, constants, steady, work, load)
        if B is None:
            T = T.copy()
            T[ts > t0, :, -1] = np.nan
        else:
            W, g = B
            g = g.copy()
            g[ts > t0] = np.nan
            B = (W, g)
        return T, B

    monkeypatch.setattr(batched, "_maps_of", poisoned)
