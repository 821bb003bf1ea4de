"""Runtime interface of a motion law and the affine combination of laws.

A *law* is an immutable function of time that returns position, velocity, acceleration and
jerk (the four "rows") at once. Positions are in m (or rad; the law does not care), t in s.
"""
from __future__ import annotations

import abc
import functools
import math
from dataclasses import dataclass

import numpy as np

N_ROWS = 4
"""Number of rows returned by :meth:`Law.evaluate`: position, velocity, acceleration, jerk."""


def as_times(t: float | np.ndarray) -> np.ndarray:
    """Return ``t`` as a float array (0-d for a scalar) without copying when possible.

    Parameters
    ----------
    t : float or numpy.ndarray
        Time [s], scalar or array of any shape.

    Returns
    -------
    numpy.ndarray
        Float array of the same shape as ``t``.
    """
    return np.asarray(t, dtype=float)


def stack_rows(rows, shape: tuple[int, ...]) -> np.ndarray:
    """Stack rows (arrays or scalars) into one ``(len(rows),) + shape`` float array.

    Parameters
    ----------
    rows : sequence
        The rows, e.g. position, velocity, acceleration, jerk; each broadcastable to ``shape``.
    shape : tuple of int
        Shape of the time argument (``()`` for one instant).

    Returns
    -------
    numpy.ndarray
        New array of shape ``(len(rows),) + shape``.
    """
    if not shape:
        return np.array(rows, dtype=float)
    out = np.empty((len(rows),) + tuple(shape), dtype=float)
    for k, row in enumerate(rows):
        out[k] = row
    return out


def is_instant(t) -> bool:
    """Whether ``t`` is one instant given as a Python (or NumPy) float: the laws and the
    components then compute in plain floats, elsewhere elementwise on arrays. The two are the
    same IEEE operations, so an instant's values equal the array's values at that time."""
    return isinstance(t, float)


def shape_of(t) -> tuple[int, ...]:
    """``numpy.shape(t)``, without its conversion for one instant (``()``)."""
    return () if isinstance(t, float) else np.shape(t)


def _memo_instant(rows):
    """Remember the rows of the last instant: in one right-hand-side evaluation several
    components ask the same law for the same instant (tuples: nothing can change them)."""

    @functools.wraps(rows)
    def wrapper(self, t):
        if isinstance(t, float):
            memo = self.__dict__.get("_memo")
            if memo is not None and memo[0] == t:
                return memo[1]
            out = rows(self, t)
            self.__dict__["_memo"] = (t, out)  # immutable law: only the memo changes
            return out
        if isinstance(t, int) and not isinstance(t, bool):
            return wrapper(self, float(t))
        return rows(self, as_times(t))

    return wrapper


class Law(abc.ABC):
    """A prescribed motion: position and its first three time derivatives.

    Subclasses are immutable and define one function, :meth:`rows`: at one instant (a float:
    plain-float arithmetic, the per-step path) or at an array of times (the same operations
    elementwise, so each time's values equal the instant's). The last instant's rows are
    remembered. :meth:`evaluate` stacks them into one array.
    """

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if "rows" in cls.__dict__:
            cls.rows = _memo_instant(cls.__dict__["rows"])

    @abc.abstractmethod
    def rows(self, t: float | np.ndarray) -> tuple:
        """Position [m], velocity [m/s], acceleration [m/s^2] and jerk [m/s^3] at ``t`` [s]:
        four floats for one instant, four arrays of the shape of ``t`` otherwise."""

    def evaluate(self, t: float | np.ndarray) -> np.ndarray:
        """Position, velocity, acceleration and jerk at times ``t``.

        Parameters
        ----------
        t : float or numpy.ndarray
            Time [s].

        Returns
        -------
        numpy.ndarray
            Shape ``(4,) + np.shape(t)``: rows position [m], velocity [m/s],
            acceleration [m/s^2], jerk [m/s^3] (:meth:`rows` stacked).
        """
        if isinstance(t, int) and not isinstance(t, bool):
            t = float(t)
        elif not is_instant(t):
            t = as_times(t)
        return stack_rows(self.rows(t), shape_of(t))

    @property
    def domain(self) -> tuple[float, float]:
        """Time range [s] where the law is defined; ``(-inf, inf)`` unless overridden."""
        return (-math.inf, math.inf)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Sorted times [s] where the jerk (or a higher derivative) jumps; empty if none."""
        return ()


@dataclass(frozen=True)
class Affine(Law):
    """Affine combination ``offset + sum(scale * law)`` of laws.

    Parameters
    ----------
    offset : float
        Constant added to the position row only [m].
    terms : tuple of (float, Law)
        Pairs ``(scale, law)``; ``scale`` is dimensionless.

    Notes
    -----
    The domain is the intersection of the term domains (it may be empty, i.e. ``lo > hi``,
    which callers should check) and the breakpoints are the sorted union of the term
    breakpoints.
    """

    offset: float
    terms: tuple[tuple[float, Law], ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "offset", float(self.offset))
        terms = tuple((float(scale), law) for scale, law in self.terms)
        for _, law in terms:
            if not isinstance(law, Law):
                raise TypeError(f"Affine term must be a Law, got {type(law).__name__}")
        object.__setattr__(self, "terms", terms)

    def rows(self, t):
        """Combined rows ``0 + s_1 r_1 + s_2 r_2 + ...``, the offset added to the position
        last; see :meth:`Law.rows`."""
        p = v = a = j = 0.0 if isinstance(t, float) else np.zeros(np.shape(t))
        for scale, law in self.terms:
            r0, r1, r2, r3 = law.rows(t)
            p, v, a, j = p + scale * r0, v + scale * r1, a + scale * r2, j + scale * r3
        return (p + self.offset, v, a, j)

    @property
    def domain(self) -> tuple[float, float]:
        """Intersection of the term domains [s]."""
        lo, hi = -math.inf, math.inf
        for _, law in self.terms:
            law_lo, law_hi = law.domain
            lo, hi = max(lo, law_lo), min(hi, law_hi)
        return (lo, hi)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Sorted union of the term breakpoints [s]."""
        times = {b for _, law in self.terms for b in law.breakpoints}
        return tuple(sorted(times))
