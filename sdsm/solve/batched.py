"""Batched generalized-alpha: the fixed-step structural integrator with its per-step algebra done
for a whole chunk of steps at once.

For a fixed-step run every step time is known in advance, and in the reduced model time enters
only through scalar factors of constant matrices (:class:`sdsm.assembly.kernel.Kernel`). So, per
chunk of steps (bounded in memory, :data:`CHUNK_BYTES`):

1. all scalar factors at all intermediate times ``t*_k`` are evaluated vectorized
   (:func:`coefficient_table`: each component's coefficient function and each law's
   ``evaluate`` called once on the array of times, the functions a step calls at one instant),
   for a block of at least :data:`TABLE_STEPS` steps at once (the
   vectorized evaluation costs mostly per call; every row depends on its own step only, so a
   chunk's slice of the block is its own table);
2. ``M_k, G_k, K_k`` of the whole chunk come from one product of the coefficient table with the
   flattened constant stacks;
3. the step ``a_{k+1} = A_k^-1 (Y_k s_k + g_k)`` (``A_k = w_m M_k + w_g G_k + w_k K_k``;
   ``Y_k s + g_k`` the residual at the Newmark predictors of ``s = [d, v, a]``, with ``Y_k``
   made of ``K_k, G_k, M_k`` scaled by the Newmark constants) is solved for all steps with one
   stacked LAPACK inversion and one stacked product, giving ``P_k = A_k^-1 Y_k`` and
   ``q_k = A_k^-1 g_k``;
4. the Newmark update makes each step an affine map ``s_{k+1} = T_k s_k + b_k``, kept as one
   ``(3n+1) x (3n+1)`` matrix acting on ``[s, 1]`` (its last row keeps the 1); when the
   matrices do not change over the chunk
   (a constant length) all its steps share one ``T`` and only ``b_k = W g_k`` is per step
   (``g_k`` the residual's load columns, ``W`` their map);
5. the states: for a time-invariant chunk of at least :data:`MIN_FILTER_STEPS` steps, the
   recurrence ``s_{k+1} = T s_k + W g_k`` runs in compiled code, one recursive filter per
   component in a basis that decouples it (:class:`sdsm.solve.lti.StepFilter`: modal, or the
   Schur form when the eigenvectors are ill-conditioned); such chunks are long (up to
   :data:`MAX_STEADY_CHUNK` steps, :func:`steady_chunk_size`, growing 8-fold from chunk to
   chunk while the matrices stay constant). Otherwise one small matrix-vector product
   per step in Python (the chunk's arrays are reused from chunk to chunk).

The steps are the steps of :class:`sdsm.solve.generalized_alpha.FixedAlpha` (same times, same
equations), so the states agree with it to round-off (``tests/test_integrators.py``,
``tests/test_lti.py``). The stacked inverse and product cost about ``8 n^3`` flops a step
against ``2/3 n^3`` for one LU solve, so the registry takes this variant only for small models
(:data:`RULE`). Stop requests are asked between chunks (a chunk is one step of the integrator
contract), so a stopped run continues from its last output; in time-invariant chunks the
continued run agrees with an uninterrupted one to round-off (the shared map of a chunk is built
with the chunk's first step size, and equal output intervals' step sizes differ in the last
bits), elsewhere bitwise.
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

from sdsm.blas import one_blas_thread
from sdsm.errors import PhysicsError
from sdsm.solve import lti
from sdsm.solve.generalized_alpha import (
    AlphaState, output_grid, parameters, start_state, step_counts,
)

CHUNK_BYTES = 32 * 2**20
"""Memory bound of one chunk's stacked arrays [bytes]."""
MAX_CHUNK = 128
"""Most steps per chunk (small chunks stay in cache)."""
MAX_STEADY_CHUNK = 16384
"""Most steps per chunk while the matrices do not change (see :func:`steady_chunk_size`)."""
MIN_FILTER_STEPS = 64
"""Fewest steps of a time-invariant chunk run by :mod:`sdsm.solve.lti` (shorter ones: the
step loop, cheaper than a Schur form)."""
MIN_STEPS_PER_OUTPUT = 2
"""Fewest steps per output for :mod:`sdsm.solve.lti` (with one step an output the filter's
block sums save nothing, and the step loop does not import ``scipy.signal``)."""
TABLE_STEPS = 2048
"""Fewest steps of one block of the coefficient table (:func:`coefficient_table` costs mostly
per call; the chunks take their rows from the block, the same values as their own table)."""


