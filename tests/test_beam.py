"""The tensioned Euler-Bernoulli beam: exact frequencies, the string limit, the static clamped
beam's end moment and shear force, and their convergence (GitHub issue 3, item 1)."""
import numpy as np
import pytest

import sdsm
from sdsm.basis.hermite import BeamBasis
from sdsm.case import case_from_text
from sdsm.errors import BuildError
from sdsm.reference import hanging_rope_frequencies
from sdsm.reference.exact import (
    clamped_clamped_beam_frequencies, tensioned_clamped_beam_static,
    tensioned_pinned_beam_frequencies,
)
from sdsm.solve.integrate import initial_state
from sdsm.solve.result import Result

from helpers import EI, L, P, Q, RHO, beam

def static_fields(doc, xi):
    model = sdsm.build(doc)
    z0, zd0 = initial_state(model)
    return Result(model, np.array([0.0]), z0[None], zd0[None]).fields(np.asarray(xi))["b"]


# --------------------------------------------------------------------------- basis
@pytest.mark.parametrize("even", [0, 1, 2])
def test_boundary_coordinates_are_the_end_quantities(even):
    """Each boundary function carries exactly its own end quantity (w, dw/dxi, and scaled
    d2w/dxi2, d4w/dxi4) and the internal functions none; the mass matrix is positive definite
    and block diagonal between boundary and internal terms."""
    b = BeamBasis(12, even)
    ends = np.array([0.0, 1.0])
    rows = [b.evaluate(ends, 0), b.evaluate(ends, 1)] + [b.evaluate(ends, 2 * k) for k in
                                                          range(1, even + 1)]
    C = np.concatenate(rows) * b.coordinate_scale
    assert np.abs(C - np.eye(b.n_boundary, b.size)).max() < 1e-12
    M = b.integral(0, 0, 0)
    nb = b.n_boundary
    d = 1.0 / np.sqrt(np.diag(M))
    scaled = M * np.outer(d, d)
    assert np.abs(scaled[:nb, nb:]).max() < 1e-8
    assert np.linalg.cond(scaled) < 1e4
    assert b.labels[:4] == ("start", "end", "start_slope", "end_slope")


def test_basis_spans_polynomials_and_sines():
    """The span holds the quintic E_2 polynomials and n + 2 sines (least-squares residual at
    round-off)."""
    b = BeamBasis(6, 2)
    xi = np.linspace(0, 1, 101)
    N = b.evaluate(xi)
    for f in (np.sin(8 * np.pi * xi), xi**5 - xi**3, 1.0 - xi):
        c = np.linalg.lstsq(N, f, rcond=None)[0]
        assert np.abs(N @ c - f).max() < 1e-10


# --------------------------------------------------------------------------- frequencies
def test_tensioned_pinned_beam_frequencies_to_1e6():
    """First 6 frequencies of the pinned tensioned beam (README, The method §7.3): the sine modes lie
    in the span, so they agree to round-off."""
    exact = tensioned_pinned_beam_frequencies(L, RHO, EI, P, 6)
    got = sdsm.modes(sdsm.build(beam(10, ends="pinned"))).omega
    assert np.abs(got / exact - 1.0).max() < 1e-6


def test_clamped_clamped_beam_frequencies_to_1e6():
    """Untensioned clamped-clamped beam (cos(bl) cosh(bl) = 1): at the default 10 trials the
    first 4 within 1e-7 (measured 6e-8) and all 6 within 1e-6 at 12 trials (measured 3.7e-7;
    the sixth is 1.4e-6 at 10); the error falls with the trial count. Without the end-curvature
    terms (every shape function has zero end curvature, which a clamped mode has not) the
    first frequency is still 7.7% off at 10 trials."""
    exact = clamped_clamped_beam_frequencies(L, RHO, EI, 6)
    errors = []
    for n in (4, 6, 10, 12):
        got = sdsm.modes(sdsm.build(beam(n, tension=0.0))).omega
        errors.append(np.abs(got / exact - 1.0))
    assert errors[2][:4].max() < 1e-7
    assert errors[3].max() < 1e-6
    assert np.all(np.diff([e.max() for e in errors]) < 0)
    plain = sdsm.modes(sdsm.build(beam(10, tension=0.0, curvature=False))).omega
    assert plain[0] / exact[0] - 1.0 > 0.05


