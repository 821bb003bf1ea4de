"""Fuzzing: every input either runs or fails with the one-line typed error (exit 1-4), within
a time bound; never an unexpected exception (which the CLI reports as an internal error with
exit code 70), never a hang, nothing half-written.

The inputs: mutated case documents and arbitrary YAML data; every numeric field of the shipped
cases (and of a case of the features none of them has: tabulated laws and rail profiles,
linear, polynomial and constant laws, a constant tension, a force) and of the shipped studies,
set to non-finite, extreme, boolean, huge-integer, text, list and null values; hostile CSV
tables; tampered checkpoints (each field deleted, retyped, NaN; bytes flipped) and manifests
(each field deleted or retyped, digests recomputed or not); hostile file names and paths
(newlines, ``$(...)``, quotes, long names, ``..``, FIFOs, /dev/zero, symlinks, directories)
for case, study, table, result and ``-o`` paths of forked command lines.

The default run is derandomized (the same inputs every time) and short; ``SDSM_FUZZ_EXAMPLES``
scales every test, ``SDSM_FUZZ_<TEST>`` sets one test's count, ``SDSM_FUZZ_VALIDATE`` and
``SDSM_FUZZ_RUN`` the shares of the case inputs validated and run (README, Reliability).
"""
import contextlib
import copy
import functools
import json
import math
import os
import signal
import stat
import tempfile
import time
import zlib
from collections import Counter
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sdsm
from sdsm.batch import manifest as manifest_mod
from sdsm.batch.study import load_study, plan_study
from sdsm.errors import SdsmError
from sdsm.output.atomic import writer
from sdsm.output import checkpoint as ckpt_mod
from tests.forkrun import Forked

BASE = {
    "name": "fuzz",
    "laws": {
        "travel": {"type": "jerk_limited", "distance": 20.0, "max_speed": 2.0,
                   "max_acceleration": 1.0, "max_jerk": 1.5, "start_time": 0.1},
        "sway": {"type": "harmonic", "amplitude": 0.01, "frequency": 0.5, "ramp_time": 0.2},
    },
    "components": [
        {"id": "rope", "type": "string", "length": {"offset": 10.0, "terms": [{"law": "travel"}]},
         "linear_density": 1.0, "tension": {"type": "gravity", "end_mass": "car"}, "trials": 4},
        {"id": "ax", "type": "rod", "length": 10.0, "linear_density": 1.0,
         "axial_stiffness": 1.0e5, "trials": 3},
        {"id": "car", "type": "point_mass", "mass": 100.0},
        {"id": "top", "type": "support"},
        {"id": "shoe", "type": "spring", "stiffness": 1.0e3, "direction": "lateral",
         "ends": ["car", "ground"]},
        {"id": "dash", "type": "damper", "damping": 10.0, "direction": "lateral",
         "ends": ["car", "ground"]},
    ],
    "interfaces": [
        {"type": "join", "points": ["rope.start", "top"]},
        {"type": "join", "points": ["rope.end", "car"]},
        {"type": "fixed", "point": "ax.start"},
        {"type": "join", "points": ["ax.end", "car"]},
    ],
    "excitations": [{"type": "motion", "support": "top", "direction": "lateral",
                     "displacement": "sway"}],
    "solver": {"end_time": 0.3, "output_step": 0.1, "method": "Radau"},
    "output": {"grid_points": 5},
}

# SDSM_FUZZ_EXAMPLES scales every property test below (SDSM_FUZZ_<TEST>, e.g.
# SDSM_FUZZ_NUMERIC=40000, sets one test's count); the default run tries a fixed set of inputs
# (derived from the tests' source), so CI is reproducible; a longer run (any of them set)
# explores new random ones each time
EXAMPLES = int(os.environ.get("SDSM_FUZZ_EXAMPLES", "60"))
EXPLORE = any(k.startswith("SDSM_FUZZ_") for k in os.environ)


def _examples(name: str, share: float) -> int:
    return int(os.environ.get(f"SDSM_FUZZ_{name}", max(1, int(EXAMPLES * share))))


OUTCOMES: Counter = Counter()  # per input tried: how it ran (OK_OUTCOMES) or the error class
OK_OUTCOMES = {"ran", "valid", "loaded", "resumed", "manifest accepted", "cli exit 0"}


@pytest.fixture(scope="module", autouse=True)
def _report_counts():
    yield
    tried = sum(OUTCOMES.values())
    ok = {k: v for k, v in OUTCOMES.items() if k in OK_OUTCOMES}
    errors = {k: v for k, v in OUTCOMES.items() if k not in OK_OUTCOMES}
    print(f"\n[fuzz] {tried} inputs tried: {sum(ok.values())} ran or accepted "
          f"({', '.join(f'{k} {v}' for k, v in sorted(ok.items()))}), "
          f"{sum(errors.values())} clean errors "
          f"({', '.join(f'{k} {v}' for k, v in sorted(errors.items()))}), "
          "0 tracebacks, 0 hangs")


ODD_VALUES = st.sampled_from([
    None, 0, -1, 1, 0.5, -0.5, 1e308, -1e308, math.inf, -math.inf, math.nan, 10**12, "abc",
    "", "car", "rope.end", "travel", [], [1, 2], {}, {"type": "constant"}, True, False,
    {"a": {"b": {"c": {"d": [1, {"e": None}]}}}}, "lateral", "axial", "1e3",
])


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


ALL_PATHS = [p for p in _paths(BASE) if p]


