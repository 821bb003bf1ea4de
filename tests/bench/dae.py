"""The DAE path (``dae_RK45``): cost of a step and the conditions over many steps.

    python tests/bench/dae.py [--steps 10000]

One row per mechanism and tolerance: steps taken, CPU time per step (``time.process_time``:
the CPU of this process, less sensitive to a loaded machine than the wall time, but still
inflated by it), right-hand side evaluations and QR factorizations (nlu) per step, the largest
residual of the conditions before the projection (``drift``) and after it (at every step),
and the energy change over the run relative to ``m g L`` (pendulum) or to the start energy.
The mechanisms are those of tests/test_dae.py: the bar pendulum (3 coordinates, 2
conditions), the parallelogram four-bar with a redundant third crank (12 coordinates, 12
conditions of rank 11) and the crank-rocker four-bar (9 coordinates, 8 conditions).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from test_dae import _FourBar, _parallelogram, _pendulum, _solver  # noqa: E402

from sdsm.solve.dae import ProjectedRK45  # noqa: E402


def mechanisms():
    system = _pendulum()
    yield "pendulum", system, np.array([0.5, 0, 0]), np.zeros(3)
    system, q0 = _parallelogram(3)
    yield "parallelogram, 3 cranks", system, q0, np.zeros(12)
    fb = _FourBar()
    yield ("crank-rocker four-bar", fb.system(), *fb.state(0.0, 8.0))


def row(name, system, q0, qd0, rtol, steps) -> str:
    it = ProjectedRK45(system, _solver(1e9, 1.0, rtol=rtol), 0.0, np.concatenate([q0, qd0]),
                       1e9)
    n = system.n
    e0 = system.energy(it.y[:n], it.y[n:])
    worst = 0.0
    t = time.process_time()
    for _ in range(steps):
        it.step()
        worst = max(worst, float(np.abs(system.conditions(it.y[:n], it.t)).max()))
    cpu = time.process_time() - t
    s = it.statistics()
    de = abs(system.energy(it.y[:n], it.y[n:]) - e0) / max(abs(e0), 1.0)
    return (f"| {name} | {rtol:g} | {it.nsteps} | {it.t:.4g} | {cpu / steps * 1e3:.3f} | "
            f"{it.nfev / steps:.1f} | {it.nlu / steps:.1f} | {s['drift_max']:.2e} | "
            f"{worst:.2e} | {de:.1e} |")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=10_000)
    parser.add_argument("--rtol", type=float, nargs="+", default=[1e-4, 1e-10])
    args = parser.parse_args(argv)
    print("| mechanism | rtol | steps | t reached [s] | CPU per step [ms] | evaluations per "
          "step | nlu per step | drift max [m] | residual max [m] | energy change [-] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, system, q0, qd0 in mechanisms():
        for rtol in args.rtol:
            print(row(name, system, q0, qd0, rtol, args.steps), flush=True)


if __name__ == "__main__":
    main()
