"""Fixed costs of the shipped cases (issue 12, item 6): what a user waits for before any
integration.

Run from the repository root (about 2 minutes, most of it the 200-case study)::

    python tests/bench/fixed_costs.py               # every shipped case and study
    python tests/bench/fixed_costs.py --only travel # the files whose name holds "travel"

For every file of ``cases/*.yaml`` and ``cases/studies/*.yaml`` it prints one row of a
markdown table:

- ``validate``: median wall time of 5 fresh processes of ``sdsm validate FILE`` (the console
  entry point :func:`sdsm.cli.main`, on this worktree), target 0.5 s. A study's row is the
  whole study: every one of its cases is validated.
- ``load + build``: median of 5 calls of ``sdsm.load_case`` + ``sdsm.build`` in one process
  whose imports are done, target 0.1 s, and the median CPU time of those calls; the ``first``
  column is the first of those calls, which also builds the case schema's validators and
  imports ``scipy.linalg`` (the elimination's pivoted QR). For a study
  it is its case 0 (the base case with the study's first overrides), one case of a sweep.

and the rows ``sdsm --help`` (target 0.2 s), ``python -c pass`` and ``python -c 'import
numpy'`` (no target: the floors under every ``validate``, the interpreter with its site
packages' start-up files and numpy, measured at the same time on the same machine). Next to
each wall time is the median CPU time of the process (user + system): on a shared machine the
wall time also holds the waits for a core, the CPU time much less.

Processes run with bytecode, as an installed sdsm has it (pip compiles on install): one
untimed run of each command writes it to a private cache, whatever
``PYTHONDONTWRITEBYTECODE`` says in this shell. Wall times of fresh processes follow the load
of the machine: compare figures taken in one run.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ENTRY = "import sys; from sdsm.cli import main; sys.argv[0] = 'sdsm'; main()"
TARGETS = {"validate": 0.5, "help": 0.2, "load_build": 0.1}

# One fresh interpreter per file: ``(first, median)`` of load + build, as JSON on stdout.
LOAD_BUILD = r"""
import json, statistics, sys, time
import sdsm
from sdsm.api import build, case_from_text, load_case
from sdsm.batch import is_study_file

path, repeats = sys.argv[1], int(sys.argv[2])
if is_study_file(path):
    from sdsm.batch.study import expand, load_study
    study = load_study(path)
    overrides = expand(study)[0][1]
    def load():
        return case_from_text(study.base_text, name=str(study.base_path),
                              base_dir=study.base_path.parent, overrides=overrides)
else:
    def load():
        return load_case(path)
walls, cpus = [], []
for _ in range(repeats):
    start, cpu = time.perf_counter(), time.process_time()
    build(load())
    walls.append(time.perf_counter() - start)
    cpus.append(time.process_time() - cpu)
print(json.dumps([walls[0], statistics.median(walls), statistics.median(cpus)]))
"""


def shipped(only: str | None) -> list[Path]:
    files = sorted((ROOT / "cases").glob("*.yaml")) + sorted(
        (ROOT / "cases" / "studies").glob("*.yaml"))
    return [f for f in files if only is None or only in f.name]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", help="only the files whose name contains this text")
    parser.add_argument("--repeats", type=int, default=5, help="runs per median (5)")
    args = parser.parse_args(argv)

    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONPYCACHEPREFIX=cache)
        env.pop("PYTHONDONTWRITEBYTECODE", None)

        def run(cmd):
            proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, env=env)
            if proc.returncode != 0:
                raise SystemExit(f"{' '.join(cmd)} exited {proc.returncode}:\n{proc.stderr}")
            return proc

        def median_wall(cmd) -> str:
            """``"wall (cpu)"``: medians of the wall time and of the process's CPU time."""
            run(cmd)  # writes the bytecode
            walls, cpus = [], []
            for _ in range(args.repeats):
                before = resource.getrusage(resource.RUSAGE_CHILDREN)
                start = time.perf_counter()
                run(cmd)
                walls.append(time.perf_counter() - start)
                after = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
            return statistics.median(walls), statistics.median(cpus)

        sdsm = [sys.executable, "-c", ENTRY]
        print(f"{platform.machine()}, {os.cpu_count()} cores, Python "
              f"{platform.python_version()}, load average "
              f"{', '.join(f'{x:.1f}' for x in os.getloadavg())} at the start; "
              f"medians of {args.repeats} runs [s]\n")
        print("| file | `sdsm validate` (< 0.5 s) | its CPU time | load + build (< 0.1 s) | "
              "its CPU time | first load + build |")
        print("|---|---|---|---|---|---|")
        worst = {"validate": 0.0, "load_build": 0.0}
        for path in shipped(args.only):
            rel = path.relative_to(ROOT)
            wall, cpu = median_wall(sdsm + ["validate", str(rel)])
            first, median, median_cpu = json.loads(run([sys.executable, "-c", LOAD_BUILD,
                                                        str(rel), str(args.repeats)]).stdout)
            worst["validate"] = max(worst["validate"], wall)
            worst["load_build"] = max(worst["load_build"], median)
            print(f"| {rel} | {wall:.3f}{mark(wall, 'validate')} | {cpu:.3f} | "
                  f"{median:.4f}{mark(median, 'load_build')} | {median_cpu:.4f} | {first:.3f} |",
                  flush=True)
        helped, cpu = median_wall(sdsm + ["--help"])
        print(f"| `sdsm --help` (< 0.2 s) | {helped:.3f}{mark(helped, 'help')} | {cpu:.3f} | | | |")
        for floor in ("pass", "import numpy"):
            wall, cpu = median_wall([sys.executable, "-c", floor])
            print(f"| `python -c '{floor}'` (floor) | {wall:.3f} | {cpu:.3f} | | | |")
        print(f"\nload average {', '.join(f'{x:.1f}' for x in os.getloadavg())} at the end")
    met = (worst["validate"] < TARGETS["validate"] and worst["load_build"] < TARGETS["load_build"]
           and helped < TARGETS["help"])
    print("all targets met" if met else "targets missed: rows marked (!)")
    return 0


def mark(value: float, target: str) -> str:
    return "" if value < TARGETS[target] else " (!)"


if __name__ == "__main__":
    sys.exit(main())
