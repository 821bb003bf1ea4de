"""Step-by-step integration with actuator inputs: a user's controller in the loop.

::

    sim = sdsm.Simulation(model)
    while sim.t < sim.end_time - 1e-9:
        v = sim["car.top_shoe.velocity.lateral"]
        sim.step(0.01, inputs={"top_damper": -2.0e3 * v})
    path = sdsm.write(sim.result(), doc)        # /inputs/top_damper records the force applied

Each :meth:`Simulation.step` integrates

    M(t) z'' + G(t) z' + K(t) z = f(t) + B u,      u held constant over the step,

from ``sim.t`` to ``sim.t + dt`` (zero-order hold: the input given to a step acts over the
whole step, as from a digital controller with a sample-and-hold output). ``B`` comes from the
case's ``actuators`` (:mod:`sdsm.assembly.actuators`); an actuator not named in ``inputs`` is
zero. The integrator is the case's (:mod:`sdsm.solve.integrators`), restarted at every step
(the input jumps there) and, for the methods that restart at law breakpoints, at those inside
it, driven by the same loop as :func:`sdsm.run` (:func:`sdsm.solve.integrate.advance`); the
fixed-step ``generalized_alpha`` divides each step into sub-steps no longer than
``solver.max_step``.
With zero inputs and steps equal to ``output_step`` the stepped run equals :func:`sdsm.run`
to the solver tolerance.
"""
from __future__ import annotations

import math
import time as _time
from types import SimpleNamespace
from typing import Callable, Mapping

import numpy as np

from sdsm.assembly.actuators import Control
from sdsm.assembly.model import Model
from sdsm.assembly.nonlinear import NonlinearSystem
from sdsm.case.methods import METHODS
from sdsm.errors import BuildError, ChannelError, InputError
from sdsm.solve import integrators
from sdsm.solve.integrate import advance, check_configuration, initial_state, output_times
from sdsm.solve.result import InputSeries, Result

QUANTITIES = ("displacement", "velocity", "acceleration")


