"""The one coefficient function of every law and component, and the kernel built on it.

Every law has one function, ``rows(t)``, and every time-dependent part of a model one coefficient
function: called with one instant (plain floats, the per-step path) or with an array of times
(the table of a chunk of steps). The instant's values must equal the array's row by row,
exactly: they are the same IEEE operations. The matrices the kernel forms from them are checked
against the Galerkin integrals of the field equation assembled independently (Gauss quadrature
of the shape functions, the analytic length law).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import sdsm
from sdsm.assembly.kernel import Kernel
from sdsm.errors import PhysicsError
from sdsm.laws import make_law
from sdsm.laws.base import Affine
from sdsm.laws.harmonic import Harmonic
from sdsm.laws.polynomial import Polynomial
from sdsm.laws.profiles import JerkLimitedProfile
from sdsm.laws.rail import HarmonicRail, RailLaw

from helpers import MOVING, hanging_rope, moving_string

# every shipped case with linear matching conditions (planar mechanisms run on the DAE path,
# sdsm.solve.dae, which has no fused kernel)
CASES = [p for p in sorted((Path(__file__).resolve().parents[1] / "cases").glob("*.yaml"))
         if "type: planar_body" not in p.read_text(encoding="utf-8")]

LAWS = [
    JerkLimitedProfile(-240.0, 5.0, 1.0, 1.5, start_time=4.0, initial=240.0),
    JerkLimitedProfile(3.0, 5.0, 1.0, 1.5, start_time=1.0),
    JerkLimitedProfile(0.02, 5.0, 1.0, 1.5, start_time=2.0, initial=-1.0),
    Harmonic(0.1, 1 / 6, phase=0.3, offset=0.2, start_time=0.5, ramp_time=6.0),
    Harmonic(0.1, 2.0),
    Polynomial((1.0, -2.0, 0.5, 0.25), start_time=1.0),
    Affine(250.0, ((-1.0, JerkLimitedProfile(-240.0, 5.0, 1.0, 1.5, 4.0, 240.0)),
                   (0.5, Harmonic(0.1, 0.7, ramp_time=2.0)))),
    RailLaw(HarmonicRail(0.002, 5.0, 0.4), JerkLimitedProfile(40.0, 4.0, 1.0, 1.2), 3.0),
]


def _times(law):
    """A grid over and around the law's span, its breakpoints and the floats just below."""
    b = np.asarray(law.breakpoints, dtype=float)
    return np.concatenate([np.linspace(-1.0, 70.0, 2003), b, np.nextafter(b, -np.inf)])


@pytest.mark.parametrize("law", LAWS, ids=lambda law: type(law).__name__)
def test_law_rows_at_an_instant_equal_the_array_rows_exactly(law):
    """``rows(t)`` at each instant (plain floats) is bitwise the column of ``rows(times)``, and
    ``evaluate`` stacks the same values (tolerance: none)."""
    times = _times(law)
    table = np.array(law.rows(times))
    assert table.shape == (4, times.size)
    assert np.array_equal(law.evaluate(times), table)
    for k, t in enumerate(times.tolist()):
        rows = law.rows(t)
        assert all(type(x) is float for x in rows)
        assert rows == tuple(table[:, k].tolist()), t
        assert np.array_equal(law.evaluate(t), table[:, k])


def test_tabulated_rows_at_an_instant_equal_the_array_rows_exactly(tmp_path):
    """The spline law too, inside its domain and outside (end value held, rates zero)."""
    (tmp_path / "t.csv").write_text("t,x\n0,0\n1,1\n2,4\n3,9\n4,16\n5,25\n")
    spec = sdsm.case_from_text("""
name: tab
laws: {x: {type: tabulated, file: t.csv}}
components:
  - {id: a, type: point_mass, mass: 1.0}
  - {id: s, type: spring, stiffness: 1.0, direction: lateral, ends: [a, ground]}
interfaces: []
solver: {end_time: 5.0, output_step: 1.0}
""").case.laws["x"]
    law = make_law(spec, tmp_path)
    times = np.linspace(-1.0, 6.0, 141)
    table = np.array(law.rows(times))
    for k, t in enumerate(times.tolist()):
        assert law.rows(t) == tuple(table[:, k].tolist())
    # the spline interpolates (to round-off) and holds the end value outside
    assert law.rows(2.0)[0] == pytest.approx(4.0, rel=1e-14)
    assert law.rows(6.0)[0] == pytest.approx(25.0, rel=1e-14) and law.rows(6.0)[1:] == (0.0,) * 3


