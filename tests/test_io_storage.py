"""Self-describing output files: units on every dataset, material names, gzip + shuffle
and single precision that read back as written, checkpoints that stay float64."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from rockblast.errors import InputError
from rockblast.io.fields import FLIGHT_UNITS, SNAPSHOT_FIELDS, column_unit, field_unit
from rockblast.io.hdf5 import (
    COMPRESS_MIN,
    SnapshotWriter,
    StorageOptions,
    read_snapshot,
    read_tree_file,
    write_flight_file,
    write_mesh_snapshot,
)
from rockblast.run import run
from rockblast.run.monitors import PointMonitor
from test_run_loop import GravityToy

NAMES = ("granite", "stemming", "anfo")


def _fields(n, rng):
    return {
        "x": rng.standard_normal((n, 2)),
        "v": rng.standard_normal((n, 2)),
        "rho": np.full(n, 2650.0),  # constant: compresses to almost nothing
        "damage": np.zeros(n),
        "material": (np.arange(n) % 3).astype(np.int32),
        "id": np.arange(n, dtype=np.int64),
        "stress": rng.standard_normal((n, 6)),
    }


@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_compressed_snapshots_read_back_and_say_their_units(tmp_path, precision):
    rng = np.random.default_rng(3)
    f = _fields(2000, rng)
    opts = StorageOptions(precision=precision, compress=True, material_names=NAMES)
    SnapshotWriter(tmp_path / "c.h5", options=opts).write(0, 0.0, 0, f)
    SnapshotWriter(tmp_path / "p.h5", options=StorageOptions(compress=False)).write(0, 0.0, 0, f)
    back = read_snapshot(tmp_path / "c.h5", 0)
    for key, value in f.items():
        expect = value.astype(precision) if value.dtype.kind == "f" else value
        assert back[key].dtype == expect.dtype and np.array_equal(back[key], expect), key
    with h5py.File(tmp_path / "c.h5") as h:
        g = h["snapshots/000000"]
        assert [str(x) for x in h.attrs["material_names"].astype(str)] == list(NAMES)
        assert list(g["material"].attrs["material_names"].astype(str)) == list(NAMES)
        assert h.attrs["precision"] == precision
        for key, ds in g.items():
            assert ds.attrs["units"] == field_unit(key, 2), key
            assert ds.compression == "gzip" and ds.shuffle, key
        stored = {k: ds.id.get_storage_size() for k, ds in g.items()}
    with h5py.File(tmp_path / "p.h5") as h:
        plain = {k: ds.id.get_storage_size() for k, ds in h["snapshots/000000"].items()}
    # constant rho and damage, sequential ids, repeating materials shrink to a few per
    # cent; random normals barely (gzip finds little in their mantissas), never grow
    for key in ("rho", "damage", "id", "material"):
        assert stored[key] < 0.05 * plain[key], key
    shrink = 0.5 if precision == "float32" else 1.0
    for key in ("x", "v", "stress"):
        assert stored[key] <= shrink * plain[key] * 1.01, key


def test_units_follow_the_dimension_and_the_column_names():
    assert field_unit("mass", 2) == "kg/m" and field_unit("mass", 3) == "kg"
    assert field_unit("v", 2) == "m/s" and field_unit("volume", 2) == "m^2"
    assert field_unit("unknown_field") == ""
    cases = {
        "time_s": "s",
        "step": "1",
        "p_Pa[3]": "Pa",
        "v_x_m_s": "m/s",
        "x_y_m": "m",
        "rho_kg_m3": "kg/m^3",
        "mass_kg": "kg",
        "e_J_kg": "J/kg",
        "kinetic_J": "J",
        "damage": "1",
    }
    assert {c: column_unit(c) for c in cases} == cases
    assert set(SNAPSHOT_FIELDS) >= {"x", "v", "rho", "p", "stress", "S", "burn", "c", "h"}


def test_small_datasets_stay_plain_and_a_bad_precision_is_refused(tmp_path):
    w = SnapshotWriter(tmp_path / "s.h5", options=StorageOptions(compress=True))
    w.write(0, 0.0, 0, {"x": np.zeros((COMPRESS_MIN // 4, 2))})
    with h5py.File(tmp_path / "s.h5") as h:
        assert h["snapshots/000000/x"].compression is None  # 3·N/4 < COMPRESS_MIN values
    with pytest.raises(InputError) as err:
        StorageOptions(precision="float16")
    assert err.value.field == "precision"


def test_mesh_datasets_carry_center_units_and_names(tmp_path):
    conn = np.array([[0, 1, 2, 3]])
    fields = {
        "conn": conn,
        "x": np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]]),
        "v": np.zeros((4, 2)),
        "mass": np.ones(4),
        "p": np.array([1e6]),
        "volume": np.array([1.0]),
        "material": np.array([1], np.int32),
    }
    opts = StorageOptions(precision="float32", material_names=("ore", "far_rock"))
    write_mesh_snapshot(tmp_path / "m.h5", 0, "fem", fields, opts)
    with h5py.File(tmp_path / "m.h5") as h:
        g = h["meshes/fem/000000"]
        assert g["x"].dtype == np.float32 and g["conn"].dtype == np.int64
        assert {k: g[k].attrs["units"] for k in g} == {
            "conn": "1",
            "x": "m",
            "v": "m/s",
            "mass": "kg/m",
            "p": "Pa",
            "volume": "m^2",
            "material": "1",
        }
        assert list(g["material"].attrs["material_names"].astype(str)) == ["ore", "far_rock"]


def test_flight_and_monitor_files_carry_units(tmp_path):
    data = {"t_handoff": 0.05, "start": np.zeros((3, 2)), "mass": np.ones(3), "index": np.arange(3)}
    write_flight_file(tmp_path / "flight.h5", data)
    with h5py.File(tmp_path / "flight.h5") as h:
        assert {k: h[k].attrs["units"] for k in h} == {k: FLIGHT_UNITS[k] for k in data}
    assert read_tree_file(tmp_path / "flight.h5")["t_handoff"] == 0.05  # still exact
    mon = PointMonitor("probe", [5.0, 5.0], fields=("v", "p"))
    res = run(GravityToy(n=30), 0.2, 0.1, tmp_path / "r", [mon], progress=False)
    with h5py.File(res.monitors_h5) as h:
        cols = h["probe/columns"][()].astype(str)
        units = h["probe/history"].attrs["units"].astype(str)
        assert list(units) == [column_unit(c) for c in cols]
        assert list(units[:4]) == ["s", "1", "m/s", "m/s"]  # time_s, step, v_x_m_s, v_y_m_s


def test_single_precision_output_keeps_checkpoints_and_resume_exact(tmp_path):
    """Snapshots in float32; the checkpoint keeps float64 state, so a resumed run ends on
    the uninterrupted run's state bit for bit and writes the same (float32) snapshots."""
    opts = StorageOptions(precision="float32")
    whole = GravityToy(n=300)
    a = run(whole, 0.5, 0.1, tmp_path / "a", progress=False, storage=opts)
    part = GravityToy(n=300)
    run(part, 0.5, 0.1, tmp_path / "b", progress=False, storage=opts, max_steps=23)
    with h5py.File(tmp_path / "b" / "checkpoint.h5") as h:
        assert h["solver/x"].dtype == np.float64
    resumed = GravityToy(n=300)
    b = run(resumed, 0.5, 0.1, tmp_path / "b", progress=False, storage=opts, resume=True)
    assert np.array_equal(whole.x, resumed.x) and np.array_equal(whole.v, resumed.v)
    assert a.output_times == b.output_times
    for i in range(len(a.output_times)):
        sa, sb = read_snapshot(a.snapshots, i), read_snapshot(b.snapshots, i)
        assert sa["x"].dtype == np.float32
        assert all(np.array_equal(sa[k], sb[k]) for k in sa), i
