"""Integrity that means what it says: every input file in the inputs hash, a digest on every
dataset of results and checkpoints, checkpoints validated field by field, and ``sdsm check``
refusing tampered files, links and impossible sizes without following, reading or blocking.

Each tampering is a reproduction from issue 11: a real result of a shipped case, written
through the API, then changed with h5py (or its raw bytes) as a user or a fault would. Where a
tampering also breaks the digests, the test re-seals the file (recomputes the digests as an
editor that knew them would) to show that the specific check stands on its own."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

import sdsm
from sdsm.batch.tasks import output_problem
from sdsm.digest import array_sha256, dataset_sha256, seal, verify
from sdsm.errors import CaseError, Interrupted
from sdsm.output.integrity import check_file
from sdsm.output import checkpoint
from sdsm.solve import stop

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "cases" / "travel_lateral.yaml"
SHORT = ["solver.end_time=1.0"]
CLI = [sys.executable, "-m", "sdsm.cli.app"]
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join(
    [str(ROOT)] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else [])))
HANG = 60  # [s] a check that takes this long is hanging (it takes about 1 s)
SEED = 20261218


def _doc(*overrides):
    return sdsm.load_case(CASE, overrides=[*SHORT, *overrides])


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    path, _ = sdsm.run_case(_doc(), tmp_path_factory.mktemp("result") / "good.h5")
    return path


@pytest.fixture(scope="module")
def interrupted(tmp_path_factory):
    """A checkpoint (and its partial result) of the shipped case stopped at its first output."""
    d = tmp_path_factory.mktemp("checkpoint")
    out = d / "run.h5"
    with pytest.raises(Interrupted):
        sdsm.run_case(_doc(), out, progress=lambda t: stop.request() if t > 0.3 else None)
    return out, checkpoint.path_for(out)


def _copy(src: Path, dst: Path) -> Path:
    shutil.copyfile(src, dst)
    return dst


def _sdsm(*args, cwd=None) -> subprocess.CompletedProcess:
    """The real command line, in its own process with a time limit: a hang fails the test."""
    return subprocess.run(CLI + [str(a) for a in args], env=ENV, cwd=cwd, capture_output=True,
                          text=True, timeout=HANG)


# --------------------------------------------------------------------------- digests
def test_every_dataset_carries_the_digest_of_its_values(result):
    with h5py.File(result, "r") as f:
        assert verify(f) == ""
        names = []
        f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
        assert len(names) > 20
        for name in names:
            ds = f[name]
            assert ds.attrs["sha256"] == dataset_sha256(ds) == array_sha256(ds[()]), name
        assert len(f.attrs["contents_sha256"]) == len(f.attrs["attributes_sha256"]) == 64
        assert list(f.attrs)[-1] == "complete"
        assert f.attrs["end_time"] == 1.0 and f["time"][-1] == 1.0
    assert check_file(result).ok


def test_the_digest_is_of_the_values_not_of_their_storage():
    """Little- and big-endian, one row or many: the canonical form (sdsm.digest)."""
    a = np.arange(12.0).reshape(3, 4)
    assert array_sha256(a) == array_sha256(a.astype(">f8")) == array_sha256(a.copy(order="F"))
    assert array_sha256(a) != array_sha256(a.reshape(4, 3))
    flipped = a.copy()
    flipped.view(np.uint64)[1, 2] ^= np.uint64(1)   # one bit of one value
    assert array_sha256(flipped) != array_sha256(a)


# --------------------------------------------------------------------------- sdsm check
def _reseal(f):
    """Recompute every digest, as an editor who knew them would."""
    seal(f)


def _set(name, value, reseal=False):
    def tamper(f):
        f.attrs[name] = value
        if reseal:
            _reseal(f)
    return tamper


def _rewrite_element(path, index, value, reseal=False):
    def tamper(f):
        f[path][index] = value
        if reseal:
            _reseal(f)
    return tamper


def _flip_element(path, index):
    def tamper(f):
        ds = f[path]
        v = np.array(ds[index], dtype=float)
        v.view(np.uint64)[...] ^= np.uint64(1 << 40)
        ds[index] = v
    return tamper


def _delete_time(f):
    del f["time"]


def _failed(f):
    f.attrs["status"], f.attrs["outcome"] = 3, "failed"
    _reseal(f)


TAMPERED = {
    # one flipped bit in a compressed time series, rewritten through h5py (the filter
    # recomputes any chunk checksum: only the stored digest sees it)
    "flipped bit": (_flip_element("bodies/car/lateral/displacement", 7),
                    "/bodies/car/lateral/displacement: its data do not match its sha256"),
    # an uncompressed, contiguous dataset edited
    "edited xi": (_rewrite_element("components/hoist/xi", 3, 0.5),
                  "/components/hoist/xi: its data do not match its sha256"),
    "nan data": (_rewrite_element("bodies/car/lateral/velocity", 4, np.nan),
                 "/bodies/car/lateral/velocity: its data do not match its sha256"),
    "nan data, resealed": (_rewrite_element("bodies/car/lateral/velocity", 4, np.nan, True),
                           "/bodies/car/lateral/velocity holds the non-finite value nan"),
    "complete as text": (_set("complete", "True"),
                         "complete is 'True', expected a boolean"),
    "failed but complete": (_failed, "complete is true but status is 3"),
    "status edited": (_set("status", 3), "the root attributes do not match attributes_sha256"),
    "time deleted": (_delete_time, "no /time dataset"),
    "short of end_time": (_set("end_time", 2.0, True),
                          "/time ends at 1 s, the run's end_time is 2 s"),
    "solver stats edited": (_set("solver_rtol", 1.0),
                            "the root attributes do not match attributes_sha256"),
}


@pytest.mark.parametrize("name", list(TAMPERED))
def test_check_refuses_a_tampered_result(result, tmp_path, name):
    tamper, reason = TAMPERED[name]
    path = _copy(result, tmp_path / "tampered.h5")
    with h5py.File(path, "a") as f:
        tamper(f)
    verdict = check_file(path)
    assert verdict.status == "corrupt" and reason in verdict.detail, verdict


def test_check_refuses_a_dataset_added_or_removed(result, tmp_path):
    added = _copy(result, tmp_path / "added.h5")
    with h5py.File(added, "a") as f:
        f["extra"] = np.zeros(3)
        f["extra"].attrs["sha256"] = array_sha256(np.zeros(3))
    removed = _copy(result, tmp_path / "removed.h5")
    with h5py.File(removed, "a") as f:
        del f["components/hoist/slope"]
    linked = _copy(result, tmp_path / "linked.h5")
    with h5py.File(linked, "a") as f:   # a hard link making a cycle: walked once, still seen
        f["components/hoist/loop"] = f["components"]
    for path in (added, removed, linked):
        verdict = check_file(path)
        assert verdict.status == "corrupt" and "the datasets are not those written" in \
            verdict.detail, verdict


def test_check_refuses_links_without_following_them(result, tmp_path):
    """An external link to a FIFO hung `check` (h5py opened the FIFO): links are refused
    from their link record, the target never opened. In a process with a time limit."""
    fifo = tmp_path / "pipe.h5"
    os.mkfifo(fifo)
    external = _copy(result, tmp_path / "external.h5")
    with h5py.File(external, "a") as f:
        f["components/hoist/evil"] = h5py.ExternalLink(str(fifo), "/data")
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["data"] = np.ones(3)
    followed = _copy(result, tmp_path / "followed.h5")
    with h5py.File(followed, "a") as f:
        f["elsewhere"] = h5py.ExternalLink(str(other), "/data")
    soft = _copy(result, tmp_path / "soft.h5")
    with h5py.File(soft, "a") as f:
        f["bodies/alias"] = h5py.SoftLink("/time")
    done = _sdsm("check", external, followed, soft, fifo)
    lines = done.stdout.splitlines()
    assert done.returncode == 1 and len(lines) == 4, done
    assert lines[0] == (f"corrupt     {external}: /components/hoist/evil is an external link to "
                        f"{fifo}:/data (not followed; sdsm writes none)")
    assert lines[1].startswith(f"corrupt     {followed}: /elsewhere is an external link to ")
    assert lines[2] == (f"corrupt     {soft}: /bodies/alias is a soft link to /time (not "
                        "followed; sdsm writes none)")
    assert lines[3] == f"foreign     {fifo}: a FIFO, not a regular file (not opened)"


def test_check_refuses_an_impossible_dataset_size_before_reading_it(result, tmp_path):
    """A chunked dataset of 8e13 bytes of values with no chunk written costs nothing to create
    and would take 80 TB to read: refused from its shape and the file size."""
    path = _copy(result, tmp_path / "huge.h5")
    with h5py.File(path, "a") as f:
        f.create_dataset("components/hoist/huge", shape=(10**7, 10**6), dtype=float,
                         chunks=(100, 1000), compression="gzip")
    done = _sdsm("check", path)
    assert done.returncode == 1
    assert "/components/hoist/huge claims shape (10000000, 1000000) of float64 " \
           "(80000000000000 bytes, 0 stored) in a file of" in done.stdout, done


def test_check_refuses_external_storage_of_a_dataset(result, tmp_path):
    fifo = tmp_path / "raw"
    os.mkfifo(fifo)
    path = _copy(result, tmp_path / "raw.h5")
    with h5py.File(path, "a") as f:
        f.create_dataset("components/hoist/raw", shape=(4,), dtype=float,
                         external=[(str(fifo), 0, 32)])
    done = _sdsm("check", path)
    assert done.returncode == 1 and "/components/hoist/raw stores its data in an external " \
        "file (not read)" in done.stdout, done


# --------------------------------------------------------------------------- checkpoints
def test_a_checkpoint_is_sealed_and_checked(interrupted):
    out, ckpt = interrupted
    with h5py.File(ckpt, "r") as f:
        assert verify(f) == "" and f.attrs["format"] == checkpoint.FORMAT
        for name in ("state", "z", "zdot"):
            assert f[name].attrs["sha256"] == array_sha256(f[name][()])
    verdict = check_file(ckpt)
    assert verdict.status == "foreign" and "an sdsm checkpoint of case travel_lateral" in \
        verdict.detail, verdict
    assert check_file(out).status == "incomplete"


def _ckpt_set(name, value):
    def tamper(f):
        f.attrs[name] = value
    return tamper


def _ckpt_del(name):
    def tamper(f):
        del f.attrs[name]
    return tamper


def _ckpt_state(values):
    def tamper(f):
        new = values(f["state"][()])
        del f["state"]
        f["state"] = new
    return tamper


def _ckpt_state_external(f):
    """The state's bytes in a FIFO beside the checkpoint: never opened."""
    fifo = Path(f.filename).with_name("state.raw")
    os.mkfifo(fifo)
    n = f["state"].size
    del f["state"]
    f.create_dataset("state", shape=(n,), dtype=float, external=[(str(fifo), 0, 8 * n)])


