"""Time integration of an assembled model: the one loop every method is driven by.

:func:`advance` steps an integrator of the contract in :mod:`sdsm.solve.integrators` (scipy's
``OdeSolver`` classes, the error-controlled generalized-alpha ``GA``, the fixed-step
``generalized_alpha`` and its batched variant) to the end of its segment, as ``solve_ivp``
does internally: it asks for a stop before every step, checks the state after it, takes the
integrator's values at the output times the step passed and reports progress. :func:`run`
(segment by segment, from a checkpoint when resumed), :class:`sdsm.Simulation` (one control
step at a time) and :func:`run_group` (a study's cases of one structure, by the stacked
implementation of the contract, with a case axis) all use it.
"""
from __future__ import annotations

import time as _time
from typing import Callable

import numpy as np
import scipy.linalg

from sdsm.assembly.model import Model
from sdsm.assembly.nonlinear import NonlinearSystem
from sdsm.case.schema import CoordinatesInitial, QuasiStaticInitial, RestInitial
from sdsm.case.methods import METHODS
from sdsm.errors import BuildError, CaseError, Interrupted, PhysicsError, SdsmError
from sdsm.solve import stop as _stop
from sdsm.solve.checkpoint import Checkpoint
from sdsm.solve.diagnose import locate
from sdsm.solve.result import Result
from sdsm.solve.timeline import check_configuration, output_times  # noqa: F401 (re-exported)



def _run_dae(system: NonlinearSystem, settings, progress, stop, resume_from):
    """The run of planar bodies on the DAE path (:func:`run_system`) from the
    case's start (``system.start``). A stop request ends it with the result so far but no
    checkpoint (these runs take seconds), so it cannot be resumed."""
    if resume_from is not None:
        raise CaseError("a dae_RK45 run of planar bodies keeps no checkpoint to continue from; "
                        "start again with --force (without --resume)")
    start = system.start
    return run_system(system, settings, start.q0, start.qd0, stop=stop, progress=progress)


def least_steps(model: Model, settings) -> tuple[float, float] | None:
    """``(steps, omega_max)``: the fewest steps an explicit method can take over the run, from
    the highest natural frequency of the system at the start time (``omega_max^2`` the largest
    eigenvalue of ``M^-1 K``, ``omega_max`` at least the largest of ``M^-1 G``); None for an
    implicit or structural method, or when the matrices give no finite frequency."""
    limit = METHODS[settings.method].stability
    if limit is None or model.n == 0 or isinstance(model, NonlinearSystem):
        return None  # planar bodies: no frequencies of the motion (the step follows it)
    M, G, K, _ = model.matrices(settings.start_time)
    try:
        with np.errstate(all="ignore"):
            MK, MG = np.linalg.solve(M, K), np.linalg.solve(M, G)
            if not (np.isfinite(MK).all() and np.isfinite(MG).all()):
                omega = np.inf  # a stiffness near 1e308: no step is small enough
            else:
                omega = max(float(np.sqrt(np.abs(np.linalg.eigvals(MK)).max())),
                            float(np.abs(np.linalg.eigvals(MG)).max()))
    except np.linalg.LinAlgError:
        return None
    return (settings.end_time - settings.start_time) * omega / limit, omega


def check_steps(model: Model, settings) -> None:
    """Refuse an explicit-method run that needs more than ``solver.max_steps`` steps (a stiff
    model, a very long run) before it starts (see :func:`least_steps`)."""
    least = least_steps(model, settings)
    if least is None or not least[0] > settings.max_steps:
        return
    steps, omega = least
    raise CaseError(
        f"the run needs at least {steps:.3g} {settings.method} steps (its highest natural "
        f"frequency {omega / (2 * np.pi):.3g} Hz over {settings.end_time - settings.start_time:g}"
        f" s: an explicit method's step stays below {METHODS[settings.method].stability:g} / "
        f"omega), more than solver.max_steps {settings.max_steps}; use an implicit method "
        "(Radau, BDF, generalized_alpha), shorten the run or raise solver.max_steps",
        key=("solver", "max_steps"))


