"""The integrator contract and the registry of its implementations.

Every method a case may name (``solver.method``, the table :data:`sdsm.case.methods.METHODS`)
is run through one contract, in the style of scipy's ``OdeSolver``, so that :func:`sdsm.run`,
:class:`sdsm.Simulation`, checkpoints and resumed runs all drive the same loop
(:func:`sdsm.solve.integrate.advance`). An integrator advances the reduced model

    M(t) z'' + G(t) z' + K(t) z = f(t) + load

over one segment ``[t0, t_bound]`` (a law breakpoint ends a segment for the methods that
restart there, :attr:`sdsm.case.methods.Method.restarts`).

The contract:

1. **Construction** ``cls(model, settings, t0, y0, t_bound, *, grid, span, first_step,
   load)``: ``model`` an assembled :class:`~sdsm.assembly.model.Model`, ``settings`` its
   :class:`~sdsm.case.schema.Solver` (``rtol``, ``atol``, ``max_step``, ``spectral_radius``);
   ``y0`` is ``[z, z']`` (the acceleration then comes from the equations of motion) or the
   integrator's own checkpoint state :attr:`state`; ``grid`` the output times of the segment
   (``grid[0] = t0``, ``grid[-1] = t_bound``; a fixed-step method steps on it, the others
   ignore it); ``span`` the span of the whole run (the error per unit step of ``GA``);
   ``first_step`` the step a resumed run continues with; ``load`` a constant force vector on
   the independent coordinates (a controller's held inputs).
2. ``step()`` advances by one step (for a variant that does its algebra for many steps at once,
   by one block of steps ending on an output time); it returns None, or a message when the
   integrator failed. A physical failure inside the step (a singular iteration matrix) raises
   :class:`~sdsm.errors.PhysicsError` with its time.
3. ``status`` is ``"running"``, ``"finished"`` (``t == t_bound``) or ``"failed"``.
4. ``t``, ``t_old`` (the start of the last step) and ``t_bound`` [s]; ``y`` is ``[z, z']`` at
   ``t``; ``state`` is what a checkpoint stores at ``t`` (``[z, z']``, or ``[z, z', a]`` for
   generalized-alpha): constructing again from it continues the run as if uninterrupted.
5. ``values(times)`` gives ``[z; z']`` of shape ``(2 n, len(times))`` at ``times`` inside the
   last step ``[t_old, t]`` (a dense output for the adaptive methods; a fixed-step method's
   steps land on the output grid, so it returns step values, never interpolated).
6. Counters: ``nsteps`` accepted steps, ``nfev`` right-hand-side or matrix evaluations,
   ``njev`` Jacobian evaluations, ``nlu`` factorizations; ``h_abs`` the next step size to
   store in a checkpoint (None: the method chooses none).
7. **Stacked implementations** integrate a group of models of one structure together along a
   leading case axis (:mod:`sdsm.solve.stacked`): constructed as in 1 from the list of models,
   ``y0`` of one row per case and ``t_bound`` of one bound per case (``t_bound`` the latest);
   ``stepped`` are the cases the last step advanced, and ``y``, ``state`` and ``values`` carry
   a leading axis over them; ``step()`` returns ``{case: PhysicsError}`` for the cases that
   failed inside the step (they leave the group, the others go on); ``drop(cases)`` takes
   cases out (the loop drops a case whose state is not finite); a case leaves at its own
   bound; the counters are arrays over the cases; ``status`` is ``"finished"`` once no case
   runs.

:data:`REGISTRY` maps each method name to its reference implementation and, where one exists,
a faster variant of the same contract with the rule that chooses it (:func:`select`), and
its stacked implementation for a study's cases (:func:`create_group`, by the rule of
:data:`STACKED_RULE`). A variant is tested against its reference implementation to a stated
tolerance (``tests/test_integrators.py``), a stacked implementation against each case's own
run (``tests/test_stacked.py``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from sdsm.case.methods import IMPLICIT, METHODS


class ScipyMethod:
    """One of scipy's ``OdeSolver`` classes (``RK45``, ``RK23``, ``DOP853``, ``Radau``,
    ``BDF``, ``LSODA``) on the first-order form ``y = [z, z']``, ``y' = [z', M^-1 (f - G z' - K
    z)]``, through the model's fused kernel; implicit methods get the exact Jacobian
    ``[[0, I], [-M^-1 K, -M^-1 G]]`` (:func:`sdsm.assembly.model.first_order`)."""

    def __init__(self, model, settings, t0: float, y0, t_bound: float, *, grid=None,
                 span=None, first_step: float | None = None, load=None):
        import scipy.integrate

        from sdsm.assembly.model import first_order

        fun, jac = first_order(model)
        if load is not None:
            fun = _loaded(model, np.asarray(load, dtype=float))
        options = dict(rtol=settings.rtol, atol=settings.atol)
        if settings.max_step is not None:
            options["max_step"] = settings.max_step
        if settings.method in IMPLICIT:
            options["jac"] = jac
        if first_step is not None:
            options["first_step"] = first_step
        y0 = np.asarray(y0, dtype=float)[: 2 * model.n]
        self.solver = getattr(scipy.integrate, settings.method)(fun, t0, y0, t_bound, **options)
        self.nsteps = 0

    def step(self) -> str | None:
        message = self.solver.step()
        self.nsteps += 1
        return message

    def values(self, times) -> np.ndarray:
        return self.solver.dense_output()(times)

    @property
    def state(self) -> np.ndarray:
        return np.array(self.solver.y)

    @property
    def h_abs(self) -> float | None:
        """The next step (LSODA keeps it inside its Fortran state: None)."""
        return getattr(self.solver, "h_abs", None)

    def __getattr__(self, name):
        # t, t_old, t_bound, y, status, nfev, njev and nlu are the OdeSolver's own
        return getattr(self.__dict__["solver"], name)


def _loaded(model, load: np.ndarray) -> Callable:
    """``y' = [z', M^-1 (f - G z' - K z + load)]`` through the model's kernel."""
    kernel, n = model.kernel, model.n

    def fun(t, y):
        return np.concatenate((y[n:], kernel.acceleration(t, y, load)))

    return fun


@dataclass(frozen=True)
class Entry:
    """How a method is integrated: its reference implementation and, optionally, a faster
    variant of the same contract with the rule (stated in ``rule_text``) that chooses it."""

    method: str
    reference: Callable
    variant: Callable | None = None
    rule: Callable | None = None
    """``rule(model, load) -> bool``: True where the variant is used."""
    rule_text: str = ""
    stacked: Callable | None = None
    """The stacked implementation (contract item 7), None: the method runs case by case."""


STACKED = frozenset({"generalized_alpha"})
"""The methods with a stacked implementation (:attr:`Entry.stacked`)."""
STACKED_RULE = ("a study's cases of a method with a stacked implementation are integrated "
                "together when at least two share their structure (sdsm.solve.stacked."
                "signature: the same coordinates, kernel layout, output times and steps): the "
                "cases share every step's interpreter cost, which dominates a step of a small "
                "model")
"""The rule that chooses the stacked implementation (:func:`sdsm.batch.tasks.run_group`)."""


def stackable(method: str) -> bool:
    """Whether cases of ``method`` may be integrated in stacked groups (:data:`STACKED`)."""
    return method in STACKED


def _registry() -> dict[str, Entry]:
    from sdsm.solve import adaptive_alpha, batched, generalized_alpha, stacked

    entries = {name: Entry(name, ScipyMethod) for name, m in METHODS.items()
               if m.family in ("explicit", "implicit")}
    entries["GA"] = Entry("GA", adaptive_alpha.AdaptiveAlpha)
    entries["generalized_alpha"] = Entry(
        "generalized_alpha", generalized_alpha.FixedAlpha, batched.BatchedAlpha,
        lambda model, load=None: batched.preferred(model, load), batched.RULE,
        stacked.StackedAlpha)
    assert {name for name, e in entries.items() if e.stacked is not None} == STACKED
    missing = set(METHODS) - set(entries)
    assert not missing, missing  # every method of the case table has an implementation
    return entries


_REGISTRY: dict[str, Entry] = {}


def registry() -> dict[str, Entry]:
    """``{method name: Entry}`` for every method of :data:`sdsm.case.methods.METHODS` (built
    on first use: the implementations import scipy, which validation never needs)."""
    if not _REGISTRY:
        _REGISTRY.update(_registry())
    return _REGISTRY


def select(method: str, model, load=None, implementation: str | None = None) -> Callable:
    """The class that integrates ``method`` for ``model``: the variant where its rule holds,
    else the reference; ``implementation`` (``"reference"`` or ``"variant"``) forces one (for
    the tests that hold the two to the same answers)."""
    entry = registry()[method]
    if implementation == "reference" or entry.variant is None:
        return entry.reference
    if implementation == "variant":
        return entry.variant
    if implementation is not None:
        raise ValueError(f"implementation must be 'reference' or 'variant', got "
                         f"{implementation!r}")
    return entry.variant if entry.rule(model, load) else entry.reference


def create(model, settings, t0: float, y0, t_bound: float, *, grid=None, span=None,
           first_step: float | None = None, load=None, implementation: str | None = None):
    """The integrator of ``settings.method`` on ``[t0, t_bound]`` (contract items 1-6)."""
    cls = select(settings.method, model, load, implementation)
    return cls(model, settings, float(t0), y0, float(t_bound), grid=grid, span=span,
               first_step=first_step, load=load)


def create_group(models, settings, t0: float, y0, t_bound, *, grid):
    """The stacked integrator of ``settings.method`` for ``models`` (contract item 7): ``y0``
    one row per model, ``t_bound`` one bound per model."""
    cls = registry()[settings.method].stacked
    if cls is None:
        raise ValueError(f"method {settings.method} has no stacked implementation")
    return cls(models, settings, float(t0), y0, t_bound, grid=grid)


__all__ = ["Entry", "STACKED", "STACKED_RULE", "ScipyMethod", "create", "create_group",
           "registry", "select", "stackable"]
