"""Real ``sdsm run`` processes stopped by signals: SIGTERM checkpoints and resumes to the
uninterrupted result; SIGKILL at random moments never leaves a file that looks complete."""
from __future__ import annotations

import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import sdsm
from sdsm.cli.app import app
from sdsm.output.atomic import remove_stale
from sdsm.output.integrity import check_file
from sdsm.output import checkpoint

from forkrun import Forked
from h5compare import RESUME_COUNTS, assert_same_datasets

ROOT = Path(__file__).resolve().parents[1]
BASE_CASE = ROOT / "cases" / "hanging_short.yaml"
CLI = [sys.executable, "-m", "sdsm.cli.app"]
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join(
    [str(ROOT)] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else [])))
KILLS = int(os.environ.get("SDSM_RELIABILITY_KILLS", "8"))
SEED = int(os.environ.get("SDSM_RELIABILITY_SEED", "20261213"))
MAX_DELAY = float(os.environ.get("SDSM_RELIABILITY_MAX_DELAY", "1.5"))  # [s] after the start


@pytest.fixture
def case(tmp_path, monkeypatch) -> Path:
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "case.yaml"
    path.write_text(BASE_CASE.read_text(encoding="utf-8"), encoding="utf-8")
    return Path("case.yaml")


def sdsm_run(*args, **kwargs) -> subprocess.Popen:
    return subprocess.Popen(CLI + ["run"] + [str(a) for a in args], env=ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kwargs)


def reference(case: Path, overrides, out: Path) -> Path:
    """The uninterrupted run, in this process (the same code gives the same bits)."""
    written, _ = sdsm.run_case(sdsm.load_case(case, overrides), out)
    return written


