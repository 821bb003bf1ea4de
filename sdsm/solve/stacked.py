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

:class:`StackedAlpha` is the stacked implementation of the integrator contract
(:mod:`sdsm.solve.integrators`, item 7): its state carries the case axis, and the run's loop
(:func:`sdsm.solve.integrate.advance`, through :func:`sdsm.solve.integrate.run_group`) drives
it as it drives every other integrator. A case that fails (a singular step matrix inside a
step, a non-finite state found by the loop) leaves the group with its own error and the others
go on; a case may also end early (its bound: the outputs its configuration stays valid for).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdsm.errors import PhysicsError
from sdsm.solve import batched
from sdsm.solve.generalized_alpha import (
    newmark_maps, output_grid, parameters, start_state, step_counts,
)

BLOCK_BYTES = 128 * 2**20
"""Memory bound of one block's stacked step matrices and load columns [bytes]. Each block
evaluates every case's coefficient tables once (a Python call per case and law), so fewer,
longer blocks cost less (the 200 cases of the benchmark study, 15 coordinates and 200 steps:
2 blocks instead of 7 at 32 MiB, about 10-15 % less integration time on the 2-core test
machine)."""
MAX_BLOCK = 256
"""Most steps per block (the coefficient tables cost mostly per call)."""


@dataclass(frozen=True)
class Signature:
    """What models must share to be integrated together: the kernel's layout (coordinates,
    prescribed motions, positions of every scalar factor and of every residual column) and the
    steps (output times, sub-steps, spectral radius, the step limit)."""

    n: int
    n_prescribed: int
    layout: tuple
    times: tuple
    counts: tuple
    rho_inf: float
    max_steps: int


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
                     float(getattr(settings, "spectral_radius", 0.9)),
                     int(getattr(settings, "max_steps", 0)))


