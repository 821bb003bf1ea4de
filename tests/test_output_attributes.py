"""sdsm.output.attributes: the attributes put() writes are those h5py writes (type, shape,
value), for every kind of value the writer gives, and get() reads what h5py reads."""
import h5py
import numpy as np
import pytest

from sdsm.output.attributes import Reader, get, put, put_all

VALUES = {
    "text": "m/s^2",
    "unicode": "\u00e9t\u00e9 \u2013 \u03c9",
    "empty": "",
    "int": 7,
    "negative": -3,
    "big": 2 ** 62,
    "float": 0.1,
    "nan": float("nan"),
    "int32": np.int32(5),
    "uint8": np.uint8(200),
    "float32": np.float32(1.5),
    "float64": np.float64(-2.25),
    "bool": True,
    "numpy_bool": np.bool_(False),
    "strings": ["a", "bc"],
    "array": np.arange(3.0),
}


def _signature(obj, name):
    attr = obj.attrs.get_id(name)
    kind = attr.get_type()
    space = attr.get_space()
    value = obj.attrs[name]
    return (kind.get_class(), kind.get_size(), kind.is_variable_str()
            if kind.get_class() == h5py.h5t.STRING else None,
            kind.get_cset() if kind.get_class() == h5py.h5t.STRING else None,
            space.get_simple_extent_type(), attr.shape, type(value).__name__,
            repr(np.asarray(value).tolist()))


def test_put_writes_what_h5py_writes(tmp_path):
    with h5py.File(tmp_path / "a.h5", "w", track_order=True) as f:
        ours = f.create_group("ours", track_order=True)
        theirs = f.create_group("theirs", track_order=True)
        put_all(ours, VALUES)
        for name, value in VALUES.items():
            theirs.attrs[name] = value
        assert list(ours.attrs) == list(theirs.attrs) == list(VALUES)
        for name in VALUES:
            assert _signature(ours, name) == _signature(theirs, name), name
            assert ours.attrs.get_id(name).get_type().equal(theirs.attrs.get_id(name).get_type())


def test_put_replaces_an_attribute(tmp_path):
    with h5py.File(tmp_path / "a.h5", "w") as f:
        ds = f.create_dataset("x", data=np.zeros(2))
        put(ds, "units", 3)
        put(ds, "units", "m")
        put(ds, "other", 1.0)
        put(ds, "other", np.arange(2))
        assert ds.attrs["units"] == "m"
        assert ds.attrs["other"].tolist() == [0, 1]
        assert sorted(ds.attrs) == ["other", "units"]


def test_a_value_h5py_refuses_is_refused(tmp_path):
    with h5py.File(tmp_path / "a.h5", "w") as f:
        with pytest.raises(TypeError):
            put(f, "bad", object())
        assert "bad" not in f.attrs


def test_get_reads_what_h5py_reads(tmp_path):
    from sdsm.digest import attrs_sha256

    with h5py.File(tmp_path / "a.h5", "w") as f:
        for name, value in VALUES.items():
            f.attrs[name] = value
        f.attrs["ascii"] = np.array(b"abc", dtype=h5py.string_dtype("ascii"))
        f.attrs["fixed"] = np.bytes_(b"fixed")
        for name in f.attrs:
            ours, theirs = get(f, name), f.attrs[name]
            assert type(ours) is type(theirs), name
            assert repr(np.asarray(ours).tolist()) == repr(np.asarray(theirs).tolist()), name
        assert attrs_sha256(Reader(f), ("int",)) == attrs_sha256(f.attrs, ("int",))
