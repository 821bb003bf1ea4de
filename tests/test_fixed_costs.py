"""Fixed costs (issue 12, item 6) as structure, not timing (the times are
``python tests/bench/fixed_costs.py``): what validating, building and a short run import, and
how often the configuration check evaluates a component's coefficients.

Modules are read from ``sys.modules`` when a fresh interpreter ends (an ``atexit`` handler:
``sdsm validate`` leaves through ``os._exit`` after running them, :mod:`sdsm.cli.process`).
"""
from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import sdsm
from sdsm.assembly.build import check_build
from sdsm.components.distributed import Distributed
from sdsm.errors import BuildError
from sdsm.solve.timeline import COEFFICIENT_SAMPLES, check_configuration, output_times

ROOT = Path(__file__).resolve().parents[1]
CASES = sorted((ROOT / "cases").glob("*.yaml"))
STUDIES = [ROOT / "cases" / "studies" / "hanging_sweep.yaml"]  # 4 cases (the other has 200)
HEAVY = ("scipy.signal", "h5py", "matplotlib", "dask")
REPORT = ("import atexit, json, sys; atexit.register(lambda: print(json.dumps(sorted("
          "m for m in sys.modules if m.split('.')[0] in ('scipy', 'h5py', 'matplotlib', "
          "'dask'))), file=sys.stderr)); ")