def _ckpt_flip(f):
    v = f["state"][()]
    v.view(np.uint64)[3] ^= np.uint64(1 << 51)
    f["state"][...] = v


CHECKPOINT_TAMPERED = {
    "time nan": (_ckpt_set("time", np.nan), "checkpoint field time: nan, expected a time in "
                                            "[0, 1] s"),
    "time beyond end": (_ckpt_set("time", 7.0), "checkpoint field time: 7.0, expected a time in"),
    "segment missing": (_ckpt_del("segment"), "checkpoint field segment: missing, expected an "
                                              "integer >= 0"),
    "segment text": (_ckpt_set("segment", "3"), "checkpoint field segment: '3', expected an "
                                                "integer >= 0"),
    "segment out of range": (_ckpt_set("segment", 7), "checkpoint field segment: 7, this run "
                                                      "has 1 segment (0 .. 0)"),
    "negative counter": (_ckpt_set("count_nfev", -5), "checkpoint field count_nfev: -5, "
                                                      "expected an integer >= 0"),
    "next_index zero": (_ckpt_set("next_index", 0), "checkpoint field next_index: 0, expected "
                                                    "an integer >= 1"),
    "step negative": (_ckpt_set("step", -1.0), "checkpoint field step: -1.0, expected a step "
                                               "> 0"),
    "times mistyped": (_ckpt_set("times", "0,1,21"), "checkpoint field times: '0,1,21', "
                                                     "expected (start, end, count)"),
    "state short": (_ckpt_state(lambda v: v[:-2]), "checkpoint field state: "),
    "state nan": (_ckpt_state(lambda v: np.where(np.arange(v.size) == 2, np.nan, v)),
                  "checkpoint field state: value nan at flat index 2 is not finite"),
    "state elsewhere": (_ckpt_state_external, "checkpoint field state: stored in other "
                                              "files, expected its data in the checkpoint"),
    "state missing": (lambda f: f.__delitem__("state"), "checkpoint field state: missing (or a "
                                                        "link), expected a dataset"),
    "state flipped bit": (_ckpt_flip, "corrupt checkpoint: /state: its data do not match its "
                                      "sha256"),
    "wall time edited": (_ckpt_set("wall_time", 1e6), "corrupt checkpoint: the root attributes "
                                                       "do not match"),
}


