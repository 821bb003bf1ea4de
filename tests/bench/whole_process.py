"""Whole-process comparison with Exudyn (benchmark (a) of the solve-layer issue): a hanging rope
with car, lateral guide spring and top sway (l = 150 m, rho = 1.2 kg/m, EA = 1e8 N (Exudyn's
cable; sdsm's string is inextensible), car 1500 kg, guide 2e4 N/m, sway 0.05 sin(pi t) m from
the static state, 20 s, the car's lateral displacement every 0.05 s), each side in its cheapest
configuration that reaches 1e-4 of its own converged car displacement (max over the output
times, relative to the largest displacement), run as a user runs it. Run from the repository
root::

    python tests/bench/whole_process.py search       # each side's configurations against its
                                                     # converged answer (10-20 minutes;
                                                     # --side sdsm or --side exudyn for one)
    python tests/bench/whole_process.py integration  # the chosen ones' integration alone
    python tests/bench/whole_process.py              # the whole processes side by side
    python tests/bench/whole_process.py --pairs 9    # (5 pairs by default), and the phases

``search`` prints, for each candidate configuration, its error against its own side's converged
answer and the best of 3 integration wall times (sdsm: ``sdsm.run`` of a built model; Exudyn:
``SolveDynamic``), and the cheapest configuration of each side at 1e-4: :data:`SDSM` and
:data:`EXUDYN` below hold what it found, and the ratio of the two integrations is the
"integration alone" figure, which ``integration`` measures again for the chosen two (best of 5
wall and CPU times; Exudyn's CPU time holds its build and static solve too).

The default command writes the case (with :data:`SDSM`) to a temporary directory and runs in
turn, ``--pairs`` times, the two whole processes:

- ``sdsm run DIR/hanging_sway.yaml -o DIR/out.h5 --force`` through the console entry point
  (imports, validation, build, run, the HDF5 file; on this worktree);
- ``python tests/bench/whole_process.py exudyn DIR``: Exudyn's whole script (imports exudyn and
  numpy only; builds the ANCF model of :data:`EXUDYN`, static solve, generalized-alpha, the car
  displacement saved with numpy as ``DIR/exudyn.npy``);

and prints the medians of their wall times, CPU times (user + system) and peak memory, the
median of the pair-by-pair ratios, and the phases of each side's process measured in one
further process (:data:`PHASES`, :data:`EXUDYN_PHASES`: each import, load, build, run and
write timed in turn, wall and CPU time). On a shared machine the wall time holds the waits for
a core; the CPU times (user + system) compare the work. Both run with bytecode, as installed
packages have it (one untimed run of each writes it to a private cache).

sdsm's case stores the generalized coordinates only (``output: {store: coordinates}``, fields
reconstructed when read), Exudyn's script the car's displacement only.
"""
from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

L, RHO, EA, EI, MASS, SPRING, G = 150.0, 1.2, 1.0e8, 1.0, 1500.0, 2.0e4, 9.81
AMP, FREQ, END, OUTPUT_STEP = 0.05, 0.5, 20.0, 0.05
SHIFT = 10.0
"""Start time [s] of Exudyn's transient: its static solve runs over a pseudo-time 0..1, where
the sway offset ``AMP sin(2 pi FREQ max(t - SHIFT, 0))`` must still be 0."""
TOL = 1e-4

SDSM = {"method": "generalized_alpha", "trials": 8, "max_step": 0.00125}
"""sdsm's cheapest configuration at :data:`TOL` (from ``search``)."""
EXUDYN = {"elements": 10, "step": 1 / 600}
"""Exudyn's cheapest configuration at :data:`TOL` (from ``search``)."""

ROOT = Path(__file__).resolve().parents[2]
ENTRY = "import sys; from sdsm.cli import main; sys.argv[0] = 'sdsm'; main()"


def case_text(method="generalized_alpha", trials=3, max_step=None, rtol=None,
              store="coordinates") -> str:
    """The sdsm case: ``method`` with ``max_step`` (generalized-alpha: the fixed step) or
    ``rtol`` (atol 1e-3 of it: the car displacement is about 1e-2 m)."""
    solver = f"end_time: {END}, output_step: {OUTPUT_STEP}, method: {method}"
    if max_step is not None:
        solver += f", max_step: {max_step!r}"
    if method in ("generalized_alpha", "GA"):
        solver += ", spectral_radius: 0.8"
    if rtol is not None:
        solver += f", rtol: {rtol!r}, atol: {rtol * 1e-3!r}"
    return f"""# benchmark (a): tests/bench/whole_process.py
name: hanging_sway
laws:
  sway: {{type: harmonic, amplitude: {AMP}, frequency: {FREQ}}}
components:
  - {{id: top, type: support}}
  - {{id: rope, type: string, length: {L}, linear_density: {RHO}, tension: {{type: gravity, end_mass: car}}, trials: {trials}}}
  - {{id: car, type: point_mass, mass: {MASS}}}
  - {{id: shoe, type: spring, stiffness: {SPRING}, direction: lateral, ends: [car, ground]}}
interfaces:
  - {{type: join, points: [top, rope.start], directions: [lateral]}}
  - {{type: join, points: [rope.end, car]}}
excitations:
  - {{type: motion, support: top, direction: lateral, displacement: sway}}
solver: {{{solver}}}
output: {{store: {store}}}
"""


