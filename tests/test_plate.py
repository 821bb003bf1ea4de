"""Rectangular membranes and Kirchhoff plates (sdsm.components.plate) against the exact
references of sdsm.reference.plates, and those references against published values.

Units: D = 1 N m, rho h = 1 kg/m^2, a = 1 m unless stated, so omega a^2 sqrt(rho h / D) is the
frequency parameter of Leissa's tables.
"""
import numpy as np
import pytest

from sdsm.components.plate import EDGE_NAMES, Edge, Plate, flexural_rigidity
from sdsm.reference.plates import (
    levy_frequencies, levy_modes, membrane_frequencies, simply_supported_plate_frequencies,
)

NU = 0.3
SSSF = ("simply_supported", "simply_supported", "simply_supported", "free")


def plate(edges, nx, ny, a=1.0, b=1.0, beam=None, **kw):
    spec = {name: Edge(kind) for name, kind in zip(EDGE_NAMES, edges)}
    if beam is not None:
        spec["yb"] = Edge("beam", *beam)
    return Plate(a=a, b=b, edges=spec, nx=nx, ny=ny, stiffness=kw.pop("stiffness", 1.0),
                 mass_per_area=kw.pop("mass_per_area", 1.0), poisson=NU, **kw)


# -- the references ------------------------------------------------------------------------

def test_levy_reference_matches_leissa_tables():
    # Leissa (1973), J. Sound Vib. 31, 257-293, square, nu = 0.3, printed to 5 digits
    sssf = [11.685, 27.756, 41.197, 59.066, 61.861, 90.294]
    sssc = [23.646, 51.674, 58.646, 86.135, 100.27, 113.23]
    got_f = levy_frequencies(1.0, 1.0, 1.0, 1.0, NU, 6)
    got_c = levy_frequencies(1.0, 1.0, 1.0, 1.0, NU, 6, clamped=True)
    assert np.abs(got_f / sssf - 1.0).max() < 5e-5
    assert np.abs(got_c / sssc - 1.0).max() < 5e-5


def test_levy_reference_edge_wave_limit():
    """A long strip's lowest mode is the free-edge (Konenkov) wave: omega^2 rho h / (D alpha^4)
    = (1 - nu)(3 nu - 1 + 2 sqrt(2 nu^2 - 2 nu + 1)), below alpha^2 where the determinant's
    second column turns hyperbolic."""
    k = levy_frequencies(1.0, 20.0, 1.0, 1.0, NU, 1)[0] / np.pi**2
    wave = np.sqrt((1 - NU) * (3 * NU - 1 + 2 * np.sqrt(2 * NU**2 - 2 * NU + 1)))
    assert k < 1.0 and abs(k / wave - 1.0) < 1e-4


@pytest.mark.parametrize("beam", [(0.0, 0.0), (1.0, 0.1), (10.0, 1.0)])
def test_levy_mode_meets_its_edge_conditions(beam):
    """The Levy mode shapes (used for the moment and shear references) satisfy the plate
    equation inside and every condition on y = 0 and y = b to round-off."""
    EI, m_b = beam
    for mode in levy_modes(1.0, 0.7, 1.0, 1.0, NU, 4, EI, m_b):
        a2, k2 = mode.alpha**2, mode.omega**2
        y = np.array([0.0, 0.3, 0.7])
        Y = [mode.Y(y, d) for d in range(4)]
        scale = max(np.abs(Y[2]).max(), np.abs(Y[3]).max() / mode.s1, 1.0)
        assert abs(Y[0][0]) + abs(Y[2][0]) < 1e-12 * scale
        assert abs(Y[2][2] - NU * a2 * Y[0][2]) < 1e-10 * scale
        beta = EI * a2**2 - m_b * k2
        assert abs(Y[3][2] - (2 - NU) * a2 * Y[1][2] - beta * Y[0][2]) < 1e-10 * scale * mode.s1
        # Y'''' = 2 alpha^2 Y'' - (alpha^4 - k^2) Y, checked by finite differences of Y''
        h = 1e-4
        d4 = (mode.Y(0.3 + h, 2) - 2 * mode.Y(0.3, 2) + mode.Y(0.3 - h, 2)) / h**2
        assert abs(d4 - 2 * a2 * Y[2][1] + (a2**2 - k2) * Y[0][1]) < 1e-5 * scale * mode.s1**2


# -- frequencies ----------------------------------------------------------------------------

