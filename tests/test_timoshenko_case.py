"""The rotating Timoshenko beam as a case component (``type: timoshenko_beam``): the model a
case builds is the component's (its frequencies those of the rotating Euler-Bernoulli
cantilever in the slender limit, the shipped case's against the reference), bad input is a
located one-line error, and the shipped case works with ``sdsm modes``."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sdsm
from sdsm.api import validate
from sdsm.assembly.build import build
from sdsm.errors import SdsmError
from sdsm.reference.rotating_beam import rotating_cantilever
from sdsm.solve.modal import modes

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "cases" / "rotating_timoshenko_beam.yaml"

# lines are 1-based in this text
CASE = """\
name: blade
laws:
  spin: {type: linear, initial: 0.0, speed: 1.0}
components:
  - type: timoshenko_beam
    id: blade
    length: 1.0
    hub_radius: 1.0
    hub_speed: spin
    plane: PLANE
    linear_density: 1.0
    rotary_inertia: 1.0e-5
    axial_stiffness: 1.0e5
    shear_stiffness: 1.0e5
    bending_stiffness: 1.0
    trials: 10
initial: {type: rest}
solver:
  end_time: 12.0
  output_step: 0.5
  method: generalized_alpha
"""


def write(tmp_path: Path, old: str = "", new: str = "", plane: str = "chordwise") -> Path:
    text = CASE.replace("PLANE", plane)
    if old:
        assert old in text, old
        text = text.replace(old, new, 1)
    path = tmp_path / "case.yaml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("plane", ["flapwise", "chordwise"])
def test_case_modes_follow_the_speed_law(tmp_path, plane):
    """``modes`` of the built case at t = 0, 6, 12 s (hub speed T = t, hub radius L) within
    1.5e-3 of the rotating Euler-Bernoulli cantilever, and below it (slenderness h = 1e-5: the
    Timoshenko corrections are O(h), measured 5e-5, 3e-4, 8e-4 at rest and up to 1.2e-3 for
    the first chordwise mode at T = 12); the speed law's rate enters as the
    Euler (tangential) terms, which leave the frequencies unchanged to 1e-6."""
    model = build(sdsm.load_case(write(tmp_path, plane=plane)))
    assert model.labels[0] == "blade.theta.end" and model.n == 3 * 13
    for t in (0.0, 6.0, 12.0):
        got = modes(model, at=t, count=3).omega
        exact = rotating_cantilever(t, 1.0, plane=plane)
        assert np.all(got < exact) and np.abs(got / exact - 1.0).max() < 1.5e-3, t
    steady = build(sdsm.load_case(write(tmp_path, "hub_speed: spin", "hub_speed: 12.0",
                                        plane=plane)))
    assert np.abs(modes(steady, at=12.0, count=3).omega / got - 1.0).max() < 1e-6


BAD = [
    ("shear-zero", "shear_stiffness: 1.0e5", "shear_stiffness: 0",
     "{f}:14: components.blade.shear_stiffness: must be > 0, got 0"),
    ("shear-negative", "shear_stiffness: 1.0e5", "shear_stiffness: -3.0e5",
     "{f}:14: components.blade.shear_stiffness: must be > 0, got -3"),
    ("rotary-negative", "rotary_inertia: 1.0e-5", "rotary_inertia: -1",
     "{f}:12: components.blade.rotary_inertia: must be > 0, got -1"),
    ("rotary-zero", "rotary_inertia: 1.0e-5", "rotary_inertia: 0",
     "{f}:12: components.blade.rotary_inertia: must be > 0, got 0"),
    ("length-huge", "length: 1.0", "length: 1.0e200",
     "{f}:5: components.blade: model coefficients out of floating-point range (length 1e+200 m"),
    ("length-tiny", "length: 1.0", "length: 1.0e-200",
     "{f}:5: components.blade: mass or stiffness matrix not positive definite in floating "
     "point"),
    ("plane", "plane: chordwise", "plane: edgewise", "{f}:10: components.blade.plane: "),
    ("unknown-law", "hub_speed: spin", "hub_speed: spun",
     "{f}:9: components.blade.hub_speed: unknown law 'spun' (known: spin)"),
    ("critical-speed", "speed: 1.0}", "speed: 40.0}",
     "{f}:9: components.blade.hub_speed: hub speed 264 rad/s at t = 6.6 s reaches the critical "
     "speed 263.673 rad/s of the beam linearized about steady rotation"),
]


@pytest.mark.parametrize("old,new,message", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_input_names_the_key(tmp_path, old, new, message):
    path = write(tmp_path, old, new)
    with pytest.raises(SdsmError) as info:
        validate(sdsm.load_case(path))
    text = str(info.value)
    assert "\n" not in text
    assert text.startswith(message.format(f=path)), text


def test_beam_is_not_a_point(tmp_path):
    """A rotating beam has no points to join (it stands alone on its hub)."""
    text = CASE.replace("PLANE", "chordwise") + ("interfaces:\n"
                                                 "  - {type: fixed, point: blade.end}\n")
    path = tmp_path / "case.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SdsmError) as info:
        validate(sdsm.load_case(path))
    assert "interfaces.0.point" in str(info.value) or "interfaces[0].point" in str(info.value)


def test_shipped_case_against_euler_bernoulli():
    """cases/rotating_timoshenko_beam.yaml at full speed (t = 2 s, T = 12.0): the first four
    chordwise frequencies within 1e-3 of the rotating Euler-Bernoulli cantilever (a slender
    steel blade: shear and rotary inertia lower them by 3e-4 to 5e-4)."""
    model = build(sdsm.load_case(SHIPPED))
    got = modes(model, at=2.0, count=4).omega
    scale = np.sqrt(41.667 / 0.785)
    exact = scale * rotating_cantilever(87.4 / scale, 0.2, count=4, plane="chordwise")
    assert np.all(got < exact) and np.abs(got / exact - 1.0).max() < 1e-3


def test_written_fields_of_steady_rotation(tmp_path):
    """A run at constant speed from the static state writes ``rotating_beams/blade/``: the
    axial force of the exact rotating rod ``EA u'' + rho A Omega^2 (R + s + u) = 0`` along the
    beam (to 1e-6 of its root value at 10 trials), no shear force or bending moment (chordwise
    steady rotation has none), held over the run; the coordinates with their units; the root
    and tip values as export channels (``blade.axial_force@top``)."""
    h5py = pytest.importorskip("h5py")
    path = write(tmp_path, "hub_speed: spin", "hub_speed: 60.0")
    path.write_text(path.read_text().replace("end_time: 12.0\n  output_step: 0.5",
                                             "end_time: 0.02\n  output_step: 0.01")
                    .replace("initial: {type: rest}\n", ""))
    doc = sdsm.load_case(path)
    result = sdsm.api.run(sdsm.build(doc))
    out = tmp_path / "out.h5"
    sdsm.api.write(result, doc, out)
    with h5py.File(out) as f:
        g = f["rotating_beams/blade"]
        s, force = g["s"][:], g["axial_force"][:]
        shear, moment = g["shear_force"][:], g["bending_moment"][:]
        assert g["axial_force"].attrs["units"] == "N" and g["q"].attrs["units"] == "mixed"
        assert list(g["q"].attrs["coordinate_units"][:2]) == ["rad", "rad"]
    k = 60.0 * np.sqrt(1.0 / 1.0e5)
    b = (1.0 + k * np.sin(k)) / (k * np.cos(k))
    exact = 1.0e5 * (-1.0 - k * np.sin(k * s) + b * k * np.cos(k * s))
    assert exact[0] > 0.9 * 60.0**2 * 1.5  # the centrifugal tension rho A Omega^2 (R L + L^2/2)
    assert np.abs(force - exact).max() < 1e-6 * exact[0]
    assert np.abs(shear).max() < 1e-9 * exact[0] and np.abs(moment).max() < 1e-9 * exact[0]
    from sdsm.post.channels import read_channel  # the export channels: root and tip values

    np.testing.assert_array_equal(read_channel(out, "blade.axial_force@top"), force[:, 0])
    np.testing.assert_array_equal(read_channel(out, "blade.axial_force@end"), force[:, -1])


def test_cli_modes_on_the_shipped_case():
    """``sdsm modes`` on the shipped case: ``--json --at 2`` equals the API, ``--set
    components.blade.plane=flapwise`` gives the flapwise beam (no in-plane softening, so every
    frequency is higher, within 1e-3 of the flapwise Euler-Bernoulli cantilever), and
    ``--along`` over the spin-up rises with the speed."""
    import json

    from typer.testing import CliRunner

    from sdsm.cli.app import app

    def run(*args):
        res = CliRunner().invoke(app, ["modes", str(SHIPPED), "--json", *args])
        assert res.exit_code == 0, res.output
        return json.loads(res.stdout)

    chord = np.array(run("--at", "2")["omega_rad_s"])
    api = modes(build(sdsm.load_case(SHIPPED)), at=2.0, count=4).omega
    np.testing.assert_allclose(chord, api, rtol=1e-12)
    flap = np.array(run("--at", "2", "--set", "components.blade.plane=flapwise")["omega_rad_s"])
    scale = np.sqrt(41.667 / 0.785)
    exact = scale * rotating_cantilever(87.4 / scale, 0.2, count=4)
    assert np.all(flap > chord) and np.abs(flap / exact - 1.0).max() < 1e-3
    along = np.array(run("--along", "0:2:3")["omega_rad_s"])
    assert along.shape == (3, 4) and np.all(np.diff(along, axis=0) > 0.0)


SWEEP = """\
base: base.yaml
parameters:
  - path: components.blade.hub_speed
    values: [0.0, 80.0]
  - path: solver.end_time
    values: [0.02]
