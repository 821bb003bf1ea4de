"""The error-controlled generalized-alpha integrator ``GA`` (sdsm.solve.adaptive_alpha): its
local error constant against the exact one-step error, its error in units of the tolerance
against converged DOP853 runs, the work it spends (steps ~ tol^(-1/2), bounded right-hand
sides), law breakpoints, exact resumption from a checkpoint and the step-by-step API."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

import sdsm
from sdsm.errors import Interrupted
from sdsm.solve.adaptive_alpha import AdaptiveAlpha, Hermite, error_constant
from sdsm.solve.generalized_alpha import parameters

from helpers import MOVING, TRAVEL_ROPE, moving_string

TOLERANCES = (1e-3, 1e-4, 1e-5, 1e-6)
# The moving string (length, mass, gyroscopic and stiffness matrices all vary in time) over
# 0.5 s: 2.5 periods of its fundamental mode.
END = 0.5


class _Oscillator:
    """A kernel for ``z'' + omega^2 z = 0`` (one coordinate), with the methods the integrator
    uses (:class:`sdsm.assembly.kernel.Kernel`'s ``fill``, ``residual``, ``solve``,
    ``structural``)."""

    n = 1

    def __init__(self, omega):
        self.k = omega * omega

    def fill(self, t):
        return None

    def residual(self, t, y):
        return np.array([-self.k * y[0]])

    def solve(self, t, r):
        return np.asarray(r, dtype=float)

    def structural(self, t, wm, wg, wk, state):
        d, v, a = state
        return np.array([[wm + wk * self.k]]), np.array([-a - self.k * d])


@pytest.mark.parametrize("rho", [1.0, 0.9, 0.5, 0.0])
def test_error_constant_is_the_one_step_displacement_error(rho):
    """From the exact state, with ``a`` the exact shifted acceleration ``z''(t + (alpha_m -
    alpha_f) h)``, one step's displacement error divided by ``h^3 z'''`` tends to ``C``
    (the derivation in the module docstring); the ratio's deviation falls as ``O(h)``."""
    omega, t0 = 2.0 * math.pi, 0.3
    am, af, _, _ = parameters(rho)
    z = lambda t: math.sin(omega * t)  # noqa: E731
    deviations = []
    for h in (1e-2, 5e-3, 2.5e-3):
        a = -omega**2 * z(t0 + (am - af) * h)
        y0 = [z(t0), omega * math.cos(omega * t0), a]
        settings = SimpleNamespace(rtol=1.0, atol=1.0, spectral_radius=rho, max_step=None)
        step = AdaptiveAlpha(SimpleNamespace(kernel=_Oscillator(omega)), settings, t0, y0,
                             t0 + h, first_step=h)
        step.step()
        assert step.t == t0 + h
        jerk = -omega**3 * math.cos(omega * t0)
        ratio = (step.d[0] - z(t0 + h)) / (h**3 * jerk)
        deviations.append(abs(ratio / error_constant(rho) - 1.0))
    assert deviations[-1] < 0.05, deviations
    assert deviations[0] / deviations[-1] > 3.0, deviations  # O(h): 4 for h / 4


def test_error_constant_of_the_limits():
    assert error_constant(1.0) == pytest.approx(1.0 / 12.0)  # Zienkiewicz-Xie, beta = 1/4
    assert error_constant(0.0) == pytest.approx(1.0 / 3.0)


def test_hermite_is_exact_for_cubics():
    times = np.linspace(1.0, 1.5, 7)
    p = Hermite(1.0, 1.5, np.array([1.0]), np.array([3.0]), np.array([1.5**3]),
                np.array([3 * 1.5**2]))
    out = p(times)
    np.testing.assert_allclose(out[0], times**3, rtol=1e-14)
    np.testing.assert_allclose(out[1], 3 * times**2, rtol=1e-14)


class _Modes:
    """A kernel for ``z'' + diag(omega^2) z = 0``: uncoupled modes with the exact solution
    ``amp sin(omega t + phase)``."""

    def __init__(self, omega):
        self.k = np.asarray(omega, dtype=float) ** 2
        self.n = self.k.size

    def fill(self, t):
        return None

    def residual(self, t, y):
        return -self.k * y[:self.n]

    def solve(self, t, r):
        return np.asarray(r, dtype=float)

    def structural(self, t, wm, wg, wk, state):
        n = self.n
        return np.diag(wm + wk * self.k), -state[2 * n:] - self.k * state[:n]


