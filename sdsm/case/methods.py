"""The integrators a case may name (``solver.method``) and what the rest of sdsm needs to know
about each: one table, read by the schema's tests, the run-size estimate, the plausibility
warning, the integration loop and the checkpoints.

Families:

- ``explicit``: scipy's explicit Runge-Kutta ``OdeSolver`` classes on the first-order form; their
  step is bounded by stability, ``h omega_max <= stability`` (below);
- ``implicit``: scipy's implicit ``OdeSolver`` classes, given the analytic Jacobian;
- ``adaptive_structural``: generalized-alpha on ``M z'' + G z' + K z = f`` with a local error
  estimate and adaptive steps (``GA``, :mod:`sdsm.solve.adaptive_alpha`), driven by the same
  loop as the scipy classes;
- ``fixed_structural``: the same scheme with fixed steps dividing each output interval
  (``generalized_alpha``, :mod:`sdsm.solve.generalized_alpha`);
- ``projected``: the Dormand-Prince 5(4) pair on the equations reduced to the null space of the
  matching conditions' Jacobian, projected back onto the conditions after every step
  (``dae_RK45``, :mod:`sdsm.solve.dae`: the DAE path of nonlinear conditions; on a model whose
  conditions are all linear and eliminated, plain Dormand-Prince). It is explicit: the same
  stability bound as ``RK45``.

``stability`` is the extent of an explicit method's stability region along the imaginary axis,
the largest ``y`` with ``|R(i y')| <= 1`` for all ``y' <= y``, ``R(z) = 1 + z b^T (I - z A)^-1 1``
from the method's Butcher tableau (Hairer and Wanner, Solving Ordinary Differential Equations
II, sec. IV.2). The undamped or lightly damped modes of a structure have eigenvalues near
``+-i omega``, so a run's step stays below ``stability / omega_max`` whatever the tolerances:
``sqrt 3 = 1.73`` for ``RK23`` (every three-stage third-order method), 5.96 for ``DOP853``;
``RK45``'s region barely leaves the imaginary axis (``|R(iy)|`` is 1.03 at ``y = 2``, 1.44 at
3), taken as 3.3 so as not to overstate its step count.

>>> METHODS["DOP853"].family, METHODS["GA"].state_rows, sorted(EXPLICIT)
('explicit', 3, ['DOP853', 'RK23', 'RK45'])
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Method:
    """An integrator's name and properties."""

    name: str
    family: str
    """``explicit``, ``implicit``, ``adaptive_structural``, ``fixed_structural`` or
    ``projected``."""
    state_rows: int = 2
    """Rows of ``n`` values in its state: ``(z, z')``, or ``(z, z', a)`` for generalized-alpha."""
    stability: float | None = None
    """Imaginary-axis extent of an explicit method's stability region (module doc)."""

    @property
    def restarts(self) -> bool:
        """Whether a law breakpoint ends a segment (a new integrator starts there, so no step
        straddles a jump of a law's jerk); a fixed-step method steps on the output grid
        instead."""
        return self.family != "fixed_structural"


METHODS = {m.name: m for m in (
    Method("RK45", "explicit", stability=3.3),
    Method("RK23", "explicit", stability=1.73),
    Method("DOP853", "explicit", stability=5.96),
    Method("Radau", "implicit"),
    Method("BDF", "implicit"),
    Method("LSODA", "implicit"),
    Method("GA", "adaptive_structural", state_rows=3),
    Method("generalized_alpha", "fixed_structural", state_rows=3),
    Method("dae_RK45", "projected", stability=3.3),
)}
"""Every method a case may name, by name (the order of the schema's list)."""


def _family(name: str) -> frozenset:
    return frozenset(m.name for m in METHODS.values() if m.family == name)


EXPLICIT = _family("explicit")
IMPLICIT = _family("implicit")
ADAPTIVE = _family("adaptive_structural")
FIXED_STEP = _family("fixed_structural")

__all__ = ["ADAPTIVE", "EXPLICIT", "FIXED_STEP", "IMPLICIT", "METHODS", "Method"]