def setup(directory: Path) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "hanging_sway.yaml").write_text(case_text(**SDSM), encoding="utf-8")


def exudyn_solve(n_el: int, h: float):
    """Exudyn's model and transient; returns ``(times, car lateral displacement, wall time of
    SolveDynamic)``. Imports only exudyn (and numpy through it)."""
    import exudyn as exu
    import numpy as np
    from exudyn.itemInterface import (
        CoordinateConstraint, CoordinateSpringDamper, Force, Gravity, MarkerBodyMass,
        MarkerNodeCoordinate, MarkerNodePosition, MassPoint2D, NodePoint2D, NodePoint2DSlope1,
        NodePointGround, ObjectANCFCable2D, SensorNode,
    )
    from exudyn.utilities import CreateSymbolicUserFunction

    esym = exu.symbolic
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddMarker(MarkerNodeCoordinate(
        nodeNumber=mbs.AddNode(NodePointGround(referenceCoordinates=[0, 0, 0])), coordinate=0))
    le = L / n_el
    nodes = [mbs.AddNode(NodePoint2DSlope1(referenceCoordinates=[0.0, -i * le, 0.0, -1.0]))
             for i in range(n_el + 1)]
    for i in range(n_el):
        obj = mbs.AddObject(ObjectANCFCable2D(
            length=le, massPerLength=RHO, bendingStiffness=EI, axialStiffness=EA,
            nodeNumbers=[nodes[i], nodes[i + 1]],
            useReducedOrderIntegration=0))
        mbs.AddLoad(Gravity(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=obj)),
                            loadVector=[0.0, -G, 0.0]))
    top = [mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[0], coordinate=c)) for c in (0, 1)]

    def offset(mbs_, t, item, l_offset):  # the sway, evaluated in C++ (symbolic)
        return AMP * esym.sin(2.0 * math.pi * FREQ * esym.max(t - SHIFT, 0.0))

    sway = CreateSymbolicUserFunction(mbs, offset, "offsetUserFunction",
                                      itemTypeName="ObjectConnectorCoordinate")
    mbs.AddObject(CoordinateConstraint(markerNumbers=[ground, top[0]], offsetUserFunction=sway))
    mbs.AddObject(CoordinateConstraint(markerNumbers=[ground, top[1]]))
    car = mbs.AddNode(NodePoint2D(referenceCoordinates=[0.0, -L]))
    mbs.AddObject(MassPoint2D(mass=MASS, nodeNumber=car))
    for c in (0, 1):
        mbs.AddObject(CoordinateConstraint(markerNumbers=[
            mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[-1], coordinate=c)),
            mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=car, coordinate=c))]))
    mbs.AddLoad(Force(markerNumber=mbs.AddMarker(MarkerNodePosition(nodeNumber=car)),
                      loadVector=[0.0, -MASS * G, 0.0]))
    mbs.AddObject(CoordinateSpringDamper(markerNumbers=[ground, mbs.AddMarker(
        MarkerNodeCoordinate(nodeNumber=car, coordinate=0))], stiffness=SPRING, damping=0.0))
    sensor = mbs.AddSensor(SensorNode(nodeNumber=car, storeInternal=True,
                                      outputVariableType=exu.OutputVariableType.Displacement))
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.staticSolver.numberOfLoadSteps = 10
    settings.staticSolver.verboseMode = 0
    settings.solution.file.write = False
    settings.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    mbs.SolveStatic(settings)
    for kind in ("ODE2", "AE"):
        get = getattr(mbs.systemData, f"Get{kind}Coordinates")
        getattr(mbs.systemData, f"Set{kind}Coordinates")(
            get(), configuration=exu.ConfigurationType.Initial)
    x_static = mbs.systemData.GetODE2Coordinates()[4 * (n_el + 1)]
    # sdsm's start: the coordinates at rest (z' = 0), the support's velocity carried by the
    # rope's boundary term 1 - x / l, so the rope moves laterally with V (1 - x / l) and the car
    # does not; the same state here (exact in the cubic elements)
    v0 = np.zeros(mbs.systemData.ODE2Size())
    speed = 2.0 * math.pi * FREQ * AMP
    v0[0:4 * (n_el + 1):4] = speed * (1.0 - np.arange(n_el + 1) / n_el)
    v0[2:4 * (n_el + 1):4] = -speed / L
    mbs.systemData.SetODE2Coordinates_t(v0, configuration=exu.ConfigurationType.Initial)
    settings = exu.SimulationSettings()
    settings.timeIntegration.numberOfSteps = int(round(END / h))
    settings.timeIntegration.startTime, settings.timeIntegration.endTime = SHIFT, SHIFT + END
    settings.timeIntegration.verboseMode = 0
    settings.timeIntegration.adaptiveStep = False
    settings.timeIntegration.generalizedAlpha.spectralRadius = 0.8
    settings.timeIntegration.newton.useModifiedNewton = True
    settings.solution.file.write = False
    settings.solution.sensors.writePeriod = OUTPUT_STEP
    settings.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    settings.show.statistics = settings.show.computationTime = False
    start = time.perf_counter()
    mbs.SolveDynamic(settings)
    wall = time.perf_counter() - start
    data = np.array(mbs.GetSensorStoredData(sensor))
    # the first row (t = 0) is the reference configuration's, not the static state the
    # transient starts from; the static state's lateral position is the vibration's zero
    data[0, 1] = x_static
    return data[:, 0] - SHIFT, data[:, 1] - x_static, wall


