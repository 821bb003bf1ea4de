"""Stacked generalized-alpha: the fixed-step structural integrator for a group of models of the
same structure, all integrated together along a leading case axis.

Cases of a study often differ only in parameter values (a car mass, a rope density): their
reduced models have the same coordinates, the same constant stacks' shapes and the same scalar
factors at the same places, only the numbers differ. :func:`signature` states that structure
(the kernel's block layout, the shapes and the time grid); models with equal signatures take
the same steps ``t_n``, ``h`` of :class:`sdsm.solve.generalized_alpha.FixedAlpha`, so with the
state ``s = [d, v, a]`` of every case as one row of ``S`` (shape ``(cases, 3n)``) each step is

1. ``S_bar = S @ bar^T``: the generalized-midpoint states (``bar`` depends on ``h`` and the
   method's constants only, so it is shared by every case);
2. ``r_i = g_i(t*) + H_i (c_i[ri] * S_bar_i[ci])``: each case's residual ``f - M a - G v - K d``
   at ``t* = t_n + (1 - alpha_f) h`` from its kernel's preassembled operator ``H_i``
   (:class:`sdsm.assembly.kernel.Kernel`; ``g_i`` its load and prescribed-motion columns, known
   before the step), one stacked matrix-vector product;
3. ``a_new = A^-1 r`` with ``A_i = w_m M_i + w_g G_i + w_k K_i`` at ``t*``: one stacked
   ``np.linalg.solve`` over the case axis;
4. ``S = [S, a_new] @ update^T``: the Newmark update, again shared.

The matrices ``A_i`` and the load columns ``g_i`` of a block of steps come from each case's
coefficient table over those steps' times (:func:`sdsm.solve.batched.coefficient_table`,
vectorized over time), in one stacked product with the case's flattened constant stacks. The
equations and steps are those of the case-by-case integrator, so every case's states agree
with its own run to round-off (``tests/test_stacked.py``).

A case that fails (a singular step matrix, a non-finite state) leaves the group with its
error (what its own run would raise, with the number of outputs filled) and the others go on;
a case may also end early (``ends``: the outputs its configuration stays valid for).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from sdsm.errors import PhysicsError
from sdsm.solve import batched
from sdsm.solve.generalized_alpha import newmark_maps, parameters, step_counts

BLOCK_BYTES = 32 * 2**20
"""Memory bound of one block's stacked step matrices and load columns [bytes]."""
MAX_BLOCK = 256
"""Most steps per block (the coefficient tables cost mostly per call)."""


@dataclass(frozen=True)
class Signature:
    """What models must share to be integrated together: the kernel's layout (coordinates,
    prescribed motions, positions of every scalar factor and of every residual column) and the
    steps (output times, sub-steps, spectral radius)."""

    n: int
    n_prescribed: int
    layout: tuple
    times: tuple
    counts: tuple
    rho_inf: float


def signature(model, settings, times: np.ndarray) -> Signature:
    """The :class:`Signature` of ``model`` integrated with ``settings`` on the output
    ``times``."""
    kernel = model.kernel
    sizes = tuple(tuple(int(s) for s in sizes) for _, sizes in kernel.parts)
    layout = (kernel.size, sizes, tuple(kernel.ria.tolist()), tuple(kernel.cia.tolist()),
              tuple(tuple(kernel.pos[k].tolist()) for k in "MGKF"), len(kernel.laws))
    times = np.asarray(times, dtype=float)
    return Signature(model.n, kernel.nl, layout, tuple(times.tolist()),
                     tuple(step_counts(times, settings.max_step).tolist()),
                     float(getattr(settings, "spectral_radius", 0.9)))


@dataclass
class Outcome:
    """The group's states: ``y[i, k] = [z, z']`` of case ``i`` at output ``k`` for ``k <
    reached[i]``; ``steps[i]`` the steps it took; ``errors[i]`` its failure (None: it reached
    its end); ``halt``: the output ``k`` a stop request came before (None: no stop), with
    ``states[i] = [d, v, a]`` at output ``k - 1`` of the cases still running then."""

    y: np.ndarray
    reached: np.ndarray
    steps: np.ndarray
    errors: list
    halt: int | None = None
    states: dict | None = None