def test_cantilever_frequencies_to_1e6():
    """Clamped-free (free end: no interface; the free-end conditions w'' = w''' = 0 are
    natural): cos(bl) cosh(bl) = -1, first 6 within 1e-6 at 10 trials (measured 3.2e-7)."""
    from scipy.optimize import brentq

    y = np.array([brentq(lambda y: np.cos(y) + 1.0 / np.cosh(y), (j - 1) * np.pi, j * np.pi,
                         xtol=1e-15) for j in range(1, 7)])
    assert y[0] == pytest.approx(1.875104068711961, rel=1e-12)
    exact = (y / L) ** 2 * np.sqrt(EI / RHO)
    doc = case_from_text(f"""
name: cantilever
components:
  - {{id: b, type: beam, length: {L}, linear_density: {RHO}, bending_stiffness: {EI}, trials: 10}}
interfaces:
  - {{type: fixed, point: b.start}}
  - {{type: fixed_slope, point: b.start}}
solver: {{end_time: 1.0, output_step: 0.1}}
modes: {{count: 6}}
""")
    got = sdsm.modes(sdsm.build(doc)).omega
    assert np.abs(got / exact - 1.0).max() < 1e-6


def test_vanishing_bending_stiffness_approaches_the_hanging_string():
    """A hanging rope with car and guide spring modelled as a pinned beam (slope free at both
    ends): as EI -> 0 the frequencies tend to the string's exact ones (README, The method §7.2); the
    difference falls in proportion to EI."""
    exact = hanging_rope_frequencies(120.0, 1.2, 1500.0, 2.0e4, 9.81, 6)
    errors = []
    for ei in (1.0e3, 1.0e1, 1.0e-1):
        doc = case_from_text(f"""
name: hanging_beam
components:
  - {{id: rope, type: beam, length: 120.0, linear_density: 1.2, bending_stiffness: {ei}, tension: {{type: gravity, end_mass: car}}, trials: 10}}
  - {{id: car, type: point_mass, mass: 1500.0}}
  - {{id: shoe, type: spring, stiffness: 2.0e4, direction: lateral, ends: [car, ground]}}
interfaces:
  - {{type: fixed, point: rope.start}}
  - {{type: join, points: [rope.end, car]}}
solver: {{end_time: 1.0, output_step: 0.01}}
modes: {{count: 6}}
""")
        got = sdsm.modes(sdsm.build(doc)).omega
        assert np.all(got > exact * (1 - 1e-9))  # bending only stiffens
        errors.append(np.abs(got / exact - 1.0).max())
    errors = np.array(errors)
    assert errors[-1] < 1e-6
    assert np.all(errors[1:] / errors[:-1] < 0.02)


def test_constant_tension_string_limit():
    """Pinned beam with EI -> 0 against the taut string n pi / l sqrt(P / rho)."""
    string = np.arange(1, 7) * np.pi / L * np.sqrt(P / RHO)
    got = sdsm.modes(sdsm.build(beam(10, ends="pinned", ei=1e-3))).omega
    assert np.abs(got / string - 1.0).max() < 1e-6


