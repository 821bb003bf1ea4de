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


def test_blockwise_writing_equals_one_block(tmp_path, monkeypatch):
    """Fields are computed and written in blocks of output times (bounded memory): many small
    blocks give exactly the file one block gives."""
    import sdsm.output.hdf5 as hdf5

    doc = sdsm.case_from_text(hanging_rope(6).text, overrides=["solver.end_time=1.0"])
    result = sdsm.run(sdsm.build(doc))
    whole = sdsm.write(result, doc, tmp_path / "whole.h5")
    monkeypatch.setattr(hdf5, "BLOCK_VALUES", 500)  # a few samples per block
    blocks = sdsm.write(result, doc, tmp_path / "blocks.h5")
    with h5py.File(whole) as a, h5py.File(blocks) as b:
        names = []
        a.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
        assert len(names) > 10
        for n in names:
            assert np.array_equal(a[n][()], b[n][()]), n
            assert dict(a[n].attrs)["units"] == dict(b[n].attrs)["units"]