def imported(code: str, *args) -> tuple[subprocess.CompletedProcess, set[str]]:
    """Run ``code`` in a fresh interpreter; ``(process, the scipy, h5py, matplotlib and dask
    modules loaded when it ended)``."""
    proc = subprocess.run([sys.executable, "-c", REPORT + code, *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT, timeout=300,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    last = proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else "null"
    return proc, set(json.loads(last))


def heavy(modules: set[str]) -> list[str]:
    return sorted(m for m in modules if m in HEAVY or m.split(".")[0] in HEAVY[1:])


def test_validate_command_imports_no_heavy_library():
    """`sdsm validate` of every shipped case (and a study) through the console entry point."""
    proc, modules = imported("from sdsm.cli import main; sys.argv[0] = 'sdsm'; main()",
                             "validate", *CASES, *STUDIES)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.count("\nok  ") + proc.stdout.startswith("ok  ") == len(CASES) + 4
    assert heavy(modules) == [] and "scipy" not in modules, sorted(modules)


def test_load_validate_and_build_import_no_heavy_library():
    """The Python API: loading, validating and building every shipped case needs scipy's
    linear algebra at most (building), never signal processing, HDF5, plotting or dask."""
    proc, modules = imported(
        "import sdsm\nfor p in sys.argv[1:]:\n    doc = sdsm.load_case(p)\n"
        "    sdsm.validate(doc)\n    sdsm.build(doc)\n", *CASES)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert heavy(modules) == [], sorted(modules)
    assert "scipy.linalg" in modules  # the reports work: building does import scipy.linalg


@pytest.mark.parametrize("method", ["DOP853", "generalized_alpha"])
def test_short_run_imports_no_signal_processing(method):
    """Integrating a case without ride-quality results (whose filters are scipy.signal's)
    imports neither scipy.signal nor plotting nor dask (h5py only when writing)."""
    extra = ", 'solver.max_step=0.01'" if method == "generalized_alpha" else ""
    proc, modules = imported(
        "import sdsm\ndoc = sdsm.load_case(sys.argv[1], overrides=['solver.end_time=0.2', "
        f"'solver.method={method}'{extra}])\nresult = sdsm.run(sdsm.build(doc))\n"
        "assert result.time[-1] == 0.2, result.time[-1]\n", ROOT / "cases" / "hanging_short.yaml")
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert heavy(modules) == [], sorted(modules)


# --------------------------------------------------------------------------- coefficient check
def _string():
    """The hoist rope of cases/hanging_short.yaml, its slice and the output times."""
    doc = sdsm.load_case(ROOT / "cases" / "hanging_short.yaml")
    (comp, where), = check_build(doc).components
    s = doc.case.solver
    return comp, where, output_times(s.start_time, s.end_time, s.output_step)


def test_coefficients_of_a_string_are_evaluated_in_one_call(monkeypatch):
    """One call over the 401 times instead of 401 one-time calls."""
    comp, where, times = _string()
    calls = []
    original = Distributed.coefficients

    def counted(self, t, frozen=False):
        calls.append(np.ndim(t))
        return original(self, t, frozen)

    monkeypatch.setattr(Distributed, "coefficients", counted)
    check_configuration(SimpleNamespace(components=((comp, where),)), times)
    assert calls == [1]


@dataclasses.dataclass(frozen=True)
class _Overflowing(Distributed):
    """A string whose coefficients overflow after ``bad_after``."""

    bad_after: float = 0.0

    def coefficients(self, t, frozen=False):
        out = list(Distributed.coefficients(self, t, frozen))
        bad = np.asarray(t) > self.bad_after
        out[0] = np.where(bad, np.inf, out[0]) if np.ndim(t) else (
            np.inf if bad else out[0])
        return out


def test_a_non_float_falls_back_to_one_call_per_time():
    """A coefficient that overflows over the array is located by the one-time calls: at the
    first of the 401 checked times after ``bad_after`` (spacing ``(t1 - t0) / 400``)."""
    comp, where, times = _string()
    t0, t1 = times[0], times[-1]
    bad_after = 0.5 * (t0 + t1)
    stub = _Overflowing(**{f.name: getattr(comp, f.name) for f in dataclasses.fields(comp)},
                        bad_after=bad_after)
    with pytest.raises(BuildError) as info:
        check_configuration(SimpleNamespace(components=((stub, where),)), times)
    assert info.value.key == ("components", "hoist")
    message = str(info.value)
    assert "model coefficients out of floating-point range at t = " in message
    t_bad = float(message.split("at t = ")[1].split(" s")[0])
    assert bad_after < t_bad <= bad_after + (t1 - t0) / (COEFFICIENT_SAMPLES - 1) + 1e-6


# --------------------------------------------------------------------------- a study's cases
def test_overrides_copy_only_their_key_paths():
    """A study's case copies the containers along its overrides' key paths and shares the rest
    with the base data, which stays as it was (a deep copy of the whole case per case cost
    more than the rest of applying the overrides)."""
    import copy

    from sdsm.case.overrides import apply_overrides_tracked
    from sdsm.case.yamlio import parse_value

    data = parse_value((ROOT / "cases" / "hanging_short.yaml").read_text(encoding="utf-8"))
    before = copy.deepcopy(data)
    out, applied = apply_overrides_tracked(data, ["components.car.mass=1500.0",
                                                  "solver.end_time=0.5", "modes.count=2"])
    assert data == before
    car = next(i for i, c in enumerate(data["components"]) if c["id"] == "car")
    assert out["components"][car]["mass"] == 1500.0 and out["solver"]["end_time"] == 0.5
    assert [path for path, _ in applied] == [("components", car, "mass"), ("solver", "end_time"),
                                             ("modes", "count")]
    assert out["components"] is not data["components"] and out["solver"] is not data["solver"]
    others = [i for i in range(len(data["components"])) if i != car]
    assert others and all(out["components"][i] is data["components"][i] for i in others)
    assert out["interfaces"] is data["interfaces"] and out["output"] is data["output"]


def test_case_variants_give_what_case_from_text_gives(monkeypatch):
    """The same documents and the same errors, from one parse of the text, and no YAML written
    until a document's text is asked for."""
    from sdsm.case import loader

    base = ROOT / "cases" / "hanging_short.yaml"
    text = base.read_text(encoding="utf-8")
    variants = [(), ("components.car.mass=1500.0",), ("components.car.mass=-1",),
                ("components.nowhere.mass=1",), ("solver.end_time=0.5", "modes.count=2")]

    def outcome(fn, overrides):
        try:
            return fn(overrides)
        except sdsm.errors.CaseError as exc:
            return exc.errors

    expected = [outcome(lambda o: loader.case_from_text(text, name=str(base),
                                                        base_dir=base.parent, overrides=o), o)
                for o in variants]
    expected_text = expected[1].text
    parses, dumps = [], []
    parse, dump = loader.parse_yaml, loader.dump_yaml
    monkeypatch.setattr(loader, "parse_yaml", lambda *a: parses.append(1) or parse(*a))
    monkeypatch.setattr(loader, "dump_yaml", lambda *a: dumps.append(1) or dump(*a))
    variant = loader.case_variants(text, name=str(base), base_dir=base.parent)
    got = [outcome(variant, o) for o in variants]
    assert got == expected
    assert isinstance(got[2], list) and "mass" in got[2][0] and "nowhere" in got[3][0]
    assert len(parses) == 1 and dumps == []
    assert got[1].text == expected_text and len(dumps) == 1
    assert got[1].sha256 == expected[1].sha256 and "mass: 1500.0" in got[1].text
    assert got[0].text == text  # no overrides: the file's own text, not written again