class Simulation:
    """A run advanced by the caller, one step at a time, with actuator inputs.

    Parameters
    ----------
    model : Model
        From :func:`sdsm.build`; its case's ``actuators`` are the inputs.
    solver : Solver, optional
        Integration settings (default: the case's). The run spans ``start_time`` to
        ``end_time``; ``output_step`` is not used (every step is an output time).
    state : (z, z'), optional
        Initial independent coordinates and their rates (default: the case's ``initial``).

    Raises
    ------
    PhysicsError
        A rope goes slack or a length reaches zero during the run (checked over the whole run
        before the first step, as :func:`sdsm.run` does); a failing integrator raises it from
        :meth:`step`, which then leaves the state unchanged.
    BuildError
        No static equilibrium for ``initial: static``.
    """

    def __init__(self, model: Model, solver=None, *, state=None):
        if isinstance(model, NonlinearSystem):
            raise BuildError("a Simulation steps a linear model with actuators; planar bodies "
                             "(the DAE path) run whole: sdsm.run(model)")
        settings = solver if solver is not None else model.meta.solver
        self.model, self.settings = model, settings
        self.start_time, self.end_time = float(settings.start_time), float(settings.end_time)
        check_configuration(model, output_times(self.start_time, self.end_time,
                                                settings.output_step))
        z0, zd0 = initial_state(model) if state is None else (
            np.asarray(state[0], dtype=float), np.asarray(state[1], dtype=float))
        if z0.shape != (model.n,) or zd0.shape != (model.n,):
            raise InputError(f"state: expected two arrays of the {model.n} independent "
                             f"coordinates, got shapes {z0.shape} and {zd0.shape}")
        self.control = model.meta.control or Control(
            (), np.zeros((model.n, 0)), (), (), (), {})
        self._y = np.concatenate([z0, zd0])
        self._t = self.start_time
        self._times, self._states, self._applied = [self._t], [self._y.copy()], []
        self._load = np.zeros(model.n)
        self._last = np.zeros(len(self.control.ids))
        self._counts = dict(nfev=0, njev=0, nlu=0, steps=0)
        self._wall = 0.0
        self._channels = self._channel_table()

    # ------------------------------------------------------------------ state
    @property
    def t(self) -> float:
        """Current time [s]."""
        return self._t

    @property
    def z(self) -> np.ndarray:
        """Independent coordinates at :attr:`t` (a copy)."""
        return self._y[:self.model.n].copy()

    @property
    def zdot(self) -> np.ndarray:
        """Their rates at :attr:`t` (a copy)."""
        return self._y[self.model.n:].copy()

    @property
    def actuators(self) -> tuple[str, ...]:
        """The input names (actuator ids of the case), in case order."""
        return self.control.ids

    @property
    def inputs(self) -> dict[str, float]:
        """The inputs held over the last step (zero before the first)."""
        return dict(zip(self.control.ids, self._last.tolist()))

    @property
    def channels(self) -> tuple[str, ...]:
        """Names readable with ``sim[name]``: ``<point>.<quantity>.<direction>``, e.g.
        ``car.velocity.lateral`` (a body's centre of mass, as in result files),
        ``car.top_shoe.displacement.lateral``, ``hoist.end.velocity.lateral``,
        ``car.displacement.rotation``; quantities displacement [m, rad], velocity [m/s,
        rad/s], acceleration [m/s^2, rad/s^2]."""
        return tuple(sorted(self._channels))

    def __getitem__(self, name: str) -> float:
        """The channel ``name`` at :attr:`t` (see :attr:`channels`). Accelerations are those
        with the last step's inputs still acting (the left limit at :attr:`t`)."""
        return self.values((name,))[name]

    def values(self, names=None) -> dict[str, float]:
        """Several channels at :attr:`t` (default: all of them)."""
        names = self.channels if names is None else tuple(names)
        unknown = [n for n in names if n not in self._channels]
        if unknown:
            raise ChannelError(f"no channel {unknown[0]!r}; valid channels: "
                               f"{', '.join(self.channels)}")
        need_acc = any(n.split(".")[-2] == "acceleration" for n in names)
        q = self._coordinates(need_acc)
        return {n: float(self._channels[n][1] @ q[self._channels[n][0]]) for n in names}

    # ------------------------------------------------------------------ stepping
    def step(self, dt: float, inputs: Mapping[str, float] | None = None) -> float:
        """Advance by ``dt`` [s] with ``inputs`` (``{actuator id: force [N] or moment [N m]}``,
        missing ones zero) held constant over the step; returns the new :attr:`t`."""
        u = self._input_vector(inputs)
        t0, t1 = self._t, self._step_end(dt)
        previous, self._load = self._load, self.control.B @ u
        start = _time.perf_counter()
        try:
            y = self._integrate(t0, t1)
        except BaseException:
            self._load = previous
            raise
        finally:
            self._wall += _time.perf_counter() - start
        self._t, self._y, self._last = t1, y, u
        self._times.append(t1)
        self._states.append(y.copy())
        self._applied.append(u)
        return t1

    def run(self, controller: Callable[["Simulation"], Mapping[str, float]], dt: float,
            until: float | None = None) -> "Simulation":
        """Step by ``dt`` until ``until`` (default: the end of the run), asking
        ``controller(sim)`` for the inputs of each step; the last step is shortened to land
        on ``until``."""
        until = self.end_time if until is None else float(until)
        tol = 1e-9 * max(1.0, abs(until))
        while self._t < until - tol:
            self.step(min(dt, until - self._t), controller(self))
        return self

    def result(self) -> Result:
        """The run so far as a :class:`Result` (every step end an output time) with the
        applied inputs; ``sdsm.write(sim.result(), doc)`` writes them to ``/inputs``."""
        n = self.model.n
        y = np.array(self._states)
        applied = np.array(self._applied) if self._applied else np.zeros(
            (0, len(self.control.ids)))
        held = np.vstack([applied, applied[-1:] if len(applied) else np.zeros(
            (1, len(self.control.ids)))])
        c = self.control
        inputs = tuple(
            InputSeries(c.ids[k], np.array(self._times), held[:, k].copy(), c.units[k],
                        c.describe(k),
                        dict(point=c.points[k], direction=c.directions[k],
                             reaction=c.reactions[k] or "ground", hold="zero_order"))
            for k in range(len(c.ids)))
        s = self.settings
        stats = dict(method=s.method, rtol=s.rtol, atol=s.atol, **self._counts,
                     wall_time=self._wall, n_coordinates=n, control_steps=len(self._applied),
                     status=0, message="completed")
        return Result(model=self.model, time=np.array(self._times), z=y[:, :n].copy(),
                      zdot=y[:, n:].copy(), stats=stats, inputs=inputs)

    # ------------------------------------------------------------------ internals
    def _input_vector(self, inputs) -> np.ndarray:
        ids = self.control.ids
        u = np.zeros(len(ids))
        for name, value in (inputs or {}).items():
            if name not in ids:
                known = ", ".join(ids) or "none: the case has no actuators"
                raise InputError(f"inputs: '{name}' is not an actuator of case "
                                 f"'{self.model.name}' (actuators: {known})")
            try:
                u[ids.index(name)] = float(value)
            except (TypeError, ValueError):
                raise InputError(f"inputs.{name}: expected a number [N or N m], got "
                                 f"{value!r}") from None
            if not math.isfinite(u[ids.index(name)]):
                raise InputError(f"inputs.{name}: expected a finite number at t = "
                                 f"{self._t:.6g} s, got {value!r}")
        return u

    def _step_end(self, dt) -> float:
        try:
            dt = float(dt)
        except (TypeError, ValueError):
            raise InputError(f"dt: expected a step in seconds, got {dt!r}") from None
        if not (math.isfinite(dt) and dt > 0.0):
            raise InputError(f"dt: must be a finite step > 0 s, got {dt!r}")
        t1, end = self._t + dt, self.end_time
        tol = 1e-9 * max(1.0, end - self.start_time)
        if t1 > end + tol:
            raise InputError(f"dt: the step from t = {self._t:.9g} s to {t1:.9g} s passes the "
                             f"end of the run (solver.end_time = {end:g} s)")
        return end if t1 > end - tol else t1

    def _acceleration(self, t: float, y: np.ndarray) -> np.ndarray:
        """``z''`` at ``t`` for the state ``y = [z, z']`` under the inputs held now, through
        the model's fused kernel (as :meth:`Result.zddot`)."""
        return self.model.kernel.acceleration(t, y, self._load)

    def _integrate(self, t0: float, t1: float) -> np.ndarray:
        """``[z, z']`` at ``t1`` from the state at ``t0`` under the held load: the case's
        integrator (:mod:`sdsm.solve.integrators`) restarted at ``t0`` (the input jumps there)
        and, for the methods that restart, at the law breakpoints inside the step; the same
        loop as :func:`sdsm.run`."""
        s = self.settings
        restarts = METHODS[s.method].restarts
        inside = [b for b in self.model.meta.breakpoints if t0 < b < t1] if restarts else []
        ta, ya = t0, self._y.copy()
        buffer = np.empty((2, ya.size))
        for tb in inside + [t1]:
            # the tolerance of GA is spent per unit step of the whole run, as in sdsm.run
            integrator = integrators.create(
                self.model, s, ta, ya, tb, grid=np.array([ta, tb]),
                span=self.end_time - self.start_time, load=self._load)
            segment = SimpleNamespace(counts=self._counts, y=buffer, end=2, k=1)
            advance(integrator, np.array([ta, tb]), segment, s.method, None, _never)
            ta, ya = tb, buffer[1].copy()
        return ya

    def _channel_table(self) -> dict:
        """``{name: (0|1|2 for Q, Q', Q'', coefficient vector on Q)}``."""
        n_q = self.model.reduction.T.shape[0]
        out = {}
        for (point, direction), coeffs in self.control.probes.items():
            c = np.zeros(n_q)
            for i, v in coeffs.items():
                c[i] += v
            for k, quantity in enumerate(QUANTITIES):
                out[f"{point}.{quantity}.{direction}"] = (k, c)
        return out

    def _coordinates(self, acceleration: bool) -> list[np.ndarray]:
        """``[Q, Q', Q'']`` at :attr:`t` (``Q''`` only when asked for)."""
        n, red, t = self.model.n, self.model.reduction, self._t
        lam = self.model.prescribed_motion(t)
        z, zd = self._y[:n], self._y[n:]
        out = [red.expand(z, lam[0]), red.expand(zd, lam[1]), None]
        if acceleration:
            out[2] = red.expand(self._acceleration(t, self._y), lam[2])
        return out


def _never() -> bool:
    """A step of a :class:`Simulation` is never stopped half-way (its caller owns the loop)."""
    return False


__all__ = ["Simulation"]
