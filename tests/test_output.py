"""The HDF5 result file: layout checked against README.md, provenance, numbers, atomicity."""
from __future__ import annotations

import hashlib
import json
import os
import re
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import sdsm
from sdsm.cli.app import app
from sdsm.errors import OutputError
from sdsm.output import hdf5
from sdsm.output.hdf5 import check_writable, read_summary, write_modes, write_result

README = Path(__file__).resolve().parents[1] / "README.md"

DEMO = """\
name: demo
components:
  - {id: rope, type: string, length: 30.0, linear_density: 1.0, tension: {type: gravity, end_mass: car}, trials: 8}
  - {id: car, type: point_mass, mass: 500}
  - {id: shoe, type: spring, stiffness: 5000, direction: lateral, ends: [car, ground]}
  - {id: top, type: support}
laws: {sway: {type: harmonic, amplitude: 0.01, frequency: 0.5}}
interfaces:
  - {type: join, points: [rope.start, top]}
  - {type: join, points: [rope.end, car]}
excitations: [{type: motion, support: top, direction: lateral, displacement: sway}]
solver: {end_time: 2.0, output_step: 0.01}
"""

# A travelling rod with the car at its end: the car has an axial coordinate and a nominal motion.
ROD = """\
name: hoist
laws: {travel: {type: linear, speed: 1.0}}
components:
  - {id: rope, type: rod, length: {offset: 10, terms: [{law: travel}]}, linear_density: 1.0, axial_stiffness: 2.0e5, trials: 3}
  - {id: car, type: point_mass, mass: 500}
  - {id: top, type: support}
interfaces:
  - {type: join, points: [rope.start, top]}
  - {type: join, points: [rope.end, car]}
solver: {end_time: 0.2, output_step: 0.05, method: Radau}
output: {grid_points: 7}
"""


# --------------------------------------------------------------------------- the README layout
def readme_layout() -> tuple[list[tuple[str, str, str, str]], list[tuple[str, str]]]:
    """``(datasets/groups, root attributes)`` from the fenced block of the layout section:
    ``(path, shape, units, contents)`` and ``(name, contents)``."""
    text = README.read_text(encoding="utf-8")
    section = text.split("## Output file layout (HDF5)", 1)[1]
    block = re.search(r"```text\n(.*?)```", section, re.S).group(1)
    entries, attrs = [], []
    for line in block.splitlines():
        cols = re.split(r"\s{2,}", line.strip())
        if line.startswith("/"):
            path, shape, units, contents = (cols + ["", "", ""])[:4]
            entries.append((path, shape, units, contents))
        elif line.startswith("@"):
            attrs.append((cols[0][1:], cols[-1]))
    return entries, attrs


def expected_paths(doc, *, modes: bool) -> dict[str, str]:
    """README paths made concrete for the case ``doc``: path -> units ('-' for groups)."""
    entries, _ = readme_layout()
    case = doc.case
    distributed = [c.id for c in case.components if c.type in ("string", "rod")]
    directions = {name: tuple(dofs) for name, dofs, _ in sdsm.build(doc).bodies}
    out = {}
    for path, _shape, units, contents in entries:
        if "[beams only]" in contents or "[stepped runs only]" in contents or (
                "[modes only]" in contents and not modes):
            continue
        concrete = set()
        if path.startswith("/components/<id>"):
            concrete = {path.replace("<id>", i) for i in distributed}
        elif path.startswith("/bodies/<id>"):
            for i, dirs in directions.items():
                for d in dirs:
                    if "/axial/" in path and d != "axial":
                        continue
                    concrete.add(path.replace("<id>", i).replace("<direction>", d))
        else:
            concrete = {path}
        for p in concrete:
            assert "<" not in p, p
            out[p.rstrip("/") or "/"] = units
    return out


def all_datasets(f: h5py.File) -> dict[str, h5py.Dataset]:
    found = {}
    # the callback returns None: a non-None return value would stop the visit
    f.visititems(lambda name, obj: found.__setitem__("/" + name, obj)
                 if isinstance(obj, h5py.Dataset) else None)
    return found