def initial_state(model: Model, initial=None) -> tuple[np.ndarray, np.ndarray]:
    """``(z0, z0')`` at the start time, velocities zero: static equilibrium (default: ``K z =
    f`` of the frozen system, every rate and acceleration zero), quasi-static (``K z = f(t0)``
    of the equations of motion, with the inertial and transport loads at ``t0``), rest, or
    given internal amplitudes."""
    initial = initial if initial is not None else model.meta.initial
    t0, n = model.t_span[0], model.n
    T = model.reduction.T
    if isinstance(initial, RestInitial):
        return np.zeros(n), np.zeros(n)
    if isinstance(initial, CoordinatesInitial):
        q = np.zeros(T.shape[0])
        for comp, sl in model.components:
            amps = initial.internal.get(comp.id, ())
            first = sl.start + comp.basis.n_boundary
            q[first: first + len(amps)] = amps
        return T.T @ q, np.zeros(n)
    _, _, K, f = model.matrices(t0, frozen=not isinstance(initial, QuasiStaticInitial))
    try:
        z0 = scipy.linalg.solve(K, f, assume_a="sym")
    except (scipy.linalg.LinAlgError, ValueError):
        z0 = None
    if z0 is None or not np.all(np.isfinite(z0)) or np.linalg.cond(K) > 1e13:
        raise BuildError("no static equilibrium at the start time (an unrestrained "
                         "motion, e.g. a body with no spring in one direction); use "
                         "initial: {type: rest}", key=("initial",))
    return z0, np.zeros(n)


def run(model: Model, solver=None, *, progress: Callable[[float], None] | None = None,
        stop: Callable[[], bool] | None = None, resume_from: Checkpoint | None = None) -> Result:
    """Integrate ``model`` with the settings ``solver`` (default: the case's) and return the
    :class:`Result` at the output times.

    Physics errors stop the run with :class:`PhysicsError` naming the time and the component;
    its ``partial`` is the :class:`Result` up to that point (a rope going slack or a length
    reaching zero later in the run: up to the last output time before it). ``stop()``
    (default: :func:`sdsm.solve.stop.requested`, set by ``SIGTERM`` in an armed run) is asked
    between steps; when true the run raises :class:`Interrupted` with the partial result and a
    :class:`Checkpoint`, which ``resume_from`` continues from.
    """
    settings = solver if solver is not None else model.meta.solver
    if isinstance(model, NonlinearSystem):
        return _run_dae(model, settings, progress, stop if stop is not None else _stop.requested,
                        resume_from)
    times = output_times(settings.start_time, settings.end_time, settings.output_step)
    if resume_from is None:
        check_steps(model, settings)
    end, failure = _reachable(model, times)
    loop = _Loop(model, settings, times, end, resume_from)
    if resume_from is None:
        loop.y[0] = np.concatenate(initial_state(model))
    stop = stop if stop is not None else _stop.requested
    try:
        if loop.k < times.size:  # a finished checkpoint (sdsm.solve.checkpoint.finished): done
            _march(model, settings, loop, stop, progress)
    except PhysicsError as exc:
        locate(exc, model, times[:loop.k], loop.y[:loop.k])  # the component and quantity
        exc.partial = loop.result(status=PhysicsError.exit_code, message=str(exc),
                                  outcome="failed")
        raise
    if loop.k < loop.end:
        # every output is filled unless the integration failed; a resumed run whose checkpoint
        # passed its checks (sdsm.output.checkpoint) and still falls short must not look complete
        filled = f"filled {loop.k} of {loop.end} output times"
        if resume_from is None:
            raise RuntimeError(f"the integration {filled}")
        raise CaseError(f"continuing from the checkpoint at t = {resume_from.time:g} s {filled}; "
                        "start again with --force (without --resume)")
    if failure is not None:
        failure.partial = loop.result(status=PhysicsError.exit_code, message=str(failure),
                                      outcome="failed")
        raise failure
    return loop.result()


def _reachable(model: Model, times: np.ndarray) -> tuple[int, PhysicsError | None]:
    """How many output times the configuration stays valid for, and the error at the first
    invalid one (None: all valid). A configuration invalid at the start raises at once."""
    try:
        check_configuration(model, times)
    except PhysicsError as exc:
        if exc.time is None or not exc.time > times[0]:
            raise
        return max(1, int(np.searchsorted(times, exc.time, side="left"))), exc
    return times.size, None


