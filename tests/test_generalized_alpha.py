"""The generalized-alpha structural integrator (Chung & Hulbert 1993): parameters, second-order
convergence (exact single-DOF, time-varying manufactured problem, the hanging rope and the
moving string against tight DOP853 runs), no dissipation at rho_inf = 1 and controllable
high-mode damping at rho_inf < 1 against the method's theoretical spectral radius."""
import math

import numpy as np
import pytest

import sdsm
from sdsm.errors import CaseError
from alpha_reference import integrate
from helpers import alpha
from sdsm.solve.generalized_alpha import parameters, spectral_radius

from helpers import hanging_rope, moving_string


def _slope(hs, errors):
    return np.polyfit(np.log(hs), np.log(errors), 1)[0]


def _sdof(omega, zeta=0.0):
    M, G, K = np.eye(1), 2.0 * zeta * omega * np.eye(1), omega**2 * np.eye(1)
    return lambda t: (M, G, K, np.zeros(1))


def test_parameters_of_the_limits():
    assert parameters(1.0) == pytest.approx((0.5, 0.5, 0.5, 0.25))
    assert parameters(0.0) == pytest.approx((-1.0, 0.0, 1.5, 1.0))
    am, af, gamma, beta = parameters(0.6)
    assert gamma == pytest.approx(0.5 - am + af) and beta == pytest.approx((1 - am + af)**2 / 4)
    with pytest.raises(ValueError):
        parameters(1.2)


@pytest.mark.parametrize("rho_inf", [0.0, 0.5, 1.0])
def test_second_order_on_exact_single_dof(rho_inf):
    """Damped free vibration against the closed form: slope ~2 on 4 step sizes."""
    omega, zeta = 2.0 * math.pi, 0.05
    wd = omega * math.sqrt(1 - zeta**2)
    times = np.linspace(0.0, 5.0, 51)   # every step size below divides the output step
    exact = np.exp(-zeta * omega * times) * (np.cos(wd * times)
                                             + zeta * omega / wd * np.sin(wd * times))
    hs = np.array([0.02, 0.01, 0.005, 0.0025])
    errors = [np.abs(integrate(_sdof(omega, zeta), times, np.ones(1), np.zeros(1), rho_inf, h)[0]
                     [:, 0] - exact).max() for h in hs]
    assert _slope(hs, errors) == pytest.approx(2.0, abs=0.15), errors
    assert errors[-1] < 1e-3


def _manufactured():
    """Time-varying 2-DOF M(t), G(t), K(t) with a given solution; f = M z'' + G z' + K z."""
    def z(t):
        return np.array([math.sin(1.3 * t) + 0.5 * math.cos(0.7 * t), math.cos(2.1 * t)])

    def zd(t):
        return np.array([1.3 * math.cos(1.3 * t) - 0.35 * math.sin(0.7 * t),
                         -2.1 * math.sin(2.1 * t)])

    def zdd(t):
        return np.array([-1.69 * math.sin(1.3 * t) - 0.245 * math.cos(0.7 * t),
                         -4.41 * math.cos(2.1 * t)])

    def matrices(t):
        M = np.array([[2.0 + 0.8 * math.sin(t), 0.3], [0.3, 1.0 + 0.5 * math.cos(2 * t)]])
        G = np.array([[0.2, 0.5 * math.cos(t)], [-0.5 * math.cos(t), 0.1]])
        K = np.array([[9.0 + 2.0 * math.sin(3 * t), -1.0], [-1.0, 5.0 + t]])
        return M, G, K, M @ zdd(t) + G @ zd(t) + K @ z(t)

    return matrices, z, zd


@pytest.mark.parametrize("rho_inf", [0.0, 0.8, 1.0])
def test_second_order_with_time_varying_matrices(rho_inf):
    """Matrices evaluated at t_{n+1-alpha_f}: still second order when M, G, K vary in time."""
    matrices, z, zd = _manufactured()
    times = np.linspace(0.0, 4.0, 9)
    exact = np.array([z(t) for t in times])
    hs = np.array([0.04, 0.02, 0.01, 0.005])
    errors = [np.abs(integrate(matrices, times, z(0.0), zd(0.0), rho_inf, h)[0] - exact).max()
              for h in hs]
    assert _slope(hs, errors) == pytest.approx(2.0, abs=0.15), errors