def block_size(cases: int, n: int, q: int) -> int:
    """Steps per block so that the stacked matrices (``cases x n x n``), load columns and
    coefficient rows (``q`` a step) stay within :data:`BLOCK_BYTES`."""
    per_step = 8 * cases * (2 * n * n + 2 * n + q + 16)
    return int(max(1, min(MAX_BLOCK, BLOCK_BYTES // max(per_step, 1))))


def integrate(models, times: np.ndarray, s0: np.ndarray, *, max_step: float | None,
              rho_inf: float = 0.9, ends=None, label: str = "generalized_alpha",
              stop: Callable[[], bool] | None = None,
              progress: Callable[[float], None] | None = None) -> Outcome:
    """Generalized-alpha steps of every model in ``models`` (equal :func:`signature`) from
    the states ``s0[i] = [d, v, a]`` at ``times[0]``, case ``i`` up to output ``ends[i] - 1``
    (default: all). ``stop()`` is asked before each output interval; ``progress(t)`` is called
    after each."""
    nc = len(models)
    kernels = [m.kernel for m in models]
    n = kernels[0].n
    times = np.asarray(times, dtype=float)
    am, af, gamma, beta = parameters(rho_inf)
    counts = step_counts(times, max_step)
    ends = np.full(nc, times.size, dtype=int) if ends is None else np.asarray(ends, dtype=int)
    y = np.empty((nc, times.size, 2 * n))
    y[:, 0] = s0[:, : 2 * n]
    reached = np.ones(nc, dtype=int)
    steps = np.zeros(nc, dtype=int)
    errors: list = [None] * nc
    k0 = kernels[0]
    state_cols = np.flatnonzero(k0.cia < 3 * n)
    load_cols = np.flatnonzero(k0.cia >= 3 * n)
    ci_state = k0.cia[state_cols]
    # per case: the residual operator's state columns (its load columns: Kernel.loads)
    H_state = np.stack([k.Ha[:, state_cols] for k in kernels])    # (nc, n, qs)
    ri_state = k0.ria[state_cols]
    alive = np.flatnonzero(ends > 1)  # cases still stepping, in order
    S = np.array(s0[alive], dtype=float)
    # the step times of every output interval, as the case-by-case loop forms them
    total = int(counts[: times.size - 1].sum())
    size = block_size(nc, n, state_cols.size)
    # the steps each case takes: those of its outputs before ``ends[i]`` (beyond them its
    # configuration is invalid, and its coefficients are not evaluated)
    last = np.concatenate([[0], np.cumsum(counts)])[np.clip(ends, 1, times.size) - 1]
    maps = {}
    k, j_in, done = 1, 0, 0  # the next output, the sub-step within its interval, steps done
    block = None
    while k < times.size and alive.size:
        if j_in == 0:
            if stop is not None and stop():
                return Outcome(y, reached, steps, errors, k,
                               {int(i): S[a].copy() for a, i in enumerate(alive)})
        if block is None or done >= block[0] + block[1]:
            block = _block(models, kernels, times, counts, done, min(total, done + size),
                           af, alive, (am, af, gamma, beta), ri_state, n, last)
        first, length, ts, hs, A, g, Cs, rows = block
        b = done - first
        m = int(counts[k - 1])
        h = (times[k] - times[k - 1]) / m
        if h not in maps:
            maps[h] = newmark_maps(n, h, am, af, gamma, beta)[:2]
        bar, update = maps[h]
        here = rows[alive]  # the rows of the block's arrays of the cases alive now
        with np.errstate(all="ignore"):  # a non-finite case is found and masked below
            Sb = S @ bar.T
            w = Cs[here, b] * Sb[:, ci_state]
            r = np.matmul(H_state[alive], w[:, :, None])[:, :, 0] + g[here, b]
        try:
            with np.errstate(all="ignore"):
                a_new = np.linalg.solve(A[here, b], r[:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:
            a_new, bad = _solve_each(A[here, b], r)
            for a in bad:
                i = int(alive[a])
                errors[i] = _failure(f"{label}: singular iteration matrix at t = "
                                     f"{ts[b]:.6g} s (Singular matrix)", float(ts[b]), k)
            keep = np.setdiff1d(np.arange(alive.size), bad)
            alive, S, a_new = alive[keep], S[keep], a_new[keep]
        with np.errstate(all="ignore"):
            S = np.concatenate((S, a_new), axis=1) @ update.T
        steps[alive] += 1
        done += 1
        j_in += 1
        if j_in < m:
            continue
        j_in = 0
        finite = np.all(np.isfinite(S[:, : 2 * n]), axis=1)
        for a in np.flatnonzero(~finite):
            i = int(alive[a])
            errors[i] = _failure(f"state became non-finite at t = {times[k]:.6g} s ({label})",
                                 float(times[k]), k, S[a, : 2 * n].copy())
        y[alive[finite], k] = S[finite, : 2 * n]
        reached[alive[finite]] = k + 1
        keep = finite & (ends[alive] > k + 1)
        alive, S = alive[keep], S[keep]
        if progress is not None:
            progress(float(times[k]))
        k += 1
    return Outcome(y, reached, steps, errors)


def _block(models, kernels, times, counts, done, stop, af, alive, constants, ri_state, n,
           last):
    """The step matrices of steps ``done .. stop - 1`` of the cases ``alive``: ``(first,
    length, ts, hs, A, g, Cs, rows)``, ``A[r, b]`` the step matrix of step ``first + b`` of the
    case in row ``r`` (``rows[i]``: the row of case ``i``), ``g`` its load columns of the
    residual, ``Cs`` the coefficients of the residual's state columns. A case's rows past its
    last step (``last[i]``) are an identity step it never takes."""
    am, _, gamma, beta = constants
    ts, hs = _step_times(times, counts, done, stop, af)
    nb, na = ts.size, alive.size
    rows = np.full(len(models), -1, dtype=int)
    rows[alive] = np.arange(na)
    A = np.empty((na, nb, n, n))
    g = np.empty((na, nb, n))
    Cs = np.empty((na, nb, ri_state.size))
    nl = kernels[0].nl
    for r, i in enumerate(alive):
        kernel = kernels[i]
        use = max(0, min(nb, int(last[i]) - done))
        if use < nb:
            A[r, use:], g[r, use:], Cs[r, use:] = np.eye(n), 0.0, 0.0
            if use == 0:
                continue
        C, L = batched.coefficient_table(kernel, ts[:use])
        # the step weights, per step (the sub-steps of unequal output intervals differ)
        hu = hs[:use]
        A[r, :use] = kernel.step_matrices(C, np.full(use, 1.0 - am), (1.0 - af) * hu * gamma,
                                          (1.0 - af) * hu * hu * beta)
        g[r, :use] = kernel.loads(C, L)
        Cs[r, :use] = C[:, ri_state]
    return done, nb, ts, hs, A, g, Cs, rows


def _step_times(times, counts, done, stop, af):
    """``(ts, hs)`` of the steps ``done .. stop - 1``: ``t* = t_n + (1 - alpha_f) h`` formed as
    the case-by-case loop forms it (``times[k - 1] + j h + (1 - alpha_f) h``)."""
    ends = np.cumsum(counts)
    step = np.arange(done, stop)
    interval = np.searchsorted(ends, step, side="right")
    j = step - (ends[interval] - counts[interval])
    hs = (times[interval + 1] - times[interval]) / counts[interval]
    return times[interval] + j * hs + (1.0 - af) * hs, hs


def _solve_each(A, r):
    """Solve the systems one by one: ``(solutions, indices of the singular ones)``."""
    out = np.zeros_like(r)
    bad = []
    for a in range(A.shape[0]):
        try:
            out[a] = np.linalg.solve(A[a], r[a])
        except np.linalg.LinAlgError:
            bad.append(a)
    return out, np.array(bad, dtype=int)


def _failure(message: str, t: float, reached: int, state=None) -> PhysicsError:
    """A case's error at output ``reached`` (``state``: its non-finite ``[z, z']``)."""
    exc = PhysicsError(message, time=t)
    exc.reached = reached
    if state is not None:
        exc.quantity, exc.state = "state", state
    return exc


__all__ = ["BLOCK_BYTES", "MAX_BLOCK", "Outcome", "Signature", "block_size", "integrate",
           "signature"]