MODES = dict(omega=2.0 * math.pi * np.array([1.0, 2.5]), amp=np.array([1.0, 0.3]), phase=0.4,
             end=0.3)


@pytest.fixture(scope="module")
def mode_runs():
    """``{tol: (worst error / tol over the run, steps, right-hand sides, rejected)}`` of GA on
    two exact modes (1 and 2.5 Hz, 0.3 s) at rtol = atol = tol, 1e-3 .. 1e-7: the error at every
    step's end and, through the dense output, at every step's midpoint, in scipy's weighted RMS
    norm against the exact solution."""
    omega, amp, phase, end = (MODES[k] for k in ("omega", "amp", "phase", "end"))
    z = lambda t: amp * np.sin(omega * t + phase)  # noqa: E731
    out = {}
    for tol in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7):
        settings = SimpleNamespace(rtol=tol, atol=tol, spectral_radius=0.9, max_step=None)
        y0 = np.concatenate((z(0.0), amp * omega * np.cos(phase)))
        ga = AdaptiveAlpha(SimpleNamespace(kernel=_Modes(omega)), settings, 0.0, y0, end)
        worst = 0.0
        while ga.status == "running":
            assert ga.step() is None
            mid = 0.5 * (ga.t_old + ga.t)
            for t, d in ((mid, ga.values(np.array([mid]))[:2, 0]), (ga.t, ga.d)):
                w = (d - z(t)) / (tol + tol * np.abs(z(t)))
                worst = max(worst, math.sqrt(float(np.mean(w * w))))
        out[tol] = (worst, ga.nsteps, ga.nfev, ga.nrejected)
    return out


def test_error_against_the_exact_solution_in_units_of_the_tolerance(mode_runs):
    """No error floor: over five decades of tolerance the global error (dense output
    included) stays between 0.5 and 5 tolerances (measured 1.2 .. 1.5) and its ratio to the
    tolerance varies by less than 2x."""
    errors = np.array([mode_runs[tol][0] for tol in sorted(mode_runs)])
    assert np.all((errors > 0.5) & (errors < 5.0)), errors
    assert errors.max() / errors.min() < 2.0, errors


def test_work_grows_as_the_inverse_square_root_of_the_tolerance(mode_runs):
    """Steps ~ tol^(-1/2) (second order, error per unit step), right-hand sides one per
    attempted step plus two for the start, few rejections, as scipy's tests bound ``nfev``."""
    tols = np.array(sorted(mode_runs))
    steps = np.array([mode_runs[t][1] for t in tols])
    slope = np.polyfit(np.log(tols), np.log(steps), 1)[0]
    assert -0.55 < slope < -0.45, steps
    assert np.all(steps <= 3.0 * tols ** -0.5), steps  # measured 1.02 .. 1.14 tol^(-1/2)
    for tol in tols:
        _, n, nfev, rejected = mode_runs[tol]
        assert nfev == n + rejected + 2 and rejected <= max(10, 0.05 * n), mode_runs[tol]


@pytest.fixture(scope="module")
def string_runs():
    """``(model, reference, {tol: result})``: GA at rtol = tol, atol = tol * amplitude
    [m], and DOP853 at rtol 1e-12 as the converged reference."""
    model = sdsm.build(moving_string(4, end_time=END, output_step=0.01))
    settings = model.meta.solver
    amp = MOVING["amp"]
    reference = sdsm.run(model, settings.model_copy(update=dict(
        method="DOP853", rtol=1e-12, atol=1e-14 * amp)))
    runs = {tol: sdsm.run(model, settings.model_copy(update=dict(
        method="GA", rtol=tol, atol=tol * amp))) for tol in TOLERANCES}
    return model, reference, runs


def _weighted_error(result, reference):
    """The largest weighted RMS error over the output times, in units of the tolerance
    (scale ``atol + rtol |z_ref|``, as scipy's error norm)."""
    s = result.stats
    w = (result.z - reference.z) / (s["atol"] + s["rtol"] * np.abs(reference.z))
    return float(np.sqrt(np.mean(w * w, axis=1)).max())


def test_error_is_within_a_few_tolerances_and_scales_with_it(string_runs):
    """Measured 2.4 .. 3.1 tolerances over four decades (rho_inf 0.9): the error of the run is
    proportional to the tolerance, at most 10 tolerances and not wastefully below it."""
    _, reference, runs = string_runs
    errors = np.array([_weighted_error(runs[tol], reference) for tol in TOLERANCES])
    assert np.all(errors <= 10.0), errors
    assert np.all(errors >= 0.3), errors
    assert errors.max() / errors.min() < 3.0, errors
    zdot = np.array([np.abs(runs[t].zdot - reference.zdot).max() for t in TOLERANCES])
    slope = np.polyfit(np.log(TOLERANCES), np.log(zdot), 1)[0]
    assert 0.8 < slope < 1.2, zdot  # velocities follow the displacements' error


