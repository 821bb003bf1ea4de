"""The basis and the elimination of matching conditions, checked against closed forms."""
import doctest

import numpy as np
import pytest
from scipy.integrate import quad

import sdsm
import sdsm.assembly.constraints as constraints
from sdsm.assembly.constraints import eliminate
from sdsm.basis.sine import SineBasis
from sdsm.errors import BuildError

from helpers import hanging_rope


@pytest.mark.parametrize("curvature", [False, True])
def test_end_values_are_the_boundary_coordinates(curvature):
    b = SineBasis(7, curvature)
    ends = np.array([0.0, 1.0])
    assert np.allclose(b.evaluate(ends, 0)[:, :2], np.eye(2), atol=1e-14)
    assert np.allclose(b.evaluate(ends, 0)[:, 2:], 0.0, atol=1e-14)
    if curvature:  # second derivatives at the ends are carried by the curvature terms alone
        d2 = b.evaluate(ends, 2)
        assert np.allclose(d2[:, 2:4], np.eye(2), atol=1e-12)
        assert np.allclose(d2[:, 4:], 0.0, atol=1e-9)


def test_sine_integrals_closed_form():
    b = SineBasis(12, curvature=False)
    j = np.pi * np.arange(1, 13)
    assert np.allclose(b.integral(0, 0, 0)[2:, 2:], 0.5 * np.eye(12), atol=1e-14)
    assert np.allclose(b.integral(0, 1, 1)[2:, 2:], 0.5 * np.diag(j**2), rtol=1e-13, atol=1e-10)
    # int xi sin(pi xi) sin(2 pi xi) = -8 / (9 pi^2)
    assert b.integral(1, 0, 0)[2, 3] == pytest.approx(-8.0 / (9.0 * np.pi**2), rel=1e-13)


def test_curvature_terms_are_orthogonal_to_the_sines_and_integrals_match_quadrature():
    b = SineBasis(6, curvature=True)
    assert np.abs(b.integral(0, 0, 0)[2:4, 4:]).max() < 1e-14
    f = lambda x, i, d: b.evaluate([x], d)[0, i]
    for (p, da, db, i, k) in [(0, 0, 0, 2, 2), (1, 0, 1, 3, 5), (2, 0, 2, 2, 7), (1, 1, 1, 3, 0)]:
        ref = quad(lambda x: x**p * f(x, i, da) * f(x, k, db), 0, 1, epsabs=1e-14, limit=200)[0]
        assert b.integral(p, da, db)[i, k] == pytest.approx(ref, abs=1e-12)


def test_eliminate_doctest():
    assert doctest.testmod(constraints).failed == 0


def test_eliminate_redundant_conditions_keep_the_null_space():
    A = np.array([[1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 0.0, 1.0]])
    red = eliminate(A, np.zeros((3, 0)))
    assert red.T.shape == (3, 1)
    assert np.allclose(A @ red.T, 0.0)
    assert np.allclose(red.T.T @ red.T, np.eye(1))


def test_eliminate_contradiction_names_the_interfaces():
    A = np.array([[1.0, 0.0], [1.0, 0.0]])
    B = np.array([[1.0], [0.0]])
    with pytest.raises(BuildError, match="contradictory matching conditions.*fixA.*supportB"):
        eliminate(A, B, ["fixA", "supportB"])


def test_redundant_join_gives_the_same_frequencies():
    base = sdsm.modes(sdsm.build(hanging_rope(6))).omega
    twice = hanging_rope(6, extra="")
    doc = sdsm.case_from_text(twice.text.replace(
        "  - {type: join, points: [rope.end, car]}",
        "  - {type: join, points: [rope.end, car]}\n  - {type: join, points: [car, rope.end]}"))
    assert len(doc.case.interfaces) == 3
    assert np.allclose(sdsm.modes(sdsm.build(doc)).omega, base, rtol=1e-12)