def _case(doc, *overrides):
    return sdsm.case_from_text(doc.text, overrides=list(overrides))


def test_hanging_rope_converges_to_dop853_at_second_order():
    """The hanging rope with car and guide spring (the model path, sdsm.run) against a tight
    DOP853 run; same output grid, same Result and statistics."""
    base = hanging_rope(6, extra="initial: {type: coordinates, internal: {rope: [0.05, 0.0, 0.01]}}")
    common = ["solver.end_time=2.0", "solver.output_step=0.1"]
    ref = sdsm.run(sdsm.build(_case(base, *common, "solver.rtol=1e-12", "solver.atol=1e-14")))
    hs = np.array([0.004, 0.002, 0.001, 0.0005])
    errors = []
    for h in hs:
        result = sdsm.run(sdsm.build(_case(base, *common, "solver.method=generalized_alpha",
                                           f"solver.max_step={h}",
                                           "solver.spectral_radius=0.8")))
        assert np.array_equal(result.time, ref.time)
        steps = int(round(2.0 / h))
        assert result.stats["steps"] == steps and result.stats["nfev"] == steps + 1
        assert result.stats["method"] == "generalized_alpha"
        errors.append(np.abs(result.z - ref.z).max() / np.abs(ref.z).max())
    assert _slope(hs, errors) == pytest.approx(2.0, abs=0.15), errors
    assert errors[-1] < 2e-3


def test_moving_string_time_varying_model_converges_to_dop853():
    """The moving string (l(t), v(t): every matrix varies in time) through sdsm.run."""
    base = moving_string(4)
    ref = sdsm.run(sdsm.build(base))
    hs = np.array([0.002, 0.001, 0.0005])
    errors = [np.abs(sdsm.run(sdsm.build(_case(base, "solver.method=generalized_alpha",
                                               f"solver.max_step={h}"))).z - ref.z).max()
              for h in hs]
    assert _slope(hs, errors) == pytest.approx(2.0, abs=0.2), errors


def test_default_step_is_the_output_step_and_schema_rejects_bad_radius():
    doc = _case(hanging_rope(4), "solver.method=generalized_alpha", "solver.end_time=0.5")
    result = sdsm.run(sdsm.build(doc))
    assert result.stats["steps"] == 50 and result.z.shape == (51, sdsm.build(doc).n)
    assert doc.case.solver.spectral_radius == 0.9
    with pytest.raises(CaseError):
        _case(hanging_rope(4), "solver.spectral_radius=1.5")


def test_no_numerical_dissipation_at_rho_one():
    """rho_inf = 1: the energy of the stationary hanging rope (12 trials) is conserved to 1e-6
    over 20 s (many periods of every mode), even with omega h > 1 for the highest modes."""
    doc = hanging_rope(12, extra="initial: {type: coordinates, internal: {rope: [0.05, 0.0, 0.01]}}")
    doc = _case(doc, "solver.end_time=20.0", "solver.output_step=0.5",
                "solver.method=generalized_alpha", "solver.spectral_radius=1.0",
                "solver.max_step=0.05")
    model = sdsm.build(doc)
    result = sdsm.run(model)
    energy = np.array([model.energy(t, z, zd) for t, z, zd in
                       zip(result.time, result.z, result.zdot)])
    assert np.abs(energy / energy[0] - 1.0).max() < 1e-6


def _amplitudes(omega, h, rho_inf, steps):
    """``sqrt(z^2 + (z'/omega)^2)`` of an undamped single DOF started at z = 1, every step."""
    times = h * np.arange(steps + 1)
    z, zd, _ = integrate(_sdof(omega), times, np.ones(1), np.zeros(1), rho_inf)
    return np.hypot(z[:, 0], zd[:, 0] / omega)


def _ratio(amp, k0, k1):
    """Measured per-step amplitude ratio between steps k0 and k1."""
    return (amp[k1] / amp[k0]) ** (1.0 / (k1 - k0))


