"""Modes of moving media with their transport terms (``transport='full'``, the default) against
the exact axially moving string, and the frozen-transport option (the configuration held still).

The belt: a string of fixed length l between two fixed ends, tension P, density rho
(c = sqrt(P/rho)), material moving through it at a constant speed v. Its free vibration
``w = phi(x) e^{i omega t}`` solves ``rho (w_tt + 2 v w_xt + v^2 w_xx) + d (w_t + v w_x) = P w_xx``
(d the distributed damping on the material velocity); with ``phi = e^{i s x}`` the two roots
``s1, s2`` of ``(P - rho v^2) s^2 - 2 rho v omega s - (rho omega^2 + kappa) = 0``,
``kappa = -d^2 / (4 rho)`` after the damping is taken out as ``e^{-d t / (2 rho)}``, and
``phi(l) = 0`` asks ``(s1 - s2) l = 2 n pi``:

    lambda_n = -d / (2 rho) + i omega_n,
    rho P omega_n^2 = (n pi / l)^2 (P - rho v^2)^2 - d^2 (P - rho v^2) / (4 rho),
    phi_n(x) = e^{i omega_n v x / (c^2 - v^2)} sin(n pi x / l),

so undamped ``omega_n = n pi c (1 - v^2/c^2) / l``.
"""
from __future__ import annotations

import json

import h5py
import numpy as np
import pytest
import scipy.linalg
from typer.testing import CliRunner

import sdsm
from sdsm.basis.sine import SineBasis
from sdsm.case import case_from_text
from sdsm.cli.app import app
from sdsm.errors import InputError
from sdsm.solve.modal import frequency_map

L, RHO, P = 10.0, 2.0, 2.0e4
C = (P / RHO) ** 0.5
RATIOS = (0.0, 0.3, 0.5, 0.7, 0.9)
TRIALS = 64  # the first 4 frequencies to <= 4e-10 at v/c = 0.9 (test_convergence_with_trials)
BELT = """
name: belt
laws:
  belt: {{type: linear, speed: {speed}}}
components:
  - {{id: s, type: string, length: {length}, material_speed: {{terms: [{{law: belt}}]}}, linear_density: {rho}, damping: {damping}, tension: {{type: constant, value: {tension}}}, trials: {trials}}}
interfaces:
  - {{type: fixed, point: s.start}}
  - {{type: fixed, point: s.end}}
solver: {{end_time: 1.0, output_step: 0.1}}
modes: {{count: 4}}
"""


def belt_text(ratio: float, trials: int = TRIALS, damping: float = 0.0) -> str:
    return BELT.format(speed=ratio * C, length=L, rho=RHO, damping=damping, tension=P,
                       trials=trials)


def belt(ratio: float, trials: int = TRIALS, damping: float = 0.0):
    return sdsm.build(case_from_text(belt_text(ratio, trials, damping)))


def exact_omega(ratio: float, damping: float = 0.0, count: int = 4) -> np.ndarray:
    k = np.pi * np.arange(1, count + 1) / L
    t = P * (1.0 - ratio**2)
    return np.sqrt((k**2 * t**2 - damping**2 * t / (4.0 * RHO)) / (RHO * P))


def frequency_error(ratio: float, trials: int = TRIALS) -> np.ndarray:
    return np.abs(sdsm.modes(belt(ratio, trials), count=4).omega / exact_omega(ratio) - 1.0)


@pytest.mark.parametrize("ratio", RATIOS)
def test_moving_string_frequencies_are_exact(ratio):
    """The first 4 frequencies to 1e-8 relative at 64 trials; the conservative gyroscopic
    system has purely imaginary eigenvalues (damping ratio exactly 0)."""
    modes = sdsm.modes(belt(ratio), count=4)
    assert modes.transport == "full"
    assert np.abs(modes.omega / exact_omega(ratio) - 1.0).max() < 1e-8
    np.testing.assert_array_equal(modes.damping_ratio, 0.0)
    assert np.abs(modes.omega / (np.pi * C * np.arange(1, 5) / L) - (1.0 - ratio**2)).max() < 1e-8