@pytest.mark.parametrize("name", list(CHECKPOINT_TAMPERED))
def test_resume_refuses_a_tampered_checkpoint_naming_the_field(interrupted, tmp_path, name):
    tamper, reason = CHECKPOINT_TAMPERED[name]
    out = tmp_path / "run.h5"
    ckpt = _copy(interrupted[1], checkpoint.path_for(out))
    with h5py.File(ckpt, "a") as f:
        tamper(f)
    with pytest.raises(CaseError) as err:
        sdsm.run_case(_doc(), out, resume=True)
    message = str(err.value)
    assert message.startswith(f"{ckpt}: ") and reason in message, message
    assert message.endswith("start again with --force (without --resume)") and "\n" not in message
    assert not out.exists()  # refused before anything is written
    assert check_file(ckpt).status == "corrupt"


def test_a_nan_checkpoint_time_is_refused_at_once_by_the_command(interrupted, tmp_path):
    """It spun at 100 % CPU ignoring SIGTERM: now exit 2 with one line, in a time limit."""
    out = tmp_path / "run.h5"
    ckpt = _copy(interrupted[1], checkpoint.path_for(out))
    with h5py.File(ckpt, "a") as f:
        f.attrs["time"] = np.nan
    done = _sdsm("run", CASE, "-o", out, "--resume", *[a for s in SHORT for a in ("--set", s)])
    assert done.returncode == 2, done
    assert done.stderr.strip().splitlines()[-1] == (
        f"error: {ckpt}: checkpoint field time: nan, expected a time in [0, 1] s; start again "
        "with --force (without --resume)")