# --------------------------------------------------------------------------- static
def _end_errors(trials, curvature=True):
    xi = np.array([0.0, 0.25, 0.5, 1.0])
    f = static_fields(beam(trials, load=Q, curvature=curvature), xi)
    ex = tensioned_clamped_beam_static(xi * L, length=L, bending_stiffness=EI, tension=P, load=Q)
    m, v = f["bending_moment"][0], f["shear_force"][0]
    return (np.abs(m[[0, -1]] / ex["bending_moment"][[0, -1]] - 1.0).max(),
            np.abs(v[[0, -1]] / ex["shear_force"][[0, -1]] - 1.0).max(),
            np.abs(f["displacement"][0] - ex["displacement"]).max() / ex["displacement"][2])


def test_static_clamped_tensioned_beam_end_moment_and_shear():
    """Uniform load on a clamped tensioned beam: end bending moment and shear force against
    the hyperbolic closed form, below 1e-3 relative at the default 10 trials (measured
    9e-6 and 2.4e-4), and the deflection to 1e-6 of the midspan value."""
    moment, shear, disp = _end_errors(10)
    assert moment < 1e-4
    assert shear < 1e-3
    assert disp < 1e-6


def test_end_moment_and_shear_converge_with_trials():
    """End moment and shear force errors fall with the trial count (measured: moment 1.2e-4,
    4.3e-5, 9.4e-6, 1.9e-6, 4.5e-7 and shear 1.6e-3, 7.4e-4, 2.4e-4, 7.2e-5, 2.4e-5 at 4, 6,
    10, 16, 24 trials; log-log slopes -3.1 and -2.4, asymptotically about -3.7 and -2.8).
    Without the end-derivative terms every shape function has zero end curvature, so the end
    moment stays wrong (error 1) and the end shear force error grows with the trial count."""
    trials = np.array([4, 6, 10, 16, 24])
    errors = np.array([_end_errors(int(n))[:2] for n in trials])
    assert np.all(np.diff(errors, axis=0) < 0)
    slopes = np.polyfit(np.log(trials), np.log(errors), 1)[0]
    assert slopes[0] < -3.0 and slopes[1] < -2.2
    plain = np.array([_end_errors(int(n), curvature=False)[:2] for n in (10, 24)])
    assert np.allclose(plain[:, 0], 1.0, atol=1e-9)
    assert plain[1, 1] > plain[0, 1] > 1.0


def test_static_untensioned_clamped_beam_is_exact():
    """Without tension the deflection is the quartic q x^2 (l - x)^2 / (24 EI), which the
    basis holds exactly (quintic end terms): moments and shear to round-off at 2 trials."""
    xi = np.linspace(0, 1, 11)
    f = static_fields(beam(2, tension=0.0, load=Q), xi)
    ex = tensioned_clamped_beam_static(xi * L, length=L, bending_stiffness=EI, tension=0.0, load=Q)
    scale = Q * L**2 / 12.0
    assert np.abs(f["bending_moment"][0] - ex["bending_moment"]).max() < 1e-9 * scale
    assert np.abs(f["shear_force"][0] - ex["shear_force"]).max() < 1e-9 * Q * L
    assert np.abs(f["slope"][0] - ex["slope"]).max() < 1e-9 * np.abs(ex["slope"]).max()


# --------------------------------------------------------------------------- interfaces
def test_fixed_slope_needs_a_beam_end():
    with pytest.raises(Exception, match="not a beam end"):
        case_from_text("""
name: bad
components:
  - {id: s, type: string, length: 10, linear_density: 1, tension: {type: constant, value: 1}}
interfaces:
  - {type: fixed, point: s.start}
  - {type: fixed_slope, point: s.start}
solver: {end_time: 1.0, output_step: 0.1}
""")


def test_free_free_beam_has_rigid_body_modes():
    """No interface at all: the two rigid-body motions make the modal analysis refuse."""
    doc = case_from_text(f"""
name: free
components:
  - {{id: b, type: beam, length: {L}, linear_density: {RHO}, bending_stiffness: {EI}}}
solver: {{end_time: 1.0, output_step: 0.1}}
""")
    with pytest.raises(BuildError, match="unrestrained"):
        sdsm.modes(sdsm.build(doc))