def test_convergence_with_trials():
    """At v/c = 0.9 (the slowest) the largest error of the first 4 frequencies falls at least
    64-fold per doubling of the trials (measured 920, 170, 140: about trials^-7) and is below
    1e-9 at 64 trials (measured 3.7e-10; 2.8e-9 at 48)."""
    errors = [frequency_error(0.9, n).max() for n in (8, 16, 32, 64)]
    assert all(b < a / 64.0 for a, b in zip(errors, errors[1:])), errors
    assert errors[-1] < 1e-9, errors


@pytest.mark.parametrize("ratio", (0.0, 0.5, 0.9))
@pytest.mark.parametrize("damping", (5.0, 50.0))
def test_damped_moving_string_is_exact(ratio, damping):
    """With distributed damping ``G`` has a symmetric part and the companion form (QZ) solves
    it: the damped frequencies to 1e-8, ``Re lambda = -d / (2 rho)`` to 1e-8 and the damping
    ratio ``-Re lambda / |lambda|`` (up to 0.98 at d = 50, v/c = 0.9)."""
    modes = sdsm.modes(belt(ratio, damping=damping), count=4)
    omega = exact_omega(ratio, damping)
    assert np.abs(modes.omega / omega - 1.0).max() < 1e-8
    decay = damping / (2.0 * RHO)
    np.testing.assert_allclose(modes.eigenvalues.real, -decay, rtol=1e-8)
    np.testing.assert_allclose(modes.damping_ratio, decay / np.hypot(decay, omega), rtol=1e-8)


def test_overdamped_modes_come_first_with_zero_frequency():
    """d = 200 N s/m^2 at v = 0 overdamps the first mode only (d > 2 rho c pi / l = 125.7):
    ``lambda = -d/(2 rho) +- sqrt(d^2/(4 rho^2) - (pi c / l)^2)``, two real modes with
    ``omega = 0`` and damping ratio 1, ordered by ``|lambda|``, then the damped second mode."""
    modes = sdsm.modes(belt(0.0, damping=200.0), count=3)
    a, w1 = 200.0 / (2.0 * RHO), np.pi * C / L
    root = np.sqrt(a**2 - w1**2)
    np.testing.assert_allclose(modes.eigenvalues[:2], [-a + root, -a - root], rtol=1e-10)
    np.testing.assert_array_equal(modes.omega[:2], 0.0)
    np.testing.assert_allclose(modes.damping_ratio[:2], 1.0, rtol=1e-12)
    second = np.sqrt((2.0 * np.pi * C / L) ** 2 - a**2)
    assert modes.omega[2] == pytest.approx(second, rel=1e-10)


@pytest.mark.parametrize("speed", (2.0, -2.0))
def test_length_rate_damps_a_lengthening_string_and_drives_a_shortening_one(speed):
    """A string between fixed ends whose length changes at ``dl/dt`` with the material (far end
    attached): ``beta = (dl/dt / l) (1 - xi)`` makes the symmetric part of ``G`` exactly
    ``(dl/dt / l) M`` (``int (1 - xi) (N_i N_k)' = int N_i N_k`` for zero end values), so
    ``Re lambda = -(dl/dt) / (2 l)`` up to the coupling through the skew part: to 1e-3
    (measured 1.3e-4). Lengthening the damping ratio is positive, shortening negative."""
    doc = case_from_text(f"""
name: hoist
laws:
  travel: {{type: linear, speed: {speed}}}
components:
  - {{id: s, type: string, length: {{offset: {L}, terms: [{{law: travel}}]}}, linear_density: {RHO}, tension: {{type: constant, value: {P}}}, trials: 16}}
interfaces:
  - {{type: fixed, point: s.start}}
  - {{type: fixed, point: s.end}}
solver: {{end_time: 1.0, output_step: 0.1}}
""")
    modes = sdsm.modes(sdsm.build(doc), count=4)
    np.testing.assert_allclose(modes.eigenvalues.real, -speed / (2.0 * L), rtol=1e-3)
    assert np.all(np.sign(modes.damping_ratio) == np.sign(speed))


