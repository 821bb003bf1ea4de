"""output.fields and output.grid choose what is written, per component."""
import h5py
import numpy as np
import pytest

import sdsm
from sdsm.errors import CaseError

from helpers import hanging_rope


def test_fields_and_per_component_grid(tmp_path):
    doc = sdsm.case_from_text(hanging_rope(6).text, overrides=[
        "output={fields: [tension, displacement], grid: {rope: 7}}", "solver.end_time=0.2"])
    path = sdsm.write(sdsm.run(sdsm.build(doc)), doc, tmp_path / "r.h5")
    with h5py.File(path) as f:
        g = f["components/rope"]
        assert g["xi"].shape == (7,) and g["displacement"].shape[1] == 7
        assert {"tension", "displacement", "length"} <= set(g)
        assert not {"velocity", "slope", "q"} & set(g)
        assert np.allclose(g["tension"][0, 0], (1500.0 + 1.2 * 120.0) * 9.81)


def test_grid_of_an_unknown_component():
    with pytest.raises(CaseError, match=r"output.grid.hose: 'hose' is not a distributed component"):
        sdsm.case_from_text(hanging_rope(6).text, overrides=["output={grid: {hose: 7}}"])


def test_unknown_field_name():
    with pytest.raises(CaseError, match=r"output.fields\[0\]: expected one of: displacement"):
        sdsm.case_from_text(hanging_rope(6).text, overrides=["output={fields: [stress]}"])