class _Loop:
    """The output rows and counters of one integration, so that a stop or a failure hands on
    what was computed (``k`` rows are filled)."""

    def __init__(self, model, settings, times, end, resume):
        self.model, self.settings, self.times, self.end = model, settings, times, end
        self.y = np.empty((times.size, 2 * model.n))
        self.counts = dict(nfev=0, njev=0, nlu=0, steps=0)
        self.k, self.wall0, self.resume = 1, 0.0, resume
        self.start = _time.perf_counter()
        if resume is not None:
            _check_resumable(resume, model, settings, times)
            self.k = int(resume.next_index)
            self.y[:self.k] = np.hstack([resume.z, resume.zdot])
            self.counts.update({k: int(v) for k, v in resume.counts.items() if k in self.counts})
            self.wall0 = float(resume.wall_time)

    def wall(self) -> float:
        return self.wall0 + _time.perf_counter() - self.start

    def result(self, *, status=0, message="completed", outcome="completed") -> Result:
        n, k, s = self.model.n, self.k, self.settings
        stats = dict(method=s.method, rtol=s.rtol, atol=s.atol, **self.counts,
                     wall_time=self.wall(), n_coordinates=n, status=status, message=message,
                     outcome=outcome, start_time=float(self.times[0]),
                     end_time=float(self.times[-1]))
        if METHODS[s.method].restarts:
            stats["segments"] = len(self.model.meta.breakpoints) + 1
        return Result(model=self.model, time=self.times[:k], z=self.y[:k, :n],
                      zdot=self.y[:k, n:], stats=stats)

    def interrupted(self, time: float, state, *, segment=0, step=None) -> Interrupted:
        name = _stop.signal_name()
        message = f"interrupted ({name}) at t = {time:.6g} s of {self.times[-1]:g} s"
        checkpoint = Checkpoint(
            method=self.settings.method, time=float(time), state=np.asarray(state, dtype=float),
            next_index=self.k, z=self.y[:self.k, :self.model.n].copy(),
            zdot=self.y[:self.k, self.model.n:].copy(), segment=segment, step=step,
            counts=dict(self.counts), wall_time=self.wall(),
            times=(float(self.times[0]), float(self.times[-1]), int(self.times.size)))
        partial = self.result(status=Interrupted.exit_code, message=message,
                              outcome="interrupted")
        return Interrupted(message, time=float(time), partial=partial, checkpoint=checkpoint)


def _check_resumable(ckpt: Checkpoint, model: Model, settings, times) -> None:
    expected = (float(times[0]), float(times[-1]), int(times.size))
    if (ckpt.method != settings.method or tuple(ckpt.times) != expected
            or ckpt.z.shape != (ckpt.next_index, model.n) or ckpt.zdot.shape != ckpt.z.shape
            or not 1 <= ckpt.next_index <= times.size):
        raise CaseError(f"checkpoint at t = {ckpt.time:g} s does not fit this run (method "
                        f"{ckpt.method}, {ckpt.z.shape[1] if ckpt.z.ndim == 2 else '?'} "
                        f"coordinates, output times {ckpt.times}; this run: {settings.method}, "
                        f"{model.n}, {expected})")


def _march(model, settings, loop: _Loop, stop, progress) -> None:
    """Integrate segment by segment (a law breakpoint ends a segment for the methods that
    restart there, :attr:`sdsm.case.methods.Method.restarts`), from the checkpoint when
    resumed."""
    from sdsm.solve import integrators

    times, end = loop.times, loop.end
    t_end = float(times[end - 1])
    if not t_end > times[0]:
        return
    restarts = METHODS[settings.method].restarts
    bounds = ([b for b in model.meta.breakpoints if b < t_end] if restarts else []) + [t_end]
    span = float(times[-1] - times[0])
    segment, ta, ya, first = 0, float(times[0]), loop.y[0].copy(), None
    if loop.resume is not None:
        r = loop.resume
        segment, ta, ya, first = r.segment, r.time, np.array(r.state, dtype=float), r.step
    for s in range(segment, len(bounds)):
        tb = bounds[s]
        # the output grid from the segment's start (a fixed-step method steps on it)
        grid = times[int(np.searchsorted(times, ta, side="left")): end] if not restarts \
            else None
        integrator = integrators.create(
            model, settings, ta, ya, tb, grid=grid, span=span,
            first_step=min(first, tb - ta) if first is not None and tb > ta else None)
        first = None
        try:
            advance(integrator, times, loop, settings.method, progress, stop,
                    settings.max_steps)
        except _Stop:
            raise loop.interrupted(integrator.t, integrator.state, segment=s,
                                   step=integrator.h_abs) from None
        # the next segment starts from (z, z'), with the acceleration of the equations of motion
        ta, ya = tb, integrator.y


class _Stop(Exception):
    """A stop request seen between two steps."""