@pytest.mark.parametrize("ratio", (0.5, 0.9))
def test_moving_string_shapes_are_travelling_waves(ratio):
    """The displacement part of the eigenvector is the exact complex shape
    ``e^{i omega v x / (c^2 - v^2)} sin(n pi x / l)`` up to a complex factor: to 1e-5 of its
    largest value at 64 trials (measured <= 3.6e-6), the error falling at least 8-fold from 32
    trials (measured 15)."""
    xi = np.linspace(0.0, 1.0, 101)
    v = ratio * C

    def shape_errors(trials):
        modes = sdsm.modes(belt(ratio, trials), count=4)
        assert np.iscomplexobj(modes.shapes)
        w = SineBasis(trials).evaluate(xi) @ modes.shapes.T
        out = []
        for k in range(4):
            exact = np.exp(1j * modes.omega[k] * v * xi * L / (C**2 - v**2)) \
                * np.sin((k + 1) * np.pi * xi)
            scale = np.vdot(exact, w[:, k]) / np.vdot(exact, exact)
            out.append(np.abs(w[:, k] - scale * exact).max() / np.abs(w[:, k]).max())
        return np.array(out)

    coarse, fine = shape_errors(32), shape_errors(TRIALS)
    assert fine.max() < 1e-5, fine
    assert np.all(fine < coarse / 8.0), (coarse, fine)


def test_shapes_are_mass_normalised_with_their_largest_coordinate_real():
    model = belt(0.5)
    modes = sdsm.modes(model, count=4)
    M = model.matrices(0.0)[0]
    z = modes.shapes[:, model.reduction.T.any(axis=1)]  # the coordinates z (ends fixed)
    np.testing.assert_allclose(np.einsum("ki,ij,kj->k", z.conj(), M, z).real, 1.0, rtol=1e-12)
    top = z[np.arange(4), np.argmax(np.abs(z), axis=1)]
    np.testing.assert_allclose(top.imag, 0.0, atol=1e-12 * np.abs(top).max())
    assert np.all(top.real > 0.0)


@pytest.mark.parametrize("ratio", RATIOS)
def test_frozen_transport_gives_the_stationary_frequencies(ratio):
    """``transport='frozen'``: the old modal analysis, the eigh of the frozen ``K, M`` (to the
    last bit), hence ``n pi c / l`` at every speed (to 1e-12): at v/c = 0.5 it is 1/0.75 - 1 =
    33 % above the full (exact) frequency."""
    model = belt(ratio)
    frozen = sdsm.modes(model, count=4, transport="frozen")
    assert frozen.transport == "frozen" and not np.iscomplexobj(frozen.shapes)
    M, _, K, _ = model.matrices(0.0, frozen=True)
    w2, phi = scipy.linalg.eigh(0.5 * (K + K.T), 0.5 * (M + M.T))
    np.testing.assert_array_equal(frozen.omega, np.sqrt(w2[:4]))
    np.testing.assert_array_equal(frozen.shapes, (model.reduction.T @ phi[:, :4]).T)
    np.testing.assert_allclose(frozen.omega, np.pi * C * np.arange(1, 5) / L, rtol=1e-12)
    full = sdsm.modes(model, count=4)
    np.testing.assert_allclose(frozen.omega / full.omega, 1.0 / (1.0 - ratio**2), rtol=1e-8)


def test_full_and_frozen_agree_at_rest_without_damping():
    """No transport and no damping (v = 0): the full form meets ``G = 0`` and solves the same
    eigh (frequencies equal to the last bit; the shapes real and the same to 1e-14, the
    rounding of their normalisation, but for the sign: the full ones have their largest
    coordinate positive, the frozen ones are eigh's as before)."""
    model = belt(0.0)
    full, frozen = sdsm.modes(model), sdsm.modes(model, transport="frozen")
    np.testing.assert_array_equal(full.omega, frozen.omega)
    assert not np.iscomplexobj(full.shapes)
    sign = np.sign(frozen.shapes[np.arange(4), np.argmax(np.abs(frozen.shapes), axis=1)])
    np.testing.assert_allclose(full.shapes, sign[:, None] * frozen.shapes, rtol=0, atol=1e-14)