def test_steps_grow_as_the_inverse_square_root_of_the_tolerance(string_runs):
    """Second order with the error per unit step: steps ~ tol^(-1/2) (measured slope -0.50),
    at most 12 tol^(-1/2) steps here (measured 9.2 .. 9.3), and one matrix evaluation and
    one LU solve per attempted step (rejections included) plus two evaluations per segment
    for the start (the acceleration and the probe of the first step); at most 10 % of the
    attempts rejected (measured 0 .. 4 %)."""
    _, _, runs = string_runs
    steps = np.array([runs[t].stats["steps"] for t in TOLERANCES])
    slope = np.polyfit(np.log(TOLERANCES), np.log(steps), 1)[0]
    assert -0.6 < slope < -0.4, steps
    assert np.all(steps <= 12.0 * np.array(TOLERANCES) ** -0.5), steps
    for tol in TOLERANCES:
        s = runs[tol].stats
        assert s["nlu"] <= 1.1 * s["steps"] and s["nfev"] == s["nlu"] + 2 * s["segments"], s


TRAVEL = TRAVEL_ROPE.format(
    solver="solver: {end_time: 1.0, output_step: 0.02, method: GA, rtol: 1.0e-4, atol: 1.0e-6}")


@pytest.fixture(scope="module")
def travel():
    model = sdsm.build(sdsm.case_from_text(TRAVEL))
    return model, sdsm.run(model)


def test_travel_with_law_breakpoints_against_dop853(travel):
    """A jerk-limited travel (breakpoints where the jerk jumps: each starts a new segment) and
    a top sway: within 10 tolerances of DOP853 at rtol 1e-12 in the weighted norm."""
    model, result = travel
    assert result.stats["segments"] == len(model.meta.breakpoints) + 1 > 2
    reference = sdsm.run(model, model.meta.solver.model_copy(update=dict(
        method="DOP853", rtol=1e-12, atol=1e-15)))
    assert _weighted_error(result, reference) <= 10.0


def test_stopped_run_resumes_exactly(travel, tmp_path):
    """The checkpoint holds ``(z, z', a)``, the segment and the next step: the resumed run
    repeats the uninterrupted one bit for bit, also through the checkpoint file."""
    from sdsm.output import checkpoint

    model, reference = travel
    calls = [0]

    def ask():  # asked before every step: stop after 60 % of them
        calls[0] += 1
        return calls[0] > 0.6 * reference.stats["steps"]

    with pytest.raises(Interrupted) as info:
        sdsm.run(model, stop=ask)
    ckpt = info.value.checkpoint
    assert ckpt.method == "GA" and ckpt.state.shape == (3 * model.n,) and ckpt.step > 0
    assert ckpt.segment >= 1  # past the first breakpoint (0.2 s)
    doc = sdsm.case_from_text(TRAVEL)
    loaded = checkpoint.load(checkpoint.save(ckpt, tmp_path / "run.h5.ckpt", doc), doc)
    resumed = sdsm.run(model, resume_from=loaded)
    np.testing.assert_array_equal(resumed.z, reference.z)
    np.testing.assert_array_equal(resumed.zdot, reference.zdot)
    assert resumed.stats["steps"] == reference.stats["steps"]


def test_simulation_steps_with_ga_agree_with_run(travel):
    """``sdsm.Simulation`` with GA, zero inputs, steps of the output step: the same run to the
    tolerance (each step restarts the integrator, as for the scipy methods)."""
    model, result = travel
    sim = sdsm.Simulation(model)
    sim.run(lambda s: {}, 0.02, until=0.6)
    k = int(np.searchsorted(result.time, 0.6 - 1e-9))
    got = sim.result()
    assert got.time[-1] == pytest.approx(0.6)
    scale = 1e-6 + 1e-4 * np.abs(result.z[k])
    assert np.sqrt(np.mean(((got.z[-1] - result.z[k]) / scale) ** 2)) < 10.0


def test_doctests():
    import doctest

    from sdsm.solve import adaptive_alpha

    result = doctest.testmod(adaptive_alpha)
    assert result.attempted >= 2 and result.failed == 0