def block_size(cases: int, n: int, q: int) -> int:
    """Steps per block so that the stacked matrices (``cases x n x n``), load columns and
    coefficient rows (``q`` a step) stay within :data:`BLOCK_BYTES`."""
    per_step = 8 * cases * (2 * n * n + 2 * n + q + 16)
    return int(max(1, min(MAX_BLOCK, BLOCK_BYTES // max(per_step, 1))))


class StackedAlpha:
    """Method ``generalized_alpha`` for a group of models of one :func:`signature`, integrated
    together along a leading case axis (module docstring), under the integrator contract
    (:mod:`sdsm.solve.integrators`, items 1-7): one :meth:`step` is one output interval of
    every case still running (its sub-steps ``solver.max_step`` apart at most), each sub-step
    one stacked solve.

    ``t_bound`` is one bound per case (an output time: a case whose configuration stays valid
    only up to some output ends there, and its coefficients are never evaluated beyond it).
    ``stepped`` are the cases the last step advanced (the rows of ``y``, ``state`` and
    :meth:`values`); a case leaves at the next :meth:`step` once it reached its bound, when it
    fails inside a step (a singular step matrix: :meth:`step` returns its
    :class:`~sdsm.errors.PhysicsError`), or when the loop drops it (:meth:`drop`: a state that
    is not finite). Counters are arrays over the cases: each case's own run would count the
    same (``nfev`` one matrix evaluation a step and one for the initial acceleration, ``nlu``
    = ``nsteps``).
    """

    def __init__(self, models, settings, t0: float, y0, t_bound, *, grid=None, span=None,
                 first_step=None, load=None):
        if load is not None:
            raise ValueError("a stacked group integrates without a held load")
        self.models = list(models)
        self.kernels = [m.kernel for m in self.models]
        self.cases = nc = len(self.models)
        self.n = n = self.kernels[0].n
        self.constants = parameters(getattr(settings, "spectral_radius", 0.9))
        self.bounds = np.broadcast_to(np.asarray(t_bound, dtype=float), (nc,)).copy()
        self.t_bound = float(self.bounds.max())
        self.grid = output_grid(grid, t0, self.t_bound)
        self.counts = step_counts(self.grid, settings.max_step)
        done = np.concatenate([[0], np.cumsum(self.counts)])  # steps done at each output
        # the steps each case takes: those up to its bound
        self.last = done[np.searchsorted(self.grid, self.bounds, side="left")]
        self.nfev = np.zeros(nc, dtype=int)
        self.nsteps = np.zeros(nc, dtype=int)
        self.nlu = np.zeros(nc, dtype=int)
        self.njev = np.zeros(nc, dtype=int)
        self.h_abs = None
        self.stepped = np.flatnonzero(self.bounds > t0)
        y0 = np.asarray(y0, dtype=float)
        self.S = np.empty((self.stepped.size, 3 * n))
        for row, i in enumerate(self.stepped):
            self.S[row], self.nfev[i] = start_state(self.kernels[i], float(t0), y0[i], None)
        k0 = self.kernels[0]
        state_cols = np.flatnonzero(k0.cia < 3 * n)
        self.ci_state, self.ri_state = k0.cia[state_cols], k0.ria[state_cols]
        # per case: the residual operator's state columns (its load columns: Kernel.loads)
        self.H_state = np.stack([k.Ha[:, state_cols] for k in self.kernels])
        self.size = block_size(nc, n, state_cols.size)
        self.total = int(done[-1])
        self.j, self.done, self.block, self.maps = 0, 0, None, {}
        self._held = None  # (cases, their rows of H_state): see _operators
        self.status = "running" if self.stepped.size and self.grid.size > 1 else "finished"

    @property
    def t(self) -> float:
        return float(self.grid[self.j])

    @property
    def t_old(self) -> float:
        return float(self.grid[max(0, self.j - 1)])

    @property
    def y(self) -> np.ndarray:
        """``[z, z']`` of the cases :attr:`stepped`, shape ``(len(stepped), 2 n)``."""
        return self.S[:, : 2 * self.n].copy()

    @property
    def state(self) -> np.ndarray:
        """``[d, v, a]`` of the cases :attr:`stepped`, shape ``(len(stepped), 3 n)``."""
        return self.S.copy()

    def drop(self, cases) -> None:
        """Take ``cases`` (indices into the group) out: they are not stepped again."""
        keep = ~np.isin(self.stepped, np.asarray(cases, dtype=int))
        self.stepped, self.S = self.stepped[keep], self.S[keep]
        if not self.stepped.size:
            self.status = "finished"

    def values(self, times) -> np.ndarray:
        """``[z; z']`` of the cases :attr:`stepped` at the end of the last step (the only output
        time inside it), shape ``(len(stepped), 2 n, len(times))``."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        if times.size and not np.all(times == self.grid[self.j]):
            raise ValueError(f"generalized_alpha gives values at its step ends only "
                             f"(t = {self.t!r}), asked for {times}")
        return np.repeat(self.S[:, : 2 * self.n, None], times.size, axis=2)

    def step(self) -> dict | None:
        """The sub-steps of the next output interval of every case still running; returns
        ``{case: PhysicsError}`` of the cases that failed inside it (None: none)."""
        j, n = self.j, self.n
        self.drop(self.stepped[self.bounds[self.stepped] <= self.grid[j]])  # at their bounds
        if not self.stepped.size:
            return None
        am, af, gamma, beta = self.constants
        m = int(self.counts[j])
        h = (self.grid[j + 1] - self.grid[j]) / m
        if h not in self.maps:
            self.maps[h] = newmark_maps(n, h, am, af, gamma, beta)[:2]
        bar, update = self.maps[h]
        failed = {}
        S, cases = self.S, self.stepped
        for _ in range(m):
            if self.block is None or self.done >= self.block[0] + self.block[1]:
                self.block = self._block(cases, min(self.total, self.done + self.size))
            first, _, ts, A, g, Cs, rows = self.block
            b, here = self.done - first, _rows(rows[cases], A.shape[0])
            H = self._operators(cases)
            with np.errstate(all="ignore"):  # a non-finite case is found and dropped by the loop
                Sb = S @ bar.T
                w = Cs[here, b] * Sb[:, self.ci_state]
                r = np.matmul(H, w[:, :, None])[:, :, 0] + g[here, b]
            try:
                with np.errstate(all="ignore"):
                    a_new = np.linalg.solve(A[here, b], r[:, :, None])[:, :, 0]
            except np.linalg.LinAlgError:
                a_new, bad = _solve_each(A[here, b], r)
                at = float(ts[b])
                for a in bad:
                    failed[int(cases[a])] = PhysicsError(
                        f"generalized_alpha: singular iteration matrix at t = {at:.6g} s "
                        "(Singular matrix)", time=at)
                self.nfev[cases[bad]] += 1
                self.nlu[cases[bad]] += 1
                keep = np.setdiff1d(np.arange(cases.size), bad)
                cases, S, a_new = cases[keep], S[keep], a_new[keep]
            with np.errstate(all="ignore"):
                S = np.concatenate((S, a_new), axis=1) @ update.T
            self.nsteps[cases] += 1
            self.nfev[cases] += 1
            self.nlu[cases] += 1
            self.done += 1
        self.S, self.stepped, self.j = S, cases, j + 1
        if self.j == self.grid.size - 1 or not np.any(self.bounds[cases] > self.t):
            self.status = "finished"
        return failed or None

    def _operators(self, cases) -> np.ndarray:
        """The residual operators' state columns of ``cases`` (``H_state`` itself while every
        case runs; a copy of their rows only when the set of cases changes, not every step)."""
        if cases.size == self.cases:
            return self.H_state
        if self._held is None or self._held[0] is not cases:
            self._held = (cases, self.H_state[cases])
        return self._held[1]

    def _block(self, cases, stop):
        """The step matrices of steps ``done .. stop - 1`` of ``cases``: ``(first, length, ts,
        A, g, Cs, rows)``, ``A[r, b]`` the step matrix of step ``first + b`` of the case in row
        ``r`` (``rows[i]``: the row of case ``i``), ``g`` its load columns of the residual,
        ``Cs`` the coefficients of the residual's state columns. A case's rows past its last
        step (:attr:`last`) are an identity step it never takes."""
        am, af, gamma, beta = self.constants
        done, n = self.done, self.n
        ts, hs = _step_times(self.grid, self.counts, done, stop, af)
        nb, na = ts.size, cases.size
        rows = np.full(self.cases, -1, dtype=int)
        rows[cases] = np.arange(na)
        A = np.empty((na, nb, n, n))
        g = np.empty((na, nb, n))
        Cs = np.empty((na, nb, self.ri_state.size))
        for r, i in enumerate(cases):
            kernel = self.kernels[i]
            use = max(0, min(nb, int(self.last[i]) - done))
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
            Cs[r, :use] = C[:, self.ri_state]
        return done, nb, ts, A, g, Cs, rows


def _rows(index: np.ndarray, size: int):
    """``index`` into a block's case axis, as a slice (a view, no copy) when it is every row
    in order, as it is until a case leaves the group."""
    if index.size == size and (size == 0 or (index[0] == 0 and index[-1] == size - 1)) \
            and np.all(np.diff(index) == 1):
        return slice(None)
    return index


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


__all__ = ["BLOCK_BYTES", "MAX_BLOCK", "Signature", "StackedAlpha", "block_size", "signature"]
