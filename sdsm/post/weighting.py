"""Frequency weightings of ISO 2631-1:1997 (Annex A) and ISO 8041, from their defining
transfer functions.

Each weighting is the product of up to four analog factors in ``s = j omega``
(``omega_i = 2 pi f_i``)::

    band limiting, high-pass   Hh(s) = s^2 / (s^2 + omega1 s / Q1 + omega1^2)
    band limiting, low-pass    Hl(s) = omega2^2 / (s^2 + omega2 s / Q2 + omega2^2)
    a-v transition             Ht(s) = (1 + s / omega3) / (1 + s / (Q4 omega4) + s^2 / omega4^2)
    upward step                Hs(s) = (1 + s / (Q5 omega5) + s^2 / omega5^2)
                                       / (1 + s / (Q6 omega6) + s^2 / omega6^2) (omega5 / omega6)^2

with ``Q1 = Q2 = 1/sqrt(2)`` (second-order Butterworth) and the overall gain ``K``. The upward
step tends to 1 at high and to ``(f5/f6)^2`` at low frequency. The parameters (ISO 2631-1
Table A.2, the same in ISO 8041) are in :data:`PARAMETERS`; ``None`` means the factor is absent
(``f = infinity`` in the standard).
"""
from __future__ import annotations

import math

import numpy as np
import scipy.signal

_Q_BUTTER = 1.0 / math.sqrt(2.0)

#: ISO 2631-1 Table A.2 parameters [Hz] and quality factors; ``None``: factor absent.
#: Wk: vertical (z) whole-body, Wd: horizontal (x, y) whole-body, Wc: seat-back x,
#: We: rotational, Wb: vertical, railway (ISO 2631-4 / BS 6841).
PARAMETERS = {
    "Wk": dict(f1=0.4, f2=100.0, f3=12.5, f4=12.5, Q4=0.63, f5=2.37, Q5=0.91, f6=3.35, Q6=0.91,
               K=1.0),
    "Wd": dict(f1=0.4, f2=100.0, f3=2.0, f4=2.0, Q4=0.63, f5=None, Q5=None, f6=None, Q6=None,
               K=1.0),
    "Wc": dict(f1=0.4, f2=100.0, f3=8.0, f4=8.0, Q4=0.63, f5=None, Q5=None, f6=None, Q6=None,
               K=1.0),
    "We": dict(f1=0.4, f2=100.0, f3=1.0, f4=1.0, Q4=0.63, f5=None, Q5=None, f6=None, Q6=None,
               K=1.0),
    "Wb": dict(f1=0.4, f2=100.0, f3=16.0, f4=16.0, Q4=0.55, f5=2.5, Q5=0.9, f6=4.0, Q6=0.95,
               K=1.024),
}


def _parameters(name: str) -> dict:
    try:
        return PARAMETERS[name]
    except KeyError:
        raise ValueError(f"unknown frequency weighting {name!r}; known: "
                         f"{', '.join(PARAMETERS)}") from None


def analog_sections(name: str, warp=None, band_limit: bool = True
                    ) -> list[tuple[np.ndarray, np.ndarray]]:
    """The analog factors of a weighting as ``(b, a)`` polynomials in ``s`` (highest power first,
    each of length 3).

    Parameters
    ----------
    name : str
        A key of :data:`PARAMETERS` (``"Wk"``, ``"Wd"``, ...).
    warp : callable, optional
        Maps each characteristic circular frequency ``omega_i`` [rad/s] before use (the
        bilinear pre-warping of :func:`weighting_sos`); identity by default.
    band_limit : bool
        Include the high-frequency band limit (the low-pass at ``f2``).

    Returns
    -------
    list of (ndarray, ndarray)
        High-pass, low-pass, a-v transition and (when present) upward step; the gain ``K`` is
        included in the first factor.
    """
    p = _parameters(name)
    w = (lambda f: warp(2.0 * math.pi * f)) if warp else (lambda f: 2.0 * math.pi * f)
    w1, w2, w3, w4 = w(p["f1"]), w(p["f2"]), w(p["f3"]), w(p["f4"])
    sections = [
        (p["K"] * np.array([1.0, 0.0, 0.0]), np.array([1.0, w1 / _Q_BUTTER, w1 * w1])),
        (np.array([0.0, 0.0, w2 * w2]), np.array([1.0, w2 / _Q_BUTTER, w2 * w2])),
        (np.array([0.0, 1.0 / w3, 1.0]), np.array([1.0 / w4**2, 1.0 / (p["Q4"] * w4), 1.0])),
    ]
    if not band_limit:
        del sections[1]
    if p["f5"] is not None:
        w5, w6 = w(p["f5"]), w(p["f6"])
        g = (w5 / w6) ** 2
        sections.append((g * np.array([1.0 / w5**2, 1.0 / (p["Q5"] * w5), 1.0]),
                         np.array([1.0 / w6**2, 1.0 / (p["Q6"] * w6), 1.0])))
    return sections


