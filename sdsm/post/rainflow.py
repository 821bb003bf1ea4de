"""Rainflow cycle counting, ASTM E1049-85 (reapproved 2017) section 5.4.4.

The history is first reduced to its reversals (peaks and valleys; the first and last samples
count as reversals, plateaus collapse to one point). Then the three-point method with half
cycles: with ``X`` the range between the newest two points on the stack and ``Y`` the range
between the two before it,

1. read the next reversal; when there is none, go to 6;
2. with fewer than three points, go to 1; form ``X`` and ``Y``;
3. if ``X < Y`` go to 1;
4. if ``Y`` contains the starting point ``S`` (the oldest point), go to 5; otherwise count
   ``Y`` as one cycle, discard its two points and go to 2;
5. count ``Y`` as one half cycle, discard its first point (``S`` moves on) and go to 2;
6. count every range left on the stack as one half cycle.
"""
from __future__ import annotations

import numpy as np


def reversals(x) -> np.ndarray:
    """Peaks and valleys of a history, with its first and last points.

    Parameters
    ----------
    x : array_like
        1-D history (for fatigue, a tension history [N]).

    Returns
    -------
    ndarray
        The reversal values in order; consecutive equal values count once.
    """
    x = np.asarray(x, dtype=float).ravel()
    if x.size == 0:
        return x
    x = x[np.concatenate([[True], np.diff(x) != 0.0])]
    if x.size < 3:
        return x
    d = np.diff(x)
    turn = np.flatnonzero(d[:-1] * d[1:] < 0.0) + 1
    return x[np.concatenate([[0], turn, [x.size - 1]])]


def rainflow(x, aggregate: bool = False) -> np.ndarray:
    """ASTM E1049-85 rainflow count of a history.

    Parameters
    ----------
    x : array_like
        1-D history (for example the tension [N] at one rope point over time).
    aggregate : bool
        Merge rows of equal range and mean (summing counts), sorted by range then mean.

    Returns
    -------
    ndarray
        ``(n, 3)`` rows ``(range, mean, count)``, ``count`` 1.0 (cycle) or 0.5 (half cycle),
        in counting order unless ``aggregate``.
    """
    rows, stack = [], []
    for point in reversals(x):
        stack.append(point)
        while len(stack) >= 3:
            a, b, c = stack[-3], stack[-2], stack[-1]
            if abs(c - b) < abs(b - a):
                break
            if len(stack) == 3:
                rows.append((abs(b - a), (a + b) / 2.0, 0.5))
                del stack[0]
            else:
                rows.append((abs(b - a), (a + b) / 2.0, 1.0))
                del stack[-3:-1]
    rows += [(abs(b - a), (a + b) / 2.0, 0.5) for a, b in zip(stack[:-1], stack[1:])]
    table = np.array(rows, dtype=float).reshape(-1, 3)
    if aggregate and table.size:
        keys, inverse = np.unique(table[:, :2], axis=0, return_inverse=True)
        counts = np.bincount(inverse.ravel(), weights=table[:, 2])
        table = np.column_stack([keys, counts])
    return table


def range_counts(table) -> dict[float, float]:
    """Total count per range of a rainflow table (``{range: count}``, ranges ascending)."""
    table = np.asarray(table, dtype=float).reshape(-1, 3)
    out: dict[float, float] = {}
    for r, _, n in table[np.argsort(table[:, 0], kind="stable")]:
        out[float(r)] = out.get(float(r), 0.0) + float(n)
    return out
