"""Plates and membranes in case files: loads and attachments against exact static and
perturbation references, the result and mode files, and the bad-input messages.

The plate is small (SI: a = 1.2 m, b = 0.8 m, steel 4 mm) and the trial counts low, so every
test builds in well under a second.
"""
import h5py
import numpy as np
import pytest

import sdsm
from sdsm.case import case_from_text
from sdsm.components.plate import flexural_rigidity
from sdsm.errors import BuildError, CaseError
from sdsm.reference.plates import (
    membrane_frequencies, navier_static, simply_supported_plate_frequencies,
)

A, B, H, E, NU, RHO = 1.2, 0.8, 0.004, 2.1e11, 0.3, 7850.0
D = flexural_rigidity(E, H, NU)


def plate_case(edges="simply_supported", extra="", trials=(6, 6), solver=None,
               initial="static", output="", modes=6):
    edges = edges if isinstance(edges, dict) else dict.fromkeys(("x0", "xa", "y0", "yb"), edges)
    edge_text = "\n".join(f"      {k}: {v}" for k, v in edges.items())
    solver = solver or "{end_time: 0.01, output_step: 0.01, method: generalized_alpha}"
    return f"""
name: p
laws: {{tap: {{type: harmonic, amplitude: 10.0, frequency: 30.0}}}}
components:
  - type: plate
    id: panel
    length_x: {A}
    length_y: {B}
    thickness: {H}
    youngs_modulus: {E}
    poisson_ratio: {NU}
    density: {RHO}
    trials_x: {trials[0]}
    trials_y: {trials[1]}
    edges:
{edge_text}
{extra}
initial: {{type: {initial}}}
solver: {solver}
{output}
modes: {{count: {modes}}}
"""


def build(text):
    return sdsm.build(case_from_text(text, name="case.yaml"))


# -- loads and attachments ---------------------------------------------------------------

def test_uniform_pressure_and_point_force_give_navier_static_solution(tmp_path):
    """initial: static under 2 kPa uniform + 300 N at (0.3, 0.5) m: the written w at the
    centre (0.6, 0.4) m, and under the pressure alone Mx, My there, against the Navier
    series (measured errors 5e-6 for w, the point force's sine series truncated at 8 x 8,
    and 1.3e-5 for the moments, both series truncated at 8 x 8)."""
    both = ("    loads: [{type: uniform, pressure: 2000.0}, {type: point, x: 0.3, y: 0.5, "
            "force: 300.0}]")
    fields = {}
    for name, extra in (("both", both), ("uniform", "    loads: [{type: uniform, pressure: "
                                                     "2000.0}]")):
        text = plate_case(extra=extra, trials=(8, 8), output="output: {grid: {panel: [5, 9]}}")
        doc = case_from_text(text, name="case.yaml")
        result = sdsm.run(sdsm.build(doc))
        path = sdsm.write(result, doc, tmp_path / f"{name}.h5")
        with h5py.File(path, "r") as f:
            g = f["plates/panel"]
            x, y = g["x"][:], g["y"][:]
            fields[name] = {k: g[k][-1] for k in ("displacement", "Mx", "My")}
            assert g["displacement"].dims[1].label == "x" and g["Qy"].dims[2].label == "y"
            assert g["Mx"].attrs["units"] == "N*m/m" and g["Qx"].attrs["units"] == "N/m"
            # along the edges: simply supported, so w = 0 and the normal moment vanishes; the
            # twisting moment is the grid's edge row; the reactions push back on the load
            e = g["edges"]
            top = np.abs(g["Mx"][-1]).max()
            for edge, normal in (("x0", "Mx"), ("xa", "Mx"), ("y0", "My"), ("yb", "My")):
                assert np.abs(e[edge]["displacement"][-1]).max() < 1e-12 * fields[name][
                    "displacement"].max()
                assert np.abs(e[edge][normal][-1]).max() < 1e-9 * top
            assert np.abs(e["xa/Mxy"][-1] - g["Mxy"][-1][-1, :]).max() < 1e-12 * top
            assert e["y0/Vy"].dims[1].label == "x" and e["y0/Vy"].attrs["units"] == "N/m"
    i, j = 2, 4
    assert (x[i], y[j]) == pytest.approx((0.6, 0.4))
    exact = navier_static(A, B, D, NU, 0.6, 0.4, pressure=2000.0, force=300.0, at=(0.3, 0.5))
    assert abs(fields["both"]["displacement"][i, j] / exact["w"] - 1.0) < 2e-5
    exact = navier_static(A, B, D, NU, 0.6, 0.4, pressure=2000.0)
    for key in ("Mx", "My"):
        assert abs(fields["uniform"][key][i, j] / exact[key] - 1.0) < 5e-5