metrics:
  - {name: f1, quantity: first_frequency}
  - {name: root_axial, quantity: rotating_beams.blade.axial_force, at: 0.0, reduce: max}
  - {name: moment, quantity: rotating_beams.blade.bending_moment, reduce: max_abs}
"""


def test_sweep_over_hub_speed(tmp_path, monkeypatch):
    """``sdsm sweep`` over ``components.blade.hub_speed`` with metrics of the rotating beam's
    fields (``rotating_beams.<id>.<field>``): the numbers equal the API's to 1e-10 (the
    writer evaluates the fields block by block: other roundings); a field the
    beam does not have is refused naming the metric."""
    from typer.testing import CliRunner

    from sdsm.batch.summary import read_summary_csv
    from sdsm.cli.app import app

    monkeypatch.chdir(tmp_path)
    (tmp_path / "base.yaml").write_text(SHIPPED.read_text(encoding="utf-8"), encoding="utf-8")
    (tmp_path / "study.yaml").write_text(SWEEP, encoding="utf-8")
    res = CliRunner().invoke(app, ["sweep", "study.yaml", "-o", "out"])
    assert res.exit_code == 0, res.output
    rows = read_summary_csv("out/summary.csv")
    doc = sdsm.load_case("base.yaml", ["components.blade.hub_speed=80.0",
                                       "solver.end_time=0.02"])
    model = build(doc)
    result = sdsm.api.run(model)
    fields = result.rotating_fields(np.linspace(0.0, 1.0, doc.case.output.grid_points))["blade"]
    assert rows[1]["f1"] == pytest.approx(float(modes(model).frequency[0]), rel=1e-10)
    assert rows[1]["root_axial"] == pytest.approx(float(np.max(fields["axial_force"][:, 0])),
                                                  rel=1e-10)
    assert rows[1]["moment"] == pytest.approx(float(np.max(np.abs(fields["bending_moment"]))),
                                              rel=1e-10)
    assert rows[0]["root_axial"] == 0.0 and rows[1]["root_axial"] > 0.0
    (tmp_path / "bad.yaml").write_text(SWEEP.replace("blade.bending_moment", "blade.torque"),
                                       encoding="utf-8")
    res = CliRunner().invoke(app, ["sweep", "bad.yaml", "-o", "out2"])
    assert res.exit_code == 2 and "unknown rotating beam quantity 'torque'" in res.output


def test_run_converges_to_the_exact_linear_response(tmp_path):
    """``sdsm run`` of the linearized beam suddenly spun at 60 rad/s from rest (the centrifugal
    and Coriolis terms all active) against the exact solution of its linear equations,
    ``expm`` of the first-order system: the tip displacement's largest error over 0.2 s falls
    like dt^2 under generalized-alpha (rho_inf = 0; measured 8.6e-2 at dt = 2e-4 s, 5.7e-3 at
    5e-5 s: the step load also excites the axial and shear modes, which the scheme damps)."""
    import scipy.linalg

    text = CASE.replace("PLANE", "chordwise").replace("hub_speed: spin", "hub_speed: 60.0")
    errors = []
    for step in (2e-4, 5e-5):
        path = tmp_path / "case.yaml"
        path.write_text(text.replace("end_time: 12.0\n  output_step: 0.5\n", "end_time: 0.2\n  "
                                     "output_step: 0.05\n").replace(
            "method: generalized_alpha", f"method: generalized_alpha\n  max_step: {step}\n"
            "  spectral_radius: 0.0"), encoding="utf-8")
        model = build(sdsm.load_case(path))
        result = sdsm.api.run(model)
        M, G, K, f = model.matrices(0.0)
        n = M.shape[0]
        A = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-np.linalg.solve(M, K), -np.linalg.solve(M, G)]])
        steady = np.linalg.solve(K, f)
        exact = np.array([steady + (scipy.linalg.expm(A * t) @ np.concatenate(
            [-steady, np.zeros(n)]))[:n] for t in result.time])
        beam = model.rotating[0][0]
        assert model.n == beam.size  # nothing eliminated: z are the beam's coordinates
        tip = beam.fields(exact, np.array([1.0]))["transverse_displacement"][:, 0]
        got = result.rotating_fields(np.array([1.0]))["blade"]["transverse_displacement"][:, 0]
        errors.append(np.abs(got - tip).max() / np.abs(tip).max())
    assert errors[1] < 1e-2 and errors[0] / errors[1] > 10.0
