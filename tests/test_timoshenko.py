"""The rotating Timoshenko beam (sdsm.components.timoshenko) against independent references
(sdsm.reference.rotating_beam): the rotating Euler-Bernoulli cantilever (Frobenius series),
the non-rotating Timoshenko cantilever (exact frequency determinant), the exact static strains
of steady rotation and of the Euler load, and the assumed-modes option's strains."""
import numpy as np
import pytest
import scipy.linalg

from sdsm.components.timoshenko import TimoshenkoBeam
from sdsm.laws import Affine
from sdsm.reference.rotating_beam import rotating_cantilever, timoshenko_cantilever

# Yoo and Shin (1998), J. Sound Vib. 212, Table 1 (flapwise, delta = 0), and the classical
# clamped-free roots beta L = 1.87510407, 4.69409113, 7.85475744 at T = 0.
PUBLISHED = {0: (3.5160, 22.0345, 61.6972), 1: (3.6816, 22.1810, 61.8418),
             2: (4.1373, 22.6149, 62.2732), 6: (7.3604, 26.8091, 66.6840),
             12: (13.1702, 37.6031, 79.6145)}


def beam(h=1e-5, hub=0.0, plane="flapwise", trials=12, **kw):
    """A unit beam (L = rho A = EI = 1) of slenderness ``h``: ``rho I = EI / kGA = EI / (EA L^2)
    = h`` (``T`` is then the speed in rad/s and ``Lambda`` the frequency)."""
    args = dict(length=1.0, linear_density=1.0, rotary_inertia=h, axial_stiffness=1.0 / h,
                shear_stiffness=1.0 / h, bending_stiffness=1.0, hub_radius=hub)
    args.update(kw)
    return TimoshenkoBeam("b", speed=Affine(0.0), trials=trials, plane=plane, **args)


def frequencies(b, omega, count=3):
    """The lowest ``count`` natural frequencies [rad/s] about steady rotation at ``omega``."""
    M, G, K, _ = b.matrices(omega)
    if not np.any(G):
        return np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True)[:count])
    n = M.shape[0]
    lam = scipy.linalg.eig(np.block([[np.zeros((n, n)), np.eye(n)], [-K, -G]]),
                           np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]]),
                           right=False)
    return np.sort(np.abs(lam.imag[lam.imag > 0.0]))[:count]


def test_reference_series_reproduces_published_frequencies():
    """The Frobenius reference against the published table to its last digit (1e-4)."""
    for T, row in PUBLISHED.items():
        assert np.abs(rotating_cantilever(T, 0.0) - row).max() < 1.0e-4, T
    # chordwise (inextensible): Lambda_c^2 = Lambda_f^2 - T^2 exactly (the softening - T^2 w)
    flap, chord = rotating_cantilever(7.0, 1.0), rotating_cantilever(7.0, 1.0, plane="chordwise")
    assert np.abs(chord**2 - (flap**2 - 49.0)).max() < 1e-9 * flap[-1] ** 2


@pytest.mark.parametrize("hub", [0.0, 1.0])
def test_euler_bernoulli_limit_to_1e6(hub):
    """First three frequencies at T = 0, 1, ..., 12, hub radius 0 and L, flapwise and
    chordwise, within 1e-6 of the rotating Euler-Bernoulli cantilever (16 trials; measured
    worst 1.8e-7, at T = 12). The slender beam approaches the limit linearly in ``h`` (shear,
    rotary inertia, axial stretch all O(h)); a direct h = 1e-7 is out of reach in double
    precision (the shear mode's omega^2 ~ 1/h^2 sits beside omega^2 ~ 10), so the limit is
    the quadratic (Richardson) extrapolation of h = 2e-5, 1e-5, 5e-6."""
    speeds = np.arange(13.0)
    for plane in ("flapwise", "chordwise"):
        exact = rotating_cantilever(speeds, hub, plane=plane)
        beams = [beam(h, hub, plane, trials=16) for h in (2e-5, 1e-5, 5e-6)]
        worst = 0.0
        for T, ex in zip(speeds, exact):
            f = [frequencies(b, T) for b in beams]
            limit = (8.0 * f[2] - 6.0 * f[1] + f[0]) / 3.0  # kills the h and h^2 terms
            worst = max(worst, np.abs(limit / ex - 1.0).max())
        assert worst < 1e-6, plane


@pytest.mark.parametrize("plane", ["flapwise", "chordwise"])
def test_slender_beam_tends_to_euler_bernoulli_linearly(plane):
    """The relative difference from Euler-Bernoulli is O(h): halving h halves it (within 3 %),
    at T = 12 and hub radius L; at h = 1e-5 it is below 1.3e-3 (measured: flapwise 0.7e-4,
    2.7e-4, 6.3e-4; chordwise 1.2e-3, 4.2e-4, 6.8e-4 for the first three)."""
    exact = rotating_cantilever(12.0, 1.0, plane=plane)
    err = [frequencies(beam(h, 1.0, plane), 12.0) / exact - 1.0 for h in (2e-5, 1e-5)]
    assert np.all(np.abs(err[1]) < 1.3e-3)
    assert np.all(np.abs(err[0] / err[1] - 2.0) < 0.06)


