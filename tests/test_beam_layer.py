"""Boundary-layer terms on a tensioned beam (GitHub issue 13, item 5): the end bending moment
of the clamped tensioned beam, static (uniform load) and under harmonic end motion, against
the exact solutions at kappa l = l sqrt(P / EI) from 10 to 1e4, with at most 20 coordinates;
the quadrature of the layer integrals; a length that varies during the run; bad input."""
import numpy as np
import pytest

import sdsm
from sdsm.basis.boundary_layer import LayerBeamBasis, graded_quadrature, layer_rates
from sdsm.case import case_from_text
from sdsm.errors import CaseError
from sdsm.reference.exact import tensioned_clamped_beam_static
from sdsm.reference.layer import tensioned_clamped_beam_harmonic
from sdsm.solve.integrate import initial_state
from sdsm.solve.result import Result

L, EI, RHO, Q, AMP = 20.0, 1.0e3, 1.0, 1.0, 0.01
KAPPA_L = (10.0, 100.0, 1.0e3, 1.0e4)


def tension(kl: float) -> float:
    return EI * (kl / L) ** 2


def clamped(kl, trials, *, rates=1, load=Q, length=L, shake=None, laws=""):
    """The clamped tensioned beam as a user writes it; ``shake = (amplitude, Hz)`` moves the
    end x = l laterally by ``amplitude sin(2 pi f t)`` (its slope held zero)."""
    layer = f", boundary_layer: {{rates: {rates}}}" if rates else ""
    end, excitation = "{type: fixed, point: b.end}", ""
    if shake is not None:
        laws += f"\n  shake: {{type: harmonic, amplitude: {shake[0]}, frequency: {shake[1]}}}"
        end = "{type: join, points: [b.end, top]}"
        excitation = ("excitations:\n  - {type: motion, support: top, direction: lateral, "
                      "displacement: shake}")
    return case_from_text(f"""
name: layer
laws: {{{'' if laws else ''}}}
components:
  - {{id: b, type: beam, length: {length}, material_speed: zero, linear_density: {RHO}, bending_stiffness: {EI}, tension: {{type: constant, value: {tension(kl)}}}, lateral_load: {load}, trials: {trials}{layer}}}
  - {{id: top, type: support}}
interfaces:
  - {{type: fixed, point: b.start}}
  - {{type: fixed_slope, point: b.start}}
  - {end}
  - {{type: fixed_slope, point: b.end}}
{excitation}
solver: {{end_time: 2.0, output_step: 0.01}}
""".replace("laws: {}", "laws:" + laws if laws else "laws: {}"))


def end_fields(model, t, z):
    return Result(model, np.array([t]), z[None], 0.0 * z[None]).fields(np.array([0.0, 1.0]))["b"]


def static_moment_error(kl, trials, rates=1):
    model = sdsm.build(clamped(kl, trials, rates=rates))
    z0, _ = initial_state(model)
    got = end_fields(model, 0.0, z0)
    exact = tensioned_clamped_beam_static(np.array([0.0, L]), length=L, bending_stiffness=EI,
                                          tension=tension(kl), load=Q)
    return (np.abs(got["bending_moment"][0] / exact["bending_moment"] - 1.0).max(),
            np.abs(got["shear_force"][0] / exact["shear_force"] - 1.0).max(), model)


def harmonic_moment_error(kl, trials, ratio):
    """Steady state of the end motion at ``omega = ratio pi c / l`` (``c = sqrt(P / rho)``):
    ``(K - omega^2 M) z = f`` at the instant the motion is at its amplitude (then ``f`` is the
    amplitude of the load of the support motion: no damping, the rate term zero)."""
    omega = ratio * np.pi / L * np.sqrt(tension(kl) / RHO)
    hz = omega / (2.0 * np.pi)
    model = sdsm.build(clamped(kl, trials, load=0.0, shake=(AMP, hz)))
    t = 0.25 / hz
    M, _, K, f = model.matrices(t)
    got = end_fields(model, t, np.linalg.solve(K - omega**2 * M, f))
    exact = tensioned_clamped_beam_harmonic(
        np.array([0.0, L]), length=L, linear_density=RHO, bending_stiffness=EI,
        tension=tension(kl), omega=omega, amplitude=AMP)
    return np.abs(got["bending_moment"][0] / exact["bending_moment"] - 1.0).max(), model