def weighting_response(name: str, f, band_limit: bool = True) -> np.ndarray:
    """Magnitude ``|H(j 2 pi f)|`` of the analog weighting (ISO 2631-1 Annex A).

    Parameters
    ----------
    name : str
        Weighting name (``"Wk"``, ``"Wd"``, ...; see :data:`PARAMETERS`).
    f : array_like
        Frequencies [Hz], >= 0.
    band_limit : bool
        Include the high-frequency band limit (low-pass at ``f2``).

    Returns
    -------
    ndarray
        The weighting factor (dimensionless), shape of ``f``.
    """
    s = 2j * math.pi * np.asarray(f, dtype=float)
    h = np.ones_like(s)
    for b, a in analog_sections(name, band_limit=band_limit):
        h = h * np.polyval(b, s) / np.polyval(a, s)
    return np.abs(h)


def weighting_sos(name: str, fs: float, band_limit: bool | None = None) -> np.ndarray:
    """Digital weighting filter as second-order sections (bilinear transform, pre-warped).

    Every characteristic frequency ``omega_i`` is pre-warped to ``2 fs tan(omega_i / (2 fs))``
    before the bilinear transform ``s = 2 fs (z - 1) / (z + 1)``, so each factor keeps its
    corner frequencies exactly; the digital magnitude follows the analog one closely well below
    the Nyquist frequency (for Wk and Wd: within 1 % over 0.5-20 Hz at ``fs = 1000 Hz``, within
    3 % over 0.5-5 Hz at ``fs = 50 Hz`` without the band limit).

    Parameters
    ----------
    name : str
        Weighting name (see :data:`PARAMETERS`).
    fs : float
        Sampling frequency [Hz]; with the band limit it must exceed ``2 f2`` (200 Hz).
    band_limit : bool, optional
        Include the high-frequency band limit (low-pass at ``f2 = 100 Hz``). Default: when
        ``fs > 2 f2``; below that the band limit lies beyond the Nyquist frequency and is left
        out (a sampled result holds nothing above ``fs / 2``; the digital response then follows
        the analog weighting without its band limit, closely well below ``fs / 2``).

    Returns
    -------
    ndarray
        ``(n_sections, 6)`` array for :func:`scipy.signal.sosfilt`.
    """
    fs = float(fs)
    p = _parameters(name)
    if not (math.isfinite(fs) and fs > 2.0 * max(p["f1"], p["f3"], p["f4"], p["f5"] or 0.0,
                                                  p["f6"] or 0.0)):
        raise ValueError(f"sampling frequency {fs} Hz is too low for {name}")
    band_limit = fs > 2.0 * p["f2"] if band_limit is None else band_limit
    if band_limit and fs <= 2.0 * p["f2"]:
        raise ValueError(f"sampling frequency must be > {2.0 * p['f2']:g} Hz for {name} with "
                         f"its band limit, got {fs}")
    warp = lambda omega: 2.0 * fs * math.tan(omega / (2.0 * fs))  # noqa: E731
    rows = []
    for b, a in analog_sections(name, warp=warp, band_limit=band_limit):
        bz, az = scipy.signal.bilinear(b, a, fs=fs)
        bz, az = np.pad(bz, (3 - bz.size, 0)), np.pad(az, (3 - az.size, 0))
        rows.append(np.concatenate([bz / az[0], az / az[0]]))
    return np.array(rows)


def apply_weighting(a, fs: float, name: str, axis: int = -1,
                    band_limit: bool | None = None) -> np.ndarray:
    """Frequency-weighted acceleration: ``a`` filtered with :func:`weighting_sos` (causal, from
    rest, :func:`scipy.signal.sosfilt`).

    Parameters
    ----------
    a : array_like
        Acceleration samples [m/s^2] at the uniform rate ``fs``.
    fs : float
        Sampling frequency [Hz].
    name : str
        Weighting name: ``"Wk"`` vertical, ``"Wd"`` horizontal (ISO 2631-1, ISO 18738-1).
    axis : int
        Time axis of ``a``.
    band_limit : bool, optional
        See :func:`weighting_sos`.

    Returns
    -------
    ndarray
        Weighted acceleration [m/s^2], shape of ``a``.
    """
    return scipy.signal.sosfilt(weighting_sos(name, fs, band_limit), np.asarray(a, dtype=float),
                                axis=axis)