def thick(trials, plane="flapwise"):
    """A thick beam: r^2 = I / (A L^2) = 1e-3, E / kG = 3 (EI / kGA L^2 = 3e-3), axial modes
    far above the first three bending ones."""
    return TimoshenkoBeam("b", 1.0, 1.0, 1e-3, 1e5, 1.0 / 3e-3, 1.0, 0.0, Affine(0.0),
                          trials=trials, plane=plane)


def test_nonrotating_timoshenko_against_exact_frequency_equation():
    """First three frequencies of the thick clamped-free beam at rest within 1e-7 at 12 trials
    (both planes: at rest they are the same beam); the third converges like N^-7 or faster
    (measured: 5.1e-7 at 8, 3.2e-8 at 12, 4.4e-9 at 16 trials)."""
    exact = timoshenko_cantilever(1.0, 1.0, 1e-3, 1.0, 1.0 / 3e-3, 3)
    assert exact[0] < 0.995 * 3.5160  # a thick beam: below Euler-Bernoulli (0.9 %, 5.9 %,
    assert exact[2] < 0.9 * 61.697  # 12 % for the first three)
    for plane in ("flapwise", "chordwise"):
        assert np.abs(frequencies(thick(12, plane), 0.0) / exact - 1.0).max() < 1e-7
    e8, e16 = (abs(frequencies(thick(n), 0.0)[2] / exact[2] - 1.0) for n in (8, 16))
    assert np.log(e8 / e16) / np.log(2.0) > 6.5


# exact static fields ---------------------------------------------------------------
L, RHO, RHO_I, EA, KGA, EI, R = 1.0, 1.0, 1e-3, 1.0e3, 3.0e2, 1.0, 1.0
S = np.linspace(0.0, L, 201)


def rotating_rod(omega):
    """``(eps, d eps / ds)`` of the steady rotating rod ``EA u'' + rho A Omega^2 (R + s + u)
    = 0``, ``u(0) = 0``, ``u'(L) = 0``."""
    k = omega * np.sqrt(RHO / EA)
    b = (1.0 + R * k * np.sin(k * L)) / (k * np.cos(k * L))
    return (-1.0 - R * k * np.sin(k * S) + b * k * np.cos(k * S),
            -R * k * k * np.cos(k * S) - b * k * k * np.sin(k * S))


def euler_load():
    """``gamma, gamma', theta', theta''`` of the beam at rest under the Euler load of a unit
    hub acceleration (``-rho A (R + s)`` per length, the distributed moment ``-rho I``):
    ``kGA gamma = -n(s)``, ``EI theta' = -int_s^L (n + rho I)``."""
    n = RHO * (R * (L - S) + 0.5 * (L * L - S * S))
    n1 = RHO * (R * (L - S) ** 2 / 2 + (L * L * (L - S) - (L**3 - S**3) / 3) / 2)
    return -n / KGA, RHO * (R + S) / KGA, -(n1 + RHO_I * (L - S)) / EI, (n + RHO_I) / EI


def static_errors(trials, discretization="sdsm"):
    """Largest errors over the beam, relative to the largest exact value, of eps, eps'
    (steady rotation at 0.8 of the critical speed) and gamma, gamma', theta', theta'' (the
    Euler load), and the computed eps'(0)."""
    omega = 0.8 * np.sqrt(EA / RHO) / L
    b = TimoshenkoBeam("b", L, RHO, RHO_I, EA, KGA, EI, R, Affine(omega), trials=trials,
                       plane="chordwise", discretization=discretization)
    _, _, K, F = b.matrices(omega)
    steady = b.fields(np.linalg.solve(K, F), S / L)
    _, _, (K0, *_), (_, F1) = b.blocks()
    loaded = b.fields(np.linalg.solve(K0, F1), S / L)

    def err(got, exact):
        return np.abs(got - exact).max() / np.abs(exact).max()

    eps, deps = rotating_rod(omega)
    gam, dgam, curv, dcurv = euler_load()
    return (np.array([err(steady["axial_strain"], eps),
                      err(steady["axial_strain_gradient"], deps),
                      err(loaded["shear_strain"], gam), err(loaded["shear_strain_gradient"], dgam),
                      err(loaded["curvature"], curv), err(loaded["curvature_gradient"], dcurv)]),
            steady["axial_strain_gradient"][0], deps[0])