def _marked(message: str, t: float, state=None) -> PhysicsError:
    """An integrator's failure for :func:`sdsm.solve.diagnose.locate`: a non-finite ``state``,
    else a failed step."""
    exc = PhysicsError(message, time=float(t))
    exc.quantity, exc.state = ("state", state) if state is not None else ("integrator", None)
    return exc


def advance(integrator, times, loop, method, progress, stop,
            max_steps: int | None = None) -> None:
    """Step ``integrator`` (the contract of :mod:`sdsm.solve.integrators`) to the end of its
    segment, filling ``loop.y`` at the output times it passes (from index ``loop.k``).
    ``stop()`` is asked before every step; ``loop.counts["steps"]`` reaching ``max_steps``
    (the run's, over all segments) is a physics error.

    A stacked integrator (contract item 7) comes with a :class:`Group` as ``loop``: the cases
    it stepped are filled together, and a case that failed inside a step or whose state is not
    finite is dropped with its error (:meth:`Group.settle`) while the others go on."""
    counts, y, end = loop.counts, loop.y, loop.end
    group = isinstance(loop, Group)
    taken = counts["steps"]
    try:
        while integrator.status == "running":
            if stop():
                raise _Stop
            try:
                message = integrator.step()
            except (OverflowError, FloatingPointError, ZeroDivisionError, ValueError) as exc:
                raise _marked(f"numerical failure at t = {integrator.t:.6g} s ({method}): "
                              f"{type(exc).__name__}: {exc}", integrator.t) from None
            if max_steps is not None and integrator.status == "running" and (
                    np.max(taken + integrator.nsteps) if group
                    else taken + integrator.nsteps) >= max_steps:
                raise _marked(f"solver.max_steps: {max_steps} integrator steps "
                              f"taken at t = {integrator.t:.6g} s of {times[-1]:g} s ({method}: "
                              "a stiff model under an explicit method, or a very long run); "
                              "raise solver.max_steps, or choose an implicit method",
                              integrator.t)
            if group:
                loop.settle(integrator, message, method)
            else:
                if integrator.status == "failed":
                    raise _marked(f"integrator {method} failed at t = {integrator.t:.6g} s: "
                                  f"{message}", integrator.t)
                state = integrator.y
                if not np.all(np.isfinite(state)):
                    raise _marked(f"state became non-finite at t = {integrator.t:.6g} s "
                                  f"({method})", integrator.t, state)
            k1 = min(end, int(np.searchsorted(times, integrator.t, side="right")))
            if integrator.status == "finished" and integrator.t_bound >= times[end - 1] \
                    and not group:  # a group's steps end on its output times
                k1 = end
            if k1 > loop.k:
                values = integrator.values(times[loop.k:k1])
                if group:
                    loop.fill(integrator.stepped, values, k1)
                else:
                    y[loop.k:k1] = values.T
                loop.k = k1
            if progress is not None:
                progress(integrator.t)
    finally:
        counts["steps"] = taken + _count(integrator.nsteps)
        for name in ("nfev", "njev", "nlu"):
            counts[name] = counts[name] + _count(getattr(integrator, name))


def _count(value):
    """A counter of the contract as an ``int`` (an array of them for a stacked integrator)."""
    return np.array(value, dtype=int) if np.ndim(value) else int(value)


class Group:
    """The loop state of a stacked group for :func:`advance`: one :class:`_Loop` per case
    (``loops``), the output index ``k`` the cases still running share, their counters (arrays
    over the cases) and every case's error (``errors[i]``, None while it runs or when it
    finished)."""

    def __init__(self, loops, k: int):
        self.loops, self.k = list(loops), int(k)
        self.end = max(loop.end for loop in self.loops)
        self.y = None  # the rows are the cases' own (fill)
        # every case's output rows in one array (each loop's ``y`` a view of its row), so a
        # step's outputs of all the cases go in by one assignment
        self.rows = np.stack([loop.y for loop in self.loops])
        for loop, own in zip(self.loops, self.rows):
            loop.y = own
        self.counts = {name: np.array([loop.counts[name] for loop in self.loops], dtype=int)
                       for name in ("nfev", "njev", "nlu", "steps")}
        self.errors: list = [None] * len(self.loops)

    def settle(self, integrator, failed, method) -> None:
        """After a step: record the cases that failed inside it (``failed``, ``{case:
        PhysicsError}``) and drop those whose state is not finite, each with the error its own
        run would raise."""
        for case, exc in (failed or {}).items():
            self.errors[case] = exc
        state = integrator.y
        bad = ~np.all(np.isfinite(state), axis=1)
        if np.any(bad):
            cases = integrator.stepped[bad]
            for row, case in zip(state[bad], cases):
                self.errors[int(case)] = _marked(
                    f"state became non-finite at t = {integrator.t:.6g} s ({method})",
                    integrator.t, row)
            integrator.drop(cases)

    def fill(self, cases, values, k1: int) -> None:
        """Output rows ``k .. k1 - 1`` of ``cases`` from ``values`` (one ``(2 n, m)`` block
        each)."""
        self.rows[cases, self.k:k1] = np.swapaxes(values, 1, 2)
        for case in cases:
            self.loops[case].k = k1


