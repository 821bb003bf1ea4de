"""Start-up of the ``sdsm`` command (issue 5): what ``--help`` and ``validate`` import, and the
quick exit after them. Behaviour, not timing (the times are benchmark (g) in tests/bench).

Modules are read from ``python -X importtime`` (every module the process imported, whatever
way it ends), with the real console entry point :func:`sdsm.cli.main` (the plain form
``sdsm validate FILE...`` runs without typer, :mod:`sdsm.cli.quick`).
"""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from sdsm.cli import process
from sdsm.cli.app import app

ROOT = Path(__file__).resolve().parents[1]
CASES = sorted((ROOT / "cases").glob("*.yaml"))
ENTRY = "import sys; from sdsm.cli import main; sys.argv[0] = 'sdsm'; main()"
BAD = ("name: bad\ncomponents:\n  - {id: car, type: point_mass, mass: -1}\n"
       "solver: {end_time: 1, output_step: 0.1}\n")


def sdsm_process(*args, prelude: str = ""):
    """Run the entry point in a fresh interpreter; ``(process, imported top-level names and
    modules)``."""
    proc = subprocess.run([sys.executable, "-X", "importtime", "-c", prelude + ENTRY,
                           *map(str, args)], capture_output=True, text=True, cwd=ROOT,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}, timeout=120)
    modules = set(re.findall(r"^import time:\s+\d+ \|\s+\d+ \|\s+(\S+)$", proc.stderr, re.M))
    assert "sdsm.cli.process" in modules, proc.stderr[-2000:]  # the entry point ran
    return proc, modules | {m.split(".")[0] for m in modules}


def messages(proc) -> list[str]:
    return [line for line in proc.stderr.splitlines() if not line.startswith("import time:")]


def test_help_imports_no_heavy_library():
    proc, modules = sdsm_process("--help")
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "validate" in proc.stdout and "Exit codes" in proc.stdout
    heavy = {"numpy", "scipy", "h5py", "pydantic", "pydantic_core", "yaml", "rich",
             "matplotlib", "sdsm.api", "sdsm.case", "sdsm.assembly"}
    assert not heavy & modules, sorted(heavy & modules)


def test_validate_imports_no_solver_writer_or_rich():
    proc, modules = sdsm_process("validate", CASES[0], CASES[-1])
    assert proc.returncode == 0, messages(proc)
    assert proc.stdout.splitlines() == [f"ok  {CASES[0]}", f"ok  {CASES[-1]}"]
    unused = {"scipy", "h5py", "netCDF4", "rich", "matplotlib", "sdsm.runner", "sdsm.output",
              "sdsm.post", "sdsm.solve.modal", "sdsm.output.checkpoint", "sdsm.batch.study",
              "typer", "sdsm.cli.app"}
    assert not unused & modules, sorted(unused & modules)


def test_validate_with_options_goes_through_the_full_command_line(tmp_path):
    """Only the plain form skips typer; with an option the same lines and exit code come from
    :mod:`sdsm.cli.app` (both run :func:`sdsm.cli.quick.validate_files`)."""
    bad = tmp_path / "bad.yaml"
    bad.write_text(BAD, encoding="utf-8")
    plain, plain_modules = sdsm_process("validate", CASES[0], bad)
    full, full_modules = sdsm_process("validate", "--strict", CASES[0], bad)
    assert "typer" not in plain_modules and "sdsm.cli.app" in full_modules
    assert plain.returncode == full.returncode == 2
    assert plain.stdout == full.stdout == f"ok  {CASES[0]}\n"
    assert messages(plain) == messages(full) and len(messages(plain)) == 1