def test_readme_layout_block_is_parseable():
    entries, attrs = readme_layout()
    paths = [e[0] for e in entries]
    assert "/time" in paths and "/components/<id>/displacement" in paths
    assert "/bodies/<id>/<direction>/acceleration" in paths and "/modes/shapes" in paths
    assert all(units for _, _, units, _ in entries)
    names = [a for a, _ in attrs]
    assert names[-1] == "complete" and "case_text" in names and "solver_nfev" in names


# --------------------------------------------------------------------------- files from the CLI
@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    """The demo case run through the CLI into a temporary directory."""
    d = tmp_path_factory.mktemp("demo")
    case = d / "demo.yaml"
    case.write_text(DEMO, encoding="utf-8")
    out = d / "demo.h5"
    res = CliRunner().invoke(app, ["run", str(case), "-o", str(out)])
    assert res.exit_code == 0, res.output
    return case, out, res


def test_cli_file_matches_readme_layout(demo_run):
    case, out, res = demo_run
    assert str(out) in res.stdout
    doc = sdsm.load_case(case)
    with h5py.File(out, "r") as f:
        assert f.attrs["complete"] == np.True_
        assert list(f.attrs)[-1] == "complete"  # written last (creation order is tracked)
        expected = expected_paths(doc, modes=False)
        assert "/components/rope/tension" in expected and "/bodies/car/lateral/velocity" in expected
        for path, units in expected.items():
            assert path in f, f"README lists {path} but the file lacks it"
            obj = f[path]
            if isinstance(obj, h5py.Dataset):
                assert obj.attrs["units"] in units.split("|"), path
        datasets = all_datasets(f)
        # every dataset is documented, and has units and a description
        for path, ds in datasets.items():
            assert path in expected, f"{path} is not documented in README.md"
            assert isinstance(ds.attrs["units"], str) and ds.attrs["units"], path
            assert isinstance(ds.attrs["description"], str) and ds.attrs["description"], path
        assert "/modes" not in f
        _, attrs = readme_layout()
        for name, contents in attrs:
            if "[studies only]" not in contents and "[stepped runs only]" not in contents:
                assert name in f.attrs, name


def test_cli_file_time_axis_and_storage(demo_run):
    _, out, _ = demo_run
    with h5py.File(out, "r") as f:
        time = f["time"]
        assert time.is_scale and time.shape == (201,)
        np.testing.assert_allclose(time[[0, -1]], [0.0, 2.0])
        for path, ds in all_datasets(f).items():
            if ds.shape[:1] == time.shape and not ds.is_scale:
                assert ds.dims[0][0] == time, path
                # the storage rule (hdf5.storage): a few kilobytes contiguous, more chunked
                # whole blocks of rows, gzip + shuffle where that halves the values
                small = ds.size * 8 <= hdf5.CONTIGUOUS_BYTES
                assert (ds.chunks is None) == small, path
                if ds.compression is not None:
                    assert ds.compression == "gzip", path
                    assert ds.compression_opts == hdf5.COMPRESSION_LEVEL, path
                    assert ds.shuffle and ds.chunks[1:] == ds.shape[1:], path
        # 201 x 51 values: chunked; the grid positions of this rope of fixed length repeat
        # every row and are compressed, the displacement (round-off noise in its low bits)
        # is not
        rope = f["components/rope"]
        assert rope["x"].compression == "gzip" and rope["displacement"].compression is None
        assert rope["displacement"].chunks == (201, 51)
        assert f["components/rope/length"].chunks is None
        assert rope.attrs["type"] == "string" and rope.attrs["direction"] == "lateral"
        assert rope.attrs["trials"] == 8 and rope.attrs["grid_points"] == 51
        assert rope["displacement"].shape == (201, 51)
        assert rope["displacement"].dims[1][0] == rope["xi"]
        np.testing.assert_allclose(rope["x"][:, -1], rope["length"][:])
        labels = [str(s) for s in rope["q"].attrs["labels"]]
        assert labels[:2] == ["rope.start", "rope.end"] and len(labels) == rope["q"].shape[1]