def test_simply_supported_plate_is_exact():
    p = plate(("simply_supported",) * 4, 4, 4, a=1.3, b=0.9, stiffness=2.0, mass_per_area=3.0)
    ref = simply_supported_plate_frequencies(1.3, 0.9, 2.0, 3.0, 6)
    assert np.abs(p.modes(6)[0] / ref - 1.0).max() < 1e-9


def test_membrane_is_exact():
    p = plate(("fixed",) * 4, 4, 4, a=1.3, b=0.9, kind="membrane", stiffness=50.0,
              mass_per_area=2.0)
    ref = membrane_frequencies(1.3, 0.9, 50.0, 2.0, 6)
    assert np.abs(p.modes(6)[0] / ref - 1.0).max() < 1e-9


@pytest.mark.parametrize("ratio", [0.5, 1.0, 2.0])
def test_three_simply_supported_one_free_against_levy(ratio):
    """a / b = ratio; first six frequencies to 1e-6 with 4 x 12 internal sines (measured
    1.6e-7, 1.2e-8, 4.9e-10: the error falls like n_y^-9)."""
    b = 1.0 / ratio
    ref = levy_frequencies(1.0, b, 1.0, 1.0, NU, 6)
    err = np.abs(plate(SSSF, 4, 12, b=b).modes(6)[0] / ref - 1.0).max()
    assert err < 1e-6


def test_free_edge_at_x_gives_the_rotated_plate():
    """The same plate turned by 90 degrees (free edge x = a): the x-edge conditions."""
    p = plate(("simply_supported", "free", "simply_supported", "simply_supported"), 12, 4,
              a=0.5, b=1.0)
    ref = levy_frequencies(1.0, 0.5, 1.0, 1.0, NU, 6)
    assert np.abs(p.modes(6)[0] / ref - 1.0).max() < 1e-6


def test_clamped_edge_against_levy():
    ref = levy_frequencies(1.0, 1.0, 1.0, 1.0, NU, 6, clamped=True)
    p = plate(SSSF[:3] + ("clamped",), 6, 10)
    assert np.abs(p.modes(6)[0] / ref - 1.0).max() < 1e-6


@pytest.mark.parametrize("beam", [(1.0, 0.1), (10.0, 1.0), (0.1, 0.5)])
@pytest.mark.parametrize("ratio", [0.5, 2.0])
def test_edge_beam_against_levy(beam, ratio):
    """EI / (D a) and m_b / (rho h a) as given; measured errors 5e-8 or less with 4 x 8."""
    b = 1.0 / ratio
    ref = levy_frequencies(1.0, b, 1.0, 1.0, NU, 6, *beam)
    err = np.abs(plate(SSSF, 4, 8, b=b, beam=beam).modes(6)[0] / ref - 1.0).max()
    assert err < 1e-6


@pytest.mark.parametrize("edge, GJ", [("yb", 0.3), ("y0", 100.0)])
def test_edge_beam_with_torsion_against_levy(edge, GJ):
    """A beam with torsional stiffness GJ / (D a) on y = b (or, mirrored, on y = 0: the
    outward normal flips the sign of its twist term): first six frequencies to 1e-6
    (measured 2e-9 and 4e-10 with 4 x 12)."""
    ref = levy_frequencies(1.0, 0.8, 1.0, 1.0, NU, 6, 1.0, 0.1, beam_GJ=GJ)
    spec = {name: Edge("simply_supported") for name in EDGE_NAMES}
    spec[edge] = Edge("beam", 1.0, 0.1, GJ)
    p = Plate(a=1.0, b=0.8, edges=spec, nx=4, ny=12, stiffness=1.0, mass_per_area=1.0,
              poisson=NU)
    assert np.abs(p.modes(6)[0] / ref - 1.0).max() < 1e-6
    # and the torsion matters: without it the frequencies differ by more than 1e-3
    assert np.abs(levy_frequencies(1.0, 0.8, 1.0, 1.0, NU, 6, 1.0, 0.1) / ref - 1.0).max() > 1e-3


def test_free_plate_has_three_rigid_body_modes_and_free_membrane_one():
    w = plate(("free",) * 4, 4, 4).modes(4)[0]
    assert np.all(w[:3] < 1e-6 * w[3]) and w[3] > 1.0
    m = plate(("free",) * 4, 4, 4, kind="membrane").modes(2)[0]
    assert m[0] < 1e-6 * m[1] and abs(m[1] / np.pi - 1.0) < 1e-6  # cos(pi x), T = rho = 1 (measured 1.4e-7 with 4 x 4)