def exudyn(directory: Path) -> None:
    """Exudyn's whole script: the model of :data:`EXUDYN`, its car displacement saved."""
    import numpy as np

    t, x, _ = exudyn_solve(EXUDYN["elements"], EXUDYN["step"])
    np.save(directory / "exudyn.npy", np.column_stack([t, x]))


# --------------------------------------------------------------------------- search
SDSM_GRID = [dict(method="generalized_alpha", trials=n, max_step=h)
             for n in (6, 8, 10, 12) for h in (0.0025, 1 / 600, 0.00125, 0.001)]
"""sdsm's candidates for ``search`` (fewer trials or longer steps miss 1e-4 by far)."""
EXUDYN_GRID = [(n_el, h) for n_el in (7, 8, 10) for h in (1 / 600, 0.00125, 0.001)]
"""Exudyn's candidates ``(elements, step)`` for ``search``."""


def search(repeat: int = 3, sides=("sdsm", "exudyn")) -> None:
    """Each side's candidates against its own converged answer; the cheapest at :data:`TOL`."""
    import numpy as np

    import sdsm

    def sdsm_run(repeat_, **config):
        model = sdsm.build(sdsm.case_from_text(case_text(store="fields", **config)))
        best = math.inf
        for _ in range(repeat_):
            start = time.perf_counter()
            result = sdsm.run(model)
            best = min(best, time.perf_counter() - start)
            if best > 1.0:  # far from the cheapest: once is enough
                break
        return result.time, result.bodies()["car"]["lateral"]["displacement"], best, model.n

    times, ref, _, _ = sdsm_run(1, method="DOP853", trials=24, rtol=1e-11)
    scale = np.abs(ref).max()
    print(f"sdsm reference: DOP853 rtol 1e-11, 24 trials; largest car displacement "
          f"{scale:.4g} m\n")
    print("| side | configuration | coordinates | error | integration [s] (best of "
          f"{repeat}) |\n|---|---|---|---|---|")
    found = {}
    for config in SDSM_GRID if "sdsm" in sides else ():
        t, x, wall, n = sdsm_run(repeat, **config)
        err = np.abs(x - ref).max() / scale
        what = ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                         for k, v in config.items())
        print(f"| sdsm | {what} | {n} | {err:.2e} | {wall:.4f} |", flush=True)
        if err <= TOL and wall < found.get("sdsm", (math.inf,))[0]:
            found["sdsm"] = (wall, what)
    if "exudyn" in sides:
        t_ref, x_ref, _ = exudyn_solve(32, 0.0003125)
        x_ref = np.interp(times, t_ref, x_ref)
        print(f"| Exudyn reference | 32 elements, h = 0.0003125 s | | vs sdsm's reference "
              f"{np.abs(x_ref - ref).max() / scale:.2e} | |")
    for n_el, h in EXUDYN_GRID if "exudyn" in sides else ():
        best = math.inf
        for _ in range(repeat):
            t, x, wall = exudyn_solve(n_el, h)
            best = min(best, wall)
        err = np.abs(np.interp(times, t, x) - x_ref).max() / scale
        print(f"| Exudyn | {n_el} elements, h {h:.4g} | {(n_el + 1) * 4 + 2} | {err:.2e} "
              f"| {best:.4f} |", flush=True)
        if err <= TOL and best < found.get("exudyn", (math.inf,))[0]:
            found["exudyn"] = (best, f"{n_el} elements, h {h:.4g}")
    print()
    for side, (wall, what) in found.items():
        print(f"cheapest {side} at {TOL:g}: {what}, {wall:.4f} s")
    if len(found) == 2:
        print(f"integration alone: Exudyn / sdsm = {found['exudyn'][0] / found['sdsm'][0]:.1f}x")