def test_polynomial_rows_are_the_exact_derivatives():
    """Independent check: ``(t - 1)^3 - 2 (t - 1) + 1`` and its derivatives at integers, where
    every operation is exact."""
    law = Polynomial((1.0, -2.0, 0.0, 1.0), start_time=1.0)
    for t in range(-3, 6):
        u = t - 1
        assert law.rows(float(t)) == (u**3 - 2 * u + 1, 3 * u**2 - 2, 6 * u, 6)


def _models():
    from test_beam_slope_join import clamped_into_car

    models = [(p.stem, sdsm.build(sdsm.load_case(p))) for p in CASES]
    return models + [("beam_physical_slopes", sdsm.build(clamped_into_car(6)))]


@pytest.fixture(scope="module")
def models():
    return _models()


@pytest.mark.parametrize("frozen", [False, True])
def test_coefficient_vector_at_an_instant_equals_the_table_row_exactly(models, frozen):
    """For every shipped case (strings, rods, weights, forces, pendulums, sheave inertias, rail
    laws, and a beam with physical slopes): ``Kernel.table(t)`` at each instant is bitwise the
    row of ``Kernel.table(times)``, both for each part's coefficient function (the table calls
    it once on the array) and for the prescribed rows."""
    for name, model in models:
        kernel = model.kernel
        times = np.linspace(*model.t_span, 37)
        C, L = kernel.table(times, frozen)
        assert C.shape == (times.size, 1 + kernel.size), name
        assert L.shape == (times.size, 3 * kernel.nl), name
        for k, t in enumerate(times.tolist()):
            c, lam = kernel.table(t, frozen)
            assert np.array_equal(c, C[k]) and np.array_equal(lam, L[k]), (name, t)
        if not frozen:  # the step buffer holds the same vector
            kernel.fill(float(times[5]))
            assert np.array_equal(kernel.c, C[5]), name


def test_frozen_rates_are_zero(models):
    """Frozen: the prescribed rates and the transport factors vanish, the positions remain."""
    for name, model in models:
        kernel = model.kernel
        t = 0.5 * sum(model.t_span)
        _, lam = kernel.table(t, True)
        _, moving = kernel.table(t)
        nl = kernel.nl
        assert np.array_equal(lam[:nl], moving[:nl]) and not lam[nl:].any(), name


def _galerkin(model, t):
    """``(M, G, K)`` of the moving string of :func:`helpers.moving_string` at ``t``, from the
    field equation directly: Gauss quadrature of ``rho l N N^T``, ``2 rho l N beta N'^T`` and
    ``rho l N (beta_t + beta beta_xi) N'^T + rho l N beta^2 N''^T + (P / l) N' N'^T`` with
    ``beta = (v - xi l') / l``, ``v = l'`` and ``l(t) = l0 + A (1 - cos w t)^2``, reduced by the
    model's ``T``."""
    A, w = MOVING["A"], 2.0 * math.pi * MOVING["f"]
    l0, P, rho = MOVING["l0"], MOVING["P"], MOVING["rho"]
    c, s = math.cos(w * t), math.sin(w * t)
    l = l0 + A * (1.0 - c) ** 2
    dl = 2.0 * A * w * (1.0 - c) * s
    ddl = 2.0 * A * w * w * (s * s + (1.0 - c) * c)
    v, dv = dl, ddl
    x, wq = np.polynomial.legendre.leggauss(80)
    xi, wq = 0.5 * (x + 1.0), 0.5 * wq
    basis = model.components[0][0].basis
    N0, N1, N2 = (basis.evaluate(xi, d) for d in range(3))
    beta = (v - xi * dl) / l
    rate = (dv - xi * ddl) / l - 2.0 * (v - xi * dl) * dl / l**2

    def integral(f, a, b):
        return (a * (wq * f)[:, None]).T @ b

    M = rho * l * integral(1.0, N0, N0)
    G = 2.0 * rho * l * integral(beta, N0, N1)
    K = rho * l * (integral(rate, N0, N1) + integral(beta**2, N0, N2)) + integral(P / l, N1, N1)
    T = model.reduction.T
    return tuple(T.T @ X @ T for X in (M, G, K))