def run_group(models, *, stop: Callable[[], bool] | None = None,
              progress: Callable[[float], None] | None = None, resume_from=None) -> list:
    """Integrate ``models`` (each with its case's settings, of a method with a stacked
    implementation, :data:`sdsm.solve.integrators.STACKED`, and of one
    :func:`sdsm.solve.stacked.signature`) together by the stacked integrator (contract item 7)
    in the loop of every run (:func:`advance`); returns per model what :func:`run` gives: its
    :class:`Result`, or the exception :func:`run` would raise (a :class:`PhysicsError` with
    its ``partial``, :class:`Interrupted` with the partial result and a checkpoint, or the
    error of a model that cannot start). One case's failure never stops the others.

    ``resume_from``: one :class:`Checkpoint` per model (or None), all at the same output; the
    group continues from them as each case's :func:`run` would. Every result's statistics are
    those of its own run (steps, evaluations, message) plus ``stacked``: the group size;
    ``wall_time`` is the group's integration time shared out equally. ``stop()`` (default
    :func:`sdsm.solve.stop.requested`) is asked between output intervals; a stop interrupts
    every case still running at the same output.
    """
    from sdsm.solve import integrators, stacked

    if not models:
        return []
    resume_from = list(resume_from) if resume_from is not None else [None] * len(models)
    settings = [m.meta.solver for m in models]
    times = output_times(settings[0].start_time, settings[0].end_time, settings[0].output_step)
    first = stacked.signature(models[0], settings[0], times)
    for model, s in zip(models, settings):
        own = output_times(s.start_time, s.end_time, s.output_step)
        if not integrators.stackable(s.method) or stacked.signature(model, s, own) != first:
            raise ValueError(f"{model.name}: not of the group's structure (method {s.method}); "
                             "stacking needs models of one method with a stacked "
                             "implementation and one signature")
    given = {(c.next_index, c.time) if c is not None else None for c in resume_from}
    if len(given) > 1:
        raise ValueError(f"the checkpoints of a group must be at one output, got {given}")
    outcomes: list = [None] * len(models)
    members, loops, failures, y0 = [], [], [], []
    for i, (model, ckpt) in enumerate(zip(models, resume_from)):
        try:
            end, failure = _reachable(model, times)
            loop = _Loop(model, settings[i], times, end, ckpt)
            if ckpt is None:
                loop.y[0] = np.concatenate(initial_state(model))
        except SdsmError as exc:
            outcomes[i] = exc  # as run() raises it, before any output
            continue
        members.append(i)
        loops.append(loop)
        failures.append(failure)
        y0.append(loop.y[0] if ckpt is None else np.asarray(ckpt.state, dtype=float))
    if not members:
        return outcomes
    k = loops[0].k
    group = Group(loops, k)
    # each case up to its last valid output (a finished checkpoint: nothing left to step)
    bounds = [float(times[max(loop.end, k) - 1]) for loop in loops]
    start = _time.perf_counter()
    stopped = False
    if k < times.size and max(bounds) > times[k - 1]:
        integrator = integrators.create_group(
            [models[i] for i in members], settings[members[0]], times[k - 1], np.array(y0),
            bounds, grid=times[k - 1: group.end])
        try:
            advance(integrator, times, group, settings[members[0]].method, progress,
                    stop if stop is not None else _stop.requested,
                    settings[members[0]].max_steps)
        except _Stop:
            stopped = True
        except PhysicsError as exc:  # of the whole group (solver.max_steps): each running case
            for case in integrator.stepped:
                own = _marked(str(exc), exc.time if exc.time is not None else integrator.t)
                group.errors[int(case)] = own
        running = {int(c): row for c, row in zip(integrator.stepped, integrator.state)}
    else:
        running = {}
    share = (_time.perf_counter() - start) / len(members)
    for a, i in enumerate(members):
        model, loop, error = models[i], loops[a], group.errors[a]
        loop.counts.update({name: int(v[a]) for name, v in group.counts.items()})
        loop.start, loop.wall0 = _time.perf_counter(), loop.wall0 + share

        def result(**kwargs):
            out = loop.result(**kwargs)
            out.stats["wall_time"], out.stats["stacked"] = loop.wall(), len(members)
            return out

        if error is not None:
            locate(error, model, times[:loop.k], loop.y[:loop.k])
            error.partial = result(status=PhysicsError.exit_code, message=str(error),
                                   outcome="failed")
            outcomes[i] = error
        elif stopped and loop.k < loop.end:
            interrupted = loop.interrupted(times[loop.k - 1], running[a])
            interrupted.partial.stats["stacked"] = len(members)
            outcomes[i] = interrupted
        elif loop.k < loop.end:
            raise RuntimeError(f"{model.name}: the integration filled {loop.k} of {loop.end} "
                               "output times")
        elif failures[a] is not None:
            failure = failures[a]
            failure.partial = result(status=PhysicsError.exit_code, message=str(failure),
                                     outcome="failed")
            outcomes[i] = failure
        else:
            outcomes[i] = result()
    return outcomes