# --------------------------------------------------------------------------- basis
@pytest.mark.parametrize("k", [1.0, 37.0, 1.0e3, 1.0e5])
def test_graded_quadrature_against_closed_forms(k):
    """The layer integrals by the graded composite Gauss rule against their closed forms (all
    written with decaying exponentials), relative 1e-12."""
    x, w = graded_quadrature(k, 14)
    e = np.exp(-k)
    pairs = [
        (np.exp(-2 * k * x), -np.expm1(-2 * k) / (2 * k)),
        (x**2 * np.exp(-2 * k * x),
         (1.0 - np.exp(-2 * k) * (1 + 2 * k + 2 * k * k)) / (4 * k**3)),
        (np.exp(-k * x) * np.exp(-k * (1 - x)), e),
    ]
    for j in (1, 7, 14):
        a = j * np.pi
        pairs.append((np.exp(-k * x) * np.sin(a * x), a * (1 - (-1) ** j * e) / (k * k + a * a)))
    for f, exact in pairs:
        assert abs(w @ f - exact) <= 1e-12 * abs(exact)


def test_layer_basis_coordinates_and_mass_blocks():
    """The first four coordinates are the end displacements and slopes (every other function
    has zero end value and slope), the mass matrix is block diagonal (4 | layer | internal)
    with an identity middle block, and its condition stays small at kappa l = 1e4."""
    b = LayerBeamBasis(6, (1.0e4,), (3.0e3,))
    ends = np.array([0.0, 1.0])
    values, slopes = b.evaluate(ends, 0), b.evaluate(ends, 1)
    assert np.abs(values - np.eye(2, b.size)).max() < 1e-12
    # a layer term's slope is a difference of terms of size K = 1e4: round-off 1e-13 K
    assert np.abs(slopes - np.eye(2, b.size, 2)).max() < 1e-13 * 1e4
    M = b.integral(0, 0, 0)
    mid = slice(4, b.n_boundary)
    assert np.abs(M[mid, mid] - np.eye(b.n_boundary - 4)).max() < 1e-10
    assert np.abs(M[:4, 4:]).max() < 1e-9 and np.abs(M[mid, b.n_boundary:]).max() < 1e-9
    d = 1.0 / np.sqrt(np.diag(M))
    assert np.linalg.cond(M * np.outer(d, d)) < 1e3
    assert b.size == 4 + 6 + 6 <= 20


def test_layer_rates():
    """One rate for a constant kappa l (the value itself), Chebyshev points in log K over a
    range, nothing below MIN_RATE."""
    assert layer_rates(500.0, 500.0, 3) == pytest.approx((500.0,))
    r = layer_rates(100.0, 400.0, 2)
    assert r == pytest.approx((100 * 4 ** (0.5 - 0.5 ** 1.5), 100 * 4 ** (0.5 + 0.5 ** 1.5)))
    assert layer_rates(0.5, 1.0, 2) == ()


# --------------------------------------------------------------------------- static
@pytest.mark.parametrize("kl", KAPPA_L)
def test_static_end_moment_within_1e3(kl):
    """Uniform load, both ends clamped: end bending moment and shear force against the exact
    hyperbolic solution with 6 internal terms (16 functions, 12 free coordinates), below 1e-8
    (measured 2e-10 at kappa l = 10, 2e-11 at 100 to 1e4: the layer is in the span, so only
    round-off is left), where the plain basis with 10 trials is 4.7e-4, 0.33, 0.92, 0.99 off."""
    moment, shear, model = static_moment_error(kl, 6)
    assert model.components[0][0].basis.size <= 20
    assert moment < 1e-8 and shear < 1e-7


def test_plain_basis_misses_the_layer():
    """Without the layer terms the end moment at kappa l = 100 is 33 % off at 10 trials (the
    issue's figure): the layer test above is not passed by the plain basis."""
    assert static_moment_error(100.0, 10, rates=0)[0] > 0.3


