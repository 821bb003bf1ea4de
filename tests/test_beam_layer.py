"""Boundary-layer terms on a tensioned beam (GitHub issue 13, item 5): the end bending moment
of the clamped tensioned beam, static (uniform load) and under harmonic end motion, against
the exact solutions at kappa l = l sqrt(P / EI) from 1 to 1e4, with at most 20 functions per
beam; with the length varying (frozen over a hoist's travel, integrated quasi-statically
against the exact static moment at each instant, and shaken against a converged reference);
the quadrature of the layer integrals; bad input. End moments both as EI w'' of the
expansion and as the reaction at the slope coordinate (:meth:`Result.end_moments`)."""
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
KAPPA_L = (1.0, 10.0, 100.0, 1.0e3, 1.0e4)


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


def reactions(model, t, z):
    """``[M(0), M(l)]`` from the reactions at the slope coordinates, with ``z''`` from the
    equations at ``t`` (at rest for a static ``z``, ``-omega^2 z`` for a harmonic one)."""
    ends = Result(model, np.array([t]), z[None], 0.0 * z[None]).end_moments().get("b")
    if ends is None:  # no layer terms: no reactions recovered
        return np.full(2, np.nan)
    return np.array([ends["start"][0], ends["end"][0]])


def static_moment_error(kl, trials, rates=1):
    """``(error of EI w'' at the ends, of the shear force, of the reactions, model)``."""
    model = sdsm.build(clamped(kl, trials, rates=rates))
    z0, _ = initial_state(model)
    got = end_fields(model, 0.0, z0)
    exact = tensioned_clamped_beam_static(np.array([0.0, L]), length=L, bending_stiffness=EI,
                                          tension=tension(kl), load=Q)
    return (np.abs(got["bending_moment"][0] / exact["bending_moment"] - 1.0).max(),
            np.abs(got["shear_force"][0] / exact["shear_force"] - 1.0).max(),
            np.abs(reactions(model, 0.0, z0) / exact["bending_moment"] - 1.0).max(), model)


