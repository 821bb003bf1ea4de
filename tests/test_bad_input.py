"""Bad case input is a clean, located error, and a run's resources are bounded before it
starts: every reproduction of issue 11 (items 4 and 6) asserts its exit code and its message.

Most go through the Python API (:func:`sdsm.api.validate` / :func:`sdsm.api.check` /
:func:`sdsm.runner.run_case` on a case file: what ``sdsm validate`` and ``sdsm run`` call);
a few through the command line in a subprocess, including the alias bomb's memory.
"""
from __future__ import annotations

import doctest
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml

import sdsm
import sdsm.case.budget as budget
from sdsm.api import check, validate
from sdsm.case.yamlio import LimitError, expanded_size, parse_yaml
from sdsm.errors import CaseError, PhysicsError, SdsmError
from sdsm.runner import run_case

ROOT = Path(__file__).resolve().parents[1]

# line numbers below are those of this text (1-based)
CASE = """\
name: bad
laws:
  sway: {type: harmonic, amplitude: 0.01, frequency: 0.5, ramp_time: 0.5}
  grow: {type: linear, speed: 1.0}
components:
  - id: rope
    type: string
    length: 30.0
    linear_density: 1.0
    tension: {type: gravity, end_mass: car}
    trials: 8
  - id: car
    type: point_mass
    mass: 500
  - {id: shoe, type: spring, stiffness: 5000, direction: lateral, ends: [car, ground]}
  - {id: top, type: support}
interfaces:
  - {type: join, points: [rope.start, top]}
  - {type: join, points: [rope.end, car]}
excitations: [{type: motion, support: top, direction: lateral, displacement: sway}]
solver:
  end_time: 2.0
  output_step: 0.01
  atol: 1.0e-10
"""


def _case(tmp_path: Path, old: str = "", new: str = "", text: str = CASE) -> Path:
    if old:
        assert old in text, old
        text = text.replace(old, new, 1)
    path = tmp_path / "case.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def _error(call, path: Path) -> SdsmError:
    with pytest.raises(SdsmError) as info:
        call(sdsm.load_case(path))
    return info.value