def _mutate(doc, path, action, value):
    parent = doc
    for key in path[:-1]:
        parent = parent[key]
    key = path[-1]
    if action == "delete":
        del parent[key]
    elif action == "replace":
        parent[key] = value
    elif action == "extra" and isinstance(parent[key], dict):
        parent[key]["unexpected_key"] = value
    elif action == "duplicate" and isinstance(parent, list):
        parent.append(copy.deepcopy(parent[key]))
    return doc


MUTATION = st.tuples(st.sampled_from(ALL_PATHS),
                     st.sampled_from(["delete", "replace", "extra", "duplicate", "replace"]),
                     ODD_VALUES)


def _check_one(doc) -> str:
    return _check_text(yaml.safe_dump(doc, sort_keys=False), ROOT, SCRATCH)


def test_base_case_runs():
    text = yaml.safe_dump(BASE, sort_keys=False)
    assert _check_text(text, ROOT, SCRATCH, tier="run") == "ran"


def test_absurd_length_is_an_input_error_not_an_overflow():
    # found by a random fuzz run in CI: l**2 of a 1e308 m length raised OverflowError; the
    # configuration check now refuses coefficients out of floating-point range, keyed by the
    # component (exit 2)
    doc = _mutate(copy.deepcopy(BASE), ("components", 0, "length"), "replace", 1e308)
    text = yaml.safe_dump(doc, sort_keys=False)
    assert _check_text(text, ROOT, SCRATCH, tier="run") == "BuildError"


@settings(max_examples=_examples("MUTATED", 1), deadline=None, derandomize=not EXPLORE,
          database=None, suppress_health_check=list(HealthCheck))
@given(st.lists(MUTATION, min_size=1, max_size=3))
def test_mutated_cases_run_or_fail_cleanly(mutations):
    doc = copy.deepcopy(BASE)
    for path, action, value in mutations:
        try:
            doc = _mutate(doc, path, action, value)
        except (KeyError, IndexError, TypeError):
            continue  # an earlier mutation removed or retyped this path
    _check_one(doc)


@settings(max_examples=_examples("DOCUMENTS", 0.5), deadline=None, derandomize=not EXPLORE,
          database=None, suppress_health_check=list(HealthCheck))
@given(st.recursive(st.none() | st.booleans() | st.floats() | st.text(max_size=5)
                    | st.integers(),
                    lambda inner: st.lists(inner, max_size=3)
                    | st.dictionaries(st.text(max_size=5), inner, max_size=3),
                    max_leaves=20))
def test_arbitrary_documents_fail_cleanly(document):
    _check_one(document)


# =========================================================================================
# Beyond mutated documents (issue 11 item 10): every numeric field of the shipped cases and
# studies with hostile values, tampered checkpoints and manifests, hostile file names and
# paths at the command line. Each input runs or stops with a one-line typed error within a
# time bound (SIGALRM in-process, a timeout for forked command lines); a hang or any other
# exception fails the test. SDSM_FUZZ_EXAMPLES scales every test below; SDSM_FUZZ_RUN (0..1,
# default 0.25) is the fraction of the numeric inputs that are also built, integrated briefly
# and written (the others are validated only), so a long run can try many inputs.
# =========================================================================================

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted((ROOT / "cases").glob("*.yaml"))
STUDIES = sorted((ROOT / "cases" / "studies").glob("*.yaml"))
HANG_SECONDS = float(os.environ.get("SDSM_FUZZ_HANG", "60"))  # per input: longer is a hang
BRIEF_RUN = 0.2  # integration time of an input that runs (then a clean Interrupted)
# the share of the case inputs that go on to sdsm.validate (budget, plausibility, the
# configuration over the run), and of those that are also built, integrated briefly and
# written; the others are only loaded (schema validation), so a long run can try many
VALIDATE_SHARE = float(os.environ.get("SDSM_FUZZ_VALIDATE", "1"))
RUN_SHARE = float(os.environ.get("SDSM_FUZZ_RUN", "0.25"))
SCRATCH = Path(tempfile.mkdtemp(prefix="sdsm-fuzz-"))  # results of the inputs that run


class Hang(BaseException):
    """An input that took longer than HANG_SECONDS (a BaseException: nothing may catch it)."""


@contextmanager
def time_bound(seconds: float = HANG_SECONDS, what=None):
    def expire(signum, frame):  # names the input: hypothesis reports no example of a Hang
        raise Hang(f"no answer within {seconds} s for {str(what)[:5000]!r}")

    old = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _clean(err: SdsmError) -> str:
    message = str(err)
    assert message and "\n" not in message and "Traceback" not in message, repr(message)
    assert err.exit_code in (1, 2, 3, 4, 75), (err.exit_code, message)
    OUTCOMES[type(err).__name__] += 1
    return type(err).__name__


# YAML texts put in place of a number: the non-finite and extreme floats, signed zero, the
# YAML 1.1 booleans, a 5001-digit integer, texts that look like numbers, other node kinds
HOSTILE = [".inf", "-.inf", ".nan", "0", "-0.0", "1.0e+308", "-1.0e+308", "5.0e-324", "-1",
           "yes", "no", "true", "on", "off", "1" + "0" * 5000, "-1" + "0" * 5000, "abc", "'12'",
           "1e3", "0x10", "1_000", "[1, 2]", "[]", "{}", "null", '""', "2.5e-310", "-5.0e-324",
           "1.7976931348623157e+308", "9007199254740993", "{a: 1}", "!!binary AAAA",
           "2001-12-14", "!!set {a: null}"]
SENTINEL = "FUZZ__VALUE__FUZZ"