def coefficient_table(kernel, ts: np.ndarray):
    """``(C, L)``: ``C[k]`` is :meth:`Kernel.fill`'s coefficient vector at ``ts[k]``, shape
    ``(T, 1 + size)``; ``L[k]`` the prescribed rows ``[lam, lam', lam'']``, shape
    ``(T, 3 nl)`` (the ``e[3n:3n+3nl]`` of the kernel): :meth:`Kernel.table` on the array of
    times (each coefficient function and law called once, on all of them)."""
    return kernel.table(np.asarray(ts, dtype=float).reshape(-1))


def _buffer(work, name, shape):
    """A reused array of ``shape`` from ``work`` (a dict kept for one run: fresh large arrays
    per chunk would cost a page fault per 4 kB); a new one when ``work`` is None."""
    if work is None:
        return np.empty(shape)
    key = (name,) + tuple(shape[1:])
    held = work.get(key)
    if held is None or held.shape[0] < shape[0]:
        held = work[key] = np.empty(shape)
    return held[: shape[0]]


def _step_maps(kernel, ts, hs, constants, work=None):
    """The affine step maps of the steps at intermediate times ``ts`` with step sizes ``hs``:
    ``(T, None)`` with ``[s_{k+1}, 1] = T[k] [s_k, 1]``, shape ``(k, 3n + 1, 3n + 1)``; or,
    when the matrices and the step do not change over the chunk, ``(T0, B)`` with
    ``s_{k+1} = T0 s_k + B[k]``."""
    C, L = coefficient_table(kernel, ts)
    steady = ts.size > 1 and _invariant_prefix(C, hs, ts) == ts.size
    T, B = _maps_of(kernel, C, L, ts, hs, constants, steady, work)
    return (T, None) if B is None else (T, B[1] @ B[0].T)


def _invariant_prefix(C, hs, ts) -> int:
    """How many leading steps share the first step's matrices and step size.

    The step sizes of equal output intervals differ by the round-off of the step times: each
    output time ``t0 + k dt`` is rounded once (half an ulp of ``|t|``), so a difference of two,
    divided into sub-steps, is off by at most about ``eps |t|``. Steps whose sizes agree to
    ``4 eps max|t|`` are the same step: a map built with the first one's size differs from
    theirs no more than the step times themselves are known."""
    tol = 4.0 * np.finfo(float).eps * float(np.max(np.abs(ts))) if ts.size else 0.0
    same = np.all(C == C[0], axis=1) & (np.abs(hs - hs[0]) <= tol)
    return int(same.size if same.all() else np.argmin(same))


def _maps_of(kernel, C, L, ts, hs, constants, steady, work=None, load=None):
    """:func:`_step_maps` from the coefficient table ``(C, L)``: ``(T, None)``, or when
    ``steady`` (the matrices and the step are those of the first step throughout)
    ``(T0, (W, g))`` with the load terms ``B[k] = W g[k]`` in factors (``W``: ``3n x n``,
    ``g``: the residual's load columns, ``(k, n)``)."""
    n = kernel.n
    # the residual's prescribed-motion and load columns g = f (Kernel.loads) at every step
    g = kernel.loads(C, L)
    if load is not None:
        g += load
    if steady:
        # time-invariant matrices over the chunk (e.g. a constant length): one step map
        # s_{k+1} = T0 s_k + W g_k, only the load term changes
        M, G, K = kernel.stacks(C[:1])
        ext = _maps(M, G, K, np.eye(n)[None], hs[:1], constants, n, ts, work)[0]
        return ext[:, : 3 * n], (ext[:, 3 * n:], g)
    M, G, K = kernel.stacks(C)
    return _varying_maps(M, G, K, g, hs, constants, n, ts, work), None