def harmonic_moment_error(kl, trials, ratio):
    """Steady state of the end motion at ``omega = ratio pi c / l`` (``c = sqrt(P / rho)``):
    ``(K - omega^2 M) z = f`` at the instant the motion is at its amplitude (then ``f`` is the
    amplitude of the load of the support motion: no damping, the rate term zero). Returns
    ``(error of EI w'' at the ends, of the reactions, model)``."""
    omega = ratio * np.pi / L * np.sqrt(tension(kl) / RHO)
    hz = omega / (2.0 * np.pi)
    model = sdsm.build(clamped(kl, trials, load=0.0, shake=(AMP, hz)))
    t = 0.25 / hz
    M, _, K, f = model.matrices(t)
    z = np.linalg.solve(K - omega**2 * M, f)
    got = end_fields(model, t, z)
    exact = tensioned_clamped_beam_harmonic(
        np.array([0.0, L]), length=L, linear_density=RHO, bending_stiffness=EI,
        tension=tension(kl), omega=omega, amplitude=AMP)["bending_moment"]
    return (np.abs(got["bending_moment"][0] / exact - 1.0).max(),
            np.abs(reactions(model, t, z) / exact - 1.0).max(), model)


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
    hyperbolic solution with 6 internal terms (16 functions, 12 free coordinates): EI w'' below
    1e-5 (measured 2.4e-6 at kappa l = 1, where no rate is added and the polynomials carry
    the layer, 2e-10 at 10, 2e-11 at 100 to 1e4: the layer is in the span, so only round-off
    is left), the reaction below 1e-10 (measured 1e-11 and less), where the plain basis with
    10 trials is 4.7e-4, 0.33, 0.92, 0.99 off at 10 to 1e4."""
    moment, shear, reaction, model = static_moment_error(kl, 6)
    assert model.components[0][0].basis.size <= 20
    assert moment < 1e-5 and shear < 1e-4 and reaction < 1e-10


def test_plain_basis_misses_the_layer():
    """Without the layer terms the end moment at kappa l = 100 is 33 % off at 10 trials (the
    issue's figure): the layer test above is not passed by the plain basis."""
    assert static_moment_error(100.0, 10, rates=0)[0] > 0.3


# --------------------------------------------------------------------------- harmonic
@pytest.mark.parametrize("kl", KAPPA_L)
def test_harmonic_end_motion_end_moment_within_1e3(kl):
    """End x = l moved harmonically below the first frequency (omega = 0.5 pi c / l) and above
    it (1.5 pi c / l), 10 internal terms (20 functions): EI w'' at the ends against the exact
    steady state below 1e-4 and 1.1e-3 (measured 1e-7, 9e-8, 3.4e-5, 3.0e-6, 1.3e-5 and
    7e-7, 1.1e-6, 2.0e-4, 8.8e-5, 1.0e-3 at kappa l = 1, 10, 100, 1e3, 1e4), the reactions
    below 1e-6 at both (measured 4e-8 and less)."""
    below, below_reaction, model = harmonic_moment_error(kl, 10, 0.5)
    above, above_reaction, _ = harmonic_moment_error(kl, 10, 1.5)
    assert model.components[0][0].basis.size <= 20
    assert below < 1e-4 and above < 1.1e-3
    assert below_reaction < 1e-6 and above_reaction < 1e-6


def test_harmonic_end_moment_converges_with_trials():
    """At kappa l = 1e3 and omega = 1.5 pi c / l the error of EI w'' at the ends falls with the
    trial count (measured 1.1e-2, 2.2e-3, 8.8e-5 at 2, 4, 10): what is left is the outer,
    string-like wave, which the sines carry; the reaction, whose error is the square of the
    expansion's, is within 1e-6 already at 2 (measured 5.6e-8)."""
    runs = [harmonic_moment_error(1.0e3, n, 1.5) for n in (2, 4, 10)]
    errors = [r[0] for r in runs]
    assert np.all(np.diff(errors) < 0) and errors[-1] < 1e-4 and errors[0] > 5e-3
    assert runs[0][1] < 1e-6


# --------------------------------------------------------------------------- varying length
def travel(kappa, l0, l1, trials, rates, duration):
    """A clamped beam whose length runs linearly from ``l0`` to ``l1`` [m] over ``duration``
    [s] (material at rest) at the fixed ``kappa = sqrt(P / EI)`` [1/m], under the load Q."""
    return case_from_text(f"""
name: travel
laws:
  trip: {{type: linear, initial: {l0}, speed: {(l1 - l0) / duration}}}
components:
  - {{id: b, type: beam, length: {{offset: 0.0, terms: [{{law: trip}}]}}, material_speed: zero, linear_density: {RHO}, bending_stiffness: {EI}, tension: {{type: constant, value: {EI * kappa**2}}}, lateral_load: {Q}, trials: {trials}, boundary_layer: {{rates: {rates}}}}}
interfaces:
  - {{type: fixed, point: b.start}}
  - {{type: fixed_slope, point: b.start}}
  - {{type: fixed, point: b.end}}
  - {{type: fixed_slope, point: b.end}}
solver: {{end_time: {duration}, output_step: {duration / 10}, method: generalized_alpha}}
""")


def static_exact(lengths, tension_value):
    return np.array([tensioned_clamped_beam_static(
        np.array([0.0, l]), length=l, bending_stiffness=EI, tension=tension_value,
        load=Q)["bending_moment"] for l in lengths])


@pytest.mark.parametrize("kappa, field_error", [(0.125, 1e-3), (33.0, 0.05)])
def test_hoist_travel_frozen_end_moments(kappa, field_error):
    """A hoist rope's length range, 8 to 298 m, at kappa = 0.125 and 33 1/m (kappa l from 1
    to 37 and from 264 to 9834; the run so slow that transport is negligible): 5 rates per
    end spread over the range, 2 internal terms (20 functions); the static problem at 9
    lengths. The reactions have the exact end moment within 1e-3 at every length (measured
    1.3e-7 and 7.0e-4); EI w'' at the ends, which needs the layer itself in the span, is off
    by more (measured 5.7e-4 and 3.7e-2), so the reaction is what carries the goal. (At
    kappa = 0.125 the rates near 2 are in the span of the polynomials and are dropped: 16
    functions.)"""
    model = sdsm.build(travel(kappa, 8.0, 298.0, 2, 5, 1.0e6))
    assert model.components[0][0].basis.size <= 20
    times = np.linspace(0.0, 1.0e6, 9)
    z = np.array([np.linalg.solve(*model.matrices(t, frozen=True)[2:]) for t in times])
    result = Result(model, times, z, 0.0 * z)
    fields = result.fields(np.array([0.0, 1.0]))["b"]
    exact = static_exact(fields["length"], EI * kappa**2)
    ends = result.end_moments()["b"]
    got = np.column_stack([ends["start"], ends["end"]])
    assert np.abs(got / exact - 1.0).max() < 1e-3
    field = np.abs(fields["bending_moment"] / exact - 1.0).max()
    assert field > 10 * np.abs(got / exact - 1.0).max() and field < field_error


QUASI_STATIC = """
name: quasi_static_growth
laws:
  grow: {{type: raised_cosine, amplitude: 2.0, frequency: 0.1, offset: 20.0}}
components:
  - {{id: b, type: beam, length: {{offset: 0.0, terms: [{{law: grow}}]}}, material_speed: zero, linear_density: 1.0e-4, bending_stiffness: {EI}, tension: {{type: constant, value: {P}}}, lateral_load: {Q}, trials: 6, boundary_layer: {{rates: 3}}}}
interfaces:
  - {{type: fixed, point: b.start}}
  - {{type: fixed_slope, point: b.start}}
  - {{type: fixed, point: b.end}}
  - {{type: fixed_slope, point: b.end}}
initial: {{type: static}}
solver: {{end_time: 2.0, output_step: 0.02, method: generalized_alpha}}
"""


@pytest.mark.parametrize("kl", [1.0, 100.0, 1.0e4])
def test_growing_length_quasi_static_end_moments(kl):
    """The length grows from 20 m by 2 (1 - cos(0.2 pi t)) m (to 21.4 m at t = 2 s) in an
    integrated run, the beam light (rho = 1e-4 kg/m: the first period is at most 0.02 s, so
    the response is the static one at each instant to about (0.02 / 10)^2): both end moments,
    as EI w'' and as reactions, against the exact static moment at each output time within
    1e-4 (measured 2.4e-5 at kappa l = 1, 1.2e-5 and less at 10 to 1e4), 3 rates per end and
    6 internal terms (20 functions); one rate is 1.1e-2 to 3.4e-2 off at kappa l = 100 to
    1e4, as the layer's rate moves by 7 % (so the rates are doing the work)."""
    doc = case_from_text(QUASI_STATIC.format(EI=EI, P=tension(kl), Q=Q))
    model = sdsm.build(doc)
    assert model.components[0][0].basis.size <= 20
    result = sdsm.run(model)
    fields = result.fields(np.array([0.0, 1.0]))["b"]
    exact = static_exact(fields["length"], tension(kl))
    ends = result.end_moments()["b"]
    reaction = np.column_stack([ends["start"], ends["end"]])
    assert np.ptp(fields["length"]) > 1.3
    assert np.abs(fields["bending_moment"] / exact - 1.0).max() < 1e-4
    assert np.abs(reaction / exact - 1.0).max() < 1e-4


SHAKEN = """
name: shaken_growth
laws:
  grow: {{type: raised_cosine, amplitude: 10.0, frequency: {grow_hz}, offset: 20.0}}
  shake: {{type: harmonic, amplitude: 0.01, frequency: {shake_hz}, ramp_time: {period}}}
components:
  - {{id: b, type: beam, length: {{offset: 0.0, terms: [{{law: grow}}]}}, material_speed: zero, linear_density: {RHO}, bending_stiffness: {EI}, tension: {{type: constant, value: {P}}}, lateral_load: {Q}, trials: {trials}, boundary_layer: {{rates: {rates}}}}}
  - {{id: top, type: support}}
interfaces:
  - {{type: fixed, point: b.start}}
  - {{type: fixed_slope, point: b.start}}
  - {{type: join, points: [b.end, top]}}
  - {{type: fixed_slope, point: b.end}}
excitations:
  - {{type: motion, support: top, direction: lateral, displacement: shake}}
initial: {{type: static}}
solver: {{end_time: {end}, output_step: {output}, method: generalized_alpha, max_step: {step}, spectral_radius: 0.0}}
"""


def shaken_end_moments(kl, trials, rates):
    """The reactions ``(nt, 2)`` [N m] of a beam whose length doubles (20 to 40 m, raised
    cosine) over 4 first periods ``T1`` while its end x = l is shaken at 1.5 times the first
    frequency (ramped over ``T1``); 1000 fixed steps, the high modes annihilated (spectral
    radius 0, so the unresolved layer modes leave no ringing in the reactions)."""
    w1 = np.pi / L * np.sqrt(tension(kl) / RHO) * np.sqrt(1.0 + (np.pi / kl) ** 2)
    period = 2.0 * np.pi / w1
    end = 4.0 * period
    doc = case_from_text(SHAKEN.format(
        grow_hz=0.5 / end, shake_hz=1.5 * w1 / (2.0 * np.pi), period=period, RHO=RHO, EI=EI,
        P=tension(kl), Q=Q, trials=trials, rates=rates, end=end, output=end / 40,
        step=end / 1000))
    model = sdsm.build(doc)
    ends = sdsm.run(model).end_moments()["b"]
    return np.column_stack([ends["start"], ends["end"]]), model.components[0][0].basis.size


@pytest.mark.parametrize("kl", [1.0, 1.0e4])
def test_shaken_growing_beam_against_converged_reference(kl):
    """Length doubling while the end is shaken above the first frequency: the end moments
    (reactions) with 4 rates per end and 4 internal terms (20 functions) against the same
    run with 6 rates and 24 internal terms (converged: 40 internal terms differ from it by at
    most 4.1e-6 of the largest moment), at the same time steps (the semi-discrete error is
    what is compared; the steps' own error is common to both), within 1e-3 of the largest
    moment (measured 1.4e-6, 3.2e-4 at kappa l = 1, 1e4; 7.9e-5 at 100)."""
    reference, size = shaken_end_moments(kl, 24, 6)
    got, size = shaken_end_moments(kl, 4, 4)
    assert size <= 20
    scale = np.abs(reference).max()
    assert np.abs(got - reference).max() < 1e-3 * scale


HOIST_TRIP = """
name: hoist_trip
laws:
  travel: {{type: jerk_limited, distance: 290.0, max_speed: 6.0, max_acceleration: 1.0, max_jerk: 1.5, start_time: 1.0}}
  sway: {{type: harmonic, amplitude: 0.05, frequency: 0.2, ramp_time: 5.0}}
components:
  - {{type: support, id: top}}
  - {{type: beam, id: hoist, length: {{offset: 8.0, terms: [{{law: travel}}]}}, linear_density: 1.6, bending_stiffness: 20.0, tension: {{type: gravity, end_mass: car}}, orientation: down, trials: {trials}, boundary_layer: {{rates: {rates}}}}}
  - {{type: point_mass, id: car, mass: 1500.0}}
  - {{type: support, id: rail}}
  - {{type: spring, id: shoe, stiffness: 6.0e4, direction: lateral, ends: [car, rail]}}
  - {{type: damper, id: shoe_damping, damping: 1.5e3, direction: lateral, ends: [car, rail]}}
interfaces:
  - {{type: join, points: [top, hoist.start], directions: [lateral]}}
  - {{type: fixed_slope, point: hoist.start}}
  - {{type: join, points: [hoist.end, car], directions: [lateral]}}
  - {{type: fixed_slope, point: hoist.end}}
excitations:
  - {{type: motion, support: top, direction: lateral, displacement: sway}}
initial: {{type: static}}
solver: {{end_time: 56.0, output_step: 0.1, method: generalized_alpha, max_step: 0.02, spectral_radius: 0.0}}
"""


def hoist_trip_end_moments(trials, rates):
    model = sdsm.build(case_from_text(HOIST_TRIP.format(trials=trials, rates=rates)))
    result = sdsm.run(model)
    ends = result.end_moments()["hoist"]
    fields = result.fields(np.array([0.0, 1.0]))["hoist"]
    return (np.column_stack([ends["start"], ends["end"]]), fields["bending_moment"],
            model.components[0][0].basis)


def test_hoist_trip_end_moments_against_converged_reference():
    """A real hoist rope over a whole trip: the length runs from 8 to 298 m (290 m at 6 m/s),
    gravity tension with a 1500 kg car (kappa l from 220 to 9100 at the two ends), both ends
    clamped, the car on a guide spring and the top swaying 50 mm at 0.2 Hz. The end moments
    (reactions) with 5 rates per end and 2 internal terms (20 functions) against the same
    run with 6 rates and 20 internal terms (converged: 30 internal terms differ by at most
    1e-5 of each end's largest moment), at the same steps: within 1e-3 of each end's largest
    moment (measured 3.1e-4, 2.8e-4), where EI w'' at the ends is 2 % off."""
    reference, _, basis = hoist_trip_end_moments(20, 6)
    assert max(basis.start_rates) / min(basis.start_rates) > 30  # the layer's range is wide
    got, field, basis = hoist_trip_end_moments(2, 5)
    assert basis.size == 20
    scale = np.abs(reference).max(axis=0)
    assert np.all(np.abs(got - reference).max(axis=0) < 1e-3 * scale)
    assert np.all(np.abs(field - reference).max(axis=0) > 1e-2 * scale)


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


def test_too_few_rates_for_the_range_are_warned_about():
    """A hoist's travel (kappa l over a factor 37 at each end) with 3 rates per end: a warning
    naming the key path and the count that is enough; a constant length with 1 rate: no
    boundary-layer warning."""
    warnings = [str(w) for w in sdsm.build(travel(33.0, 8.0, 298.0, 6, 3, 1.0e6)).warnings]
    assert len(warnings) == 1
    assert warnings[0].startswith("components.b.boundary_layer.rates: kappa l = l sqrt(P / EI) "
                                  "runs from 264 to 9830")
    assert "use rates: 5" in warnings[0] and "\n" not in warnings[0]
    assert not [w for w in sdsm.build(clamped(100.0, 4)).warnings if "boundary_layer" in str(w)]