def test_patch_load_is_the_integral_of_the_pressure():
    """A patch covering the plate equals the uniform load; two halves add up to it."""
    loads = {
        "uniform": "[{type: uniform, pressure: 100.0}]",
        "patch": f"[{{type: patch, x: [0.0, {A}], y: [0.0, {B}], pressure: 100.0}}]",
        "halves": f"[{{type: patch, x: [0.0, 0.5], y: [0.0, {B}], pressure: 100.0}}, "
                  f"{{type: patch, x: [0.5, {A}], y: [0.0, {B}], pressure: 100.0}}]",
    }
    F = {k: build(plate_case(extra=f"    loads: {v}", trials=(3, 3))).matrices(0.0)[3]
         for k, v in loads.items()}
    scale = np.abs(F["uniform"]).max()
    assert np.abs(F["patch"] - F["uniform"]).max() < 1e-12 * scale
    assert np.abs(F["halves"] - F["uniform"]).max() < 1e-12 * scale


@pytest.mark.parametrize("kind", ["point_mass", "spring"])
def test_attachment_shifts_the_first_frequency_as_perturbation_theory(kind):
    """A small point mass dm (spring dk) at (x0, y0) of a simply supported plate: d(omega^2)
    = -omega^2 dm phi^2 (+dk phi^2), phi = 2 sin sin / sqrt(rho h a b) the mass-normalised
    first mode; first order, so with dm / (rho h a b) = 1e-4 the prediction holds to ~1e-4 of
    the shift."""
    x0, y0 = 0.45, 0.3
    base = simply_supported_plate_frequencies(A, B, D, RHO * H, 1)[0]
    phi2 = 4.0 * (np.sin(np.pi * x0 / A) * np.sin(np.pi * y0 / B)) ** 2 / (RHO * H * A * B)
    if kind == "point_mass":
        dm = 1e-4 * RHO * H * A * B
        item, shift = f"mass: {dm}", -base**2 * dm * phi2
    else:
        dk = 1e-4 * base**2 * RHO * H * A * B
        item, shift = f"stiffness: {dk}", dk * phi2
    extra = f"    attachments: [{{type: {kind}, x: {x0}, y: {y0}, {item}}}]"
    omega = sdsm.modes(build(plate_case(extra=extra, trials=(4, 4))), count=1,
                       transport="frozen").omega[0]
    assert abs((omega**2 - base**2) / shift - 1.0) < 1e-3


def test_viscous_damping_gives_the_modal_damping_ratio():
    """Damping c per area on a simply supported plate: every mode has zeta = c / (2 rho h
    omega) (the damping is proportional to the plate's mass), and the damped frequency
    omega sqrt(1 - zeta^2)."""
    c = 40.0
    modes = sdsm.modes(build(plate_case(extra=f"    damping: {c}", trials=(3, 3))), count=3)
    omega = simply_supported_plate_frequencies(A, B, D, RHO * H, 3)
    zeta = c / (2.0 * RHO * H * omega)
    assert np.abs(modes.damping_ratio / zeta - 1.0).max() < 1e-8
    assert np.abs(modes.omega / (omega * np.sqrt(1.0 - zeta**2)) - 1.0).max() < 1e-8


MOVING = "{condition: simply_supported, motion: lift}"


def moving_case(lift: str, **kw) -> str:
    return plate_case(edges=MOVING, **kw).replace("laws: {tap:", f"laws: {{lift: {lift}, tap:")