# --------------------------------------------------------------------------- harmonic
@pytest.mark.parametrize("kl", KAPPA_L)
def test_harmonic_end_motion_end_moment_within_1e3(kl):
    """End x = l moved harmonically below the first frequency (omega = 0.5 pi c / l) and above
    it (1.5 pi c / l), 10 internal terms (20 functions): end moments against the exact steady
    state below 1e-4 and 1.1e-3 (measured 1e-7, 3.4e-5, 3.0e-6, 1.3e-5 and 1.1e-6, 2.0e-4,
    8.8e-5, 1.03e-3 at kappa l = 10, 100, 1e3, 1e4)."""
    below, model = harmonic_moment_error(kl, 10, 0.5)
    assert model.components[0][0].basis.size <= 20
    assert below < 1e-4
    assert harmonic_moment_error(kl, 10, 1.5)[0] < 1.1e-3


def test_harmonic_end_moment_converges_with_trials():
    """At kappa l = 1e3 and omega = 1.5 pi c / l the end-moment error falls with the trial
    count (measured 1.1e-2, 2.2e-3, 6.2e-4, 8.8e-5 at 2, 4, 6, 10): what is left is the
    outer, string-like wave, which the sines carry."""
    errors = [harmonic_moment_error(1.0e3, n, 1.5)[0] for n in (2, 4, 6, 10)]
    assert np.all(np.diff(errors) < 0) and errors[-1] < 1e-4 and errors[0] > 5e-3


# --------------------------------------------------------------------------- varying length
VARYING = "\n  grow: {type: harmonic, amplitude: 4.0, frequency: 0.5}"


@pytest.mark.parametrize("rates, tolerance", [(3, 1e-3), (4, 5e-5)])
def test_varying_length_frozen_moments_match_the_exact(rates, tolerance):
    """Length 20 + 4 sin(pi t) m (kappa l from 80 to 120 at each end): the rates spread over
    that range and the frozen static problem at 9 lengths has the exact end moment at each
    (measured 1.6e-4 with 3 rates, 7.4e-6 with 4); the error falls with the rate count."""
    doc = clamped(100.0, 10 - 2 * rates, rates=rates, length="{offset: 20.0, terms: [{law: grow}]}",
                  laws=VARYING)
    model = sdsm.build(doc)
    assert model.components[0][0].basis.size <= 20
    errors = []
    for t in np.linspace(0.0, 2.0, 9):
        _, _, K, f = model.matrices(t, frozen=True)
        got = end_fields(model, t, np.linalg.solve(K, f))
        l = float(got["length"][0])
        exact = tensioned_clamped_beam_static(np.array([0.0, l]), length=l,
                                              bending_stiffness=EI, tension=tension(100.0),
                                              load=Q)
        errors.append(np.abs(got["bending_moment"][0] / exact["bending_moment"] - 1.0).max())
    assert max(errors) < tolerance


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("component, expected", [
    ("{id: b, type: string, length: 10, linear_density: 1, tension: {type: constant, value: 1},"
     " boundary_layer: {rates: 1}}", "components.b.boundary_layer: a boundary-layer basis "
     "needs bending stiffness, and a string has none"),
    ("{id: b, type: beam, length: 10, linear_density: 1, bending_stiffness: 10, "
     "boundary_layer: {rates: 1}}", "components.b.boundary_layer: a beam without tension"),
    ("{id: b, type: beam, length: 10, linear_density: 1, bending_stiffness: 10, "
     "tension: {type: constant, value: 1}, boundary_layer: {rates: 7}}",
     "components.b.boundary_layer.rates"),
])
def test_boundary_layer_bad_input(component, expected):
    with pytest.raises(CaseError) as info:
        case_from_text(f"""
name: bad
components:
  - {component}
interfaces:
  - {{type: fixed, point: b.start}}
  - {{type: fixed, point: b.end}}
solver: {{end_time: 1.0, output_step: 0.1}}
""")
    message = str(info.value)
    assert expected in message and "\n" not in message