# --------------------------------------------------------------------------- input files
CSV_SWAY = ["laws.sway={type: tabulated, file: sway.csv}"]


def _csv_case(directory: Path, amplitude: float) -> Path:
    t = np.linspace(0.0, 2.0, 41)
    rows = "".join(f"{a!r},{b!r}\n" for a, b in zip(t.tolist(),
                                                   (amplitude * np.sin(np.pi * t)).tolist()))
    (directory / "sway.csv").write_text("time,position\n" + rows, encoding="utf-8")
    case = directory / "case.yaml"
    case.write_text(CASE.read_text(encoding="utf-8"), encoding="utf-8")
    return case


def test_the_inputs_hash_covers_every_file_the_case_reads(tmp_path):
    case = _csv_case(tmp_path, 0.05)
    doc = sdsm.load_case(case, [*SHORT, *CSV_SWAY])
    (record,) = doc.inputs.files
    assert record.key == "laws.sway.file" and record.name == "sway.csv"
    assert record.path == str(tmp_path / "sway.csv")
    out, _ = sdsm.run_case(doc, tmp_path / "out.h5")
    with h5py.File(out, "r") as f:
        assert f.attrs["inputs_sha256"] == doc.inputs.sha256
        assert f"\"sha256\": \"{record.sha256}\"" in f.attrs["input_files"]
    assert output_problem(out, doc.sha256, None) is None
    _csv_case(tmp_path, 0.06)  # the same case text over an edited table
    again = sdsm.load_case(case, [*SHORT, *CSV_SWAY])
    assert again.sha256 == doc.sha256 and again.inputs.sha256 != doc.inputs.sha256
    # a study task over it is no longer done: its metrics would be stale
    assert output_problem(out, doc.sha256, None) == (
        f"an output of other inputs (sway.csv ({tmp_path / 'sway.csv'}) changed since)")
    # a case directory moved with its files keeps its inputs hash
    moved = tmp_path / "moved"
    moved.mkdir()
    shutil.copy(tmp_path / "sway.csv", moved)
    assert sdsm.load_case(_copy(case, moved / "case.yaml"),
                          [*SHORT, *CSV_SWAY]).inputs.sha256 == again.inputs.sha256


def test_resume_refuses_a_checkpoint_of_an_edited_table(tmp_path):
    case = _csv_case(tmp_path, 0.05)
    out = tmp_path / "out.h5"
    doc = sdsm.load_case(case, [*SHORT, *CSV_SWAY])
    with pytest.raises(Interrupted):
        sdsm.run_case(doc, out, progress=lambda t: stop.request() if t > 0.3 else None)
    _csv_case(tmp_path, 0.06)
    edited = sdsm.load_case(case, [*SHORT, *CSV_SWAY])
    with pytest.raises(CaseError) as err:
        sdsm.run_case(edited, out, resume=True)
    assert str(err.value) == (
        f"{checkpoint.path_for(out)}: the checkpoint was computed from other inputs: sway.csv "
        f"(laws.sway.file) changed (inputs_sha256 {doc.inputs.sha256[:12]}, now "
        f"{edited.inputs.sha256[:12]}); start again with --force (without --resume)")
    _csv_case(tmp_path, 0.05)  # the table restored: the checkpoint fits again
    written, _ = sdsm.run_case(sdsm.load_case(case, [*SHORT, *CSV_SWAY]), out, resume=True)
    assert check_file(written).ok