def test_support_motion_held_still_translates_the_plate_rigidly():
    """All four edges at a constant lift: the static plate is the lifted plane (w = lift
    everywhere, to round-off) and its frequencies are those of the fixed plate."""
    model = build(moving_case("{type: constant, value: 0.002}", trials=(4, 4)))
    result = sdsm.run(model)
    plate, sl = model.plates[0]
    w = plate.derivative(result.coordinates()[0][-1, sl], np.linspace(0, A, 7),
                         np.linspace(0, B, 5))
    assert np.abs(w - 0.002).max() < 1e-12
    omega = sdsm.modes(model, count=3, transport="frozen").omega
    assert np.abs(omega / simply_supported_plate_frequencies(A, B, D, RHO * H, 3) - 1).max() < 1e-9


def test_support_motion_next_to_a_held_edge_is_refused():
    edges = {"x0": "simply_supported", "xa": "simply_supported", "y0": MOVING, "yb": "free"}
    text = plate_case(edges=edges).replace("laws: {tap:", "laws: {lift: {type: constant, value: 0.001}, tap:")
    with pytest.raises(BuildError) as info:
        build(text)
    assert "components.panel.edges.y0.motion: " \
        "edge y0 moves (its support motion) but the adjacent edge x0 is simply supported and " \
        "held still" in str(info.value)
    build(text.replace("x0: simply_supported", "x0: free").replace("xa: simply_supported",
                                                                   "xa: free"))


def test_support_motion_of_the_edges_against_the_modal_solution():
    """All edges moving u = U (1 - cos Omega t) (5 Hz) from rest: w - u is the simply
    supported plate under the inertial pressure -rho h u'', whose modal solution is
    ``-16 U Omega^2 (cos Omega t - cos omega_mn t) / (pi^2 m n (omega_mn^2 - Omega^2))`` (odd
    m, n). At the centre the run follows it to 3 % of its amplitude (measured 1.9 % at
    dt = 0.5 ms, 0.7 % at 0.25 ms: the integrator's period error)."""
    U, f = 0.001, 5.0
    model = build(moving_case(f"{{type: raised_cosine, amplitude: {U}, frequency: {f}}}",
                              trials=(4, 4), initial="rest",
                              solver="{end_time: 0.2, output_step: 0.0005, "
                                     "method: generalized_alpha}"))
    result = sdsm.run(model)
    plate, sl = model.plates[0]
    Q = result.coordinates()[0][:, sl]
    X, Y = plate.directions
    centre = np.kron(X.evaluate(0.5)[0], Y.evaluate(0.5)[0])
    t, Om = result.time, 2.0 * np.pi * f
    u = U * (1.0 - np.cos(Om * t))
    m = np.arange(1, 60, 2)[:, None, None]
    n = np.arange(1, 60, 2)[None, :, None]
    omega = np.pi**2 * np.sqrt(D / (RHO * H)) * ((m / A) ** 2 + (n / B) ** 2)
    v = np.sum(-16.0 * U * Om**2 * (np.cos(Om * t) - np.cos(omega * t))
               / (np.pi**2 * m * n * (omega**2 - Om**2))
               * np.sin(m * np.pi / 2) * np.sin(n * np.pi / 2), axis=(0, 1))
    assert np.abs(Q @ centre - u - v).max() < 3e-2 * np.abs(v).max()


def test_membrane_case_modes_are_exact(tmp_path):
    text = f"""
name: m
components:
  - {{type: membrane, id: skin, length_x: 1.3, length_y: 0.9, tension: 50.0,
      mass_per_area: 2.0, trials_x: 4, trials_y: 4,
      edges: {{x0: fixed, xa: fixed, y0: fixed, yb: fixed}}}}
solver: {{end_time: 0.01, output_step: 0.01, method: generalized_alpha}}
"""
    doc = case_from_text(text, name="case.yaml")
    model = sdsm.build(doc)
    modes = sdsm.modes(model, count=6, transport="frozen")
    exact = membrane_frequencies(1.3, 0.9, 50.0, 2.0, 6)
    assert np.abs(modes.omega / exact - 1.0).max() < 1e-9
    assert modes.frequency.size == 6