# (id, old text, new text, the call, exit code, message with {f} for the file)
REPRODUCTIONS = [
    ("mass-yes", "mass: 500", "mass: yes", validate, 2,
     "{f}:14: components.car.mass: expected a number [kg], got a boolean (yes)"),
    ("trials-on", "trials: 8", "trials: on", validate, 2,
     "{f}:11: components.rope.trials: expected an integer [-], got a boolean (on)"),
    ("stiffness-true", "stiffness: 5000", "stiffness: true", validate, 2,
     "{f}:15: components.shoe.stiffness: expected a number [N/m], got a boolean (true)"),
    ("atol-inf", "atol: 1.0e-10", "atol: .inf", validate, 2,
     "{f}:24: solver.atol: must be a finite number, got inf"),
    ("ramp-1e-308", "ramp_time: 0.5", "ramp_time: 1e-308", validate, 2,
     "{f}:3: laws.sway.ramp_time: too short: the ramp's jerk scale (1 / ramp_time)^3 would "
     "overflow; expected 0 (no ramp) or at least 1e-100 s, got 1e-308"),
    ("frequency-1e308", "frequency: 0.5", "frequency: 1e308", validate, 2,
     "{f}:3: laws.sway.frequency: too high: the law's jerk (2 pi frequency)^3 would overflow; "
     "expected at most 1.59e+99 Hz, got 1e+308"),
    ("end-time-1e308", "end_time: 2.0", "end_time: 1e308", validate, 2,
     "{f}: output.max_bytes: the run would write without bound (solver.end_time 1e+308 s / "
     "solver.output_step 0.01 s = inf rows x "),
    ("output-step-1e-308", "output_step: 0.01", "output_step: 1e-308", validate, 2,
     "{f}: output.max_bytes: the run would write without bound (solver.end_time 2 s / "
     "solver.output_step 1e-308 s = inf rows x "),
    ("rows-1e8", "end_time: 2.0\n  output_step: 0.01", "end_time: 1e5\n  output_step: 1e-3",
     validate, 2, "{f}: output.max_bytes: the run would write about 211 GiB (solver.end_time "
     "100000 s / solver.output_step 0.001 s = 1e+08 rows x 283 values, mostly grid fields: "
     "output.grid_points, output.grid, output.fields), over the limit 2 GiB; raise "
     "output.max_bytes or coarsen solver.output_step"),
    ("end-time-1e12", "end_time: 2.0", "end_time: 1e12", validate, 2,
     "{f}: output.max_bytes: the run would write about 201 PiB (solver.end_time 1e+12 s"),
    ("linear-density-1e308", "linear_density: 1.0", "linear_density: 1e308", validate, 2,
     "{f}:6: components.rope: model coefficients out of floating-point range at t = 0 s "
     "(linear_density 1e+308 kg/m, length 30 m, tension inf to nan N"),
    ("gravity-1e308", "name: bad\n", "name: bad\ngravity: 1e308\n", validate, 2,
     "{f}:7: components.rope: model coefficients out of floating-point range at t = 0 s"),
    ("length-1e308", "length: 30.0", "length: 1e308", validate, 2,
     "{f}:6: components.rope: model coefficients out of floating-point range at t = 0 s "
     "(linear_density 1 kg/m, length 1e+308 m"),
    ("length-scale-1e308", "length: 30.0", "length: {offset: 30, terms: [{law: grow, scale: "
     "1e308}]}", validate, 2, "{f}:8: components.rope.length: out of floating-point range at "
     "t = "),
    ("nesting-400", "mass: 500", "mass: " + "[" * 400 + "1" + "]" * 400, validate, 2,
     "{f}:14: YAML over a limit: nested more than 64 levels deep"),
    ("integer-5001-digits", "mass: 500", "mass: " + "9" * 5001, validate, 2,
     "{f}:14: YAML over a limit: an integer of 5001 characters; at most 400 (numbers end "
     "near 1.8e308)"),
    ("integer-390-digits", "mass: 500", "mass: " + "9" * 390, validate, 2,
     "{f}:14: components.car.mass: expected a number, got an integer of 390 digits"),
    ("steps-1e12-1e11", "end_time: 2.0\n  output_step: 0.01",
     "end_time: 1e12\n  output_step: 1e11", check, 2,
     "{f}:21: solver.max_steps: the run needs at least "),
    ("stiffness-1e308", "stiffness: 5000", "stiffness: 1e308", check, 2,
     "{f}:21: solver.max_steps: the run needs at least 1.5e+152 DOP853 steps (its highest "
     "natural frequency 7.12e+151 Hz over 2 s: an explicit method's step stays below 5.96 / "
     "omega), more than solver.max_steps 1000000; use an implicit method"),
    ("alpha-steps", "atol: 1.0e-10", "method: generalized_alpha\n  max_step: 1e-6", validate, 2,
     "{f}:21: solver.max_steps: the run needs at least 2010000 generalized_alpha steps (201 "
     "output intervals x ceil(solver.output_step / solver.max_step 1e-06 s)), more than the "
     "limit 1000000; raise solver.max_steps or shorten the run"),
]


@pytest.mark.parametrize("old, new, call, code, message",
                         [r[1:] for r in REPRODUCTIONS], ids=[r[0] for r in REPRODUCTIONS])
def test_bad_input_is_a_located_error(tmp_path, old, new, call, code, message):
    path = _case(tmp_path, old, new)
    error = _error(call, path)
    assert error.exit_code == code
    assert str(error).startswith(message.format(f=path)), str(error)
    assert "\n" not in str(error)


def test_table_of_huge_values_is_refused(tmp_path):
    # +-1e308 samples: the spline's rates overflow (NaN lengths used to pass `<= 0` checks)
    (tmp_path / "big.csv").write_text("t,l\n0,1e308\n1,-1e308\n2,1e308\n3,-1e308\n",
                                      encoding="utf-8")
    path = _case(tmp_path, "laws:\n", "laws:\n  tab: {type: tabulated, file: big.csv}\n")
    path.write_text(path.read_text().replace("length: 30.0", "length: {terms: [{law: tab}]}"))
    error = _error(validate, path)
    assert error.exit_code == 2
    assert str(error).startswith(f"{path}:9: components.rope.length: out of floating-point "
                                 "range at t = 0 s (l = nan, dl = nan, ddl = nan)"), str(error)