def test_cli_file_provenance(demo_run):
    case, out, _ = demo_run
    s = read_summary(out)
    assert s["complete"] is True and s["status"] == 0 and s["message"] == "completed"
    assert s["sdsm_version"] == sdsm.__version__ and s["schema_version"] == 1
    assert s["case_name"] == "demo" and s["case_path"] == str(case)
    assert s["overrides"] == []
    assert s["case_text"] == DEMO
    assert s["case_sha256"] == hashlib.sha256(s["case_text"].encode("utf-8")).hexdigest()
    assert sdsm.case_from_text(s["case_text"]).case == sdsm.load_case(case).case
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", s["created"])
    assert s["solver_method"] == "DOP853" and s["solver_n_coordinates"] == 11
    assert s["solver_nfev"] > 0 and s["solver_steps"] > 0 and s["solver_wall_time"] > 0
    assert {"solver_rtol", "solver_atol", "solver_njev", "solver_nlu"} <= set(s)


def test_numbers_equal_the_api(demo_run):
    case, out, _ = demo_run
    doc = sdsm.load_case(case)
    result = sdsm.run(sdsm.build(doc))
    bodies = result.bodies()
    fields = result.fields(np.linspace(0.0, 1.0, 51))["rope"]
    with h5py.File(out, "r") as f:
        np.testing.assert_array_equal(f["time"][:], result.time)
        for key in ("displacement", "velocity", "acceleration"):
            np.testing.assert_array_equal(f[f"bodies/car/lateral/{key}"][:],
                                          bodies["car"]["lateral"][key])
        for key in ("displacement", "velocity", "slope", "tension", "q"):
            np.testing.assert_array_equal(f[f"components/rope/{key}"][:], fields[key])
        np.testing.assert_allclose(f["components/rope/tension"][0, 0], (500 + 30) * 9.81)


def test_overrides_are_recorded(tmp_path):
    case = tmp_path / "demo.yaml"
    case.write_text(DEMO, encoding="utf-8")
    out = tmp_path / "short.h5"
    res = CliRunner().invoke(app, ["run", str(case), "-o", str(out),
                                   "--set", "solver.end_time=1.0"])
    assert res.exit_code == 0, res.output
    s = read_summary(out)
    assert s["overrides"] == ["solver.end_time=1.0"]
    assert sdsm.case_from_text(s["case_text"]).case.solver.end_time == 1.0
    assert s["case_sha256"] == hashlib.sha256(s["case_text"].encode()).hexdigest()
    with h5py.File(out, "r") as f:
        assert f["time"][-1] == 1.0 and json.loads(f.attrs["overrides"]) == s["overrides"]


# --------------------------------------------------------------------------- the API writer
@pytest.fixture(scope="module")
def rod_run():
    doc = sdsm.case_from_text(ROD)
    model = sdsm.build(doc)
    return doc, model, sdsm.run(model)


def test_axial_body_and_modes_follow_readme(rod_run, tmp_path):
    doc, model, result = rod_run
    modes = sdsm.modes(model, at=0.1, count=3)
    out = write_result(result, doc, tmp_path / "rod.h5", modes=modes)
    assert out == (tmp_path / "rod.h5").resolve()
    bodies = result.bodies()
    with h5py.File(out, "r") as f:
        expected = expected_paths(doc, modes=True)
        assert "/bodies/car/axial/nominal_position" in expected and "/modes/omega" in expected
        for path, units in expected.items():
            assert path in f, path
            if isinstance(f[path], h5py.Dataset):
                assert f[path].attrs["units"] in units.split("|"), path
        assert set(all_datasets(f)) <= set(expected)
        rope = f["components/rope"]
        assert rope.attrs["type"] == "rod" and rope.attrs["direction"] == "axial"
        assert rope["displacement"].shape == (5, 7)
        np.testing.assert_allclose(rope["length"][:], 10.0 + result.time)
        np.testing.assert_allclose(rope["length_rate"][:], 1.0)
        for key, values in bodies["car"]["axial"].items():
            np.testing.assert_array_equal(f[f"bodies/car/axial/{key}"][:], values)
        g = f["modes"]
        assert g.attrs["time"] == 0.1
        np.testing.assert_array_equal(g["omega"][:], modes.omega)
        np.testing.assert_allclose(g["frequency"][:], modes.omega / (2 * np.pi))
        assert g["shapes"].shape == (3, len(model.labels))
        assert [str(s) for s in g["shapes"].attrs["labels"]] == list(model.labels)


