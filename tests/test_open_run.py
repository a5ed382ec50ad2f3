"""rockblast.open_run: a run folder as arrays with units; rockblast export: one VTU,
VTKHDF or CSV file per snapshot, read back with meshio / VTK / the CSV reader equal to
the snapshot arrays."""

from __future__ import annotations

import json

import meshio
import numpy as np
import pytest
from click.testing import CliRunner

import rockblast
from rockblast.cli.main import cli
from rockblast.errors import InputError
from rockblast.io.csv import read_history_csv
from rockblast.io.export import csv_columns, export_run
from rockblast.io.hdf5 import StorageOptions, read_snapshot, write_flight_file
from rockblast.run import run
from rockblast.run.monitors import ClusterMonitor
from test_run_loop import GravityToy


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    mon = ClusterMonitor("all", np.arange(20))
    opts = StorageOptions(precision="float32", material_names=("rock", "stemming", "air"))
    run(GravityToy(n=20), 0.3, 0.1, out, [mon], progress=False, storage=opts)
    (out / "summary.json").write_text(json.dumps({"case": "toy", "throw_m": 1.5}))
    write_flight_file(
        out / "flight.h5",
        {
            "start": np.ones((2, 2)),
            "end": np.full((2, 2), 3.0),
            "fragment_size": np.array([0.2, 0.5]),
            "fragment_mass": np.array([10.0, 90.0]),
            "fragment_label": np.array([0, 0, 1, -1]),
        },
    )
    return out


def test_open_run_gives_arrays_with_units(folder):
    r = rockblast.open_run(folder)
    assert isinstance(r, rockblast.RunResults)
    assert r.summary == {"case": "toy", "throw_m": 1.5}
    assert np.allclose(r.times, [0.0, 0.1, 0.2, 0.3])
    assert r.material_names == ("rock", "stemming", "air")
    last = r.snapshot()  # the last one
    same = read_snapshot(folder / "snapshots.h5", 3)
    assert set(last) == {k for k, v in same.items() if np.ndim(v)}
    for k in last:
        assert np.array_equal(last[k], same[k]), k
    assert last["x"].shape == (20, 2) and last["x"].dtype == np.float32
    assert last.units["v"] == "m/s" and last.units["mass"] == "kg/m" and last.units["id"] == "1"
    assert last.attrs["time"] == pytest.approx(0.3)
    near = r.snapshot(time=0.12)  # the snapshot nearest 120 ms
    assert near.attrs["time"] == pytest.approx(0.1)
    assert r.snapshot(-4).attrs["time"] == 0.0
    with pytest.raises(InputError) as err:
        r.snapshot(7)
    assert err.value.field == "index"
    m = r.monitors["all"]
    assert m.units["time_s"] == "s" and m.units["v_x_m_s"] == "m/s"
    assert len(m["time_s"]) >= 4 and np.all(np.diff(m["time_s"]) > 0)
    assert r.flight.units["end"] == "m" and np.array_equal(r.flight["end"], np.full((2, 2), 3.0))
    assert r.fragments.units == {
        "fragment_size": "m",
        "fragment_mass": "kg/m",
        "fragment_label": "1",
    }
    assert r.energy is None  # no recorder in this run
    with pytest.raises(InputError):
        rockblast.open_run(folder / "nowhere")


def test_exported_vtu_holds_the_snapshot_arrays(folder, tmp_path):
    files = export_run(folder, "vtu", tmp_path)
    r = rockblast.open_run(folder)
    assert [f.name for f in files[:-1]] == [f"snapshot_{i:06d}.vtu" for i in range(4)]
    assert files[-1].name == "snapshots.pvd" and 'timestep="0.3"' in files[-1].read_text()
    for k, path in enumerate(files[:-1]):
        s = r.snapshot(k)
        mesh = meshio.read(path)
        assert np.array_equal(mesh.points[:, :2], s["x"]) and not mesh.points[:, 2].any()
        assert mesh.cells[0].type == "vertex" and len(mesh.cells[0].data) == 20
        for key, value in s.items():
            if key == "x":
                continue
            got = mesh.point_data[key]
            if value.ndim == 2 and value.shape[1] == 2:  # 2D vectors travel padded to 3
                assert not got[:, 2].any()
                got = got[:, :2]
            assert got.dtype == value.dtype and np.array_equal(got, value), key


