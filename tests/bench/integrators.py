"""Integration time and error of the shipped cases by method (the README's GA table).

    python tests/bench/integrators.py cases/travel_lateral.yaml --end 4 --methods shipped GA \
        GA:1e-4 DOP853:1e-4 generalized_alpha

One row per method: integration wall time only (scipy.integrate imported before timing),
steps, and the error, the largest ``|z - z_ref|`` over the largest ``|z_ref|``, against DOP853
at rtol 1e-12 (Radau at rtol 1e-9 for cases shipped with Radau, the stiff axial ones).
``METHOD:RTOL`` runs a method at another rtol (the case's atol kept).
"""
from __future__ import annotations

import argparse
import time

import numpy as np

import sdsm


def reference(model):
    s = model.meta.solver
    update = dict(method="Radau", rtol=1e-9, atol=1e-12) if s.method == "Radau" else \
        dict(method="DOP853", rtol=1e-12, atol=1e-14)
    return sdsm.run(model, s.model_copy(update=update)).z


def row(model, spec: str, z_ref) -> str:
    s = model.meta.solver
    method, _, rtol = spec.partition(":")
    update = {} if method == "shipped" else dict(method=method)
    if rtol:
        update["rtol"] = float(rtol)
    settings = s.model_copy(update=update)
    start = time.perf_counter()
    result = sdsm.run(model, settings)
    wall = time.perf_counter() - start
    error = np.abs(result.z - z_ref).max() / np.abs(z_ref).max()
    return (f"| {model.name} | {settings.method} | {settings.rtol:g} | {settings.atol:g} | "
            f"{wall:.3f} | {error:.1e} | {result.stats['steps']} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("case")
    parser.add_argument("--end", type=float, help="solver.end_time override [s]")
    parser.add_argument("--methods", nargs="+", default=["shipped", "GA", "generalized_alpha"])
    args = parser.parse_args()
    overrides = [f"solver.end_time={args.end}"] if args.end is not None else []
    model = sdsm.build(sdsm.load_case(args.case, overrides=overrides))
    import scipy.integrate  # noqa: F401  (its import is not integration time)

    z_ref = reference(model)
    print("| case | method | rtol | atol | time [s] | error | steps |")
    for spec in args.methods:
        print(row(model, spec, z_ref), flush=True)


if __name__ == "__main__":
    main()
