"""Benchmark of the boundary-layer beam basis (GitHub issue 13, item 5): the end bending moment
of a clamped tensioned beam (l = 20 m, EI = 1e3 N m^2, rho = 1 kg/m) at
kappa l = l sqrt(P / EI) = 10, 100, 1e3, 1e4, static (uniform load q = 1 N/m) and under
harmonic end motion (omega = 1.5 pi c / l, above the first frequency), against the closed
forms of sdsm/reference, for

* sdsm with the boundary-layer terms (`boundary_layer: {rates: 1}`),
* sdsm plain (the Hermite-type sine basis, no layer terms),
* assumed modes (clamped-free beam modes, `discretization: assumed_modes`; they have no
  clamped end x = l of their own, so the moment at x = 0 is compared),
* Hermite cubic finite elements from scikit-fem (`ElementLineHermite`), on a uniform mesh and
  on a mesh graded to the layer (the first element max(2 / n, 0.1) / kappa, each next one 1.3 times
  longer, up to the uniform size l / n);

each end moment two ways where the method has them: ``EI w''`` of the expansion at the end,
and the reaction at the clamped slope coordinate (sdsm: ``Result.end_moments``, the
finite elements: ``K u - f`` at the slope dof, as FE codes report it; the plain sdsm basis
gets it with a `termination` block). For each method the first table gives the free
coordinates needed for 1e-3 (sizes searched up to a cap) with the error there and the median
wall time (3 repeats) of build + solve at that size; the second the errors at about 20
functions. The third table: the hoist's travel, a length from 8 to 298 m at kappa = 33 1/m
(kappa l 264 to 9834), the frozen static end moment at 9 lengths with 1 to 6 rates per end
and 20 functions; the fourth the same travel as a dynamic trip (6 m/s, gravity tension, building
sway) against a converged run.

    python tests/bench/layer.py            # a few minutes on 2 loaded cores
    python tests/bench/layer.py --trip     # the dynamic hoist trip only
    python tests/bench/layer.py --quick    # kappa l = 100 and 1e4 only

Not collected by pytest.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
import skfem  # noqa: E402
from skfem.helpers import dd, grad  # noqa: E402

import sdsm  # noqa: E402
from sdsm.case import case_from_text  # noqa: E402
from sdsm.reference.exact import tensioned_clamped_beam_static  # noqa: E402
from sdsm.reference.layer import tensioned_clamped_beam_harmonic  # noqa: E402
from sdsm.solve.integrate import initial_state  # noqa: E402
from sdsm.solve.result import Result  # noqa: E402

L, EI, RHO, Q, AMP, RATIO = 20.0, 1.0e3, 1.0, 1.0, 0.01, 1.5
TARGET = 1e-3


def tension(kl):
    return EI * (kl / L) ** 2


def omega(kl):
    return RATIO * np.pi / L * np.sqrt(tension(kl) / RHO)


def exact_moments(kl, harmonic):
    x = np.array([0.0, L])
    if harmonic:
        return tensioned_clamped_beam_harmonic(
            x, length=L, linear_density=RHO, bending_stiffness=EI, tension=tension(kl),
            omega=omega(kl), amplitude=AMP)["bending_moment"]
    return tensioned_clamped_beam_static(x, length=L, bending_stiffness=EI,
                                         tension=tension(kl), load=Q)["bending_moment"]


# --------------------------------------------------------------------------- sdsm
def case(kl, trials, kind, harmonic):
    extra = {"layer": ", boundary_layer: {rates: 1}",
             "plain": ", termination: {wire_diameter: 1.0e-3}",
             "assumed": ", discretization: assumed_modes"}[kind]
    end, exc, laws = "{type: fixed, point: b.end}", "", "laws: {}"
    load = 0.0 if harmonic else Q
    if harmonic:
        hz = omega(kl) / (2 * np.pi)
        laws = f"laws:\n  shake: {{type: harmonic, amplitude: {AMP}, frequency: {hz}}}"
        end = "{type: join, points: [b.end, top]}"
        exc = ("excitations:\n  - {type: motion, support: top, direction: lateral, "
               "displacement: shake}")
    return case_from_text(f"""