def test_rho_zero_annihilates_the_highest_mode_and_keeps_the_lowest():
    """rho_inf = 0: a mode with omega h = 1000 is gone (below 1e-8 of its start) after 6
    steps and the measured per-step amplitude ratio is the theoretical spectral radius (0.01);
    a mode with omega h = 0.05 is barely damped (1 - rho ~ 3e-6 per step), at the rate the
    spectral radius predicts, measured over 160 periods."""
    amp = _amplitudes(1000.0, 1.0, 0.0, 60)
    assert amp[6] < 1e-8
    rho_high = spectral_radius(1000.0, 0.0)
    assert rho_high < 0.011
    assert _ratio(amp, 10, 60) == pytest.approx(rho_high, rel=0.02)
    amp = _amplitudes(1.0, 0.05, 0.0, 20000)
    rho_low = spectral_radius(0.05, 0.0)
    assert 1.0 - rho_low < 1e-5
    assert math.log(_ratio(amp, 0, 20000)) == pytest.approx(math.log(rho_low), rel=0.01)
    assert amp[-1] > 0.9


@pytest.mark.parametrize("rho_inf", [0.3, 0.6, 0.9])
def test_high_mode_damping_is_controlled_by_rho_inf(rho_inf):
    """The measured per-step amplitude ratio of a mode with omega h = 1000 is the theoretical
    spectral radius, close to rho_inf; with rho_inf = 1 the amplitude is kept."""
    rho = spectral_radius(1000.0, rho_inf)
    assert rho == pytest.approx(rho_inf, abs=0.01)
    assert _ratio(_amplitudes(1000.0, 1.0, rho_inf, 400), 50, 400) == pytest.approx(rho, rel=0.01)
    amp = _amplitudes(1000.0, 1.0, 1.0, 400)
    assert spectral_radius(1000.0, 1.0) == pytest.approx(1.0, abs=1e-12)
    assert np.abs(amp / amp[0] - 1.0).max() < 1e-6


@pytest.mark.parametrize("case, end, implementation", [
    ("travel_lateral", 8.0, "reference"), ("car_compensated_axial", 0.5, "reference"),
    ("mine_conveyance", 1.0, "reference"),
    # the variant where the registry's rule takes it (n <= 34: 15 and 18 coordinates)
    ("travel_lateral", 8.0, "variant"), ("car_compensated_axial", 0.5, "variant")])
def test_both_implementations_equal_the_textbook_scheme(case, end, implementation):
    """Both implementations of ``generalized_alpha`` (the step-by-step reference on the fused
    kernel with preassembled Newmark maps and dgesv, and the batched variant) take the steps of
    the textbook scheme on the model's matrices (tests/alpha_reference.py): the states agree to
    round-off relative to their size (one-factor and general mass paths, prescribed motion,
    moving lengths). Velocities carry the round-off of the stiff high modes amplified by
    cond(M) ~ 1e9 in both, hence their looser bound (an algorithmic slip gives O(1)
    differences)."""
    assert_model_path_equals_generic(case, end, implementation)


def assert_model_path_equals_generic(case: str, end: float, implementation=None) -> None:
    """``generalized_alpha`` on the shipped ``case`` (to ``end``) through the integrator
    contract against the textbook scheme on Model.matrices, three steps an output: the same
    steps, states to round-off (displacements 1e-9, velocities 1e-7 of their scale)."""
    from pathlib import Path

    from sdsm.solve.integrate import initial_state, output_times

    path = Path(__file__).resolve().parents[1] / "cases" / f"{case}.yaml"
    model = sdsm.build(sdsm.load_case(path, overrides=[f"solver.end_time={end}"]))
    step = model.meta.solver.output_step
    times = output_times(model.t_span[0], end, step)
    z0, zd0 = initial_state(model)
    ref = integrate(model.matrices, times, z0, zd0, 0.8, step / 3)
    got = alpha(model, times, 0.8, step / 3, implementation=implementation)
    assert got[2]["steps"] == ref[2]["steps"] == 3 * (times.size - 1)
    scale = np.abs(ref[0]).max()
    assert scale > 0
    assert np.abs(got[0] - ref[0]).max() <= 1e-9 * scale
    assert np.abs(got[1] - ref[1]).max() <= 1e-7 * max(np.abs(ref[1]).max(), scale / step)