def test_membrane_edges_lifted_together_translate_it():
    text = """
name: m
laws: {lift: {type: constant, value: 0.01}}
components:
  - {type: membrane, id: skin, length_x: 1.3, length_y: 0.9, tension: 50.0,
     mass_per_area: 2.0, trials_x: 4, trials_y: 4, edges: {x0: {condition: fixed,
     motion: lift}, xa: {motion: lift}, y0: {motion: lift}, yb: {motion: lift}}}
solver: {end_time: 0.01, output_step: 0.01, method: generalized_alpha}
"""
    model = build(text)
    plate, sl = model.plates[0]
    q = sdsm.run(model).coordinates()[0][-1, sl]
    w = plate.derivative(q, np.linspace(0.0, 1.3, 5), np.linspace(0.0, 0.9, 4))
    assert np.abs(w - 0.01).max() < 1e-12
    with pytest.raises(CaseError) as info:
        case_from_text(text.replace("yb: {motion: lift}", "yb: {condition: free, motion: lift}"),
                       name="case.yaml")
    assert "components.skin.edges.yb: a free edge has no support to move" in str(info.value)


def test_mode_file_has_plate_fields_and_labels(tmp_path):
    """sdsm modes: /modes/plates/<id> over (mode, x, y); labels name the half-waves."""
    from sdsm.cli.app import app
    from typer.testing import CliRunner

    path = tmp_path / "case.yaml"
    path.write_text(plate_case(trials=(4, 4), modes=3), encoding="utf-8")
    out = tmp_path / "m.h5"
    res = CliRunner().invoke(app, ["modes", str(path), "-o", str(out)])
    assert res.exit_code == 0, res.output
    with h5py.File(out, "r") as f:
        g = f["modes/plates/panel"]
        assert g["displacement"].shape == (3, 21, 21) and g["My"].attrs["units"] == "N*m/m"
        labels = [v.decode() for v in f["modes/label"][:]]
        omega = f["modes/omega"][:]
    # a = 1.5 b: (1, 1), (2, 1), (1, 2)
    assert labels == ["panel m=1,n=1", "panel m=2,n=1", "panel m=1,n=2"]
    exact = simply_supported_plate_frequencies(A, B, D, RHO * H, 3)
    assert np.abs(omega / exact - 1.0).max() < 1e-9


# -- bad input -----------------------------------------------------------------------------

BAD = [
    ("thickness: 0.004", "thickness: 0", "components.panel.thickness: must be > 0"),
    (f"density: {RHO}", "density: -1", "components.panel.density: must be > 0"),
    (f"youngs_modulus: {E}", "youngs_modulus: 0", "components.panel.youngs_modulus: must be > 0"),
    (f"length_x: {A}", "length_x: 0", "components.panel.length_x: must be > 0"),
    (f"poisson_ratio: {NU}", "poisson_ratio: 0.5", "components.panel.poisson_ratio: must be < 0.5"),
    (f"poisson_ratio: {NU}", "poisson_ratio: -1", "components.panel.poisson_ratio: must be > -1"),
    ("trials_x: 6", "trials_x: 0", "components.panel.trials_x: must be >= 1"),
    ("trials_y: 6", "trials_y: 1000", "components.panel.trials_y: must be <= 60"),
    ("y0: simply_supported", "y0: {condition: clamped, beam: {bending_stiffness: 1, "
     "linear_density: 1}}", "components.panel.edges.y0: an edge beam on a clamped edge would "
     "be ignored"),
    ("trials_y: 6", "trials_y: 6\n    attachments: [{type: point_mass, x: 0.5, y: 0.9, mass: 1}]",
     "components.panel.attachments[0].y: y = 0.9 m lies outside the plate (0 to 0.8 m"),
    ("trials_y: 6", "trials_y: 6\n    loads: [{type: point, x: -0.1, y: 0.5, force: 1}]",
     "components.panel.loads[0].x: x = -0.1 m lies outside the plate"),
    ("trials_y: 6", "trials_y: 6\n    loads: [{type: patch, x: [0.2, 1.5], y: [0, 0.1], "
     "pressure: 1}]", "components.panel.loads[0].x: patch [0.2, 1.5] m must satisfy"),
    ("trials_y: 6", "trials_y: 6\n    loads: [{type: uniform, pressure: gust}]",
     "components.panel.loads[0].pressure: unknown law 'gust'"),
    ("modes:", "output: {grid: {panel: [1, 5]}}\nmodes:", "output.grid.panel[0]: must be >= 2"),
    ("y0: simply_supported", "y0: {condition: free, motion: tap}",
     "components.panel.edges.y0: a free edge has no support to move"),
    ("y0: simply_supported", "y0: {condition: clamped, motion: sway}",
     "components.panel.edges.y0.motion: unknown law 'sway'"),
]


