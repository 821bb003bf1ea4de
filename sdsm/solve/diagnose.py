"""Where a numerical failure happened: the component coordinates it shows in.

The integrators raise :class:`~sdsm.errors.PhysicsError` with the time; :func:`locate` (called
by :func:`sdsm.solve.integrate.run` with the model and the output rows computed so far) adds
the component and the quantity when they can be told cheaply, and sets ``component``:

- a state that became non-finite (``quantity`` ``"state"``, with the ``state`` ``[z, z']``
  when the integrator kept it): the component coordinates (``model.labels``, through the
  reduction ``Q = T z``) whose displacement or velocity is non-finite; when all are, or the
  state is not known, the coordinate with the largest displacement at the last finite output;
- an integrator failure (``quantity`` ``"integrator"``): that largest coordinate too;
- otherwise, a mass matrix that is not positive definite at the time of the error: the
  coordinate its most negative direction is largest in.
"""
from __future__ import annotations

import numpy as np

LISTED = 4  # coordinates named in a message, then "and N more"


def locate(exc, model, times, history) -> None:
    """Add the component and quantity to ``exc`` when known (message, ``component``); a
    diagnosis that cannot be made leaves ``exc`` as it is."""
    if getattr(exc, "component", None) is not None or getattr(exc, "located", False):
        return
    try:
        where, component = _where(exc, model, np.asarray(times), np.asarray(history))
    except Exception:  # noqa: BLE001 - the diagnosis never hides the error itself
        return
    if not where:
        return
    message = f"{str(exc).rstrip('.')}; {where}"
    exc.args, exc.detail, exc.located = (message,), message, True
    exc.component = component


def _where(exc, model, times, history) -> tuple[str, str | None]:
    quantity = getattr(exc, "quantity", None)
    if quantity == "state":
        state = getattr(exc, "state", None)
        if state is not None:
            text, component = non_finite(model, np.asarray(state, dtype=float))
            if text:
                return text, component
        return largest(model, times, history)
    if quantity == "integrator":
        return largest(model, times, history)
    if exc.time is None:
        return "", None
    return indefinite_mass(model, float(exc.time))


def _dofs(model, reduced: np.ndarray) -> np.ndarray:
    """Which component coordinates the reduced coordinates flagged in ``reduced`` feed."""
    T = np.abs(model.reduction.T)
    scale = T.max(axis=0, initial=0.0)
    feeds = T > 1e-12 * np.where(scale > 0.0, scale, 1.0)
    return (feeds.astype(np.int64) @ reduced.astype(np.int64)) > 0


def _component(label: str) -> str:
    return label.rsplit(".", 1)[0]


def _names(labels) -> str:
    shown = ", ".join(labels[:LISTED])
    return shown + (f" and {len(labels) - LISTED} more" if len(labels) > LISTED else "")


def non_finite(model, state: np.ndarray) -> tuple[str, str | None]:
    """``'non-finite displacement of car.lateral (component car)'`` for the component
    coordinates whose displacement or velocity is not finite in ``state = [z, z', ...]``; ''
    when every coordinate that is not held fixed is, in one or the other (nothing to tell them
    apart: a NaN spreads to every coupled coordinate within a step, through the mass matrix
    solve)."""
    n, labels = model.n, list(model.labels)
    fed = _dofs(model, np.ones(n, dtype=bool))  # the coordinates that are not held fixed
    parts, components, seen = [], [], np.zeros(len(labels), dtype=bool)
    for name, part in (("displacement", state[:n]), ("velocity", state[n:2 * n])):
        bad = _dofs(model, ~np.isfinite(part))
        seen |= bad
        chosen = [labels[i] for i in np.flatnonzero(bad)]
        if chosen:
            parts.append(f"{name} of {_names(chosen)}")
        for c in chosen:
            if _component(c) not in components:
                components.append(_component(c))
    if not parts or np.all(seen[fed]):
        return "", None
    return (f"non-finite {' and '.join(parts)} (component{'s' if len(components) > 1 else ''} "
            f"{', '.join(components)})", components[0] if len(components) == 1 else None)


def largest(model, times, history) -> tuple[str, str | None]:
    """The component coordinate with the largest displacement at the last finite output."""
    from sdsm.assembly.coordinates import coordinate_units

    n = model.n
    finite = np.flatnonzero(np.all(np.isfinite(history[:, :2 * n]), axis=1))
    if finite.size == 0:
        return "", None
    k = int(finite[-1])
    q = model.reduction.T @ history[k, :n]
    i = int(np.argmax(np.abs(q)))
    label = model.labels[i]
    unit = coordinate_units(model)[i]
    return (f"the largest displacement at the last finite output (t = {times[k]:.6g} s): "
            f"{label} = {q[i]:.4g} {unit} (component {_component(label)})", _component(label))


def indefinite_mass(model, t: float) -> tuple[str, str | None]:
    """The coordinate the mass matrix at ``t`` is not positive along ('' when it is)."""
    M = model.matrices(t)[0]
    w, V = np.linalg.eigh(0.5 * (M + M.T))
    if w.size == 0 or w[0] > 1e-14 * max(abs(w[-1]), 1e-300):
        return "", None
    q = model.reduction.T @ V[:, 0]
    i = int(np.argmax(np.abs(q)))
    label = model.labels[i]
    return (f"the mass matrix has eigenvalue {w[0]:.4g} along a direction largest in {label} "
            f"(component {_component(label)})", _component(label))


__all__ = ["indefinite_mass", "largest", "locate", "non_finite"]