def _iteration(M, G, K, hs, constants, n, width, work=None):
    """``(A, rhs)`` of the steps with sizes ``hs``: the iteration matrices
    ``A_k = (1 - am) M + (1 - af) gamma h G + (1 - af) beta h^2 K`` and, in the first ``3n`` of
    ``width`` columns of ``rhs``, ``Y_k``: the residual at the Newmark predictors of
    ``s = [d, v, a]`` is ``Y_k s + g_k`` (the load columns are the caller's)."""
    am, af, gamma, beta = constants
    h = hs[:, None, None]
    # the same operations in the same order as the plain expressions, in reused buffers (the
    # blocks of rhs built contiguously and copied once)
    A, tmp, part = (_buffer(work, name, M.shape) for name in ("A", "tmp", "part"))
    np.multiply(M, 1.0 - am, out=A)
    A += np.multiply(((1.0 - af) * gamma) * h, G, out=tmp)
    A += np.multiply(((1.0 - af) * beta) * (h * h), K, out=tmp)
    rhs = _buffer(work, "rhs", (M.shape[0], n, width))
    np.negative(K, out=rhs[:, :, :n])
    np.multiply(rhs[:, :, :n], (1.0 - af) * h, out=tmp)
    rhs[:, :, n: 2 * n] = np.subtract(tmp, G, out=tmp)
    np.multiply(K, -((1.0 - af) * (0.5 - beta)) * (h * h), out=tmp)
    tmp -= np.multiply(((1.0 - af) * (1.0 - gamma)) * h, G, out=part)
    rhs[:, :, 2 * n: 3 * n] = np.subtract(tmp, np.multiply(am, M, out=part), out=tmp)
    return A, rhs


def _inverse(A, ts=None):
    """The stacked inverse of the iteration matrices ``A``; a singular one is a
    :class:`PhysicsError` naming its intermediate time ``ts[k]``."""
    try:
        return np.linalg.inv(A)
    except np.linalg.LinAlgError:
        for k in range(A.shape[0]):
            try:
                np.linalg.inv(A[k])
            except np.linalg.LinAlgError as exc:
                at = float(ts[k]) if ts is not None else math.nan
                raise PhysicsError(f"generalized_alpha: singular iteration matrix at "
                                   f"t = {at:.6g} s ({exc})", time=at) from None
        raise


def _maps(M, G, K, g, hs, constants, n, ts=None, work=None):
    """``T`` of shape ``(k, 3n, 3n + c)``: the step maps of ``s`` followed by the maps of the
    ``c`` columns of ``g`` (shape ``(k, n, c)``, or ``(nk, n)`` used as ``c = nk`` columns of a
    single step when ``k = 1``)."""
    am, af, gamma, beta = constants
    nk = M.shape[0]
    if g.ndim == 2:
        g = g.T[None]
    A, rhs = _iteration(M, G, K, hs, constants, n, 3 * n + g.shape[2], work)
    rhs[:, :, 3 * n:] = g
    Pq = np.matmul(_inverse(A, ts), rhs, out=_buffer(work, "Pq", rhs.shape))
    # [d, v, a]_{k+1} = Newmark(h) [d, v, a]_k + [h^2 beta, h gamma, 1] a_{k+1}
    T = _buffer(work, "T", (nk, 3, n, rhs.shape[2]))
    np.multiply(np.stack([beta * hs * hs, gamma * hs, np.ones(nk)], axis=1)[:, :, None, None],
                Pq[:, None], out=T)
    T = T.reshape(nk, 3 * n, rhs.shape[2])
    i, col = np.arange(n), hs[:, None]
    T[:, i, i] += 1.0
    T[:, i, n + i] += col
    T[:, i, 2 * n + i] += (0.5 - beta) * col * col
    T[:, n + i, n + i] += 1.0
    T[:, n + i, 2 * n + i] += (1.0 - gamma) * col
    return T