# --------------------------------------------------------------------------- random bit flips
def _data_extents(path: Path) -> list[tuple[int, int]]:
    """``(offset, size)`` in the file of every stored block of dataset values."""
    extents = []
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if not isinstance(obj, h5py.Dataset) or obj.shape in (None, ()):
                return
            if obj.chunks is None:
                offset = obj.id.get_offset()
                if offset is not None and obj.id.get_storage_size():
                    extents.append((offset, obj.id.get_storage_size()))
                return
            for i in range(obj.id.get_num_chunks()):
                info = obj.id.get_chunk_info(i)
                extents.append((info.byte_offset, info.size))
        f.visititems(visit)
    return extents


def _values(path: Path):
    """Every dataset's values (None when the file cannot be read through)."""
    try:
        with h5py.File(path, "r") as f:
            out = {}
            f.visititems(lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset)
                         else None)
            return out
    except (OSError, RuntimeError, ValueError):
        return None


def _changed(a, b) -> bool:
    if a is None or b is None or a.keys() != b.keys():
        return True
    return any(np.asarray(a[k]).tobytes() != np.asarray(b[k]).tobytes() for k in a)


def _flip_bits(src: Path, dst: Path, rng, bits: int) -> None:
    raw = bytearray(src.read_bytes())
    extents = _data_extents(src)
    for _ in range(bits):
        offset, size = extents[rng.integers(len(extents))]
        bit = int(rng.integers(8 * size))
        raw[offset + bit // 8] ^= 1 << (bit % 8)
    dst.write_bytes(bytes(raw))


@pytest.mark.parametrize("bits", [1, 20])
def test_random_bit_flips_in_data_are_all_refused(result, interrupted, tmp_path, bits):
    """Seeded flips of stored data bytes (compressed chunks of the result, the plain arrays of
    the checkpoint): every file whose values changed is refused by check, and every such
    checkpoint by --resume (the issue measured 4 of 6 accepted)."""
    rng = np.random.default_rng(SEED + bits)
    ckpt = interrupted[1]
    originals = {result: _values(result), ckpt: _values(ckpt)}
    trials, changed = 12, {result: 0, ckpt: 0}
    for i in range(trials):
        for src in (result, ckpt):
            path = tmp_path / f"{i}-{src.name}"
            _flip_bits(src, path, rng, bits)
            if not _changed(originals[src], _values(path)):
                continue
            changed[src] += 1
            verdict = check_file(path)
            assert verdict.status in ("corrupt", "truncated"), (i, src.name, verdict)
            if src == ckpt:
                out = tmp_path / f"{i}-resumed.h5"
                os.replace(path, checkpoint.path_for(out))
                with pytest.raises(CaseError):
                    checkpoint.load(checkpoint.path_for(out), _doc(), sdsm.build(_doc()))
    assert changed[result] >= trials // 2 and changed[ckpt] == trials


def test_digest_doctest():
    import doctest

    import sdsm.digest

    assert doctest.testmod(sdsm.digest).failed == 0


def test_resume_refuses_a_segment_that_does_not_hold_the_checkpoint_time(tmp_path):
    """A segment index in range but not the one the time lies in would integrate from the
    wrong law segment (the issue's 'completed' file with 125 of 401 rows)."""
    doc = _doc("laws.height.start_time=0.1")
    out = tmp_path / "run.h5"
    with pytest.raises(Interrupted):
        sdsm.run_case(doc, out, progress=lambda t: stop.request() if t > 0.05 else None)
    ckpt = checkpoint.path_for(out)
    model = sdsm.build(doc)
    bounds = [b for b in model.meta.breakpoints if b < 1.0] + [1.0]
    assert len(bounds) >= 3  # the jerk-limited start inside the run
    with h5py.File(ckpt, "a") as f:
        time, segment = float(f.attrs["time"]), int(f.attrs["segment"])
        assert time <= bounds[segment]
        f.attrs["segment"] = len(bounds) - 1
    with pytest.raises(CaseError) as err:
        sdsm.run_case(doc, out, resume=True)
    assert str(err.value) == (
        f"{ckpt}: checkpoint field segment: {len(bounds) - 1} spans [{bounds[-2]:g}, 1] s, the "
        f"checkpoint time {time:g} s is outside it; start again with --force (without --resume)")
