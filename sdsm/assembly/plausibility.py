"""Every plausibility warning of a case: the magnitudes of :mod:`sdsm.case.plausibility` and
those that need the model, a stiff model under an explicit integrator.

An explicit Runge-Kutta method is stable on ``M z'' + K z = 0`` only while ``h omega_max <= c``
(``omega_max`` the highest natural frequency of the frozen system, ``c`` the extent of the
method's stability region along the imaginary axis, where the undamped eigenvalues
``+-i omega`` lie), whatever accuracy the tolerances ask for. A run over ``T`` seconds then
takes at least about ``omega_max T / c`` steps. Stiff ropes (a large ``EA``, short lengths,
many trial functions) make ``omega_max`` huge while the motion of interest stays slow: the
explicit method grinds through millions of steps that an implicit one (``Radau``, ``BDF``,
``generalized_alpha``), stepping by accuracy alone, does not need.

``omega_max`` is estimated cheaply from the case, without assembling (as ``sdsm validate``
needs), from the highest trial function of each distributed component at its shortest length
``l`` over the run (401 samples): ``j pi c / l`` with ``j`` the number of trials and the wave
speed ``c = sqrt(EA / rho)`` for a rod, ``sqrt(P / rho)`` for a string (``P`` the largest
quasi-static tension, accelerations left out), and for a beam
``sqrt((j pi / l)^4 EI / rho + (j pi / l)^2 P / rho)``. The boundary-induced terms reach
somewhat higher frequencies, so the estimate is a lower bound (1.4 times below the assembled
model's highest frequency for the shipped rod-and-car case with ``EA = 1e12 N``), as the step
count that follows is.

The extents ``c`` are the methods' stability along the imaginary axis
(:data:`sdsm.case.methods.METHODS`), the same numbers the run-size check uses.
"""
from __future__ import annotations

import math

import numpy as np

from sdsm.case.methods import METHODS
from sdsm.case.plausibility import CaseWarning, case_warnings, short_number as num
from sdsm.basis.boundary_layer import MIN_RATE
from sdsm.case.schema import DISTRIBUTED, BeamComponent
from sdsm.components.beam import layer_range


MAX_EXPLICIT_STEPS = 1e5
"""Estimated stability-limited steps of an explicit method above which a case is warned
about: a run that needs this many steps for stability alone is one for an implicit method."""

SAMPLES = 401
"""Times at which the lengths are sampled for the shortest length of each component."""


def plausibility(case, distributed: dict, t_span) -> tuple[CaseWarning, ...]:
    """Every plausibility warning of ``case`` (its :class:`~sdsm.components.distributed.
    Distributed` components by id, built over ``t_span``): the magnitudes of
    :func:`sdsm.case.plausibility.case_warnings`, then :func:`stiffness_warnings`.
    :func:`sdsm.build` keeps them as ``Model.warnings``, :func:`sdsm.validate` returns them."""
    return (case_warnings(case) + stiffness_warnings(case, distributed, t_span)
            + layer_warnings(case, distributed, t_span))


def highest_frequency(case, distributed: dict, t_span) -> tuple[float, str, str]:
    """``(omega_max [rad/s], component id, how it was estimated)``, the estimate of the
    module docstring (``(0, "", "")`` without distributed components)."""
    times = np.linspace(t_span[0], t_span[1], SAMPLES)
    best = (0.0, "", "")
    for spec in case.components:
        if not isinstance(spec, DISTRIBUTED) or spec.id not in distributed:
            continue
        comp = distributed[spec.id]
        with np.errstate(all="ignore"):
            lengths = np.asarray(comp.length.evaluate(times)[0], dtype=float)
        if not np.all(np.isfinite(lengths)) or lengths.min() <= 0.0:
            continue  # the configuration check reports it
        l_min, l_max = float(lengths.min()), float(lengths.max())
        rho, j = comp.linear_density, spec.trials
        k = j * math.pi / l_min
        if comp.kind == "rod":
            c = math.sqrt(comp.axial_stiffness / rho)
            omega, how = k * c, f"wave speed sqrt(EA / rho) = {num(c)} m/s"
        else:
            tension = _largest_tension(comp, l_max)
            omega2 = k * k * tension / rho
            how = f"tension up to {num(tension)} N"
            ei = getattr(comp, "bending_stiffness", 0.0)
            if ei:
                omega2 += (k * k) * (k * k) * ei / rho  # float products overflow to inf
                how += f", EI = {num(ei)} N m^2"
            omega = math.sqrt(omega2)
        if math.isfinite(omega) and omega > best[0]:
            best = (omega, spec.id, f"{j} trials, shortest length {num(l_min)} m, {how}")
    return best


