"""Natural frequencies and mode shapes of the system frozen at one instant.

The frozen system has the lengths of time ``t`` held still: no length rate, material speed or
accelerations (so tensions are static). Its free vibration obeys ``K phi = omega^2 M phi`` on
the independent coordinates; both matrices are symmetric and ``M`` is positive definite.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdsm.assembly.model import Model
from sdsm.errors import BuildError


@dataclass(frozen=True)
class Modes:
    """``omega`` [rad/s] and ``frequency`` [Hz] ascending; ``shapes`` ``(count, n_Q)`` are the
    mode shapes in every component's generalized coordinates (mass-normalised in ``z``)."""

    time: float
    omega: np.ndarray
    shapes: np.ndarray
    labels: tuple[str, ...]
    units: tuple[str, ...] = ()
    """Unit of each coordinate (``m``, ``rad`` or ``1``: see :mod:`sdsm.assembly.coordinates`)."""

    @property
    def frequency(self) -> np.ndarray:
        return self.omega / (2.0 * np.pi)


def modes(model: Model, at: float | None = None, count: int | None = None) -> Modes:
    """Modal analysis at time ``at`` (default the start time); ``count`` default from the case.

    Raises :class:`BuildError` when the system has an unrestrained rigid-body motion (a zero
    eigenvalue) or is unstable (a negative one), naming the coordinate the mode moves most.
    """
    t = model.t_span[0] if at is None else float(at)
    count = count or model.meta.modes.count
    M, _, K, _ = model.matrices(t, frozen=True)
    K = 0.5 * (K + K.T)
    import scipy.linalg  # on first use: loading and validating cases do not need it

    w2, phi = scipy.linalg.eigh(K, 0.5 * (M + M.T))
    scale = max(np.abs(w2).max(), 1e-300)
    if w2[0] <= 1e-10 * scale:
        q = model.reduction.T @ phi[:, 0]
        if abs(w2[0]) <= 1e-10 * scale:
            _check_pinned_rotation(model, q, t)
        worst = model.labels[int(np.argmax(np.abs(q)))]
        kind = "an unrestrained rigid-body motion" if w2[0] > -1e-10 * scale else "an unstable mode"
        raise BuildError(f"modal analysis at t = {t:g} s: the system has {kind} "
                         f"(omega^2 = {w2[0]:.3g}), mostly in coordinate '{worst}'; "
                         "restrain it with a spring, support or fixed interface")
    count = min(count, w2.size)
    shapes = (model.reduction.T @ phi[:, :count]).T
    from sdsm.assembly.coordinates import coordinate_units

    return Modes(time=t, omega=np.sqrt(w2[:count]), shapes=shapes, labels=model.labels,
                 units=coordinate_units(model))


def _check_pinned_rotation(model: Model, q: np.ndarray, t: float) -> None:
    """The dedicated error for an unrestrained mode in which a rigid body turns about a beam
    end pinned to it (joined with its slope free): name the body, the beam end and the fix.
    A body's rotation counts when it moves its pinned point (``|theta| |e_ax|``, at least
    ``|theta|`` x 1 m) by a tenth of the mode's largest coordinate or more."""
    largest = np.abs(q).max()
    for body, point, end, lever in model.meta.pinned_beam_ends:
        label = f"{body}.rotation"
        if label not in model.labels:
            continue
        if abs(q[model.labels.index(label)]) * max(lever, 1.0) >= 0.1 * largest:
            raise BuildError(
                f"modal analysis at t = {t:g} s: rigid body '{body}' turns freely: beam end "
                f"'{end}' is joined to '{point}' with its slope free (a pin) and nothing else "
                f"restrains the rotation; clamp it with {{type: slope_join, point: {end}, "
                f"body: {point}}}, or add a guide shoe (spring) at another offset of '{body}'",
                key=("components", body))


def frequency_map(model: Model, times, count: int | None = None) -> np.ndarray:
    """Natural circular frequencies [rad/s] of the frozen configuration at each of ``times``:
    an array ``(len(times), count)``, row ``k`` equal to ``modes(model, at=times[k],
    count).omega`` (``count`` default from the case). How the frequencies of a travelling
    system drift as its lengths change (a frozen-time, quasi-static view of a time-varying
    system). Raises as :func:`modes` does at the first time where the system is not
    restrained."""
    times = np.atleast_1d(np.asarray(times, dtype=float))
    count = count or model.meta.modes.count
    rows = [modes(model, at=float(t), count=count).omega for t in times]
    width = min(len(r) for r in rows) if rows else 0
    return np.array([r[:width] for r in rows]).reshape(len(rows), width)
