"""Traction at a traction sheave.

Traction (EN 81-20 with the traction calculation of EN 81-50, formerly EN 81-1:1998 Annex M;
clause numbers differ between editions): with the rope tensions ``T1 >= T2`` on the two sides
of a traction sheave, the rope does not slip while ::

    T1 / T2 <= exp(f alpha)

(Euler-Eytelwein), ``alpha`` the wrap angle [rad] and ``f`` the friction factor of the groove,
derived from the rope-groove friction coefficient ``mu`` (EN 81-50: ``mu = 0.1`` for car
loading, ``0.1 / (1 + v / 10)`` for emergency braking with the rope speed ``v`` [m/s], ``0.2``
for the car stalled) by the groove shape (angles in radians)::

    semicircular / undercut  f = mu 4 (cos(gamma/2) - sin(beta/2))
                                   / (pi - beta - gamma - sin(beta) + sin(gamma))
    V-groove, hardened       f = mu / sin(gamma/2)
    V-groove, not hardened   f = mu 4 (1 - sin(beta/2)) / (pi - beta - sin(beta))

with ``gamma`` the groove (seat) angle and ``beta`` the undercut angle (``beta = 0``: a
semicircular groove without undercut, ``f = 4 mu / pi`` for ``gamma = 0``).

The standard checks car loading and emergency braking against ``T1/T2 <= exp(f alpha)``
(:func:`traction_margin` ``holds``) and the stalled car against the reverse inequality (the
rope must slip on the sheave when the car or counterweight is held: ``holds`` False wanted).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

GROOVES = ("semicircular", "undercut", "v_hardened", "v_undercut")


class TractionError(ValueError):
    """Traction inputs are invalid (unknown groove, angles out of range, non-finite values)."""


def friction_coefficient(condition: str = "loading", rope_speed: float = 0.0) -> float:
    """Rope-groove friction coefficient ``mu`` of EN 81-50 for a design condition.

    Parameters
    ----------
    condition : {"loading", "emergency_braking", "stalled"}
        Car loading (0.1), emergency braking (``0.1 / (1 + v/10)``), car stalled (0.2).
    rope_speed : float
        Rope speed at the rated car speed [m/s] (emergency braking only).
    """
    if condition == "loading":
        return 0.1
    if condition == "emergency_braking":
        return 0.1 / (1.0 + abs(rope_speed) / 10.0)
    if condition == "stalled":
        return 0.2
    raise TractionError(f"unknown traction condition {condition!r}; known: loading, "
                        f"emergency_braking, stalled")


def friction_from_groove(groove: str, angle: float, mu: float = 0.1, *,
                         seat_angle: float = 0.0) -> float:
    """Friction factor ``f`` of a sheave groove (EN 81-50 5.11.2, formulas in the module doc).

    Parameters
    ----------
    groove : {"semicircular", "undercut", "v_hardened", "v_undercut"}
        Groove type.
    angle : float
        [rad] ``semicircular``: the groove (seat) angle ``gamma`` (no undercut);
        ``undercut``: the undercut angle ``beta`` (seat angle ``seat_angle``);
        ``v_hardened``: the V angle ``gamma``; ``v_undercut`` (V-groove not hardened, with
        undercut): the undercut angle ``beta``.
    mu : float
        Friction coefficient (:func:`friction_coefficient`), > 0.
    seat_angle : float
        ``gamma`` [rad] of an ``undercut`` groove.
    """
    if not (math.isfinite(mu) and mu > 0.0):
        raise TractionError(f"friction coefficient must be > 0, got {mu}")
    if groove == "v_hardened":
        if not 0.0 < angle < math.pi:
            raise TractionError(f"V-groove angle must be in (0, pi) rad, got {angle}")
        return mu / math.sin(angle / 2.0)
    if groove in ("semicircular", "undercut", "v_undercut"):
        beta, gamma = (0.0, angle) if groove == "semicircular" else (
            angle, seat_angle if groove == "undercut" else 0.0)
        den = math.pi - beta - gamma - math.sin(beta) + math.sin(gamma)
        if not (0.0 <= beta < math.pi and 0.0 <= gamma < math.pi and den > 0.0):
            raise TractionError(f"groove angles out of range: undercut {beta}, seat {gamma} rad")
        return mu * 4.0 * (math.cos(gamma / 2.0) - math.sin(beta / 2.0)) / den
    raise TractionError(f"unknown groove type {groove!r}; known: {', '.join(GROOVES)}")


def traction_limit(friction: float, wrap_angle: float) -> float:
    """Largest tension ratio without slip, ``exp(f alpha)`` (``alpha`` [rad], both > 0)."""
    if not (math.isfinite(friction) and friction > 0 and math.isfinite(wrap_angle)
            and wrap_angle > 0):
        raise TractionError(f"friction factor and wrap angle must be > 0, got {friction}, "
                            f"{wrap_angle}")
    return math.exp(friction * wrap_angle)


def traction_ratio(t1, t2) -> np.ndarray:
    """Ratio of the larger to the smaller of the two rope tensions at each instant.

    Parameters
    ----------
    t1, t2 : array_like
        Tensions [N] on the two sides of the sheave over time, same shape.

    Returns
    -------
    ndarray
        ``max(t1, t2) / min(t1, t2)``; ``inf`` where the smaller tension is <= 0 (a slack
        rope has no traction).
    """
    t1, t2 = np.asarray(t1, dtype=float), np.asarray(t2, dtype=float)
    if t1.shape != t2.shape:
        raise TractionError(f"tension histories differ in shape: {t1.shape}, {t2.shape}")
    hi, lo = np.maximum(t1, t2), np.minimum(t1, t2)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(lo > 0.0, hi / np.where(lo > 0.0, lo, 1.0), np.inf)


@dataclass(frozen=True)
class TractionCheck:
    """Traction over a trip: ``margin = 1 - ratio / limit`` (> 0: holds, < 0: slips)."""

    ratio: np.ndarray
    limit: float
    margin: np.ndarray
    worst_index: int
    worst_time: float | None
    worst_margin: float
    holds: bool


def traction_margin(t1, t2, friction: float, wrap_angle: float, time=None) -> TractionCheck:
    """Traction margin over time and the worst instant.

    Parameters
    ----------
    t1, t2 : array_like
        Tensions [N] on the two sides of the sheave, shape ``(nt,)``.
    friction : float
        Friction factor ``f`` (:func:`friction_from_groove`).
    wrap_angle : float
        Wrap angle ``alpha`` [rad].
    time : array_like, optional
        Times [s] for :attr:`TractionCheck.worst_time`.

    Returns
    -------
    TractionCheck
        ``holds`` is False when the ratio exceeds ``exp(f alpha)`` at any instant.
    """
    ratio = traction_ratio(t1, t2)
    limit = traction_limit(friction, wrap_angle)
    margin = 1.0 - ratio / limit
    k = int(np.argmin(margin))
    worst_time = None if time is None else float(np.asarray(time, dtype=float)[k])
    return TractionCheck(ratio, limit, margin, k, worst_time, float(margin[k]),
                         bool(np.all(margin >= 0.0)))
