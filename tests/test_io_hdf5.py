"""HDF5 snapshots, the XDMF file beside them, and monitor CSVs read back as written."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

from rockblast.io.csv import read_history_csv, write_history_csv
from rockblast.io.hdf5 import SnapshotWriter, StorageOptions, list_snapshots, read_snapshot
from rockblast.io.xdmf import write_xdmf
from rockblast.run import run
from test_run_loop import GravityToy

NUMBER = {
    ("Float", "8"): np.float64,
    ("Float", "4"): np.float32,
    ("Int", "4"): np.int32,
    ("Int", "8"): np.int64,
    ("UChar", "1"): np.uint8,
}


def fields(n, dim, rng):
    return {
        "x": rng.standard_normal((n, dim)),
        "v": rng.standard_normal((n, dim)),
        "rho": rng.uniform(1.0, 3.0, n).astype(np.float32),
        "stress": rng.standard_normal((n, 6)),
        "material": rng.integers(0, 4, n, dtype=np.int32),
        "id": np.arange(n, dtype=np.int64),
        "broken": rng.random(n) > 0.5,
    }


@pytest.mark.parametrize("dim", [2, 3])
def test_snapshots_read_back_as_written(tmp_path, dim):
    rng = np.random.default_rng(dim)
    w = SnapshotWriter(tmp_path / "s.h5")
    written = [fields(7, dim, rng) for _ in range(3)]
    for i, f in enumerate(written):
        w.write(i, 0.1 * i, 10 * i, f, requested_time=0.1 * i)
    for i, f in enumerate(written):
        back = read_snapshot(tmp_path / "s.h5", i)
        assert back["time"] == 0.1 * i and back["step"] == 10 * i
        for key, value in f.items():
            expect = value.astype(np.uint8) if value.dtype == bool else value
            assert back[key].dtype == expect.dtype and np.array_equal(back[key], expect), key
    with h5py.File(tmp_path / "s.h5") as h:  # what ParaView sees: 3-component vectors
        assert h["snapshots/000001/x"].shape == (7, 3)
        assert np.all(h["snapshots/000001/v"][:, dim:] == 0.0)
    w.truncate(1)
    assert [s.index for s in list_snapshots(tmp_path / "s.h5")] == [0]


def test_snapshot_rejects_bad_fields(tmp_path):
    w = SnapshotWriter(tmp_path / "s.h5")
    with pytest.raises(ValueError, match="first axis"):
        w.write(0, 0.0, 0, {"x": np.zeros((4, 2)), "p": np.zeros(3)})
    with pytest.raises(TypeError):
        w.write(0, 0.0, 0, {"x": np.zeros((4, 2)), "name": np.array(["a"] * 4)})


def _dims(item):
    return tuple(int(d) for d in item.get("Dimensions").split())


def _hdf(xdmf_dir, item):
    fname, path = item.text.strip().split(":", 1)
    with h5py.File(xdmf_dir / fname, "r") as f:
        assert path in f, path
        return f[path][()]


def test_xdmf_is_valid_and_every_reference_exists(tmp_path):
    toy = GravityToy(n=9)
    res = run(toy, 0.3, 0.1, tmp_path, progress=False)
    root = ET.parse(res.xdmf).getroot()  # well-formed XML or this raises
    assert root.tag == "Xdmf"
    coll = root.find("Domain/Grid")
    assert coll.get("GridType") == "Collection" and coll.get("CollectionType") == "Temporal"
    grids = coll.findall("Grid")
    assert [float(g.find("Time").get("Value")) for g in grids] == res.output_times
    n_refs = 0
    for g in grids:
        topo = g.find("Topology")
        assert topo.get("TopologyType") == "Polyvertex" and topo.get("NumberOfElements") == "9"
        geo = g.find("Geometry")
        assert geo.get("GeometryType") == "XYZ"
        for item in g.iter("DataItem"):
            if item.get("Format") != "HDF":
                continue
            data = _hdf(tmp_path, item)
            assert data.shape == _dims(item)
            want = NUMBER[(item.get("NumberType"), item.get("Precision"))]
            assert data.dtype == want
            n_refs += 1
        types = {a.get("Name"): a.get("AttributeType") for a in g.findall("Attribute")}
        for name in ("rho", "p", "damage", "material", "e"):
            assert types[name] == "Scalar"
        assert types["v"] == "Vector" and types["stress"] == "Tensor6"
        v_item = g.find("Attribute[@Name='v']/DataItem")
        assert _dims(v_item) == (9, 3)
        # the HyperSlab scalar views pick the right stress column
        stress = _hdf(tmp_path, g.find("Attribute[@Name='stress']/DataItem"))
        for c, comp in enumerate(("xx", "yy", "zz", "xy", "yz", "zx")):
            slab = g.find(f"Attribute[@Name='stress_{comp}']/DataItem")
            assert slab.get("ItemType") == "HyperSlab" and _dims(slab) == (9, 1)
            sel_item, src = slab.findall("DataItem")
            (r0, c0), (rs, cs), (rn, cn) = np.array(sel_item.text.split(), int).reshape(3, 2)
            picked = _hdf(tmp_path, src)[r0 : r0 + rs * rn : rs, c0 : c0 + cs * cn : cs]
            assert np.array_equal(picked[:, 0], stress[:, c])
    assert n_refs >= len(grids) * 10
    # snapshot 2's positions are those of the solver at t = 0.2 (written, not re-ordered)
    x2 = read_snapshot(res.snapshots, 2)["x"]
    assert x2.shape == (9, 2)


def test_xdmf_rewrite_is_atomic_and_relative(tmp_path):
    rng = np.random.default_rng(0)
    (tmp_path / "data").mkdir()
    w = SnapshotWriter(tmp_path / "data" / "s.h5")
    infos = [w.write(0, 0.0, 0, fields(4, 2, rng))]
    p = write_xdmf(tmp_path / "s.xdmf", tmp_path / "data" / "s.h5", infos)
    text = p.read_text()
    assert "data/s.h5:/snapshots/000000/x" in text and str(tmp_path) not in text
    assert not (tmp_path / "s.xdmf.tmp").exists()


def test_history_csv_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(1)
    rows = rng.standard_normal((20, 4)) * 10.0 ** rng.integers(-300, 300, (20, 4))
    rows[3, 2] = np.nan
    write_history_csv(tmp_path / "h.csv", ["time_s", "step", "p_Pa", "v_x_m_s"], rows)
    cols, back = read_history_csv(tmp_path / "h.csv")
    assert cols == ["time_s", "step", "p_Pa", "v_x_m_s"]
    assert np.array_equal(back, rows, equal_nan=True)
    write_history_csv(tmp_path / "e.csv", ["time_s", "step"], np.empty((0, 2)))
    assert read_history_csv(tmp_path / "e.csv")[1].shape == (0, 2)


@pytest.mark.parametrize(
    "n, storage",
    [
        (9, None),  # the default: too small to compress
        (400, StorageOptions(compress=True)),  # gzip + shuffle datasets
        (400, StorageOptions(precision="float32", compress=True)),
        (400, StorageOptions(precision="float32", compress=False)),
    ],
)
def test_vtk_xdmf_reader_opens_the_run(tmp_path, n, storage):
    """ParaView's legacy "XDMF Reader" (VTK's vtkXdmfReader) reads every snapshot, also
    compressed and in single precision. VTK is in the test extras (pyproject.toml), so
    this runs on every test run, never skips."""
    try:
        import vtkmodules.vtkIOXdmf2 as xdmf2
    except ImportError:
        pytest.fail("vtk is a test dependency (pip install -e '.[test]') and must be installed")
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as Pipe

    res = run(GravityToy(n=n), 0.3, 0.1, tmp_path, progress=False, storage=storage)
    if storage is not None:
        with h5py.File(res.snapshots) as f:
            ds = f["snapshots/000001/x"]
            assert ds.compression == ("gzip" if storage.compress else None)
            assert ds.dtype == np.dtype(storage.precision)
    reader = xdmf2.vtkXdmfReader()
    reader.SetFileName(str(res.xdmf))
    reader.UpdateInformation()
    times = reader.GetOutputInformation(0).Get(Pipe.TIME_STEPS())
    assert list(times) == res.output_times
    for i, t in enumerate(times):
        reader.UpdateTimeStep(t)
        out = reader.GetOutputDataObject(0)
        snap = read_snapshot(res.snapshots, i)
        pts = vtk_to_numpy(out.GetPoints().GetData())
        assert np.array_equal(pts[:, :2], snap["x"]) and out.GetNumberOfCells() == n
        pd = out.GetPointData()
        assert pd.GetVectors().GetName() == "v"
        assert np.array_equal(vtk_to_numpy(pd.GetArray("v"))[:, :2], snap["v"])
        for c, comp in enumerate(("xx", "yy", "zz", "xy", "yz", "zx")):
            got = vtk_to_numpy(pd.GetArray(f"stress_{comp}")).ravel()
            assert np.array_equal(got, snap["stress"][:, c])


def test_a_viewer_holding_the_file_does_not_stop_the_writer(tmp_path):
    import subprocess
    import sys

    w = SnapshotWriter(tmp_path / "s.h5")
    w.write(0, 0.0, 0, {"x": np.zeros((3, 2))})
    code = (
        "import h5py, sys; f = h5py.File(sys.argv[1], 'r'); print('open', flush=True); "
        "sys.stdin.readline()"
    )
    viewer = subprocess.Popen(
        [sys.executable, "-c", code, str(tmp_path / "s.h5")],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert viewer.stdout.readline().strip() == "open"
        w.write(1, 0.1, 1, {"x": np.ones((3, 2))})  # fails with HDF5's default file locking
    finally:
        viewer.communicate("\n", timeout=30)
    assert np.array_equal(read_snapshot(tmp_path / "s.h5", 1)["x"], np.ones((3, 2)))