def test_assumed_modes_converge_in_frequency_only_slowly():
    """Beam modes in y: the first six frequencies converge (in energy) but slowly: 0.3 % error
    with 16 modes, where the method has 1e-9."""
    ref = levy_frequencies(1.0, 1.0, 1.0, 1.0, NU, 6)
    err = np.abs(plate(SSSF, 4, 16, discretization="assumed_modes").modes(6)[0] / ref - 1).max()
    assert 1e-3 < err < 5e-3


# -- moments and shear forces ----------------------------------------------------------------

GRID = np.linspace(0.0, 1.0, 41)


def _resultant_errors(p, mode, shape):
    """Largest errors of Mx, My and Vy over the plate and on the edge y = b, relative to the
    largest exact value over the plate, after scaling the computed shape to the exact one."""
    x, y = GRID * p.a, GRID * p.b
    w0 = mode.derivative(x, y)
    w = p.derivative(shape, x, y)
    got = p.resultants(shape * np.sum(w0 * w0) / np.sum(w * w0), x, y)
    d = {(i, j): mode.derivative(x, y, i, j) for i, j in ((2, 0), (0, 2), (2, 1), (0, 3))}
    exact = {"Mx": -(d[2, 0] + NU * d[0, 2]), "My": -(d[0, 2] + NU * d[2, 0]),
             "Vy": -(d[0, 3] + (2 - NU) * d[2, 1])}
    out = {}
    for key, ref in exact.items():
        scale = np.abs(ref).max()
        out[key] = np.abs(got[key] - ref).max() / scale
        out[key + "_edge"] = np.abs(got[key][:, -1] - ref[:, -1]).max() / scale
    return out


@pytest.mark.parametrize("beam", [None, (1.0, 0.1)])
def test_moments_and_shear_converge_uniformly(beam):
    """Third mode (m = 2): uniform errors of Mx, My and the effective shear Vy with
    n_y = 6, 12, 24; observed rates (measured: moments ~4, shear ~3; the free edge's My and Vy
    held to round-off, the beam edge's Vy converging with the rest)."""
    modes = levy_modes(1.0, 1.0, 1.0, 1.0, NU, 3, *(beam or ()))
    errors = []
    for ny in (6, 12, 24):
        p = plate(SSSF, 4, ny, beam=beam)
        errors.append(_resultant_errors(p, modes[2], p.modes(3)[1][2]))
    rate = {k: np.log(errors[0][k] / errors[-1][k]) / np.log(4.0) for k in ("Mx", "My", "Vy")}
    assert rate["Mx"] > 3.5 and rate["My"] > 3.5 and rate["Vy"] > 2.5, rate
    assert errors[-1]["Mx"] < 3e-6 and errors[-1]["My"] < 5e-5 and errors[-1]["Vy"] < 3e-4
    if beam is None:
        assert errors[-1]["My_edge"] < 1e-10 and errors[-1]["Vy_edge"] < 1e-10


def test_assumed_modes_miss_the_free_edge_moment_and_shear():
    """The beam modes have w_yy = w_yyy = 0 at y = b, so there My = -D nu w_xx and Vy does not
    vanish: the free edge's My error stays ~130 % and Vy's ~90 % of the largest exact value at
    any number of modes (8 and 16 here), against round-off for the method at 4 x 12."""
    mode = levy_modes(1.0, 1.0, 1.0, 1.0, NU, 1)[0]
    amm = [_resultant_errors(p, mode, p.modes(1)[1][0]) for p in
           (plate(SSSF, 4, ny, discretization="assumed_modes") for ny in (8, 16))]
    for e in amm:
        assert e["My_edge"] > 1.0 and e["Vy_edge"] > 0.5 and e["Mx_edge"] > 0.05
    p = plate(SSSF, 4, 12)
    ours = _resultant_errors(p, mode, p.modes(1)[1][0])
    assert ours["My_edge"] < 1e-10 and ours["Mx_edge"] < 1e-6


def test_flexural_rigidity():
    assert flexural_rigidity(12.0, 1.0, 0.0) == 1.0
    assert abs(flexural_rigidity(2.1e11, 0.01, 0.3) - 2.1e11 * 1e-6 / (12 * 0.91)) < 1e-6