@pytest.mark.parametrize("target, kind", [("/dev/zero", "a device"),
                                          ("fifo", "a FIFO (named pipe)"),
                                          (".", "a directory")])
def test_tables_are_regular_files_only(tmp_path, target, kind):
    if target == "fifo":
        os.mkfifo(tmp_path / "fifo")  # opening it for reading would block without O_NONBLOCK
    path = _case(tmp_path, "laws:\n", f"laws:\n  tab: {{type: tabulated, file: '{target}'}}\n")
    code = ("import sdsm, sys\nfrom sdsm.api import validate\n"
            "try:\n    validate(sdsm.load_case(sys.argv[1]))\n"
            "except sdsm.errors.SdsmError as e:\n    print(e.exit_code, e)\n")
    res = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True,
                         text=True, timeout=120, env=_env())
    expected = "a directory, not a file" if kind == "a directory" else f"{kind}, not a regular file"
    assert res.stdout.startswith(f"2 {path}:3: laws.tab.file: tabulated law file "), res.stdout
    assert f"cannot be read (is {expected}); expected a CSV file" in res.stdout, res.stdout


def test_case_file_that_is_a_fifo_is_refused(tmp_path):
    os.mkfifo(tmp_path / "case.yaml")
    res = _cli("validate", tmp_path / "case.yaml")
    assert res.returncode == 2
    assert res.stderr == (f"error: {tmp_path / 'case.yaml'}: is a FIFO (named pipe), not a "
                          "regular file\n")


def test_max_bytes_is_a_limit_an_override_raises(tmp_path):
    longer = ("end_time: 2.0\n  output_step: 0.01", "end_time: 1e3\n  output_step: 1e-3")
    path = _case(tmp_path, *longer)
    error = _error(validate, path)
    assert str(error).startswith(f"{path}: output.max_bytes: the run would write about 2.11 GiB")
    raised = _case(tmp_path, text=CASE.replace(*longer) + "output: {max_bytes: 1e10}\n")
    validate(sdsm.load_case(raised))  # the estimate is within the raised limit
    # the message is located at the key once the file has it
    lower = _case(tmp_path, "atol: 1.0e-10", "atol: 1.0e-10\noutput:\n  max_bytes: 1000")
    error = _error(validate, lower)
    assert str(error).startswith(f"{lower}:26: output.max_bytes: the run would write about "
                                 "447 KiB (solver.end_time 2 s / solver.output_step 0.01 s = "
                                 "202 rows x 283 values"), str(error)


def test_run_refuses_before_writing_anything(tmp_path):
    path = _case(tmp_path, "end_time: 2.0", "end_time: 1e5")
    with pytest.raises(CaseError, match="output.max_bytes: the run would write about"):
        run_case(sdsm.load_case(path), tmp_path / "out.h5", handle_signals=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.yaml"]


def test_estimate_counts_what_the_writer_writes(tmp_path):
    """The estimate is an upper bound on the values per output time of a real result, within
    a few values per component (the boundary terms a join removes)."""
    import h5py

    doc = sdsm.load_case(_case(tmp_path))
    written, result = run_case(doc, tmp_path / "out.h5", handle_signals=False)
    e = budget.estimate(doc.case)
    with h5py.File(written) as f:
        values = []
        f.visititems(lambda name, obj: values.append(obj.size // obj.shape[0])
                     if isinstance(obj, h5py.Dataset) and obj.ndim and obj.shape[0] ==
                     result.time.size else None)
    assert e.rows >= result.time.size >= e.rows - 1
    assert e.values >= sum(values) >= e.values - 8
    assert e.coordinates >= result.z.shape[1] >= e.coordinates - 4


def test_adaptive_run_stops_at_max_steps(tmp_path):
    path = _case(tmp_path, "atol: 1.0e-10", "atol: 1.0e-10\n  max_steps: 20\n  method: Radau")
    with pytest.raises(PhysicsError) as info:
        sdsm.run(sdsm.build(sdsm.load_case(path)))
    assert str(info.value).startswith("solver.max_steps: 20 integrator steps taken at t = ")
    assert info.value.exit_code == 3
    assert info.value.partial is not None


def test_modes_along_is_bounded(tmp_path):
    res = _cli("modes", _case(tmp_path), "--along", "0:2:1000000000")
    assert res.returncode == 2, res.stderr
    assert res.stderr == ("error: --along: 1000000000 times, more than 100000 (one "
                          "eigen-analysis each); take fewer times\n")


def test_cli_boolean_for_a_number(tmp_path):
    path = _case(tmp_path, "mass: 500", "mass: yes")
    res = _cli("run", path, "-o", tmp_path / "out.h5")
    assert res.returncode == 2
    assert res.stderr == (f"error: {path}:14: components.car.mass: expected a number [kg], "
                          "got a boolean (yes)\n")
    assert not (tmp_path / "out.h5").exists()


# --------------------------------------------------------------------------- YAML work
def _bomb(levels: int = 40, width: int = 10) -> str:
    lines = ["a0: &a0 [" + ", ".join(["x"] * width) + "]"]
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * width) + "]")
    return "\n".join(lines) + "\n"


