"""`sdsm plot`: PNG files of a result and of a study summary, written and not blank."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from sdsm.cli.app import app

pytest.importorskip("matplotlib")

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "cases" / "studies" / "hanging_sweep.yaml"


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def swept(tmp_path_factory) -> Path:
    directory = tmp_path_factory.mktemp("plot") / "out"
    res = invoke("sweep", STUDY, "-o", directory, "--quiet")
    assert res.exit_code == 0, res.output
    return directory


def assert_png(path: Path) -> None:
    import matplotlib.image

    assert path.is_file() and path.stat().st_size > 10_000, path
    image = matplotlib.image.imread(path)
    assert image.ndim == 3 and image.shape[0] > 200 and image.shape[1] > 300
    rgb = image[..., :3].reshape(-1, 3)
    assert rgb.std() > 0.05                                   # not a blank image
    assert len(np.unique((rgb * 255).astype(np.uint8), axis=0)) > 50   # lines, text, fills


def test_plot_result(swept):
    res = invoke("plot", swept / "cases" / "0.h5")
    assert res.exit_code == 0, res.output
    written = [Path(line) for line in res.stdout.splitlines()]
    assert [p.name for p in written] == ["0_hoist.png", "0_hoist_end_tensions.png",
                                         "0_bodies.png", "0_modes.png"]
    for path in written:
        assert_png(path)


def test_plot_summary_one_and_two_parameters(swept, tmp_path):
    res = invoke("plot", swept / "summary.csv", "--x", "components.car.mass", "--metric", "f1",
                 "-o", tmp_path)
    assert res.exit_code == 0, res.output
    assert res.stdout.strip().endswith("summary_f1_vs_components_car_mass.png")
    assert_png(tmp_path / "summary_f1_vs_components_car_mass.png")
    res = invoke("plot", swept / "summary.h5", "--x", "components.car.mass", "--y",
                 "components.hoist.linear_density", "--metric", "car_max", "-o", tmp_path)
    assert res.exit_code == 0, res.output
    assert_png(tmp_path / "summary_car_max_vs_components_car_mass_components_hoist_linear_"
                          "density.png")


def test_plot_errors(swept, tmp_path):
    res = invoke("plot", swept / "summary.csv", "--x", "mass", "--metric", "f1", "-o", tmp_path)
    assert res.exit_code == 2
    assert res.stderr == (f"error: --x mass: no such column in {swept / 'summary.csv'} (columns: "
                          "components.car.mass, components.hoist.linear_density, car_max, "
                          "car_rms, mid_disp_end, tension_max, tension_min, f1)\n")
    res = invoke("plot", swept / "summary.csv", "--x", "components.car.mass", "-o", tmp_path)
    assert res.exit_code == 2 and res.stderr.startswith("error: ")
    assert "give --metric NAME" in res.stderr
    assert not list(tmp_path.iterdir())


def test_summary_h5_axes_carry_units(swept, tmp_path, monkeypatch):
    import sdsm.batch.plot as plot

    labels = []
    real = plot._save

    def save(fig, path):
        labels.extend(label for ax in fig.axes for label in (ax.get_xlabel(), ax.get_ylabel()))
        return real(fig, path)

    monkeypatch.setattr(plot, "_save", save)
    res = invoke("plot", swept / "summary.h5", "--x", "components.car.mass", "--y",
                 "components.hoist.linear_density", "--metric", "car_max", "-o", tmp_path)
    assert res.exit_code == 0, res.output
    assert labels[:2] == ["components.car.mass [kg]", "car_max [m]"]