def test_sigterm_checkpoints_and_resume_agrees_with_an_uninterrupted_run(case):
    overrides = ["solver.end_time=5"]
    proc = sdsm_run(case, "-o", "x.h5", "--log-progress", "--set", overrides[0])
    first = proc.stderr.readline()  # the 10 % line: the integration is under way
    assert first.startswith("progress: t = ") and first.rstrip().endswith("(10 %)"), first
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 75, stderr
    last = stderr.strip().splitlines()[-1]
    assert last.startswith("error: interrupted (SIGTERM) at t = ") and " of 5 s; " in last
    assert last.endswith(f"checkpoint {Path('x.h5.ckpt').resolve()}, partial result "
                         f"{Path('x.h5').resolve()} (complete = false); continue with --resume")
    assert stdout == "" and "Traceback" not in stderr
    with h5py.File("x.h5", "r") as f:
        assert not f.attrs["complete"] and f.attrs["outcome"] == "interrupted"
        assert f.attrs["status"] == 75
        reached = float(f.attrs["time_reached"])
        assert 0.5 <= reached < 5.0 and f["time"][-1] == reached
    assert check_file("x.h5").status == "incomplete"
    assert checkpoint.load("x.h5.ckpt", sdsm.load_case(case, overrides)).time >= reached

    done = subprocess.run(CLI + ["run", str(case), "-o", "x.h5", "--set", overrides[0],
                                 "--resume"], env=ENV, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("x.h5: 9 coordinates, 5 s simulated in ")
    assert done.stdout.splitlines()[0].endswith("(DOP853) (resumed)")
    assert not Path("x.h5.ckpt").exists() and check_file("x.h5").ok
    ref = reference(case, overrides, Path("ref.h5"))
    with h5py.File("x.h5", "r") as a, h5py.File(ref, "r") as b:
        for name in ("bodies/car/lateral/displacement", "components/hoist/q",
                     "components/hoist/tension"):
            scale = np.abs(b[name][()]).max()
            # stated tolerance: 1e-9 of the largest value (rtol 1e-8); DOP853 continues exactly
            assert np.abs(a[name][()] - b[name][()]).max() <= 1e-9 * scale, name
    assert assert_same_datasets("x.h5", ref, ignore=RESUME_COUNTS) == 26
    # a resume without a checkpoint is refused with one line
    again = CliRunner().invoke(app, ["run", str(case), "-o", "x.h5", "--set", overrides[0],
                                     "--resume"])
    assert again.exit_code == 2
    assert again.stderr == (f"error: {Path('x.h5.ckpt').resolve()}: no checkpoint to resume "
                            "from (run without --resume)\n")


def test_sigkill_at_random_moments_never_leaves_a_complete_looking_file(case, capsys):
    """Runs killed at random moments (half of them first asked to stop by SIGTERM, so some die
    while writing the checkpoint or the partial result): a file at the output path either
    cannot be opened, has ``complete`` false or missing, or is the full result (of a run that
    had finished, or was killed after renaming its result into place, while it printed its
    summary); a checkpoint is either absent or complete. The runs are forked processes
    running the CLI entry point (no interpreter start-up, so the moments fall in building,
    integrating and writing)."""
    overrides = ["solver.end_time=16"]
    ref = reference(case, overrides, Path("ref.h5"))
    rng = random.Random(SEED)
    logs = Path("../logs")
    logs.mkdir(exist_ok=True)
    killed = looked_complete = finished = 0
    for i in range(KILLS):
        out = Path(f"k{i}.h5")
        proc = Forked("run", case, "-o", out, "-q", "--set", overrides[0], logs=logs)
        time.sleep(rng.uniform(0.0, MAX_DELAY))
        if rng.random() < 0.5 and proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
            time.sleep(rng.uniform(0.0, 0.1))
        running = proc.poll() is None
        proc.kill()
        proc.wait()
        completed = proc.returncode == 0  # it may have finished between the poll and the kill
        killed += running and not completed
        finished += completed
        looks_complete = False
        if out.exists():
            try:
                with h5py.File(out, "r") as f:
                    looks_complete = bool(f.attrs.get("complete", False))
            except OSError:
                pass
        # a complete-looking file is only ever the whole result: a run that ended by itself
        # (exit 0, or 143 for a SIGTERM after its result was renamed into place), or one that
        # SIGKILL ended after the rename (while it printed its summary)
        ended = proc.returncode != -signal.SIGKILL
        if looks_complete:
            looked_complete += not ended
            assert check_file(out).ok and assert_same_datasets(out, ref) == 26, \
                f"kill {i}: a complete-looking {out} that is not the whole result"
        else:
            assert not completed
            assert check_file(out).status in ("missing", "incomplete"), check_file(out)
        ckpt = checkpoint.path_for(out)
        if ckpt.exists():
            checkpoint.load(ckpt, sdsm.load_case(case, overrides))  # complete and of the case
        leftovers = {p.name for p in Path(".").iterdir()} - {
            "case.yaml", "ref.h5", *(f"k{j}.h5" for j in range(KILLS)),
            *(f"k{j}.h5.ckpt" for j in range(KILLS))}
        assert all(n.startswith(".k") and n.endswith((".tmp", ".probe")) for n in leftovers), \
            leftovers  # hidden temporary files of killed writers, never the output path
    temporaries = {p for p in Path(".").iterdir() if p.name.startswith(".k")}
    assert set(remove_stale(Path("."))) == temporaries  # every writer is gone: all removed
    with capsys.disabled():
        print(f"\n[sigkill] seed {SEED}: {KILLS} runs, {killed} killed while running, "
              f"{finished} finished first, {looked_complete} whole results left by runs "
              f"killed after the rename, {len(temporaries)} temporaries left (all removed)")
    assert killed >= KILLS // 4  # the moments are spread over building, integrating, writing


# --------------------------------------------------------------------------- every phase
# A case whose result takes seconds to write (3001 rows on a grid of 401 points), so that
# random moments fall in start-up, loading, building, integrating and writing alike.
WRITE_HEAVY = ["solver.end_time=3", "solver.output_step=0.001", "output.grid_points=401"]
RESPONSE = float(os.environ.get("SDSM_SIGNAL_RESPONSE", "3.0"))  # [s], generous: not a benchmark
TRIALS = int(os.environ.get("SDSM_SIGNAL_TRIALS", "6"))
# a signal before sdsm installed its handlers (interpreter start-up) ends the process as the
# signal's default action does: nothing has been written then either
EXITS = {signal.SIGTERM: {0, 75, 143, -signal.SIGTERM}, signal.SIGINT: {0, 130, -signal.SIGINT}}


def sets(overrides) -> list[str]:
    return [a for o in overrides for a in ("--set", o)]


def hidden() -> list[str]:
    return sorted(p.name for p in Path(".").rglob(".*"))


def signalled(proc: subprocess.Popen, signum: int) -> tuple[float, str]:
    """Send ``signum``; the seconds until the process ended, and its stderr."""
    sent = time.monotonic()
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=120)
    return time.monotonic() - sent, stderr