def _varying_maps(M, G, K, g, hs, constants, n, ts, work=None):
    """``T`` of shape ``(k, 3n + 1, 3n + 1)``: the step maps of :func:`_maps` (``g`` of shape
    ``(k, n)``, one column per step; the same values) with a last row ``[0, ..., 0, 1]``, so
    that ``[s_{k+1}, 1] = T[k] [s_k, 1]`` is one product a step; built in place in one reused
    buffer (the ``a_{k+1}`` rows written by the stacked product itself)."""
    am, af, gamma, beta = constants
    nk, m = M.shape[0], 3 * n + 1
    A, rhs = _iteration(M, G, K, hs, constants, n, m, work)
    rhs[:, :, 3 * n] = g
    T = _buffer(work, "Tv", (nk, m, m))
    rows = T[:, : 3 * n].reshape(nk, 3, n, m)
    Pq = np.matmul(_inverse(A, ts), rhs, out=rows[:, 2])
    # [d, v, a]_{k+1} = Newmark(h) [d, v, a]_k + [h^2 beta, h gamma, 1] a_{k+1}
    np.multiply((beta * hs * hs)[:, None, None], Pq, out=rows[:, 0])
    np.multiply((gamma * hs)[:, None, None], Pq, out=rows[:, 1])
    # Newmark(h): the entries (i, i), (i, n + i), (i, 2n + i), (n + i, n + i), (n + i, 2n + i),
    # i < n, each a strided run of the flattened map
    flat, col = T.reshape(nk, m * m), hs[:, None]
    for start, value in ((0, 1.0), (n, col), (2 * n, (0.5 - beta) * col * col),
                         (n * m + n, 1.0), (n * m + 2 * n, (1.0 - gamma) * col)):
        flat[:, start: start + (n - 1) * (m + 1) + 1: m + 1] += value
    T[:, 3 * n] = 0.0
    T[:, 3 * n, 3 * n] = 1.0
    return T