def test_matrices_equal_the_independently_assembled_galerkin_integrals():
    """The moving string (constant tension, both ends fixed, length and material moving):
    ``Model.matrices(t)`` (the kernel's one product of the coefficient vector with the
    constant stacks) against :func:`_galerkin`, to 1e-12 of each matrix's largest entry
    (measured 2e-15: sums of the same integrals in another order); the table of times gives
    the instants' matrices to round-off (the same coefficient vectors, exactly, in a
    matrix-matrix instead of a vector-matrix product: 1e-14 of the largest entry)."""
    model = sdsm.build(moving_string(6))
    kernel = model.kernel
    times = np.linspace(0.05, 0.95, 7)
    Ms, Gs, Ks, fs = kernel.combine(*kernel.table(times))
    for k, t in enumerate(times.tolist()):
        got = model.matrices(t)
        for a, b in zip(got, (Ms[k], Gs[k], Ks[k], fs[k])):
            assert np.abs(a - b).max() <= 1e-14 * max(np.abs(a).max(), 1e-300)
        assert not got[3].any()
        for a, ref in zip(got[:3], _galerkin(model, t)):
            assert np.abs(a - ref).max() <= 1e-12 * np.abs(ref).max()


@pytest.mark.parametrize("path", CASES, ids=lambda p: p.stem)
def test_kernel_accelerations_solve_its_own_system(path):
    """The fused right-hand side (residual operator and mass solve, pencil or general or
    constant) against ``Model.matrices`` at the same times and random states: the
    accelerations solve ``M a = f - G z' - K z`` with a backward error at round-off."""
    model = sdsm.build(sdsm.load_case(path))
    kernel, n = Kernel(model), model.n
    rng = np.random.default_rng(7)
    for t in np.linspace(*model.t_span, 9).tolist():
        y = rng.standard_normal(2 * n)
        M, G, K, f = model.matrices(t)
        r = f - G @ y[n:] - K @ y[:n]
        out = kernel.rhs(t, y)
        # the backward error of a solve is relative to |M| |a| as well as to |r|: the
        # rotating Timoshenko beam's M spans 1e-3 to 1e3 (rotary inertia and strains)
        scale = (np.abs(f).max() + np.abs(G).max() * np.abs(y[n:]).sum()
                 + np.abs(K).max() * np.abs(y[:n]).sum()
                 + np.abs(M).max() * np.abs(out[n:]).sum())
        assert np.array_equal(out[:n], y[n:])
        assert np.abs(M @ out[n:] - r).max() <= 1e-12 * scale


def test_every_mass_matrix_mode_is_covered():
    """The shipped cases exercise the one-factor (pencil) and the general mass path (the
    constant one is the next test)."""
    modes = {Kernel(sdsm.build(sdsm.load_case(p))).mode for p in CASES}
    assert {"pencil", "general"} <= modes


def test_constant_mass_matrix_uses_one_factorization():
    """Two point masses on springs: M is constant, factored once, and the accelerations are
    exact (k / m)."""
    doc = sdsm.case_from_text("""
name: two_masses
components:
  - {id: a, type: point_mass, mass: 2.0}
  - {id: b, type: point_mass, mass: 4.0}
  - {id: s1, type: spring, stiffness: 10.0, direction: lateral, ends: [a, ground]}
  - {id: s2, type: spring, stiffness: 20.0, direction: lateral, ends: [b, ground]}
interfaces: []
initial: {type: rest}
solver: {end_time: 1.0, output_step: 0.1}
""")
    model = sdsm.build(doc)
    kernel = Kernel(model)
    assert kernel.mode == "constant"
    y = np.array([1.0, 1.0, 0.0, 0.0])
    acc = kernel.rhs(0.3, y)[2:]
    assert np.allclose(sorted(acc), sorted([-10.0 / 2.0, -20.0 / 4.0]), rtol=1e-15)


def test_length_reaching_zero_is_a_physics_error_at_an_instant_and_in_a_table():
    """A length that is not positive stops the evaluation with the component and the time,
    whether one instant or a table of times is asked for."""
    doc = hanging_rope(4, extra="laws: {drop: {type: linear, initial: 0.0, speed: 200.0}}")
    doc = sdsm.case_from_text(doc.text.replace("length: 120.0", "length: {offset: 120.0, "
                                               "terms: [{law: drop, scale: -1.0}]}"))
    model = sdsm.build(doc)
    kernel = Kernel(model)
    with pytest.raises(PhysicsError, match=r"component rope: length reaches .* at t = 0\.7"):
        kernel.rhs(0.7, np.zeros(2 * model.n))
    with pytest.raises(PhysicsError, match=r"component rope: length reaches 0 m at t = 0\.6 s"):
        kernel.table(np.array([0.1, 0.6, 0.7]))