def integration(repeat: int = 5) -> None:
    """Integration alone, the chosen configurations: ``sdsm.run`` of a built model against
    Exudyn's ``SolveDynamic`` (its static solve and build not counted), best of ``repeat``
    wall and CPU times each, in one process."""
    import sdsm

    model = sdsm.build(sdsm.case_from_text(case_text(**SDSM)))
    rows = {}
    for side in ("sdsm", "exudyn"):
        walls, cpus = [], []
        for _ in range(repeat):
            start, cpu = time.perf_counter(), time.process_time()
            if side == "sdsm":
                sdsm.run(model)
                walls.append(time.perf_counter() - start)
            else:
                walls.append(exudyn_solve(EXUDYN["elements"], EXUDYN["step"])[2])
            cpus.append(time.process_time() - cpu)
        rows[side] = (min(walls), min(cpus))
    print(f"integration alone, best of {repeat}: sdsm {SDSM}, Exudyn {EXUDYN}\n")
    print("| | wall [s] | CPU [s] |\n|---|---|---|")
    print(f"| sdsm.run | {rows['sdsm'][0]:.4f} | {rows['sdsm'][1]:.4f} |")
    print(f"| Exudyn SolveDynamic | {rows['exudyn'][0]:.4f} | {rows['exudyn'][1]:.4f} (with "
          "its build and static solve) |")
    print(f"| Exudyn / sdsm | {rows['exudyn'][0] / rows['sdsm'][0]:.1f} | "
          f"{rows['exudyn'][1] / rows['sdsm'][1]:.1f} |")


# --------------------------------------------------------------------------- phases
PHASES = r"""
import os, sys, time
os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")  # as the sdsm command sets it
last = (time.perf_counter(), time.process_time())
def lap(name):
    global last
    now = (time.perf_counter(), time.process_time())
    print(f"{name}\t{now[0] - last[0]:.4f}\t{now[1] - last[1]:.4f}"); last = now
import numpy; lap("import numpy")
import pydantic, yaml, typer; lap("import pydantic, yaml, typer")
import sdsm.cli.app; from sdsm.case import load_case; lap("import sdsm's command line and case models")
import scipy.linalg; lap("import scipy.linalg (the run's LAPACK calls)")
import h5py; lap("import h5py")
import sdsm.api as api; lap("import the rest of sdsm")
doc = load_case(sys.argv[1]); lap("load_case (YAML, validation)")
model = api.build(doc); lap("build")
result = api.run(model); lap("run (integration)")
api.write(result, doc, sys.argv[2], force=True); lap("write (HDF5)")
"""
"""sdsm's process in phases (wall and CPU time of each, in turn; the command also prints a
summary, not timed here)."""

EXUDYN_PHASES = r"""
import sys, time
last = (time.perf_counter(), time.process_time())
def lap(name):
    global last
    now = (time.perf_counter(), time.process_time())
    print(f"{name}\t{now[0] - last[0]:.4f}\t{now[1] - last[1]:.4f}"); last = now
import numpy; lap("import numpy")
import exudyn; lap("import exudyn")
sys.path.insert(0, sys.argv[1])
import whole_process as bench; lap("(this script)")
t, x, wall = bench.exudyn_solve(bench.EXUDYN["elements"], bench.EXUDYN["step"])
total = time.perf_counter() - last[0]
print(f"build, static solve\t{total - wall:.4f}\t")
print(f"SolveDynamic (integration)\t{wall:.4f}\t")
lap("build, static solve, SolveDynamic")
"""
"""Exudyn's script in phases (the build and static solve are timed together with the transient
in CPU time; their wall times apart)."""