def _numeric_leaves(node, prefix=()):
    """Key paths of the int and float leaves (not booleans) of plain data."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _numeric_leaves(v, prefix + (k,))
    elif isinstance(node, (list, tuple)):
        for i, v in enumerate(node):
            yield from _numeric_leaves(v, prefix + (i,))
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        yield prefix


def _placeable(data, path) -> bool:
    """Whether ``path`` can be set in ``data``: every parent exists (a missing last key of a
    mapping is added, a missing mapping on the way too)."""
    node = data
    for key in path[:-1]:
        if isinstance(node, dict):
            node = node.get(key, {})
        elif isinstance(node, list) and isinstance(key, int) and key < len(node):
            node = node[key]
        else:
            return False
    return isinstance(node, dict) or (isinstance(node, list) and path[-1] < len(node))


def _set(data, path, value):
    node = data
    for key in path[:-1]:
        node = node.setdefault(key, {}) if isinstance(node, dict) else node[key]
    node[path[-1]] = value


def _field_paths(text: str, model) -> list[tuple]:
    """The numeric key paths of a document: those written in its text and those of the
    validated pydantic model (defaults included, from ``model_dump``) that can be placed."""
    data = yaml.safe_load(text)
    written = set(_numeric_leaves(data))
    dumped = set(_numeric_leaves(model.model_dump(by_alias=True)))
    return sorted(written | {p for p in dumped if _placeable(data, p)}, key=str)


def _with_values(text: str, changes) -> str:
    """``text`` (a YAML document) with each ``(path, yaml_text)`` of ``changes`` set."""
    data = yaml.safe_load(text)
    for i, (path, _) in enumerate(changes):
        _set(data, path, f"{SENTINEL}{i}")
    out = yaml.safe_dump(data, sort_keys=False, width=10**6)
    for i, (_, value) in enumerate(changes):
        out = out.replace(f"{SENTINEL}{i}", value)
    return out


# the features no shipped case has: tabulated laws and rail profiles (CSV files), linear,
# polynomial and constant laws, a constant tension, a force excitation
FEATURES = """name: features
laws:
  travel: {type: linear, speed: 1.0, initial: 2.0}
  sway: {type: tabulated, file: law.csv, scale: 1.0, time_offset: 0.0}
  push: {type: polynomial, coefficients: [0.0, 10.0, -1.0]}
  still: {type: constant, value: 0.0}
components:
  - {id: belt, type: string, length: 5.0, linear_density: 1.0, trials: 3,
     tension: {type: constant, value: 1000.0}}
  - {id: hoist, type: string, length: {offset: 10.0, terms: [{law: travel, scale: 1.0}]},
     linear_density: 2.0, tension: {type: gravity, end_mass: car}, trials: 3}
  - {id: car, type: point_mass, mass: 500.0}
  - {id: top, type: support}
  - {id: rail, type: support}
  - {id: shoe, type: spring, stiffness: 2.0e4, direction: lateral, ends: [car, rail]}
  - {id: shoe_damping, type: damper, damping: 200.0, direction: lateral, ends: [car, rail]}
interfaces:
  - {type: join, points: [hoist.start, top]}
  - {type: join, points: [hoist.end, car]}
  - {type: fixed, point: belt.start}
  - {type: fixed, point: belt.end}
excitations:
  - {type: motion, support: top, direction: lateral, displacement: sway}
  - {type: rail, support: rail, position: travel, offset: 1.0,
     profile: {type: tabulated, file: rail.csv, scale: 1.0}}
  - {type: force, point: car, direction: lateral, force: push}