def test_exported_vtkhdf_reads_back_through_vtk(folder, tmp_path):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOHDF import vtkHDFReader

    files = export_run(folder, "vtkhdf", tmp_path)
    s = rockblast.open_run(folder).snapshot(2)
    reader = vtkHDFReader()
    reader.SetFileName(str(files[2]))
    reader.Update()
    out = reader.GetOutput()
    assert out.GetNumberOfPoints() == out.GetNumberOfCells() == 20
    assert np.array_equal(vtk_to_numpy(out.GetPoints().GetData())[:, :2], s["x"])
    pd = out.GetPointData()
    assert np.array_equal(vtk_to_numpy(pd.GetArray("v"))[:, :2], s["v"])
    assert np.array_equal(vtk_to_numpy(pd.GetArray("stress")), s["stress"])
    assert np.array_equal(vtk_to_numpy(pd.GetArray("id")), s["id"])


def test_exported_csv_holds_every_component_with_its_unit(folder, tmp_path):
    files = export_run(folder, "csv", tmp_path)
    s = rockblast.open_run(folder).snapshot(1)
    cols, data = read_history_csv(files[1])
    assert cols[:2] == ["x_x_m", "x_y_m"] and "stress_xy_Pa" in cols and "mass_kg_m" in cols
    assert "id" in cols and "v_y_m_s" in cols
    assert np.array_equal(data[:, cols.index("stress_xy_Pa")], s["stress"][:, 3])
    assert np.array_equal(data[:, cols.index("v_y_m_s")], s["v"][:, 1])
    assert csv_columns(s)[0] == cols


def test_export_command(folder, tmp_path):
    res = CliRunner().invoke(
        cli, ["export", str(folder), "--format", "csv", "--out", str(tmp_path), "--json"]
    )
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["count"] == 4 and all(p.endswith(".csv") for p in out["files"])
    bad = CliRunner().invoke(cli, ["export", str(tmp_path / "missing")])
    assert bad.exit_code == 2 and "no such run folder" in bad.output
    fmt = CliRunner().invoke(cli, ["export", str(folder), "--format", "xyz"])
    assert fmt.exit_code == 2


def test_exported_fem_mesh_holds_its_cells_and_fields(tmp_path):
    """An element system beside the particles: <system>_<index>.vtu with its quadrilaterals,
    nodal velocities as point data and element pressures as cell data."""
    from rockblast.fem import FEMConfig, FEMSystem, box_quad
    from rockblast.simulation import Simulation
    from rockblast.verification.setups import elastic_block, elastic_material

    mesh = box_quad((3.0, 0.0), (4.0, 1.0), (4, 3))
    v0 = np.zeros_like(mesh.x)
    v0[:, 0] = 1.0
    fem = FEMSystem(mesh, [elastic_material(1e7, 0.3, 1000.0)], FEMConfig(), v0=v0)
    fem.name = "fem"
    run(Simulation([elastic_block(n=6).solver(), fem]), 2e-3, 1e-3, tmp_path / "r", progress=False)
    files = export_run(tmp_path / "r", "vtu", tmp_path / "x")
    assert (tmp_path / "x" / "fem_000002.vtu") in files
    m = rockblast.open_run(tmp_path / "r").meshes(2)["fem"]
    got = meshio.read(tmp_path / "x" / "fem_000002.vtu")
    assert got.cells[0].type == "quad" and np.array_equal(got.cells[0].data, m["conn"])
    assert np.array_equal(got.points[:, :2], m["x"])
    assert np.array_equal(got.point_data["v"][:, :2], m["v"])
    assert np.array_equal(got.cell_data["p"][0], m["p"])
    pvd = (tmp_path / "x" / "snapshots.pvd").read_text()
    assert 'part="1" file="fem_000002.vtu"' in pvd