def test_expanded_size_counts_aliases_by_what_they_name():
    text = "a: &x [1, 2]\nb: [*x, *x]\n"
    node = yaml.compose(text, Loader=yaml.SafeLoader)
    # root, key a, the list and its 2 items, key b, the outer list and twice the 3 nodes of x
    assert expanded_size(node) == 1 + 1 + 3 + 1 + 1 + 2 * 3
    data, _ = parse_yaml(text, "x.yaml")
    assert data == {"a": [1, 2], "b": [[1, 2], [1, 2]]}


def test_alias_bomb_is_refused_before_anything_is_built(monkeypatch):
    """10^40 nodes once expanded, in 3 KB of text: refused from the node graph, before a single
    node is constructed (counted, not timed)."""
    constructed = []
    original = yaml.constructor.BaseConstructor.construct_object

    def counting(self, node, deep=False):
        constructed.append(node)
        return original(self, node, deep)

    monkeypatch.setattr(yaml.constructor.BaseConstructor, "construct_object", counting)
    text = _bomb()
    assert len(text) < 4000
    with pytest.raises(CaseError) as info:
        parse_yaml(text, "bomb.yaml")
    assert str(info.value) == ("bomb.yaml:6: YAML over a limit: the document expands to more "
                               "than 1000000 nodes (through aliases: each *name counts as "
                               "what it names)")
    assert constructed == []
    with pytest.raises(LimitError):  # a recursive alias has no finite size
        expanded_size(yaml.compose("a: &x [1, *x]\n", Loader=yaml.SafeLoader))


def test_alias_bomb_subprocess_memory(tmp_path):
    """The command line refuses the bomb (900 nested aliases: too deep once expanded, whatever
    its size) with little memory: a very
    generous bound on the peak RSS of the whole process (interpreter and imports included)."""
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text(_bomb(levels=900, width=2), encoding="utf-8")
    # a fresh wrapper whose only child is the command: RUSAGE_CHILDREN is that child's peak
    code = textwrap.dedent("""
        import resource, subprocess, sys
        res = subprocess.run([sys.executable, "-m", "sdsm.cli.app", "validate", sys.argv[1]],
                             capture_output=True, text=True, timeout=120)
        sys.stderr.write(res.stderr)
        print(res.returncode, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
    """)
    res = subprocess.run([sys.executable, "-c", code, str(bomb)], capture_output=True,
                         text=True, timeout=180, env=_env())
    assert res.stderr == f"error: {bomb}:837: YAML over a limit: nested more than 64 levels deep\n"
    status, rss_kib = res.stdout.split()
    assert status == "2"
    assert int(rss_kib) < 400 * 1024  # the unbounded loader took 7.9 GB


def test_budget_doctest():
    assert doctest.testmod(budget).failed == 0


# --------------------------------------------------------------------------- helpers
def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _cli(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sdsm.cli.app", *map(str, args)],
                          capture_output=True, text=True, timeout=120, env=_env())