solver: {end_time: 0.3, output_step: 0.1, method: Radau}
output: {grid_points: 5}
"""
LAW_CSV = "t,x\n0,0\n0.5,0.001\n1,0\n2,0\n"
RAIL_CSV = "s,r\n0,0\n5,0.001\n10,0\n20,0.0005\n40,0\n"
FEATURE_DIR = SCRATCH / "features"
FEATURE_DIR.mkdir()
(FEATURE_DIR / "law.csv").write_text(LAW_CSV)
(FEATURE_DIR / "rail.csv").write_text(RAIL_CSV)

CASE_TEXTS = {p.name: p.read_text(encoding="utf-8") for p in SHIPPED}
CASE_TEXTS["features.yaml"] = FEATURES
CASE_DIRS = {name: FEATURE_DIR if name == "features.yaml" else ROOT / "cases"
             for name in CASE_TEXTS}
CASE_FIELDS = {name: _field_paths(text, sdsm.case_from_text(text, base_dir=CASE_DIRS[name]).case)
               for name, text in CASE_TEXTS.items()}


def _tier(text: str) -> str:
    """How far this input goes ("load", "validate" or "run"): a fixed share, by its CRC."""
    share = zlib.crc32(text.encode("utf-8", "surrogatepass")) % 10000 / 10000
    return "run" if share < RUN_SHARE else "validate" if share < VALIDATE_SHARE else "load"


def _check_text(text: str, base_dir: Path, tmp: Path, name: str = "fuzz.yaml",
                tier: str | None = None) -> str:
    """Load the case ``text`` and, by its tier, validate it, or also check, integrate briefly
    and write it; the outcome ("loaded", "valid", "ran" or the error class)."""
    tier = tier or _tier(text)
    try:
        with time_bound(what=text):
            doc = sdsm.case_from_text(text, name=name, base_dir=base_dir)
            if tier == "load":
                OUTCOMES["loaded"] += 1
                return "loaded"
            sdsm.validate(doc)
            if tier == "validate":
                OUTCOMES["valid"] += 1
                return "valid"
            model = sdsm.check(doc)
            limit = time.monotonic() + BRIEF_RUN
            try:
                result = sdsm.run(model, stop=lambda: time.monotonic() > limit)
            except SdsmError as err:
                result = getattr(err, "partial", None)
                if result is None:
                    raise
            sdsm.write(result, doc, tmp / "out.h5")
            OUTCOMES["ran"] += 1
            return "ran"
    except SdsmError as err:
        return _clean(err)


@settings(max_examples=_examples("NUMERIC", 1), deadline=None, derandomize=not EXPLORE,
          database=None, suppress_health_check=list(HealthCheck))
@given(st.sampled_from(sorted(CASE_TEXTS)).flatmap(lambda name: st.tuples(
    st.just(name), st.lists(st.tuples(st.sampled_from(CASE_FIELDS[name]),
                                       st.sampled_from(HOSTILE)), min_size=1, max_size=2))))
def test_numeric_fields_of_shipped_cases_run_or_fail_cleanly(tmp_path_factory, case):
    name, changes = case
    text = _with_values(CASE_TEXTS[name], changes)
    _check_text(text, CASE_DIRS[name], tmp_path_factory.mktemp("num"), name)


def test_every_numeric_field_is_enumerated():
    # the walk finds the written numbers and the defaults of the model, in every section
    fields = {p for paths in CASE_FIELDS.values() for p in paths}
    heads = {p[0] for p in fields}
    assert {"laws", "components", "excitations", "solver", "output", "results",
            "initial", "modes"} <= heads, heads
    assert ("solver", "atol") in fields and ("solver", "max_steps") in fields
    assert sum(len(v) for v in CASE_FIELDS.values()) > 300


# ------------------------------------------------------------------ tampered checkpoints

RETYPED = ["x", b"x", 1, -1, 2**40, 0.5, math.nan, math.inf, -math.inf, True,
           np.array([1.0, 2.0]), np.array([], dtype=float), np.array([math.nan] * 3), ""]


@pytest.fixture(scope="module")
def checkpoint_case(tmp_path_factory):
    """A checkpoint of BASE stopped after a few steps, its case and model."""
    doc = sdsm.case_from_text(yaml.safe_dump(BASE, sort_keys=False))
    model = sdsm.check(doc)
    calls = iter(range(40))
    from sdsm.errors import Interrupted

    with pytest.raises(Interrupted) as info:
        sdsm.run(model, stop=lambda: next(calls, None) is None)
    path = tmp_path_factory.mktemp("ckpt") / "good.h5.ckpt"
    ckpt_mod.save(info.value.checkpoint, path, doc)
    return doc, model, path


def _same_checkpoint(a, b) -> bool:
    return (a.method == b.method and a.time == b.time and a.next_index == b.next_index
            and a.segment == b.segment and a.step == b.step and a.counts == b.counts
            and tuple(a.times) == tuple(b.times) and a.case_sha256 == b.case_sha256
            and a.inputs_sha256 == b.inputs_sha256 and a.sdsm_version == b.sdsm_version
            and all(np.array_equal(getattr(a, n), getattr(b, n)) for n in ckpt_mod.ARRAYS))


def _tamper(path: Path, action: str, name: str, value, offset: int) -> None:
    import h5py

    if action == "flip":
        data = bytearray(path.read_bytes())
        data[offset % len(data)] ^= 1 << (value % 8 if isinstance(value, int) else 0)
        path.write_bytes(bytes(data))
        return
    with h5py.File(path, "r+") as f:
        if name in ckpt_mod.ARRAYS:
            if action == "delete":
                del f[name]
            elif action == "nan":
                data = np.asarray(f[name][()])  # an earlier tampering may have retyped it
                if data.dtype.kind == "f" and data.size:
                    data.reshape(-1)[offset % data.size] = math.nan
                del f[name]
                f[name] = data
            elif action == "link":
                del f[name]
                f[name] = h5py.ExternalLink("/dev/zero", "/x") if offset % 2 else \
                    h5py.SoftLink("/" + name)
            else:  # retype
                del f[name]
                f[name] = np.asarray(value) if not isinstance(value, (str, bytes)) else value
        else:
            if action == "delete":
                del f.attrs[name]
            elif action == "nan":
                f.attrs[name] = math.nan
            else:
                f.attrs[name] = value


CKPT_FIELDS = ["kind", "format", "sdsm_version", "case_name", "case_sha256", "inputs_sha256",
               "input_files", "method", "time", "next_index", "segment", "wall_time", "step",
               "times", "complete", "count_nfev", "sha256", *ckpt_mod.ARRAYS]


@settings(max_examples=_examples("CHECKPOINTS", 0.5), deadline=None, derandomize=not EXPLORE,
          database=None, suppress_health_check=list(HealthCheck))
@given(st.lists(st.tuples(st.sampled_from(["delete", "retype", "nan", "flip", "link", "retype"]),
                          st.sampled_from(CKPT_FIELDS), st.sampled_from(RETYPED),
                          st.integers(0, 10**6)), min_size=1, max_size=3))
def test_tampered_checkpoints_are_refused_or_unchanged(checkpoint_case, tmp_path_factory,
                                                       changes):
    doc, model, good = checkpoint_case
    path = tmp_path_factory.mktemp("tampered") / good.name
    path.write_bytes(good.read_bytes())
    for action, name, value, offset in changes:
        try:
            _tamper(path, action, name, value, offset)
        except (KeyError, OSError, TypeError, ValueError, RuntimeError):
            continue  # not there (deleted before), h5py cannot store that value or the file
            # is already too damaged to edit
    try:
        with time_bound(what=changes):
            loaded = ckpt_mod.load(path, doc, model)
            # accepted: only when nothing that matters changed, and then it continues
            assert _same_checkpoint(loaded, ckpt_mod.read(good)), changes
            limit = time.monotonic() + BRIEF_RUN
            try:
                sdsm.run(model, resume_from=loaded, stop=lambda: time.monotonic() > limit)
            except SdsmError as err:
                assert err.exit_code in (3, 75), err  # stopped by the bound, or physics
            OUTCOMES["resumed"] += 1  # one input, one count
    except SdsmError as err:
        _clean(err)


def test_checkpoint_fixture_resumes(checkpoint_case):
    doc, model, good = checkpoint_case
    result = sdsm.run(model, resume_from=ckpt_mod.load(good, doc, model))
    assert result.time[-1] == pytest.approx(doc.case.solver.end_time)


# ------------------------------------------------------------------ tampered manifests


@pytest.fixture(scope="module")
def planned_study(tmp_path_factory):
    directory = tmp_path_factory.mktemp("batch")
    study = load_study(ROOT / "cases" / "studies" / "hanging_sweep.yaml")
    manifest_mod.write_manifest(plan_study(study, check=False), directory)
    return directory, json.loads((directory / manifest_mod.MANIFEST_NAME).read_text())


def _manifest_paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _manifest_paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _manifest_paths(v, prefix + (i,))


MANIFEST_VALUES = [None, "x", "", "/dev/zero", 1, -1, 1.5, math.nan, math.inf, True, [], {}, [1], {"a": 1},
                   "a\nb", "$(touch pwned)", "../../etc", 10**30, "0", 1.0]


@settings(max_examples=_examples("MANIFESTS", 0.5), deadline=None, derandomize=not EXPLORE,
          database=None, suppress_health_check=list(HealthCheck))
@given(st.data())
def test_tampered_manifests_are_refused_cleanly(planned_study, tmp_path_factory, data):
    directory, original = planned_study
    paths = [p for p in _manifest_paths(original) if p and p[0] != "digests"]
    doc = copy.deepcopy(original)
    for _ in range(data.draw(st.integers(1, 2))):
        path = data.draw(st.sampled_from(paths))
        action = data.draw(st.sampled_from(["delete", "retype", "retype"]))
        try:
            node = doc
            for key in path[:-1]:
                node = node[key]
            if action == "delete":
                del node[path[-1]]
            else:
                node[path[-1]] = data.draw(st.sampled_from(MANIFEST_VALUES))
        except (KeyError, IndexError, TypeError):
            continue
    if data.draw(st.booleans()):  # a careful editor also recomputes the digests
        with pytest.MonkeyPatch.context():
            try:
                doc["digests"] = manifest_mod.field_digests(doc)
            except (TypeError, ValueError, AttributeError):
                pass
    target = tmp_path_factory.mktemp("edited")
    (target / "cases").mkdir()
    (target / manifest_mod.MANIFEST_NAME).write_text(json.dumps(doc, allow_nan=True))
    try:
        with time_bound(what=doc):
            manifest = manifest_mod.load_manifest(target)
            manifest.specs()
            manifest.study
            manifest_mod.select_tasks(manifest, data.draw(st.integers(-1, 5)), None)
            manifest_mod.slurm_script(manifest)
            OUTCOMES["manifest accepted"] += 1
    except SdsmError as err:
        _clean(err)


# ------------------------------------------------------------ hostile file names and paths

NAMES = ["a\nb", "$(touch PWNED)", "x; touch PWNED #", "it's \"quoted\"", "n" * 240,
         "l" * 300, "tab\tname", "ünïcødé", "back\\slash", "*?[a]", " lead space", "`id`",
         ".hidden", "-dash", "%s%n", "a\rb"]
CASE_SHORT = (ROOT / "cases" / "hanging_short.yaml").read_text(encoding="utf-8").replace(
    "end_time: 1.0", "end_time: 0.1")


def _tabulated_case(file: str) -> str:
    return FEATURES.replace("file: law.csv", "file: " + json.dumps(file))


def _rail_case(file: str) -> str:
    return FEATURES.replace("file: rail.csv", "file: " + json.dumps(file))


@functools.lru_cache(maxsize=1)
def _short_result() -> Path:
    """A result file to export (written once)."""
    path, _ = sdsm.run_case(sdsm.case_from_text(CASE_SHORT), SCRATCH / "short.h5",
                            handle_signals=False)
    return Path(path)


def _special(directory: Path, kind: str, name: str) -> str:
    """A path of the given kind in ``directory`` (created there; never outside tmp)."""
    path = directory / name
    try:
        if kind == "fifo":
            os.mkfifo(path)
        elif kind == "dir":
            path.mkdir()
        elif kind == "link_zero":
            path.symlink_to("/dev/zero")
        elif kind == "link_file":
            (directory / "target.txt").write_text("not ours\n")
            path.symlink_to(directory / "target.txt")
        elif kind == "dangling":
            path.symlink_to(directory / "nowhere")
        elif kind == "text":
            path.write_text("my notes\n")
        elif kind == "empty":
            path.write_text("")
        elif kind == "under_file":
            (directory / "plain").write_text("x")
            return str(directory / "plain" / name)
        elif kind == "missing_dir":
            return str(directory / "no_such_dir" / name)
        elif kind == "dotdot":
            (directory / "sub").mkdir(exist_ok=True)
            return str(directory / "sub" / ".." / name)
        elif kind == "dev_zero":
            return "/dev/zero"
    except OSError:
        pass  # a name the file system refuses (too long): the command gets it all the same
    return str(path)


KINDS = ["plain", "fifo", "dir", "link_zero", "link_file", "dangling", "text", "empty",
         "under_file", "missing_dir", "dotdot", "dev_zero"]
OUTPUT_KINDS = ["plain", "fifo", "dir", "link_file", "dangling", "text", "empty", "under_file",
                "missing_dir", "dotdot"]  # never a device: an output is only ever in tmp


def _snapshot(directory: Path) -> dict:
    out = {}
    for root, dirs, files in os.walk(directory):
        for f in files + dirs:
            p = Path(root) / f
            try:
                st_ = os.lstat(p)
            except OSError:
                continue
            if stat.S_ISREG(st_.st_mode) and p.suffix not in (".h5", ".ckpt", ".err", ".out"):
                out[p] = p.read_bytes()
    return out


def _command(directory: Path, *argv, timeout: float = HANG_SECONDS,
             target: str | None = None) -> tuple[int, str]:
    """Run ``sdsm *argv`` (forked, cwd ``directory``): its exit code and stderr, checked to be
    a clean outcome."""
    logs = directory.parent / (directory.name + ".logs")
    logs.mkdir(exist_ok=True)
    before = _snapshot(directory)
    cwd = os.getcwd()
    os.chdir(directory)
    try:
        proc = Forked(*argv, logs=logs)
    finally:
        os.chdir(cwd)
    code = proc.wait(timeout)
    if code is None:
        proc.kill()
        proc.wait(10)
        raise AssertionError(f"sdsm {argv!r} hung (no exit within {timeout} s)")
    err = proc.stderr
    proc.cleanup()
    assert "Traceback" not in err, err
    assert code in (0, 1, 2, 3, 4), (argv, code, err)
    lines = [line for line in err.splitlines() if line and not line.startswith("warning: ")]
    if code:
        assert lines and all(line.startswith("error: ") for line in lines), (argv, err)
    leftovers = [f for _, _, files in os.walk(directory) for f in files if writer(f)]
    assert not leftovers, (argv, leftovers)
    after = _snapshot(directory)
    changed = [p for p, data in before.items() if after.get(p) != data and str(p) != target]
    assert not changed, (argv, changed)  # nothing not ours replaced (no --force given)
    OUTCOMES[f"cli exit {code}"] += 1
    return code, err


@settings(max_examples=_examples("PATHS", 0.1), deadline=None, derandomize=not EXPLORE,
          database=None, suppress_health_check=list(HealthCheck))
@given(st.sampled_from(["case", "output", "table", "rail", "study", "schema", "export",
                        "check"]), st.sampled_from(NAMES),
       st.sampled_from(KINDS), st.sampled_from(OUTPUT_KINDS))
def test_hostile_paths_at_the_command_line(tmp_path_factory, role, name, kind, out_kind):
    d = tmp_path_factory.mktemp("hostile")
    out = str(d / "out.h5")
    if role == "output":
        out = _special(d, out_kind, name if out_kind != "plain" else name + ".h5")
        case = d / "case.yaml"
        case.write_text(CASE_SHORT)
        # an existing file at -o that is not ours is the safe writer's to refuse (not merged
        # yet: test_an_existing_file_not_ours_is_kept); any other file must stay as it was
        _command(d, "run", str(case), "-o", out, "-q", target=out)
        return
    if role in ("schema", "export"):
        out = _special(d, out_kind, name)
        argv = (["schema", "-o", out] if role == "schema" else
                ["export", str(_short_result()), "--csv", "-o", out])
        _command(d, *argv, target=out)  # an existing file not ours at -o: see run above
        return
    if role == "check":
        _command(d, "check", _special(d, kind, name))
        return
    if role == "case":
        path = _special(d, kind, name)
        if kind == "plain" or (kind == "dotdot" and not os.path.exists(path)):
            with contextlib.suppress(OSError):
                Path(path).write_text(CASE_SHORT)
        _command(d, "validate", path)
        _command(d, "run", path, "-o", out, "-q")
        return
    if role in ("table", "rail"):
        path = _special(d, kind, name)
        if kind in ("plain", "dotdot"):
            with contextlib.suppress(OSError):
                Path(path).write_text(LAW_CSV if role == "table" else RAIL_CSV)
        text = _tabulated_case(path) if role == "table" else _rail_case(path)
        (d / "case.yaml").write_text(text)
        (d / "law.csv").write_text(LAW_CSV)
        (d / "rail.csv").write_text(RAIL_CSV)
        _command(d, "validate", "case.yaml")
        _command(d, "run", "case.yaml", "-o", out, "-q")
        return
    # a study file of a hostile name (its stem becomes the study name) and batch directory
    path = _special(d, kind, name + ".yaml" if kind == "plain" else name)
    if kind in ("plain", "dotdot"):
        study = (ROOT / "cases" / "studies" / "hanging_sweep.yaml").read_text()
        with contextlib.suppress(OSError):
            Path(path).write_text(study.replace("../hanging_short.yaml",
                                                str(ROOT / "cases" / "hanging_short.yaml")))
    _command(d, "validate", path)
    batch = _special(d, out_kind, "batch_" + name)
    code, _ = _command(d, "batch", "plan", path, "-o", batch)
    if code == 0:
        _command(d, "batch", "slurm", batch)
        script = Path(batch, "job.sbatch")
        if script.exists():  # a hostile directory name is only ever inside quotes
            for line in script.read_text().splitlines():
                assert "PWNED" not in line or "'" in line.split("PWNED")[0], line


def test_an_existing_file_not_ours_is_kept(tmp_path):
    (tmp_path / "case.yaml").write_text(CASE_SHORT)
    (tmp_path / "notes.txt").write_text("my notes\n")
    code, err = _command(tmp_path, "run", "case.yaml", "-o", "notes.txt", "-q")
    assert code == 4 and (tmp_path / "notes.txt").read_text() == "my notes\n", err
    assert "notes.txt: refusing to replace" in err, err


def test_an_output_name_too_long_is_an_output_error(tmp_path):
    # found by the fuzz run: a 300-byte name raised OSError (ENAMETOOLONG) from is_dir (exit
    # 70); a 240-byte one, whose temporary's name is too long, was called a directory that is
    # not writable
    (tmp_path / "case.yaml").write_text(CASE_SHORT)
    for n in (300, 240):
        code, err = _command(tmp_path, "run", "case.yaml", "-o", "l" * n, "-q")
        assert code == 4, err
        # 300 bytes: the name itself (lstat); 240: its temporary's name (the probe)
        assert "l" * n + ": " in err and "too long" in err and err.count("\n") == 1, err


def test_the_features_case_runs():
    assert _check_text(FEATURES, FEATURE_DIR, SCRATCH, tier="run") == "ran"


# ------------------------------------------------------------ hostile table files (CSV)
CELLS = ["1e308", "-1e308", "nan", "inf", "-inf", "abc", "", "1" + "0" * 400, "0x10",
         "5e-324", "-0", "1,2,3,4", "\x00", "1e-308", "  ", "\"1\"", "1;2", "yes"]


@settings(max_examples=_examples("TABLES", 0.5), deadline=None, derandomize=not EXPLORE,
          database=None, suppress_health_check=list(HealthCheck))
@given(st.sampled_from(["law.csv", "rail.csv"]),
       st.lists(st.tuples(st.integers(0, 6), st.integers(0, 1), st.sampled_from(CELLS)),
                max_size=3),
       st.sampled_from(["keep", "reverse", "one row", "empty", "header only", "duplicate",
                        "keep", "crlf", "bom", "binary"]))
def test_hostile_tables_run_or_fail_cleanly(tmp_path_factory, table, cells, shape):
    d = tmp_path_factory.mktemp("table")
    (d / "law.csv").write_text(LAW_CSV)
    (d / "rail.csv").write_text(RAIL_CSV)
    rows = [line.split(",") for line in (LAW_CSV if table == "law.csv" else RAIL_CSV).split()]
    for row, col, cell in cells:
        if row < len(rows):
            rows[row][col] = cell
    body = rows[:1] + {"reverse": rows[1:][::-1], "one row": rows[1:2], "empty": [],
                       "header only": [], "duplicate": rows[1:] + rows[-1:]}.get(shape, rows[1:])
    text = "\n".join(",".join(r) for r in body) + "\n"
    data = {"empty": b"", "crlf": text.replace("\n", "\r\n").encode(),
            "bom": b"\xef\xbb\xbf" + text.encode(),
            "binary": b"\xff\xfe\x00" + text.encode()}.get(shape, text.encode())
    (d / table).write_bytes(data)
    _check_text(FEATURES, d, d, "features.yaml", tier="run" if _tier(repr(data)) == "run"
                else "validate")


# ------------------------------------------------------------ numeric fields of studies
# travel_bench.yaml's 200 cases made 4, each input validated and planned in a second
STUDY_TEXTS = {p.name: p.read_text(encoding="utf-8").replace(
    "[1500.0, 2500.0, 20]", "[1500.0, 2500.0, 2]").replace("[1.0e4, 5.0e4, 10]", "[1.0e4, 5.0e4, 2]")
    for p in STUDIES}
STUDY_FIELDS = {name: _field_paths(text, load_study(ROOT / "cases" / "studies" / name).study)
                for name, text in STUDY_TEXTS.items()}
# every study has numeric fields to vary: at least its parameter values and the seed
assert all(len(v) >= 4 for v in STUDY_FIELDS.values()), STUDY_FIELDS


@settings(max_examples=_examples("STUDIES", 0.5), deadline=None, derandomize=not EXPLORE,
          database=None, suppress_health_check=list(HealthCheck))
@given(st.sampled_from(sorted(STUDY_TEXTS)).flatmap(lambda name: st.tuples(
    st.just(name), st.lists(st.tuples(st.sampled_from(STUDY_FIELDS[name]),
                                       st.sampled_from(HOSTILE)), min_size=1, max_size=2))))
def test_numeric_fields_of_studies_plan_or_fail_cleanly(study):
    from sdsm.batch.study import expand, study_from_text, validate_cases

    name, changes = study
    text = _with_values(STUDY_TEXTS[name], changes)
    tier = _tier(text)
    try:
        with time_bound(what=text):
            doc = study_from_text(text, path=ROOT / "cases" / "studies" / name)
            if len(expand(doc)) > 40:
                tier = "load"  # validating hundreds of cases takes longer than the bound
            if tier != "load":
                for _, _, error in validate_cases(doc):
                    if error is not None:
                        _clean(error)
            if tier == "run":
                plan_study(doc, check=True)
            OUTCOMES["loaded" if tier == "load" else "valid"] += 1
    except SdsmError as err:
        _clean(err)


# ------------------------------------------------------------ what the fuzz runs found
def test_a_binary_value_is_shown_on_one_line():
    # found by the numeric-field fuzz: a YAML !!binary in place of a number was shown as a
    # block scalar, a message of two lines
    text = _with_values(CASE_TEXTS["hanging_short.yaml"],
                        [(("components", 1, "mass"), "!!binary AAAA")])
    with pytest.raises(SdsmError) as info:
        sdsm.case_from_text(text, name="h.yaml")
    assert str(info.value) == ("h.yaml:17: components.car.mass: expected a number, got "
                               "!!binary | AAAA")


@pytest.mark.parametrize("kind", ["dev_zero", "fifo", "dir"])
def test_a_study_file_is_read_only_from_a_bounded_regular_file(tmp_path, kind):
    # found by the hostile-path fuzz: `sdsm batch plan /dev/zero` read until the kernel killed
    # it (-9); a FIFO blocked
    from sdsm.batch.study import StudyError

    path = _special(tmp_path, kind, "study.yaml")
    with time_bound(20), pytest.raises(StudyError) as info:
        load_study(path)
    expected = {"dev_zero": "is a device, not a regular file",
                "fifo": "is a FIFO (named pipe), not a regular file",
                "dir": "is a directory, not a study file"}[kind]
    assert str(info.value) == f"{path}: {expected}"


def test_a_study_base_is_read_only_from_a_bounded_regular_file(tmp_path):
    from sdsm.batch.study import StudyError

    os.mkfifo(tmp_path / "base.yaml")
    (tmp_path / "study.yaml").write_text("base: base.yaml\n")
    with time_bound(20), pytest.raises(StudyError) as info:
        load_study(tmp_path / "study.yaml")
    assert str(info.value) == (f"{tmp_path / 'study.yaml'}:1: base: {tmp_path / 'base.yaml'}: "
                               "is a FIFO (named pipe), not a regular file")


def test_a_manifest_naming_a_device_as_its_study_is_not_read(planned_study, tmp_path):
    # the study path of a manifest edited (digests recomputed) to /dev/zero: reading it to
    # compare hashes would never end; the manifest's own copy of the study is used
    directory, original = planned_study
    doc = copy.deepcopy(original)
    doc["study"]["path"] = "/dev/zero"
    doc["digests"] = manifest_mod.field_digests(doc)
    (tmp_path / manifest_mod.MANIFEST_NAME).write_text(json.dumps(doc))
    with time_bound(20):
        manifest = manifest_mod.load_manifest(tmp_path)
    assert len(manifest.tasks) == 4


@pytest.mark.parametrize("command", ["validate", "run"])
def test_a_case_file_name_with_a_newline_stays_on_one_line(tmp_path, command):
    # found by the hostile-path fuzz: `sdsm validate` printed the path raw, so a name with a
    # newline split its error line in two
    path = _special(tmp_path, "fifo", "a\nb.yaml")
    code, err = _command(tmp_path, command, path, *(["-o", "out.h5"] if command == "run" else []))
    assert code == 2
    assert err == f"error: {_one(path)}: is a FIFO (named pipe), not a regular file\n"


def test_a_study_file_name_with_a_newline_stays_on_one_line(tmp_path):
    path = tmp_path / "a\nb.yaml"
    path.write_text("base: " + str(ROOT / "cases" / "hanging_short.yaml") + "\n")
    code, err = _command(tmp_path, "validate", str(path))
    assert code == 2 and len(err.splitlines()) == 1, err
    assert err.startswith(f"error: {_one(path)}: "), err
    assert "the file name gives the study name 'a\\nb', not a safe name" in err, err


def test_a_table_that_cannot_be_interpolated_is_a_case_error(tmp_path):
    # found by the table fuzz: times 0, 0.5, 1, 1e308 (finite, increasing) gave a singular
    # spline system, numpy's LinAlgError (exit 70)
    (tmp_path / "law.csv").write_text("t,x\n0,0\n0.5,0.001\n1,0\n1e308,0\n")
    (tmp_path / "rail.csv").write_text(RAIL_CSV)
    with pytest.raises(SdsmError) as info:
        sdsm.check(sdsm.case_from_text(FEATURES, base_dir=tmp_path))
    assert str(info.value).endswith(
        f"tabulated law file '{tmp_path / 'law.csv'}': the samples cannot be interpolated "
        "(times from 0 to 1e+308 s with steps down to 0.5 s: a singular spline system); "
        "expected times of comparable spacing")


@pytest.mark.parametrize("value, kind", [("!!binary AAAA", "bytes"), ("2001-12-14", "date")])
def test_a_study_value_that_is_not_plain_data_is_a_study_error(value, kind):
    # found by the study fuzz: a YAML binary (or timestamp) among a parameter's values reached
    # json.dumps when the cases were expanded (TypeError, exit 70)
    from sdsm.batch.study import StudyError, study_from_text

    text = _with_values(STUDY_TEXTS["hanging_sweep.yaml"], [(("parameters", 0, "values", 0),
                                                            value)])
    with pytest.raises(StudyError) as info:
        study_from_text(text, path=Path("s.yaml"))
    assert str(info.value) == ("s.yaml:7: parameters[0].values[0]: must be a number, a text, a "
                               "boolean, null or a list or mapping of them, got " + kind)


def _one(text) -> str:
    return " ".join(str(text).split())


@pytest.mark.parametrize("kind", ["fifo", "dir", "link_file"])
def test_the_schema_is_never_written_into_a_fifo_or_through_a_link(tmp_path, kind):
    # found by the hostile-path fuzz: `sdsm schema -o FIFO` opened the FIFO and blocked
    path = _special(tmp_path, kind, "schema.json")
    code, err = _command(tmp_path, "schema", "-o", path, timeout=30)
    assert code == 4
    what = {"fifo": "a FIFO", "dir": "directory", "link_file": "symlink"}[kind]
    assert err.startswith(f"error: {path}: refusing ") and err.count("\n") == 1, err
    assert what in err, err