def test_strains_and_derivatives_converge_uniformly():
    """Largest errors of the strains and their first derivatives along the whole beam (ends
    included) fall with the trial count N: eps like N^-4, eps' like N^-3, the curvature
    (bending moment) like N^-3 and its derivative like N^-2 (measured over 8 -> 16: 3.8, 2.9,
    2.9, 1.96); gamma, quadratic here, is exact to round-off."""
    e8, *_ = static_errors(8)
    e16, *_ = static_errors(16)
    rates = np.log(e8 / e16) / np.log(2.0)
    assert rates[0] > 3.5 and rates[1] > 2.7 and rates[4] > 2.7 and rates[5] > 1.8
    assert e16[2] < 1e-10 and e16[3] < 1e-9
    assert np.all(e16[[0, 1, 4, 5]] < [2e-8, 3e-6, 3e-6, 3e-4])


def test_assumed_modes_strains_are_inaccurate():
    """The assumed-modes option (theta: sin((2j-1) pi xi / 2), eps and gamma:
    cos((2j-1) pi xi / 2)) forces eps'(0) = gamma'(0) = 0: the root strain gradient (exact
    -R k^2 = -0.64 1/m) comes out 0 at any N, eps' and gamma' errors stay at 37 % and 50 %,
    and the strains converge only like N^-1 (16 trials: eps 0.6 %, gamma 0.8 %, curvature
    2.3 %; 32 trials: 0.3 %, 0.4 %, 1.1 %), where SDSM at 16 trials has eps to 9e-9, gamma to
    round-off and the root gradient eps'(0) to 4e-6."""
    for n in (4, 16):
        e, root, exact_root = static_errors(n, "assumed_modes")
        assert abs(root) < 1e-12 and abs(exact_root + 0.64) < 1e-12
        assert e[1] > 0.35 and e[3] > 0.45 and e[5] > 0.9
    e8, *_ = static_errors(8, "assumed_modes")
    e16, *_ = static_errors(16, "assumed_modes")
    assert np.all(np.abs(e8[[0, 2, 4]] / e16[[0, 2, 4]] - 2.0) < 0.1)  # N^-1
    sdsm16, root, exact_root = static_errors(16)
    assert abs(root / exact_root - 1.0) < 1e-5 and sdsm16[0] < 1e-7


@pytest.mark.parametrize("plane", ["flapwise", "chordwise"])
def test_axial_critical_speed_is_the_first_axial_frequency(plane):
    """The axial softening -rho A Omega^2 X^2 has the form of the axial kinetic energy, so with
    a shear-stiff beam (kGA = 1e7) the linearized beam diverges when Omega reaches the first
    axial frequency of the rod at rest, (pi / 2) sqrt(EA / rho A) / L; the stiffness is
    positive definite just below and not just above."""
    b = TimoshenkoBeam("b", 1.0, 1.0, 1e-3, 1e5, 1e7, 1.0, 0.0, Affine(0.0), trials=12,
                       plane=plane)
    oc = b.critical_speed()
    assert abs(oc / (0.5 * np.pi * np.sqrt(1e5)) - 1.0) < 1e-9
    assert np.linalg.eigvalsh(b.matrices(1.001 * oc)[2])[0] < 0.0
    assert np.linalg.eigvalsh(b.matrices(0.999 * oc)[2])[0] > 0.0