def test_quick_exit_keeps_exit_codes_messages_and_exit_handlers(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(BAD, encoding="utf-8")
    prelude = "import atexit; atexit.register(print, 'exit handler ran', file=sys.stderr); "
    proc, _ = sdsm_process("validate", CASES[0], bad, prelude="import sys; " + prelude)
    assert proc.returncode == 2
    assert proc.stdout == f"ok  {CASES[0]}\n"  # flushed before the process left
    lines = messages(proc)
    assert lines[-1] == "exit handler ran"
    assert len(lines) == 2 and lines[0].startswith(f"error: {bad}:3: ") and "mass" in lines[0]
    proc, _ = sdsm_process("--version", prelude="import sys; " + prelude)
    assert proc.returncode == 0 and proc.stdout.startswith("sdsm ")
    assert messages(proc) == ["exit handler ran"]
    proc, _ = sdsm_process("validate", "--no-such-option")
    assert proc.returncode == 2 and "No such option" in proc.stderr


def test_garbage_collection_resumes_after_start_up():
    """Off while the command starts (imports, the case schema), on again from the first case
    of ``validate`` on, with start-up's objects frozen."""
    prelude = ("import sys, gc, atexit; atexit.register(lambda: print('gc', gc.isenabled(), "
               "gc.get_freeze_count() > 10000, file=sys.stderr)); ")
    proc, _ = sdsm_process("validate", CASES[0], CASES[-1], prelude=prelude)
    assert proc.returncode == 0 and messages(proc) == ["gc True True"]
    proc, _ = sdsm_process("--version", prelude=prelude)
    assert proc.returncode == 0 and messages(proc) == ["gc False False"]


def test_the_command_looks_for_no_pydantic_plugins():
    """The ``sdsm`` process sets ``PYDANTIC_DISABLE_PLUGINS`` before its first schema, so no
    installed distribution's entry points are read (``importlib.metadata.distributions``
    never called); a value the user set is kept; ``import sdsm`` leaves the environment
    alone."""
    prelude = ("import sys, os, atexit, importlib.metadata as md; calls = []; "
               "scan = md.distributions; md.distributions = lambda *a, **k: "
               "calls.append(1) or scan(*a, **k); atexit.register(lambda: print('plugins', "
               "os.environ.get('PYDANTIC_DISABLE_PLUGINS'), len(calls), file=sys.stderr)); ")
    proc, _ = sdsm_process("validate", CASES[0], prelude=prelude)
    assert proc.returncode == 0 and messages(proc) == ["plugins __all__ 0"]
    proc, _ = sdsm_process("validate", CASES[0],
                           prelude="import os; os.environ['PYDANTIC_DISABLE_PLUGINS'] = 'x'; "
                           + prelude)
    assert proc.returncode == 0 and messages(proc)[0].startswith("plugins x ")
    proc = subprocess.run(
        [sys.executable, "-c", prelude + "import sdsm; sdsm.load_case(sys.argv[1])", CASES[0]],
        capture_output=True, text=True, cwd=ROOT, timeout=120,
        env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert proc.returncode == 0 and proc.stderr.strip() == "plugins None 1", proc.stderr


@pytest.mark.parametrize("argv, allowed", [
    (["validate", str(CASES[0])], True),
    (["schema", "-o", "{tmp}/case.schema.json"], False),
    (["modes", str(CASES[0]), "--count", "1"], False),
])
def test_quick_exit_only_after_validate(tmp_path, argv, allowed):
    """Commands that write files or start threads end the normal way."""
    process._state["quick_exit"] = True
    try:
        res = CliRunner().invoke(app, [a.format(tmp=tmp_path) for a in argv])
        assert res.exit_code == 0, res.output
        assert process.quick_exit_allowed() is allowed
    finally:
        process._state["quick_exit"] = True


# --------------------------------------------------------------------------- YAML on libyaml
TRICKY = [
    "a: 1\r\nb: [1, 2,\r\n  3]\r\nc: {d: 1e3, e: 2.5e-4, f: .5, g: 0x1f, h: ~, i: yes}\r\n",
    "base: &b {x: 1, y: [1, 2]}\nother:\n  <<: *b\n  y: 3\nlist:\n  - *b\n  - - 1\n    - 2\n",
    "# comment\nk: 'quoted: text'\nm: |\n  two\n  lines\nn: >\n  folded\n  text\n",
    "a: 1\na: 2\nb:\n  c: 1\n  c: 3\n",               # duplicate keys (reported after parsing)
    "? complex\n: value\nplain: text with - dash and ? mark\n",
    "unicode: \"\\u00e9t\\u00e9\"\nnel: \"a\u0085b\"\n",
    "",
    "# only a comment\n",
]
BROKEN = [
    "a: [1\nb: 2\n", "a: 1\n---\nb: 2\n", "a: !!python/object/apply:os.system ['true']\n",
    "a: !include x.yaml\n", "a: \x07\n", "a:\n\tb: 1\n", "a: *nowhere\n", "{a: 1\n",
    "[" * 100_000 + "]" * 100_000,   # deeper than libyaml's composer survives: never given to it
]


def _python_only(monkeypatch, text):
    from sdsm.case import yamlio

    monkeypatch.setattr(yamlio, "_CLineLoader", None)
    try:
        return yamlio.parse_yaml(text, "case.yaml")
    except Exception as exc:  # noqa: BLE001 - compared below
        return type(exc), str(exc)
    finally:
        monkeypatch.undo()


def _default(text):
    from sdsm.case import yamlio

    try:
        return yamlio.parse_yaml(text, "case.yaml")
    except Exception as exc:  # noqa: BLE001 - compared below
        return type(exc), str(exc)


@pytest.mark.parametrize("text", TRICKY + [p.read_text(encoding="utf-8") for p in CASES],
                         ids=lambda t: repr(t[:20]))
def test_libyaml_reads_what_pyyaml_reads(monkeypatch, text):
    """Same data, the same line of every key and item, the same duplicate-key errors."""
    from sdsm.case import yamlio

    if yamlio._CLineLoader is None:
        pytest.skip("PyYAML without libyaml")
    assert yamlio._c_loaded(text) is not None  # it is used for these
    assert _default(text) == _python_only(monkeypatch, text)


@pytest.mark.parametrize("text", BROKEN, ids=lambda t: repr(t[:20]))
def test_yaml_errors_are_pyyaml_errors(monkeypatch, text):
    """libyaml's errors are never shown: PyYAML reads the text again and reports."""
    from sdsm.case import yamlio

    assert yamlio._c_loaded(text) is None
    expected = _python_only(monkeypatch, text)
    assert isinstance(expected, tuple) and expected[0].__name__ == "CaseError", expected
    assert _default(text) == expected