FLOOR = "import numpy, pydantic, yaml, typer, h5py"
"""The libraries every ``sdsm run`` imports before any of sdsm's own work (scipy besides, for
the run's LAPACK calls): a process importing them and doing nothing else shows how much of
Exudyn's whole script is left for sdsm."""


def harness(pairs: int) -> None:
    import resource

    with tempfile.TemporaryDirectory() as tmp, tempfile.TemporaryDirectory() as cache:
        directory = Path(tmp)
        setup(directory)
        env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONPYCACHEPREFIX=cache)
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        case, out = directory / "hanging_sway.yaml", directory / "out.h5"
        commands = {
            "sdsm": [sys.executable, "-c", ENTRY, "run", str(case), "-o", str(out), "--force"],
            "exudyn": [sys.executable, str(Path(__file__).resolve()), "exudyn", str(directory)],
        }

        def once(cmd):
            start = time.perf_counter()
            proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.PIPE)
            _, status, usage = os.wait4(proc.pid, 0)
            wall = time.perf_counter() - start
            proc.returncode = os.waitstatus_to_exitcode(status)
            if proc.returncode:
                raise SystemExit(f"{' '.join(cmd)} exited {proc.returncode}:\n"
                                 f"{proc.stderr.read().decode()}")
            proc.stderr.close()
            return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0

        for cmd in commands.values():
            once(cmd)  # bytecode
        rows = {side: [] for side in commands}
        for _ in range(pairs):
            for side, cmd in commands.items():
                rows[side].append(once(cmd))
        print(f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
              f"; sdsm {SDSM}, Exudyn {EXUDYN}; medians of {pairs} pairs; load average "
              f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}\n")
        print("| | wall [s] | CPU [s] | peak memory [MiB] |\n|---|---|---|---|")
        names = {"sdsm": "`sdsm run` (whole process)", "exudyn": "Exudyn's whole script"}
        for side, values in rows.items():
            wall, cpu, mem = (statistics.median(v) for v in zip(*values))
            print(f"| {names[side]} | {wall:.3f} | {cpu:.3f} | {mem:.0f} |")
        ratio = [(e[0] / s[0], e[1] / s[1]) for s, e in zip(rows["sdsm"], rows["exudyn"])]
        print(f"| Exudyn / sdsm (pair by pair) | {statistics.median(r[0] for r in ratio):.2f} | "
              f"{statistics.median(r[1] for r in ratio):.2f} | |")
        for side, code, args in (("sdsm", PHASES, [str(case), str(out)]),
                                 ("Exudyn", EXUDYN_PHASES, [str(Path(__file__).parent)])):
            phases = subprocess.run([sys.executable, "-c", code, *args], cwd=ROOT, env=env,
                                    capture_output=True, text=True, check=True).stdout
            print(f"\nphases of {side}'s process (one further process, in turn):\n")
            print("| phase | wall [s] | CPU [s] |\n|---|---|---|")
            for line in phases.splitlines():
                name, wall, cpu = line.split("\t")
                print(f"| {name} | {float(wall):.3f} | {float(cpu):.3f} |" if cpu else
                      f"| {name} | {float(wall):.3f} | |")
        exudyn_cpu = statistics.median(e[1] for e in rows["exudyn"])
        print("\nfloors (no work; CPU time as a fraction of Exudyn's whole script):\n")
        print("| process | wall [s] | CPU [s] | CPU / Exudyn's |\n|---|---|---|---|")
        for code in ("pass", "import numpy", FLOOR):
            walls, cpus = zip(*(once([sys.executable, "-c", code])[:2] for _ in range(pairs)))
            cpu = statistics.median(cpus)
            print(f"| `python -c '{code}'` | {statistics.median(walls):.3f} | {cpu:.3f} | "
                  f"{cpu / exudyn_cpu:.2f} |")
        print(f"\nload average {', '.join(f'{x:.1f}' for x in os.getloadavg())} at the end")


def main(argv=None) -> int:
    if argv is None:
        argv = sys.argv[1:]
    if argv[:1] in (["setup"], ["exudyn"]):
        {"setup": setup, "exudyn": exudyn}[argv[0]](Path(argv[1]))
        return 0
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("what", nargs="?", choices=["search", "integration"],
                        help="search configurations; or time the chosen ones' integration")
    parser.add_argument("--pairs", type=int, default=5, help="pairs of processes (5)")
    parser.add_argument("--side", choices=["sdsm", "exudyn"],
                        help="search one side's configurations only")
    args = parser.parse_args(argv)
    if args.what == "search":
        search(sides=(args.side,) if args.side else ("sdsm", "exudyn"))
    elif args.what == "integration":
        integration()
    else:
        harness(args.pairs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
