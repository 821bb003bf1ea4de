"""Convergence of the rotating Timoshenko beam (sdsm.components.timoshenko) with the trial
count, SDSM against assumed modes, and its Euler-Bernoulli limit against the rotating
cantilever, as tables.

    python tests/bench/timoshenko_convergence.py

Table 1: the largest errors along the whole beam (ends included), relative to the largest
exact value, of the axial strain and its gradient (steady rotation at 0.8 of the axial
critical speed, against the exact rotating rod) and of the shear strain, its gradient, the
curvature (bending moment / EI) and its gradient (the Euler load of a unit hub acceleration,
against its exact static solution), with the observed rate between successive trial counts.
Table 2: the first three frequencies' largest relative error against the rotating
Euler-Bernoulli cantilever (Frobenius series) at T = 0..12, hub radius 0 and L, flapwise and
chordwise, Richardson-extrapolated to zero slenderness, by trial count.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from test_timoshenko import beam, frequencies, static_errors  # noqa: E402
from sdsm.reference.rotating_beam import rotating_cantilever  # noqa: E402

NAMES = ("eps", "eps'", "gamma", "gamma'", "theta'", "theta''")


def strains() -> None:
    for method in ("sdsm", "assumed_modes"):
        print(f"\n{method}: largest error along the beam, relative (rate N^-p between rows)")
        print("| N | " + " | ".join(NAMES) + " |")
        print("|---|" + "---|" * len(NAMES))
        previous = None
        for n in (4, 8, 16, 32):
            e = static_errors(n, method)[0]
            cells = [f"{v:.2e}" for v in e]
            if previous is not None:
                with np.errstate(divide="ignore", invalid="ignore"):
                    rate = np.log(previous / e) / np.log(2.0)
                cells = [f"{c} (p {r:.2f})" if e[i] > 1e-8 else c
                         for i, (c, r) in enumerate(zip(cells, rate))]  # not round-off
            print(f"| {n} | " + " | ".join(cells) + " |")
            previous = e


def limit() -> None:
    print("\nEuler-Bernoulli limit: largest relative error of the first three frequencies, "
          "T = 0..12")
    print("| N | flapwise R = 0 | flapwise R = L | chordwise R = 0 | chordwise R = L |")
    print("|---|---|---|---|---|")
    speeds = np.arange(13.0)
    exact = {(p, d): rotating_cantilever(speeds, d, plane=p)
             for p in ("flapwise", "chordwise") for d in (0.0, 1.0)}
    for n in (8, 12, 16, 24):
        row = []
        for (plane, hub), ref in exact.items():
            beams = [beam(h, hub, plane, trials=n) for h in (2e-5, 1e-5, 5e-6)]
            worst = 0.0
            for T, ex in zip(speeds, ref):
                f = [frequencies(b, T) for b in beams]
                worst = max(worst, np.abs((8.0 * f[2] - 6.0 * f[1] + f[0]) / 3.0 / ex - 1).max())
            row.append(f"{worst:.2e}")
        print(f"| {n} | " + " | ".join(row) + " |")


if __name__ == "__main__":
    strains()
    limit()