def test_modes_only_file(rod_run, tmp_path):
    doc, model, _ = rod_run
    out = write_modes(sdsm.modes(model), doc, tmp_path / "m.h5")
    s = read_summary(out)
    assert s["complete"] is True and s["message"] == "modes only" and s["case_name"] == "hoist"
    assert not any(k.startswith("solver_") for k in s)
    with h5py.File(out, "r") as f:
        assert set(f) == {"modes"}


def test_default_path_creates_outputs(rod_run, tmp_path, monkeypatch):
    doc, _, result = rod_run
    monkeypatch.chdir(tmp_path)
    out = sdsm.write(result, doc)
    assert out == tmp_path / "outputs" / "hoist.h5" and out.is_file()
    assert sorted(p.name for p in (tmp_path / "outputs").iterdir()) == ["hoist.h5"]


def test_output_path_from_the_case(tmp_path, monkeypatch, rod_run):
    _, _, result = rod_run
    monkeypatch.chdir(tmp_path)
    doc = sdsm.case_from_text(ROD, overrides=["output.path=res.h5"])
    assert sdsm.write(result, doc) == tmp_path / "res.h5"
    doc = sdsm.case_from_text(ROD, overrides=["output.path=missing/res.h5"])
    with pytest.raises(OutputError, match=r"missing/res\.h5.*does not exist"):
        sdsm.write(result, doc)
    assert not (tmp_path / "missing").exists()


def test_existing_file_is_replaced_whole(rod_run, tmp_path):
    doc, _, result = rod_run
    target = tmp_path / "r.h5"
    target.write_bytes(b"old")  # not an sdsm result: replaced only when forced
    with pytest.raises(OutputError, match=r"r\.h5: refusing to replace a file that is not an "
                       r"sdsm result \(remove it, choose another path, or give --force\)"):
        write_result(result, doc, target)
    assert target.read_bytes() == b"old"
    write_result(result, doc, target, force=True)
    assert read_summary(target)["complete"] is True
    write_result(result, doc, target)  # an sdsm result is replaced without force
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.h5"]
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask  # not mkstemp's 0600


def test_failure_leaves_no_file(rod_run, tmp_path, monkeypatch):
    doc, _, result = rod_run
    target = tmp_path / "r.h5"
    write_result(result, doc, target)
    previous = target.read_bytes()

    def boom(*args, **kwargs):
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(hdf5, "_write_run", boom)
    with pytest.raises(RuntimeError, match="disk on fire"):
        write_result(result, doc, target)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.h5"]
    assert target.read_bytes() == previous

    def disk_full(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(hdf5, "_write_run", disk_full)
    with pytest.raises(OutputError, match=r"cannot write result to .*r\.h5: No space left"):
        write_result(result, doc, target)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.h5"]


def test_check_writable(tmp_path):
    assert check_writable(tmp_path / "a.h5") == tmp_path / "a.h5"
    assert list(tmp_path.iterdir()) == []  # the probe file is removed
    afile = tmp_path / "afile"
    afile.write_text("x")
    with pytest.raises(OutputError, match=r"afile/x\.h5.*not a directory"):
        check_writable(afile / "x.h5")
    with pytest.raises(OutputError, match=r"afile/x\.h5"):
        check_writable(afile / "x.h5", create_parents=True)
    with pytest.raises(OutputError, match=r"nope/x\.h5: directory .*nope does not exist"):
        check_writable(tmp_path / "nope" / "x.h5")
    assert check_writable(tmp_path / "new" / "x.h5", create_parents=True).parent.is_dir()
    with pytest.raises(OutputError, match=r"new: refusing to write to a directory \(give a "
                       r"regular file path\)"):
        check_writable(tmp_path / "new")
    assert not any(p.name.startswith(".") for p in tmp_path.rglob("*"))