class DaeRows:
    """The output rows :func:`sdsm.solve.integrate.advance` fills."""

    def __init__(self, times, width):
        self.y = np.empty((times.size, width))
        self.k, self.end = 1, times.size
        self.counts = dict(nfev=0, njev=0, nlu=0, steps=0)


def run_system(system, settings, q0, qd0, *, stop=None, progress=None) -> DaeResult:
    """Integrate ``system`` from ``(q0, qd0)`` (checked and projected by
    :func:`consistent_start`) with ``settings`` (a :class:`~sdsm.case.schema.Solver`,
    method ``dae_RK45``) through the integrator contract and its loop
    (:func:`advance`).

    Raises BuildError when the conditions do not hold at the start, PhysicsError (with the
    time and the bodies) at a singular configuration, its ``partial`` the result up to the
    last output time before it; ``stop()`` true between two steps raises Interrupted with the
    result so far and no checkpoint."""
    import time as _time

    from sdsm.solve import integrators
    from sdsm.solve.dae import DaeResult, consistent_start

    if settings.method != "dae_RK45":
        raise BuildError(f"planar bodies and joints are integrated by dae_RK45 (the null-space "
                         f"method with projection), not {settings.method}",
                         key=("solver", "method"))
    wall = _time.perf_counter()
    t0 = float(settings.start_time)
    times = output_times(t0, settings.end_time, settings.output_step)
    q, qd = consistent_start(system, t0, q0, qd0)
    rows = DaeRows(times, 2 * system.n)
    rows.y[0] = np.concatenate([q, qd])
    integrator = integrators.create(system, settings, t0, rows.y[0], times[-1])
    n = system.n

    def result(k, status=0, message="completed", outcome="completed"):
        stats = dict(method=settings.method, rtol=settings.rtol, atol=settings.atol,
                     **rows.counts, **integrator.statistics(),
                     wall_time=_time.perf_counter() - wall, n_coordinates=n, status=status,
                     message=message, outcome=outcome, start_time=float(times[0]),
                     end_time=float(times[-1]))
        return DaeResult(system, times[:k], rows.y[:k, :n].copy(), rows.y[:k, n:].copy(),
                         stats)

    def asked() -> bool:
        # a stop request ends the run between two steps with the result so far; it keeps no
        # checkpoint (these runs take seconds: run again)
        if stop is None or not stop():
            return False
        message = (f"interrupted at t = {integrator.t:.6g} s of {times[-1]:g} s (a dae_RK45 "
                   "run keeps no checkpoint)")
        raise Interrupted(message, time=float(integrator.t), partial=result(
            rows.k, Interrupted.exit_code, message, "interrupted"), checkpoint=None)

    try:
        advance(integrator, times, rows, settings.method, progress, asked, settings.max_steps)
    except PhysicsError as exc:
        exc.partial = result(rows.k, PhysicsError.exit_code, str(exc), "failed")
        raise
    out = result(rows.k)
    out.stats["residual_max"] = float(out.residual.max())
    return out