name: layer_bench
{laws}
components:
  - {{id: b, type: beam, length: {L}, material_speed: zero, linear_density: {RHO}, bending_stiffness: {EI}, tension: {{type: constant, value: {tension(kl)}}}, lateral_load: {load}, trials: {trials}{extra}}}
  - {{id: top, type: support}}
interfaces:
  - {{type: fixed, point: b.start}}
  - {{type: fixed_slope, point: b.start}}
  - {end}
  - {{type: fixed_slope, point: b.end}}
{exc}
solver: {{end_time: 2.0, output_step: 0.01, method: generalized_alpha}}
""")


def sdsm_run(kl, trials, kind, harmonic):
    """``(error of EI w'', error of the reaction or nan, free coordinates, functions)``."""
    model = sdsm.build(case(kl, trials, kind, harmonic))
    if harmonic:
        w = omega(kl)
        t = 0.25 / (w / (2 * np.pi))  # the end motion at its amplitude, at rest
        M, _, K, f = model.matrices(t)
        z = np.linalg.solve(K - w * w * M, f)
    else:
        t = 0.0
        z, _ = initial_state(model)
    result = Result(model, np.array([t]), z[None], 0.0 * z[None])
    field = result.fields(np.array([0.0, 1.0]))["b"]["bending_moment"][0]
    exact = exact_moments(kl, harmonic)
    cols = [0] if kind == "assumed" else [0, 1]
    e_field = float(np.abs(field[cols] / exact[cols] - 1.0).max())
    ends = result.end_moments().get("b")
    e_reac = np.nan
    if ends is not None:
        got = np.array([ends["start"][0], ends["end"][0]])
        e_reac = float(np.abs(got / exact - 1.0).max())
    return e_field, e_reac, model.n, model.components[0][0].basis.size


# --------------------------------------------------------------------------- scikit-fem
def mesh_points(kl, n, graded):
    """Node positions [m]: ``n`` equal elements, or graded from each end (first element
    ``max(2 / n, 0.1) / kappa``, each next one 1.3 times longer) up to the uniform length
    ``l / n``, so that refining ``n`` refines the layer too (down to a tenth of its width:
    smaller first elements made EI w'' of the end element lose digits to round-off)."""
    h = L / n
    if not graded:
        return np.linspace(0.0, L, n + 1)
    side, e = [], min(max(2.0 / n, 0.1) * L / kl, h)
    while e < h and sum(side) + e < 0.5 * L:
        side.append(e)
        e *= 1.3
    side = np.array(side)
    rest = L - 2 * side.sum()
    middle = max(int(np.ceil(rest / h)), 1)
    hs = np.concatenate([side, np.full(middle, rest / middle), side[::-1]])
    return np.concatenate([[0.0], np.cumsum(hs)])


@skfem.BilinearForm
def _stiffness(u, v, w):
    return w["ei"] * dd(u)[0, 0] * dd(v)[0, 0] + w["p"] * grad(u)[0] * grad(v)[0]


@skfem.BilinearForm
def _mass(u, v, w):
    return w["rho"] * u * v


@skfem.LinearForm
def _load(v, w):
    return w["q"] * v


def fe_run(kl, n_uniform, graded, harmonic):
    """Hermite cubic elements (scikit-fem): ``(error of EI w'' of the first and last
    element at the ends, error of the reactions K u - f at the slope dofs, free dofs)``."""
    x = mesh_points(kl, n_uniform, graded)
    mesh = skfem.MeshLine(x)
    basis = skfem.Basis(mesh, skfem.ElementLineHermite())
    K = _stiffness.assemble(basis, ei=EI, p=tension(kl))
    f = _load.assemble(basis, q=0.0 if harmonic else Q)
    if harmonic:
        w = omega(kl)
        K = K - w * w * _mass.assemble(basis, rho=RHO)
    value, slope = basis.nodal_dofs[0], basis.nodal_dofs[1]
    ends = np.array([0, x.size - 1])
    fixed = np.concatenate([value[ends], slope[ends]])
    u = np.zeros(basis.N)
    if harmonic:
        u[value[-1]] = AMP
    u = skfem.solve(*skfem.condense(K, f, x=u, D=fixed))
    r = K @ u - f
    # K u - f at a clamped slope dof is the moment the support applies: M(0) = -r, M(l) = r
    reaction = np.array([-r[slope[0]], r[slope[-1]]])
    h0, h1 = x[1] - x[0], x[-1] - x[-2]
    m0 = EI * (6.0 / h0**2 * (u[value[1]] - u[value[0]])
               - 2.0 / h0 * (2.0 * u[slope[0]] + u[slope[1]]))
    m1 = EI * (-6.0 / h1**2 * (u[value[-1]] - u[value[-2]])
               + 2.0 / h1 * (2.0 * u[slope[-1]] + u[slope[-2]]))
    exact = exact_moments(kl, harmonic)
    return (float(np.abs(np.array([m0, m1]) / exact - 1.0).max()),
            float(np.abs(reaction / exact - 1.0).max()), basis.N - fixed.size)


# --------------------------------------------------------------------------- tables
def median_time(fun, repeats=3):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fun()
        times.append(time.perf_counter() - t)
    return float(np.median(times))


METHODS = (
    # label, run(size) -> (e_field, e_reaction, coords, ...), sizes searched, which error
    ("sdsm + layer, EI w''", "sdsm", "layer", 0, tuple(range(1, 40))),
    ("sdsm + layer, reaction", "sdsm", "layer", 1, tuple(range(1, 40))),
    ("sdsm plain, EI w''", "sdsm", "plain", 0, (2, 4, 8, 16, 32, 64, 128, 256)),
    ("sdsm plain, reaction", "sdsm", "plain", 1, (2, 4, 8, 16, 32, 64, 128, 256)),
    ("assumed modes, EI w''", "sdsm", "assumed", 0, (4, 8, 16, 32, 64, 128)),
    ("FE uniform, EI w''", "fe", False, 0, (2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048,
                                            4096)),
    ("FE uniform, reaction", "fe", False, 1, (2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048,
                                              4096)),
    ("FE graded, EI w''", "fe", True, 0, (1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024)),
    ("FE graded, reaction", "fe", True, 1, (1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024)),
)


def runner(family, kind, kl, harmonic):
    if family == "sdsm":
        return lambda n: sdsm_run(kl, n, kind, harmonic)
    return lambda n: fe_run(kl, n, kind, harmonic)


def needed(fun, which, sizes):
    """``(size, error, coordinates, met)``: the first size within TARGET, or the last."""
    last = None
    for n in sizes:
        out = fun(n)
        last = (n, out[which], out[2], out[which] <= TARGET)
        if last[3]:
            break
    return last


def at_twenty(fun, which, family, kind):
    """Error at about 20 functions (sdsm: basis size <= 20; FE: 16 free dofs or the
    graded mesh's smallest)."""
    if family == "sdsm":
        trials = {"layer": 10, "plain": 12, "assumed": 20}[kind]
        out = fun(trials)
        return out[which], out[2]
    sizes = (1, 2, 4, 8) if kind else (9,)
    best = None
    for n in sizes:
        out = fun(n)
        if best is None or abs(out[2] - 16) < abs(best[1] - 16):
            best = (out[which], out[2])
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--trip", action="store_true", help="only the hoist-trip tables")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT / "tests"))
    if args.trip:
        return trip_tables()
    kls = (100.0, 1.0e4) if args.quick else (10.0, 100.0, 1.0e3, 1.0e4)
    print(f"# boundary-layer benchmark, load average {os.getloadavg()[0]:.1f} "
          f"({os.cpu_count()} cores)\n")
    for harmonic in (False, True):
        what = ("harmonic end motion, omega = 1.5 pi c / l" if harmonic
                else "static, uniform load")
        print(f"## End moment, {what}: free coordinates for {TARGET:g}\n")
        print("| method | kappa l | free coordinates for 1e-3 | error there | time [s] | "
              "error at ~20 functions (free coords) |")
        print("|---|---|---|---|---|---|")
        for kl in kls:
            for label, family, kind, which, sizes in METHODS:
                if family == "sdsm" and kind == "assumed" and which == 1:
                    continue
                fun = runner(family, kind, kl, harmonic)
                n, err, coords, met = needed(fun, which, sizes)
                t = median_time(lambda: fun(n))
                e20, c20 = at_twenty(fun, which, family, kind)
                mark = f"{coords}" if met else f"> {coords}"
                print(f"| {label} | {kl:g} | {mark} | {err:.1e} | {t:.4f} | "
                      f"{e20:.1e} ({c20}) |", flush=True)
        print()
    print("## Hoist travel: length 8 to 298 m, kappa = 33 1/m (kappa l 264 to 9834), frozen "
          "static end moment at 9 lengths, 20 functions\n")
    print("| rates per end | internal terms | functions | worst error EI w'' | worst error "
          "reaction |")
    print("|---|---|---|---|---|")
    from test_beam_layer import static_exact, travel

    kappa = 33.0
    for rates in range(1, 7):
        trials = max(20 - 8 - 2 * rates, 1)  # 6 rates: 21 functions
        model = sdsm.build(travel(kappa, 8.0, 298.0, trials, rates, 1.0e6))
        times = np.linspace(0.0, 1.0e6, 9)
        z = np.array([np.linalg.solve(*model.matrices(t, frozen=True)[2:]) for t in times])
        result = Result(model, times, z, 0.0 * z)
        fields = result.fields(np.array([0.0, 1.0]))["b"]
        exact = static_exact(fields["length"], EI * kappa**2)
        ends = result.end_moments()["b"]
        got = np.column_stack([ends["start"], ends["end"]])
        print(f"| {rates} | {trials} | {model.components[0][0].basis.size} | "
              f"{np.abs(fields['bending_moment'] / exact - 1).max():.1e} | "
              f"{np.abs(got / exact - 1).max():.1e} |", flush=True)
    print()
    trip_tables()


def trip_tables():
    """The hoist's whole trip, dynamic (tests/test_beam_layer.py's HOIST_TRIP)."""
    from test_beam_layer import hoist_trip_end_moments

    print("## Hoist trip, dynamic: 8 to 298 m at 6 m/s, gravity tension (car 1500 kg), both "
          "ends clamped, 50 mm building sway; end-moment error against 6 rates and 30 internal "
          "terms, relative to each end's largest moment, worst end\n")
    print("| rates per end | internal terms | functions | error EI w'' | error reaction | "
          "CPU time of the run [s] |")
    print("|---|---|---|---|---|---|")
    reference, _, _ = hoist_trip_end_moments(30, 6)
    scale = np.abs(reference).max(axis=0)
    for rates, trials in ((1, 10), (2, 8), (3, 6), (4, 4), (5, 2), (6, 20)):
        t = time.process_time()
        got, field, basis = hoist_trip_end_moments(trials, rates)
        cpu = time.process_time() - t
        print(f"| {rates} | {trials} | {basis.size} | "
              f"{(np.abs(field - reference).max(axis=0) / scale).max():.1e} | "
              f"{(np.abs(got - reference).max(axis=0) / scale).max():.1e} | {cpu:.2f} |",
              flush=True)


if __name__ == "__main__":
    main()
