"""Independent checks of ``tensioned_clamped_beam_static`` (the reference of the beam tests):
the ODE and boundary conditions by finite differences, its limits, and large k l."""
import numpy as np
import pytest

from sdsm.reference.exact import tensioned_clamped_beam_static

L, EI, Q = 10.0, 2.0e5, 100.0


@pytest.mark.parametrize("tension", [0.0, 2.0e3, 2.0e4, 2.0e6])
def test_solution_satisfies_the_ode_and_clamped_ends(tension):
    """Fourth-order central differences of w: w'' = M/EI, w' = slope, V = -M', and the field
    equation M'' - P w'' = q (EI w'''' - P w'' = q) at interior points; w = w' = 0 at both
    ends; end shear forces +-q l / 2 (equilibrium)."""
    h = L / 2000.0
    x = np.linspace(0.1, L - 0.1, 97)

    def f(name, shift=0.0):
        return tensioned_clamped_beam_static(x + shift, length=L, bending_stiffness=EI,
                                             tension=tension, load=Q)[name]

    def d1(name):
        return (-f(name, 2 * h) + 8 * f(name, h) - 8 * f(name, -h) + f(name, -2 * h)) / (12 * h)

    def d2(name):
        return (-f(name, 2 * h) + 16 * f(name, h) - 30 * f(name) + 16 * f(name, -h)
                - f(name, -2 * h)) / (12 * h**2)

    m_scale = np.abs(f("bending_moment")).max()
    assert np.abs(d1("displacement") - f("slope")).max() < 1e-7 * np.abs(f("slope")).max()
    assert np.abs(EI * d2("displacement") - f("bending_moment")).max() < 1e-6 * m_scale
    assert np.abs(-d1("bending_moment") - f("shear_force")).max() < 1e-7 * Q * L
    residual = d2("bending_moment") - tension * d2("displacement") - Q
    assert np.abs(residual).max() < 1e-5 * Q
    ends = tensioned_clamped_beam_static(np.array([0.0, L]), length=L, bending_stiffness=EI,
                                         tension=tension, load=Q)
    w_scale = np.abs(f("displacement")).max()
    assert np.abs(ends["displacement"]).max() < 1e-12 * w_scale
    assert np.abs(ends["slope"]).max() < 1e-12 * np.abs(f("slope")).max()
    assert ends["shear_force"] == pytest.approx([Q * L / 2, -Q * L / 2], rel=1e-12)


def test_small_tension_tends_to_the_untensioned_beam():
    """P -> 0: the end moment tends to q l^2 / 12 and the deflection to q x^2 (l-x)^2/(24 EI),
    with corrections of order P l^2 / EI."""
    x = np.linspace(0, L, 11)
    plain = tensioned_clamped_beam_static(x, length=L, bending_stiffness=EI, tension=0.0, load=Q)
    assert plain["bending_moment"][0] == pytest.approx(Q * L**2 / 12.0, rel=1e-14)
    previous = np.inf
    for p in (1e2, 1e0, 1e-2):
        got = tensioned_clamped_beam_static(x, length=L, bending_stiffness=EI, tension=p, load=Q)
        err = np.abs(got["bending_moment"] - plain["bending_moment"]).max() / (Q * L**2)
        assert err < 1e-3 * p / 1e2 + 1e-9
        assert err < previous
        previous = err


def test_large_kl_is_finite_and_tends_to_the_string():
    """k l = 2000 (a rope): no overflow; the deflection is the string's q x (l - x)/(2P) less
    q l / (2 P k) away from the ends (boundary layers of width 1/k), and the end moment to
    q/k^2 (k l/2 - 1)."""
    p = EI * (2000.0 / L) ** 2
    x = np.linspace(0, L, 101)
    got = tensioned_clamped_beam_static(x, length=L, bending_stiffness=EI, tension=p, load=Q)
    assert all(np.all(np.isfinite(v)) for v in got.values())
    string = Q * x * (L - x) / (2 * p)
    k = np.sqrt(p / EI)
    inner = (x > 1.0) & (x < L - 1.0)
    offset = Q * L / (2 * p * k)  # the clamps lift the string sag by q l / (2 P k) inside
    assert np.allclose(string[inner] - got["displacement"][inner], offset, rtol=1e-9, atol=0)
    assert got["bending_moment"][0] == pytest.approx(Q / k**2 * (k * L / 2 - 1), rel=1e-12)


def test_rejects_bad_input():
    with pytest.raises(ValueError, match="tension"):
        tensioned_clamped_beam_static([0.0], length=L, bending_stiffness=EI, tension=-1.0, load=Q)
    with pytest.raises(ValueError, match="bending_stiffness"):
        tensioned_clamped_beam_static([0.0], length=L, bending_stiffness=0.0, tension=1.0, load=Q)
