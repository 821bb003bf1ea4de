"""Fuzzed case documents: every mutation of a valid case either runs or fails with the
one-line typed error; never an unexpected exception (which the CLI reports as an internal
error with exit code 70)."""
import copy
import math
import os
import time
from collections import Counter

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sdsm
from sdsm.errors import SdsmError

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

# SDSM_FUZZ_EXAMPLES scales both property tests for a longer one-off run (README figures)
EXAMPLES = int(os.environ.get("SDSM_FUZZ_EXAMPLES", "120"))
# the default run tries a fixed set of inputs (derived from the test's source), so CI is
# reproducible; a longer run (SDSM_FUZZ_EXAMPLES set) explores new random ones each time
EXPLORE = "SDSM_FUZZ_EXAMPLES" in os.environ
OUTCOMES: Counter = Counter()  # "ran" or the error class, per input tried
RUN_SECONDS = 10.0  # integration time bound per input (then Interrupted, a clean stop)


@pytest.fixture(scope="module", autouse=True)
def _report_counts():
    yield
    tried = sum(OUTCOMES.values())
    clean = tried - OUTCOMES["ran"]
    print(f"\n[fuzz] {tried} inputs tried: {OUTCOMES['ran']} ran, {clean} clean one-line errors "
          f"({', '.join(f'{k} {v}' for k, v in sorted(OUTCOMES.items()) if k != 'ran')}), "
          "0 tracebacks")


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
    text = yaml.safe_dump(doc, sort_keys=False)
    try:
        case = sdsm.case_from_text(text)
        case = sdsm.case_from_text(case.text, overrides=["solver.end_time=0.3",
                                                         "solver.output_step=0.1"])
        model = sdsm.check(case)
        limit = time.monotonic() + RUN_SECONDS  # a bounded time each: stopped between steps
        sdsm.run(model, stop=lambda: time.monotonic() > limit)
        OUTCOMES["ran"] += 1
        return "ran"
    except SdsmError as err:
        message = str(err)
        assert message and "\n" not in message, repr(message)
        assert "Traceback" not in message
        OUTCOMES[type(err).__name__] += 1
        return type(err).__name__


def test_base_case_runs():
    assert _check_one(copy.deepcopy(BASE)) == "ran"


def test_absurd_length_is_an_input_error_not_an_overflow():
    # found by a random fuzz run in CI: l**2 of a 1e308 m length raised OverflowError; the
    # configuration check now refuses coefficients out of floating-point range, keyed by the
    # component (exit 2)
    doc = _mutate(copy.deepcopy(BASE), ("components", 0, "length"), "replace", 1e308)
    assert _check_one(doc) == "BuildError"


@settings(max_examples=EXAMPLES, deadline=None, derandomize=not EXPLORE,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(MUTATION, min_size=1, max_size=3))
def test_mutated_cases_run_or_fail_cleanly(mutations):
    doc = copy.deepcopy(BASE)
    for path, action, value in mutations:
        try:
            doc = _mutate(doc, path, action, value)
        except (KeyError, IndexError, TypeError):
            continue  # an earlier mutation removed or retyped this path
    _check_one(doc)


@settings(max_examples=max(1, EXAMPLES // 2), deadline=None, derandomize=not EXPLORE)
@given(st.recursive(st.none() | st.booleans() | st.floats() | st.text(max_size=5)
                    | st.integers(),
                    lambda inner: st.lists(inner, max_size=3)
                    | st.dictionaries(st.text(max_size=5), inner, max_size=3),
                    max_leaves=20))
def test_arbitrary_documents_fail_cleanly(document):
    _check_one(document)