def chunk_size(n: int) -> int:
    """Steps per chunk so that the stacked arrays stay within :data:`CHUNK_BYTES`."""
    per_step = 8 * (2 * (3 * n + 1) ** 2 + 6 * n * n + 2 * n * (3 * n + 1) + 4 * n + 64)
    return int(max(1, min(MAX_CHUNK, CHUNK_BYTES // per_step)))


def steady_chunk_size(kernel) -> int:
    """Steps per chunk while the matrices stay constant: per step only the coefficient and load
    rows, the load terms and the filter's complex states are held."""
    n = kernel.n
    rest = int(np.count_nonzero(kernel.cia >= 3 * n))
    per_step = 8 * (1 + kernel.size + 2 * kernel.e.size + rest + 40 * n)
    return int(max(1, min(MAX_STEADY_CHUNK, CHUNK_BYTES // per_step)))


RULE = ("n <= 34 coordinates: a batched step costs about 8 n^3 flops in stacked LAPACK calls "
        "(run with one BLAS thread) and a step-by-step one 2/3 n^3 flops plus the interpreter's "
        "cost of its calls, about 60 us a step (3e5 flops at the 5 GFlop/s of one core), so "
        "the batched step is the cheaper while 22/3 n^3 < 3e5")
"""The rule of the registry (:mod:`sdsm.solve.integrators`) that chooses :class:`BatchedAlpha`
over the step-by-step :class:`~sdsm.solve.generalized_alpha.FixedAlpha`
(``tests/bench/alpha_variants.py`` prints both side by side by size)."""
BATCHED_N = 34
"""The size of :data:`RULE`: ``(3e5 * 3 / 22) ** (1 / 3)`` = 34.4."""


def preferred(model, load=None) -> bool:
    """:data:`RULE`."""
    return model.n <= BATCHED_N


class BatchedAlpha(AlphaState):
    """Method ``generalized_alpha`` with its algebra done for a chunk of steps at once (module
    docstring), under the integrator contract (:mod:`sdsm.solve.integrators`): one
    :meth:`step` is one chunk, ending on an output time, and :meth:`values` gives the chunk's
    outputs. The steps are those of :class:`~sdsm.solve.generalized_alpha.FixedAlpha`.

    Chunks: :func:`chunk_size` steps; after a time-invariant chunk the next may be 8 times
    longer, up to :func:`steady_chunk_size` (a candidate whose matrices start to change ends
    there when its time-invariant head has at least :func:`chunk_size` steps). A state that
    turns non-finite inside a chunk ends the step at the last finite output; the next
    :meth:`step` raises the :class:`PhysicsError`.
    """

    def __init__(self, model, settings, t0: float, y0, t_bound: float, *, grid=None,
                 span=None, first_step=None, load=None):
        kernel = model.kernel
        self.kernel, self.n = kernel, kernel.n
        self.constants = parameters(getattr(settings, "spectral_radius", 0.9))
        self.times = times = output_grid(grid, t0, t_bound)
        self.t_bound = float(t_bound)
        self.load = None if load is None else np.asarray(load, dtype=float)
        s0, self.nfev = start_state(kernel, t0, y0, self.load)
        counts = self.counts = step_counts(times, settings.max_step)
        # equal sub-step counts (the usual case): the step's interval by division, no arrays
        # over all outputs (a 10^6-sample run would hold three more of them)
        self.m = int(counts[0]) if counts.size and np.all(counts == counts[0]) else 0
        self.ends = None if self.m else np.cumsum(counts)  # steps done at output k+1
        self.total = self.m * counts.size if self.m else (
            int(self.ends[-1]) if self.ends.size else 0)
        self.size = chunk_size(self.n)
        self.wide = max(steady_chunk_size(kernel), self.size)
        self.s = np.array(s0, dtype=float)  # the state at output k_out - 1
        self.state_end = self.s.copy()      # the state after the last step done
        self.done, self.k_out, self.work, self.span, self.table = 0, 1, {}, self.size, None
        self.njev = self.nlu = self.nsteps = 0
        self.h_abs = None
        self.t_old = self.t = float(times[0])
        self.picked = np.empty((0, 3 * self.n))
        self.failure = None
        self.status = "running" if self.total else "finished"

    def step(self) -> None:
        """The next chunk of steps."""
        if self.failure is not None:
            raise self.failure
        with one_blas_thread():  # small stacked matrices (sdsm.blas)
            self._chunk()

    def _chunk(self) -> None:
        """The body of :meth:`step`."""
        kernel, times, constants, n = self.kernel, self.times, self.constants, self.n
        m, ends, done, size = self.m, self.ends, self.done, self.size
        stop = min(self.total, done + self.span)
        table = self.table
        if table is None or stop > table[1]:
            table = self.table = _table_block(kernel, times, self.counts, m, ends, done, stop,
                                              self.total, constants[1])
        ts, hs, C, L = (block[done - table[0]: stop - table[0]] for block in table[2:])
        prefix = _invariant_prefix(C, hs, ts)
        steady = prefix == ts.size
        keep = prefix if (steady or prefix >= size) else min(ts.size, size)
        # a time-invariant chunk: the next may be 8 times longer (up to ``wide``); otherwise
        # back to ``size`` (a long candidate whose matrices change costs one long table)
        self.span = min(self.wide, 8 * keep) if steady else size
        if keep < ts.size:
            stop = done + keep
            ts, hs, C, L = ts[:keep], hs[:keep], C[:keep], L[:keep]
        T, B = _maps_of(kernel, C, L, ts, hs, constants, keep > 1 and keep <= prefix,
                        self.work, self.load)
        # outputs reached in this chunk: output k+1 after step ends[k]
        k_out = self.k_out
        if m:
            k_hi = stop // m
            rows = np.arange(k_out, k_hi + 1) * m - done
        else:
            k_hi = int(np.searchsorted(ends, stop, side="right"))
            rows = ends[k_out - 1: k_hi] - done
        picked, state = _advance(T, B, self.state_end, rows, self.work)
        self.nfev += stop - done
        self.nlu += stop - done
        self.nsteps += stop - done
        bad = ~np.all(np.isfinite(picked[:, : 2 * n]), axis=1)
        if np.any(bad):
            good = int(np.argmax(bad))
            picked = picked[:good]
            self.failure = _non_finite(times, k_out + good)
            k_hi = k_out + good - 1
        elif not np.all(np.isfinite(state)) and k_hi + 1 < times.size:
            self.failure = _non_finite(times, k_hi + 1)
        self.t_old = self.t
        self.picked = picked
        if picked.shape[0]:
            self.s = picked[-1].copy()
            self.t = float(times[k_hi])
        self.k_out, self.done, self.state_end = k_hi + 1, stop, state
        if self.done >= self.total and self.failure is None:
            self.status = "finished"
        return None

    def values(self, times) -> np.ndarray:
        """``[z; z']`` at output times of the last chunk."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        mine = self.times[self.k_out - self.picked.shape[0]: self.k_out]
        at = np.searchsorted(mine, times)
        if times.size and (at.max() >= mine.size or not np.all(mine[at] == times)):
            raise ValueError(f"generalized_alpha gives values at the output times of its "
                             f"steps only ({mine[:1]} .. {mine[-1:]}), asked for {times}")
        return self.picked[at, : 2 * self.n].T


def _table_block(kernel, times, counts, m, ends, done, stop, total, af):
    """``(first, end, ts, hs, C, L)``: the step times, step sizes and coefficient table of the
    steps ``first = done .. end - 1``, at least the chunk ``done .. stop - 1`` and at least
    :data:`TABLE_STEPS` steps (up to ``total``). Every row depends on its own step only, so a
    chunk's slice of the block equals its own :func:`_chunk_times` and :func:`coefficient_table`."""
    end = min(total, done + max(TABLE_STEPS, stop - done))
    ts, hs = _chunk_times(times, counts, m, ends, done, end, af)
    return (done, end, ts, hs) + coefficient_table(kernel, ts)


def _chunk_times(times, counts, m, ends, done, stop, af):
    """``(ts, hs)`` of the steps ``done .. stop - 1``: the intermediate times
    ``t_n + (1 - alpha_f) h`` and the step sizes (``m`` equal sub-steps an interval, or the
    cumulative step counts ``ends``)."""
    step = np.arange(done, stop)
    if m:
        interval = step // m
        first = interval * m
    else:
        interval = np.searchsorted(ends, step, side="right")
        first = ends[interval] - counts[interval]
    hs = (times[interval + 1] - times[interval]) / counts[interval]
    return (times[interval] + (step - first) * hs) + (1.0 - af) * hs, hs


def _advance(T, B, state, rows, work):
    """``(states after rows[i] steps, state after the chunk)`` from ``state``: with one step map
    ``T`` and load terms ``B = (W, g)`` (a time-invariant chunk of at least
    :data:`MIN_FILTER_STEPS` steps with finite maps) by :class:`sdsm.solve.lti.StepFilter`;
    otherwise one matrix-vector product a step (``T[k]`` acting on ``[s, 1]``, or
    ``T s + W g[k]``)."""
    n3 = state.size
    if B is not None:
        W, g = B
        if (g.shape[0] >= MIN_FILTER_STEPS and g.shape[0] >= MIN_STEPS_PER_OUTPUT * rows.size
                and np.all(np.isfinite(T)) and np.all(np.isfinite(W))):
            form = work.get("filter")
            if form is None or not form.matches(T):
                form = work["filter"] = lti.StepFilter(T)
            got = form.run(state, W, g, np.append(rows, g.shape[0]))
            return got[:-1], got[-1].copy()
    nk = T.shape[0] if B is None else B[1].shape[0]
    S = np.empty((nk + 1, n3 + 1))
    S[0, :n3], S[:, n3] = state, 1.0
    if B is None:  # T[i] acts on [s, 1] and keeps the 1
        dot = np.dot
        for Ti, si, s_next in zip(T, S, S[1:]):
            dot(Ti, si, out=s_next)
    else:
        S[1:, :n3] = B[1] @ B[0].T
        add = np.add
        for i in range(nk):
            add(S[i + 1, :n3], T @ S[i, :n3], out=S[i + 1, :n3])
    return S[rows, :n3], S[-1, :n3].copy()


def _non_finite(times, k: int, label: str = "generalized_alpha") -> PhysicsError:
    """The error of a state that is not finite at output ``k`` (``reached``: outputs before
    it are filled)."""
    exc = PhysicsError(f"state became non-finite at t = {times[k]:.6g} s ({label})",
                       time=float(times[k]))
    exc.reached = k
    exc.quantity = "state"  # sdsm.solve.diagnose.locate names the largest coordinate before
    return exc


__all__ = ["BATCHED_N", "BatchedAlpha", "CHUNK_BYTES", "RULE", "TABLE_STEPS", "chunk_size",
           "coefficient_table", "preferred"]