def test_frequency_map_takes_the_transport():
    model = belt(0.5)
    times = [0.0, 0.5, 1.0]  # a constant speed: the same at every time
    full, frozen = (frequency_map(model, times, 4, t) for t in ("full", "frozen"))
    np.testing.assert_allclose(full, np.tile(exact_omega(0.5), (3, 1)), rtol=1e-8)
    np.testing.assert_allclose(frozen, np.tile(np.pi * C * np.arange(1, 5) / L, (3, 1)),
                               rtol=1e-12)


def test_bad_transport_in_the_api():
    with pytest.raises(InputError) as info:
        sdsm.modes(belt(0.5, trials=4), transport="quick")
    assert str(info.value) == "transport 'quick': expected one of full, frozen"


# --------------------------------------------------------------------------- command line
runner = CliRunner()


def write_belt(tmp_path, ratio=0.5, damping=0.0):
    path = tmp_path / "belt.yaml"
    path.write_text(belt_text(ratio, damping=damping))
    return str(path)


def test_cli_transport_json(tmp_path):
    case = write_belt(tmp_path)
    data = {}
    for transport in ("full", "frozen"):
        res = runner.invoke(app, ["modes", case, "--json", "--transport", transport])
        assert res.exit_code == 0, res.output
        data[transport] = json.loads(res.stdout)
        assert data[transport]["transport"] == transport
    np.testing.assert_allclose(data["full"]["omega_rad_s"], exact_omega(0.5), rtol=1e-8)
    np.testing.assert_allclose(data["frozen"]["omega_rad_s"], np.pi * C * np.arange(1, 5) / L,
                               rtol=1e-12)
    assert data["full"]["damping_ratio"] == [0.0] * 4
    res = runner.invoke(app, ["modes", case, "--json"])  # the default is full
    assert json.loads(res.stdout)["omega_rad_s"] == data["full"]["omega_rad_s"]


def test_cli_table_and_file_of_damped_belt(tmp_path):
    case = write_belt(tmp_path, damping=50.0)
    out = tmp_path / "m.h5"
    res = runner.invoke(app, ["modes", case, "-o", str(out)])
    assert res.exit_code == 0, res.output
    lines = res.stdout.splitlines()
    assert lines[0] == ("belt: 4 modes of the system at t = 0 s (transport full: with the "
                        "transport terms and damping)")
    expected = sdsm.modes(belt(0.5, damping=50.0))
    assert float(lines[2].split()[3]) == pytest.approx(expected.damping_ratio[0], rel=1e-5)
    with h5py.File(out, "r") as f:
        g = f["modes"]
        assert g.attrs["transport"] == "full"
        np.testing.assert_allclose(g["omega"][:], exact_omega(0.5, 50.0), rtol=1e-8)
        np.testing.assert_array_equal(g["damping_ratio"][:], expected.damping_ratio)
        np.testing.assert_array_equal(g["shapes"][:] + 1j * g["shapes_imaginary"][:],
                                      expected.shapes)
        assert np.abs(g["shapes_imaginary"][:]).max() > 0.1 * np.abs(g["shapes"][:]).max()
    res = runner.invoke(app, ["modes", case, "--transport", "frozen", "--along", "0:1:3"])
    assert res.exit_code == 0, res.output
    assert res.stdout.splitlines()[0] == ("belt: natural frequencies [Hz] along the run "
                                          "(transport frozen: held still, undamped)")


def test_cli_bad_transport(tmp_path):
    res = runner.invoke(app, ["modes", write_belt(tmp_path), "--transport", "gyro"])
    assert res.exit_code == 2
    assert res.stderr.strip() == "error: --transport gyro: expected full or frozen"
