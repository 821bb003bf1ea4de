"""Which integrator is fastest at each shipped case's stated accuracy (issue 12, item 2).

    python tests/bench/methods.py                       # every case in cases/, ~30-60 min
    python tests/bench/methods.py --only travel_lateral --limit 120

For each case: a converged reference (the shipped method at rtol and atol 1e-3 of the stated
ones, at most 1e-12 and 1e-15; cached in ``outputs/bench/methods/``), then DOP853, Radau and GA
at the case's own rtol and atol. One row per method: the integration wall time (scipy imported
and the model built before timing), the steps, and the error, the largest ``|z - z_ref|`` over
the largest ``|z_ref|``; runs under a second are repeated three times and the fastest kept.
A run longer than ``--limit`` seconds is stopped (``> limit``). The last column marks the
fastest method at the case's stated accuracy, an error at most the larger of its rtol and the
error of the method it ships with: the method the case should ship with. The studies inherit
their base case's solver (``cases/studies``).
"""
from __future__ import annotations

import argparse
import pathlib
import time

import numpy as np

import sdsm
from sdsm.errors import Interrupted

ROOT = pathlib.Path(__file__).resolve().parents[2]
CACHE = ROOT / "outputs" / "bench" / "methods"
METHODS = ("DOP853", "Radau", "GA")


def reference(name: str, model) -> np.ndarray:
    """``z`` of the converged run (cached by case name and tolerances): the shipped method at
    1e-3 of the stated tolerances, or at 1e-2 where it fails there (Radau's step size falling
    below the spacing of the times on the stiff axial cases)."""
    from sdsm.errors import PhysicsError

    s = model.meta.solver
    for factor in (1e-3, 1e-2):
        rtol, atol = max(s.rtol * factor, 1e-12), max(s.atol * factor, 1e-15)
        path = CACHE / f"{name}_{s.method}_{rtol:g}_{atol:g}_{s.end_time:g}.npy"
        if path.exists():
            return np.load(path)
        try:
            z = sdsm.run(model, s.model_copy(update=dict(rtol=rtol, atol=atol))).z
        except PhysicsError as exc:
            print(f"reference of {name} at rtol {rtol:g}: {exc}", flush=True)
            continue
        CACHE.mkdir(parents=True, exist_ok=True)
        np.save(path, z)
        return z
    raise SystemExit(f"{name}: no reference")


def measure(model, method: str, z_ref: np.ndarray, limit: float):
    """``(seconds, steps, error)``; error None when stopped after ``limit`` seconds."""
    settings = model.meta.solver.model_copy(update=dict(method=method))
    start = time.perf_counter()
    try:
        result = sdsm.run(model, settings, stop=lambda: time.perf_counter() - start > limit)
    except Interrupted:
        return time.perf_counter() - start, None, None
    wall = time.perf_counter() - start
    if wall < 1.0:
        for _ in range(2):
            again = time.perf_counter()
            sdsm.run(model, settings)
            wall = min(wall, time.perf_counter() - again)
    error = float(np.abs(result.z - z_ref).max() / np.abs(z_ref).max())
    return wall, result.stats["steps"], error


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", help="case names (default: all of cases/)")
    parser.add_argument("--end", type=float, help="solver.end_time override [s]")
    parser.add_argument("--limit", type=float, default=300.0, help="seconds per run")
    args = parser.parse_args()
    names = args.only or sorted(p.stem for p in (ROOT / "cases").glob("*.yaml"))
    import scipy.integrate  # noqa: F401  (its import is not integration time)

    print("| case | shipped | rtol | atol | method | time [s] | steps | error | pick |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name in names:
        overrides = [f"solver.end_time={args.end}"] if args.end is not None else []
        model = sdsm.build(sdsm.load_case(ROOT / "cases" / f"{name}.yaml", overrides=overrides))
        s = model.meta.solver
        z_ref = reference(name, model)
        rows = {m: measure(model, m, z_ref, args.limit) for m in METHODS}
        shipped = rows[s.method][2] if s.method in rows else None
        bound = max(s.rtol, shipped) if shipped is not None else s.rtol
        good = [m for m, (_, _, e) in rows.items() if e is not None and e <= bound]
        pick = min(good, key=lambda m: rows[m][0]) if good else None
        for m, (wall, steps, error) in rows.items():
            shown = f"{wall:.3f}" if error is not None else f"> {args.limit:g}"
            err = f"{error:.1e}" if error is not None else "-"
            print(f"| {name} | {s.method} | {s.rtol:g} | {s.atol:g} | {m} | {shown} | "
                  f"{steps if steps is not None else '-'} | {err} | "
                  f"{'<-' if m == pick else ''} |", flush=True)


if __name__ == "__main__":
    main()
