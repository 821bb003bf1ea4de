"""Interrupted-and-resumed runs against uninterrupted ones (the README's reliability figures).

Run from the repository root:

    python tests/bench/reliability.py            # 6 stops per method and case
    python tests/bench/reliability.py --stops 3

For each shipped case (cut short) and integrator, the run is stopped at seeded random steps,
its checkpoint written to a file and read back, resumed, and compared with the uninterrupted
run: the largest difference of any coordinate over the run relative to the largest coordinate,
also as a multiple of the case's ``rtol``. Not collected by pytest.
"""
from __future__ import annotations

import argparse
import random
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import sdsm  # noqa: E402
from sdsm.errors import Interrupted  # noqa: E402
from sdsm.output import checkpoint  # noqa: E402

CASES = {  # case file, overrides (short runs), methods
    "travel_lateral": ("cases/travel_lateral.yaml", ["solver.end_time=6"],
                       ["DOP853", "RK45", "Radau", "BDF", "LSODA", "generalized_alpha"]),
    "travel_axial": ("cases/travel_axial.yaml", ["solver.end_time=3",
                                                 "laws.height.start_time=0.5"],
                     ["Radau", "BDF", "generalized_alpha"]),
    "car_rigid_lateral": ("cases/car_rigid_lateral.yaml", ["solver.end_time=3"],
                          ["DOP853", "Radau"]),
}
EXTRA = {"generalized_alpha": ["solver.max_step=0.002"]}


def counted_stop(n: int):
    calls = [0]

    def ask() -> bool:
        calls[0] += 1
        return calls[0] > n

    return ask


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stops", type=int, default=6, help="Stops per case and method.")
    parser.add_argument("--seed", type=int, default=6)
    args = parser.parse_args()
    rng = random.Random(args.seed)
    total, worst, worst_tol = 0, 0.0, 0.0
    print(f"{'case':<20} {'method':<18} {'runs':>4} {'z difference':>13} {'/ rtol':>8}")
    with tempfile.TemporaryDirectory() as tmp:
        for name, (path, overrides, methods) in CASES.items():
            for method in methods:
                doc = sdsm.load_case(ROOT / path, overrides + [f"solver.method={method}"]
                                     + EXTRA.get(method, []))
                model = sdsm.build(doc)
                s = model.meta.solver
                reference = sdsm.run(model)
                steps = max(int(reference.stats["steps"]), 2)
                diff = tol = 0.0
                for _ in range(args.stops):
                    try:
                        sdsm.run(model, stop=counted_stop(rng.randrange(1, steps)))
                        continue
                    except Interrupted as exc:
                        file = checkpoint.save(exc.checkpoint, Path(tmp) / "c.ckpt", doc)
                    resumed = sdsm.run(model, resume_from=checkpoint.load(file, doc))
                    diff = max(diff, float(np.abs(resumed.z - reference.z).max()
                                           / np.abs(reference.z).max()))
                    tol = diff / s.rtol
                    total += 1
                worst, worst_tol = max(worst, diff), max(worst_tol, tol)
                print(f"{name:<20} {method:<18} {args.stops:>4} {diff:>13.2e} {tol:>8.2g}",
                      flush=True)
    print(f"{total} interrupted-and-resumed runs; largest difference {worst:.2e} of the largest "
          f"coordinate, at most {worst_tol:.2g} x rtol")


if __name__ == "__main__":
    main()