def tension_shear_critical_speed(rho, rho_i, kga, ei, length):
    """The flapwise critical speed of the tension-shear (Haringx) instability, independently:
    with gamma eliminated pointwise (gamma = -Omega^2 n theta / kGA, the minimum of
    kGA gamma^2 + 2 Omega^2 n theta gamma) the stiffness of theta is the Sturm-Liouville form
    EI theta'^2 + q theta^2, q = Omega^2 [n (1 - Omega^2 n / kGA) - rho I]; it is lost at the
    first Omega at which EI theta'' = q theta, theta(0) = 0, theta'(0) = 1 reaches theta'(L) = 0
    (shooting with DOP853 to 1e-12, Brent's method on Omega)."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    def tip_slope(om):
        def rhs(s, y):
            n = rho * 0.5 * (length**2 - s * s)
            return [y[1], om * om * (n * (1.0 - om * om * n / kga) - rho_i) * y[0] / ei]
        return solve_ivp(rhs, (0.0, length), [0.0, 1.0], method="DOP853", rtol=1e-12,
                         atol=1e-14).y[1, -1]

    # a scan about the EI = 0 value sqrt(kGA / n(0)), in steps well below the spacing of
    # the roots of theta'(L)
    grid = np.sqrt(kga / (0.5 * rho * length**2)) * np.linspace(0.5, 1.5, 6)
    vals = [tip_slope(om) for om in grid]
    i = next(i for i in range(grid.size - 1) if vals[i] > 0.0 >= vals[i + 1])
    return brentq(tip_slope, grid[i], grid[i + 1], xtol=1e-13)


def test_tension_shear_critical_speed():
    """With the shear stiffness of a real section (kGA = EA / 3 here, kGA / EA ~ 0.3-0.4 for
    metals) the first instability is not axial: the exact kinematics give the prestress term
    n (theta^2 + 2 theta gamma), indefinite in (theta, gamma), so the beam loses stability when
    the root axial force Omega^2 n(0) approaches kGA (EI = 0: exactly sqrt(kGA / n(0)) = 25.8
    rad/s; EI = 1: 27.85 rad/s) far below the axial divergence (497 rad/s); the linearized
    critical speed agrees with the shooting reference to 1e-9 at 12 trials."""
    b = thick(12)
    exact = tension_shear_critical_speed(1.0, 1e-3, 1.0 / 3e-3, 1.0, 1.0)
    assert 25.82 < exact < 0.1 * 0.5 * np.pi * np.sqrt(1e5)
    assert abs(b.critical_speed() / exact - 1.0) < 1e-9


def test_matrices_structure():
    """M and K symmetric (M positive definite), G skew-symmetric and proportional to Omega;
    the Euler terms (alpha) only chordwise."""
    b = thick(6, "chordwise")
    M, G, K, F = b.matrices(3.0, 0.0)
    assert np.abs(M - M.T).max() < 1e-14 * np.abs(M).max()
    assert np.abs(G + G.T).max() == 0.0 and np.abs(G).max() > 0.0
    assert np.abs(K - K.T).max() < 1e-13 * np.abs(K).max()
    assert np.linalg.eigvalsh(M)[0] > 0.0
    _, _, Ka, Fa = b.matrices(3.0, 2.0)
    assert np.abs(Ka - K).max() > 0.0 and np.abs(Fa - F).max() > 0.0
    f = thick(6, "flapwise")
    _, Gf, Kf, Ff = f.matrices(3.0, 2.0)
    assert not np.any(Gf) and np.array_equal(Kf, f.matrices(3.0, 0.0)[2])


def axial_share(b, omega, count=5):
    """The lowest ``count`` frequencies [Hz] about steady rotation at ``omega`` and the axial
    share of each mode's kinetic energy, ``x^H M_X x / x^H M x`` (``M_X = rho A int X^T X``),
    from the gyroscopic eigenproblem (complex modes); the three mass parts add up to M."""
    M, G, K, _ = b.matrices(omega)
    n = M.shape[0]
    lam, V = scipy.linalg.eig(np.block([[np.zeros((n, n)), np.eye(n)], [-K, -G]]),
                              np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]]))
    keep = lam.imag > 0.0
    order = np.argsort(lam.imag[keep])[:count]
    lam, V = lam[keep][order], V[:n, keep][:, order]
    assert np.abs(sum(b.mass_parts().values()) - M).max() < 1e-14 * np.abs(M).max()
    X = b.mass_parts()["axial"]
    share = np.real(np.einsum("ik,ij,jk->k", V.conj(), X, V)
                    / np.einsum("ik,ij,jk->k", V.conj(), M, V))
    return lam.imag / (2.0 * np.pi), share


def strip(plane):
    """The polyurethane strip of cases/rotating_strip_veering.yaml (slenderness 69)."""
    return TimoshenkoBeam("strip", 1.0, 3.0, 6.25e-4, 62500.0, 17477.6, 13.0208, 0.1,
                          Affine(0.0), trials=8, plane=plane)


def test_chordwise_veering_and_flapwise_crossing():
    """Third bending and first axial mode of a thick strip, hub speed 40 to 60 rad/s:
    chordwise the Coriolis coupling makes them veer (the gap never falls below 0.35 Hz,
    measured 0.375 Hz at 50 rad/s, while the shapes are exchanged: the axial share of mode 3
    goes from 0.2 % to 80 %, of mode 4 from 89 % to 0.4 %); flapwise the two are uncoupled
    (axial shares exactly 0 and 1) and cross between 42 and 44 rad/s."""
    chord = strip("chordwise")
    gaps = []
    for om in np.arange(40.0, 60.5, 1.0):
        f, _ = axial_share(chord, om)
        gaps.append(f[3] - f[2])
    assert min(gaps) > 0.35 and np.argmin(gaps) == 10  # the closest approach at 50 rad/s
    _, low = axial_share(chord, 40.0)
    _, high = axial_share(chord, 60.0)
    assert low[2] < 0.01 and low[3] > 0.85 and high[2] > 0.75 and high[3] < 0.01
    flap = strip("flapwise")
    (f42, s42), (f44, s44) = axial_share(flap, 42.0), axial_share(flap, 44.0)
    assert np.allclose(s42[2:4], [0.0, 1.0], atol=1e-10)
    assert np.allclose(s44[2:4], [1.0, 0.0], atol=1e-10)
