"""The two implementations of ``generalized_alpha`` side by side, by model size: the step-by-step
reference (:class:`sdsm.solve.generalized_alpha.FixedAlpha`) and the batched variant
(:class:`sdsm.solve.batched.BatchedAlpha`), with the registry's choice (its rule, n <= 24).

    python tests/bench/alpha_variants.py [--repeats 5] [--steps 2000]

The travel case (cases/travel_lateral.yaml, a moving length: every step's matrices differ, so
the time-invariant filter never runs) at trial counts giving n = 7 to 67 coordinates; each
row is the median over ``repeats`` of the integration time per step through the contract's
loop, and the largest difference of the two in z relative to the largest |z|.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import sdsm  # noqa: E402
from helpers import alpha  # noqa: E402
from sdsm.solve import batched, integrators  # noqa: E402
from sdsm.solve.integrate import output_times  # noqa: E402

CASE = Path(__file__).resolve().parents[2] / "cases" / "travel_lateral.yaml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--steps", type=int, default=2000)
    args = parser.parse_args()
    print("| trials | n | reference [us/step] | batched [us/step] | reference / batched | "
          "rule picks | difference |")
    print("|---|---|---|---|---|---|---|")
    for trials in (2, 4, 6, 8, 10, 12, 16, 20, 26, 32):
        model = sdsm.build(sdsm.load_case(CASE, overrides=[
            f"components.hoist.trials={trials}", "solver.end_time=40"]))
        times = output_times(20.0 - args.steps * 0.005, 20.0, 0.005)  # mid-trip: moving
        got = {}
        for impl in ("reference", "variant"):
            walls = []
            for _ in range(args.repeats):
                start = time.perf_counter()
                z, _, counts = alpha(model, times, 0.9, None, implementation=impl,
                                     y0=np.zeros(2 * model.n))
                walls.append((time.perf_counter() - start) / counts["steps"])
            got[impl] = (statistics.median(walls), z)
        ref, var = got["reference"], got["variant"]
        scale = max(np.abs(ref[1]).max(), 1e-300)
        pick = "batched" if integrators.select("generalized_alpha", model) is \
            batched.BatchedAlpha else "reference"
        print(f"| {trials} | {model.n} | {ref[0] * 1e6:.1f} | {var[0] * 1e6:.1f} | "
              f"{ref[0] / var[0]:.2f} | {pick} | {np.abs(ref[1] - var[1]).max() / scale:.1e} |",
              flush=True)


if __name__ == "__main__":
    main()