@pytest.mark.parametrize("old, new, expected", BAD, ids=[b[2].split(":")[0] + str(i)
                                                         for i, b in enumerate(BAD)])
def test_bad_input_is_one_line_naming_the_key(old, new, expected):
    text = plate_case()
    assert old in text
    with pytest.raises(CaseError) as info:
        case_from_text(text.replace(old, new, 1), name="case.yaml")
    message = str(info.value)
    assert "\n" not in message and message.startswith("case.yaml:") and expected in message


@pytest.mark.parametrize("edges, motion", [
    ({"x0": "free", "xa": "free", "y0": "simply_supported", "yb": "free"},
     "a rotation about its edge y0"),
    ({"x0": "free", "xa": "free", "y0": "free", "yb": "free"}, "rigid-body motion"),
])
def test_modal_analysis_of_an_unheld_plate_says_which_motion(edges, motion):
    model = build(plate_case(edges=edges, trials=(3, 3)))
    for transport in ("frozen", "full"):
        with pytest.raises(BuildError) as info:
            sdsm.modes(model, transport=transport)
        assert motion in str(info.value) and "components.panel.edges" in str(info.value)


# -- studies and plots --------------------------------------------------------------------

def test_study_metrics_reduce_plate_fields(tmp_path):
    """plates.<id>.<field> reduces over time and the whole grid; a plate the base case lacks,
    or a field a membrane lacks, is named when the study is planned."""
    from sdsm.batch.metrics import metric_value
    from sdsm.batch.study import Metric, StudyError, load_study, plan_study

    text = plate_case(extra="    loads: [{type: uniform, pressure: 100.0}]", trials=(3, 3))
    doc = case_from_text(text, name="case.yaml")
    path = sdsm.write(sdsm.run(sdsm.build(doc)), doc, tmp_path / "r.h5")
    with h5py.File(path, "r") as f:
        Mx = f["plates/panel/Mx"][()]
        got = metric_value(f, Metric(name="m", quantity="plates.panel.Mx", reduce="max_abs"))
    assert got == np.abs(Mx).max() > 0.0
    (tmp_path / "base.yaml").write_text(text, encoding="utf-8")
    (tmp_path / "s.yaml").write_text(
        "base: base.yaml\nparameters:\n  - {path: components.panel.thickness, values: [0.004]}\n"
        "metrics:\n  - {name: a, quantity: plates.skin.Mx, reduce: max}\n", encoding="utf-8")
    with pytest.raises(StudyError) as info:
        plan_study(load_study(tmp_path / "s.yaml"))
    assert "no plate or membrane 'skin' in the base case (plates: panel)" in info.value.errors[0]


def test_plot_draws_plate_modes_and_fields(tmp_path):
    from sdsm.batch.plot import plot_file
    from sdsm.output.hdf5 import write_modes

    text = plate_case(extra="    loads: [{type: point, x: 0.4, y: 0.3, force: tap}]",
                      trials=(3, 3), initial="rest", modes=1,
                      solver="{end_time: 0.02, output_step: 0.002, method: generalized_alpha}")
    doc = case_from_text(text, name="case.yaml")
    model = sdsm.build(doc)
    run = sdsm.write(sdsm.run(model), doc, tmp_path / "run.h5")
    modes = sdsm.modes(model)
    mpath = write_modes(modes, doc, tmp_path / "modes.h5",
                        mode_shapes=sdsm.mode_shapes(model, modes))
    names = {p.name for p in plot_file(run) + plot_file(mpath)}
    assert {"run_panel_fields.png", "modes_panel_mode_shapes.png",
            "modes_panel_mode_moments.png"} <= names