def stiffness_warnings(case, distributed: dict, t_span) -> tuple[CaseWarning, ...]:
    """A warning when the explicit ``solver.method`` needs more than
    :data:`MAX_EXPLICIT_STEPS` steps for stability alone (see the module docstring)."""
    method = case.solver.method
    limit = METHODS[method].stability
    if limit is None:
        return ()
    omega, name, how = highest_frequency(case, distributed, t_span)
    span = t_span[1] - t_span[0]
    steps = omega * span / limit
    if not steps > MAX_EXPLICIT_STEPS:
        return ()
    return (CaseWarning(("solver", "method"), (
        f"{method} is explicit and the model is stiff: its highest frequency is about "
        f"{num(omega)} rad/s (components.{name}: {how}), so {method} needs at least about "
        f"{num(float(f'{steps:.2g}'))} steps for the {num(span)} s run for stability alone "
        f"(more than {num(MAX_EXPLICIT_STEPS)}); an implicit method steps by accuracy only: use "
        "solver.method: Radau (or BDF, generalized_alpha)")),)


LAYER_REACH = ((1.2, 1), (2.0, 2), (4.5, 3), (12.0, 4), (40.0, 5), (90.0, 6))
"""``(largest K_max / K_min, rates per end)``: the range of the layer rate ``K = kappa l`` over
which that many fixed rates keep the end moments (the reactions at the slope coordinates)
within 1e-3 at its worst ``K`` (measured on the clamped beam's static problem with 20
functions at these factors: 9.3e-4, 2.0e-4, 1.9e-4, 3.2e-4; 6.6e-4 at 37 and 1.1e-3 at 47
for 5 rates; 1.1e-3 at 100 for 6). The dynamic hoist trip of tests/bench/layer.py, a factor
47 with 5 rates, is within 3.1e-4: the worst ``K`` is not where the moments are largest."""


def layer_warnings(case, distributed: dict, t_span) -> tuple[CaseWarning, ...]:
    """A warning for each beam whose ``boundary_layer.rates`` are too few for the range of
    ``kappa l`` its ends cover over the run (:data:`LAYER_REACH`; below
    :data:`~sdsm.basis.boundary_layer.MIN_RATE` the polynomials carry the layer)."""
    out = []
    for spec in case.components:
        if (not isinstance(spec, BeamComponent) or spec.boundary_layer is None
                or spec.id not in distributed):
            continue
        ends = layer_range(distributed[spec.id], t_span)
        ratio = max(max(hi, MIN_RATE) / max(lo, MIN_RATE) for lo, hi in ends)
        need = next((rates for reach, rates in LAYER_REACH if ratio <= reach), None)
        given = spec.boundary_layer.rates
        if need is not None and given >= need:
            continue
        advice = (f"use rates: {need}" if need is not None else
                  "even 6 rates (the most) leave them beyond 1e-3")
        out.append(CaseWarning(("components", spec.id, "boundary_layer", "rates"), (
            f"kappa l = l sqrt(P / EI) runs from {num(float(f'{min(e[0] for e in ends):.3g}'))} "
            f"to {num(float(f'{max(e[1] for e in ends):.3g}'))} over the run (a factor "
            f"{ratio:.3g} at one end): {given} rate(s) per end may leave the end moments "
            f"beyond 1e-3 where kappa l falls between the rates; {advice}")))
    return tuple(out)


def _largest_tension(comp, l_max: float) -> float:
    t = comp.tension
    if t is None:
        return 0.0
    g = abs(comp.gx)
    if t.kind == "constant":
        return abs(t.force)
    if t.kind == "end":
        return (t.mass + comp.linear_density * l_max) * g + abs(t.force)
    return abs(t.force) + comp.linear_density * l_max * g