def test_sigterm_while_writing_keeps_the_finished_integration(case):
    """SIGTERM after the integration finished, while the result is written: the write stops
    within a block, nothing is left at the output path, the whole integration is the
    checkpoint (exit 75), and --resume only writes the result, the same as an uninterrupted
    run's."""
    proc = sdsm_run(case, "-o", "x.h5", "--log-progress", *sets(WRITE_HEAVY))
    for line in proc.stderr:
        if line.rstrip().endswith("(100 %)"):
            break
    time.sleep(0.1)  # into the write (about 0.5 s on the 2-core test machine)
    elapsed, stderr = signalled(proc, signal.SIGTERM)
    assert proc.returncode == 75, stderr
    assert elapsed < RESPONSE
    assert stderr.strip().splitlines()[-1] == (
        f"error: terminated (SIGTERM) while writing the result of the finished run: nothing "
        f"written to {Path('x.h5').resolve()}; the whole integration is in the checkpoint "
        f"{Path('x.h5.ckpt').resolve()}, continue with --resume (which only writes the result)")
    assert not Path("x.h5").exists() and hidden() == []
    doc = sdsm.load_case(case, WRITE_HEAVY)
    assert checkpoint.load("x.h5.ckpt", doc).next_index == 3001  # every output row
    done = subprocess.run(CLI + ["run", str(case), "-o", "x.h5", "--resume", *sets(WRITE_HEAVY)],
                          env=ENV, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[0].endswith("(resumed)")
    assert check_file("x.h5").ok and not Path("x.h5.ckpt").exists()
    ref = reference(case, WRITE_HEAVY, Path("ref.h5"))
    assert assert_same_datasets("x.h5", ref, ignore=RESUME_COUNTS) > 20


def test_sigterm_and_sigint_at_random_moments_of_a_run(case, capsys):
    """Seeded random moments over the whole run: the process ends within RESPONSE seconds
    with a documented exit code, and what is on disk is a complete result, a valid checkpoint
    (with the partial result of an interrupted integration), or nothing; no temporaries."""
    doc = sdsm.load_case(case, WRITE_HEAVY)
    rng = random.Random(SEED + 11)
    seen, slowest = [], 0.0
    for i in range(TRIALS):
        signum = (signal.SIGTERM, signal.SIGINT)[i % 2]
        out, ckpt = Path(f"s{i}.h5"), Path(f"s{i}.h5.ckpt")
        proc = sdsm_run(case, "-o", out, "-q", *sets(WRITE_HEAVY))
        time.sleep(rng.uniform(0.5, 6.0))  # from after the interpreter started
        elapsed, stderr = signalled(proc, signum)
        code = proc.returncode
        slowest = max(slowest, elapsed if code else 0.0)
        assert code in EXITS[signum], (i, code, stderr)
        assert elapsed < RESPONSE or code == 0, (i, elapsed, stderr)
        assert "Traceback" not in stderr, stderr
        if code == 0:
            assert check_file(out).ok and not ckpt.exists()
        elif code == 75:
            finished = checkpoint.load(ckpt, doc).next_index == 3001
            assert (not out.exists()) if finished else check_file(out).status == "incomplete"
            code = "75 (write)" if finished else "75 (integration)"
        else:  # nothing, or the whole result when the signal came after its rename
            assert not ckpt.exists(), (i, code, stderr)
            assert not out.exists() or check_file(out).ok, (i, code, stderr)
            if out.exists():
                code = f"{code} (after the write)"
        assert hidden() == [], (i, code)
        seen.append(code)
    with capsys.disabled():
        print(f"\n[signals] seed {SEED + 11}: exit codes {seen}; slowest response "
              f"{slowest:.2f} s")


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> Path:
    """A result of the write-heavy case (for the commands that read one)."""
    directory = tmp_path_factory.mktemp("written")
    path = directory / "case.yaml"
    path.write_text(BASE_CASE.read_text(encoding="utf-8"), encoding="utf-8")
    out, _ = sdsm.run_case(sdsm.load_case(path, WRITE_HEAVY), directory / "big.h5")
    return out


PNG_END = b"IEND\xaeB`\x82"


@pytest.mark.parametrize("command", ["export", "check", "plot"])
def test_signals_while_exporting_checking_and_plotting(case, written, command):
    """SIGTERM and SIGINT at seeded random moments of export, check and plot: a documented
    exit code within RESPONSE seconds; a CSV or PNG is whole or absent, no temporaries."""
    args = {"export": ["export", str(written), "--csv", "-o", "e.csv"],
            "check": ["check", str(written)],
            "plot": ["plot", str(written), "-o", "plots"]}[command]
    Path("plots").mkdir()
    rows = 3001 + 1
    rng = random.Random(SEED + len(command))
    for i in range(max(2, TRIALS // 3)):
        signum = (signal.SIGTERM, signal.SIGINT)[i % 2]
        proc = subprocess.Popen(CLI + args, env=ENV, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        time.sleep(rng.uniform(0.2, 3.0))
        elapsed, stderr = signalled(proc, signum)
        assert proc.returncode in EXITS[signum] - {75}, (proc.returncode, stderr)
        assert elapsed < RESPONSE or proc.returncode == 0, (elapsed, stderr)
        assert "Traceback" not in stderr, stderr
        if Path("e.csv").exists():
            assert len(Path("e.csv").read_text().splitlines()) == rows
            Path("e.csv").unlink()
        for png in Path("plots").iterdir():
            assert png.read_bytes().endswith(PNG_END), png
            png.unlink()
        assert hidden() == []


def test_sigkill_never_leaves_a_complete_looking_export_or_script(case, written):
    """A killed export or `batch slurm` leaves its output whole or absent (and a temporary,
    which the next writer removes)."""
    study = (ROOT / "cases" / "studies" / "hanging_sweep.yaml").read_text()
    Path("study.yaml").write_text(study.replace(f"../{BASE_CASE.name}", BASE_CASE.name))
    shutil.copy(BASE_CASE, BASE_CASE.name)
    assert subprocess.run(CLI + ["batch", "plan", "study.yaml", "-o", "arr"], env=ENV,
                          capture_output=True, timeout=120).returncode == 0
    rng = random.Random(SEED + 3)
    for i in range(max(2, KILLS // 2)):
        csv, script = Path(f"k{i}.csv"), Path(f"arr/k{i}.sbatch")
        export = subprocess.Popen(CLI + ["export", str(written), "--csv", "-o", str(csv)],
                                  env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        slurm = subprocess.Popen(CLI + ["batch", "slurm", "arr", "-o", str(script)], env=ENV,
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(rng.uniform(0.0, 2.5))
        for proc in (export, slurm):
            proc.kill()
            proc.wait()
        # a file there is whole (a writer may be killed after its rename, before it exits)
        if csv.exists():
            assert len(csv.read_text().splitlines()) == 3002
        else:
            assert export.returncode != 0
        if script.exists():
            assert script.read_text().rstrip().endswith("arr")
        else:
            assert slurm.returncode != 0
    for directory in (Path("."), Path("arr")):
        left = {p for p in directory.iterdir() if p.name.startswith(".k")}
        assert set(remove_stale(directory)) == left


STUCK = """\
import sys
import scipy.integrate

step = scipy.integrate.DOP853.step


def stuck(self):  # an integrator that never returns from one step
    if self.t > 0.2:
        print("stuck", file=sys.stderr, flush=True)
        while True:
            pass
    return step(self)


scipy.integrate.DOP853.step = stuck
sys.argv = ["sdsm", "run", "case.yaml", "-o", "x.h5", "-q"]
from sdsm.cli import main
main()
"""


@pytest.mark.parametrize("twice", [False, True])
def test_sigterm_ends_an_integrator_stuck_in_one_step(case, twice):
    """The stop flag is looked at between steps; a step that never returns is ended where it
    is, GRACE seconds after SIGTERM or at once on a second one: exit 143, nothing written."""
    from sdsm.solve.stop import GRACE

    proc = subprocess.Popen([sys.executable, "-c", STUCK], env=ENV, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert proc.stderr.readline() == "stuck\n"
    sent = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    if twice:
        time.sleep(0.2)
        proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=60)
    elapsed = time.monotonic() - sent
    assert proc.returncode == 143, stderr
    assert stderr == "terminated (SIGTERM)\n"
    assert elapsed < (0.2 + RESPONSE if twice else GRACE + RESPONSE)
    assert sorted(p.name for p in Path(".").iterdir()) == ["case.yaml"]


LATE = """\
import os
import signal
import sys

import sdsm.solve.integrate as integrate

run = integrate.run


def run_then_signal(*args, **kwargs):  # SIGTERM after the integration's last look at the flag
    result = run(*args, **kwargs)
    os.kill(os.getpid(), signal.SIGTERM)
    return result


integrate.run = run_then_signal
sys.argv = ["sdsm", "run", "case.yaml", "-o", "w.h5", "-q"]
from sdsm.cli import main
main()
"""


def test_a_sigterm_after_the_last_step_still_stops_the_write(case):
    """SIGTERM between the integration's last look at the flag and the write: the write
    answers it (a finished checkpoint, exit 75), it does not go on to exit 0."""
    done = subprocess.run([sys.executable, "-c", LATE], env=ENV, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 75, done.stderr
    assert "while writing the result of the finished run" in done.stderr
    doc = sdsm.load_case(case)
    assert not Path("w.h5").exists()
    assert checkpoint.load("w.h5.ckpt", doc).next_index == 51
    written, _ = sdsm.run_case(doc, "w.h5", resume=True)
    assert check_file(written).ok and not Path("w.h5.ckpt").exists()


PLACED = """\
import os
import signal
import sys

import sdsm.output.hdf5 as hdf5

write_result = hdf5.write_result


def write_then_signal(*args, **kwargs):  # SIGTERM after the write's last poll
    written = write_result(*args, **kwargs)
    os.kill(os.getpid(), signal.SIGTERM)
    return written


hdf5.write_result = write_then_signal
sys.argv = ["sdsm", "run", "case.yaml", "-o", "w.h5", "-q"]
from sdsm.cli import main
main()
"""


def test_a_sigterm_after_the_result_is_in_place_ends_as_terminated(case):
    """SIGTERM after the write's last poll, raised when the write's deferral ends: the whole
    result is already in place, so the run ends terminated (exit 143) with the complete file
    and no checkpoint, never saying that nothing was written."""
    done = subprocess.run([sys.executable, "-c", PLACED], env=ENV, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 143, done.stderr
    assert "nothing written" not in done.stderr
    assert check_file("w.h5").ok and not Path("w.h5.ckpt").exists()
