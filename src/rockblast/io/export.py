"""Snapshots of a run folder as VTU, VTKHDF or CSV files, one per snapshot.

- ``vtu``: VTK XML unstructured grid (meshio), the particles as vertex cells, every field
  as point data (vectors with three components); a ``snapshots.pvd`` collection gives
  ParaView the times. An element system (FEM far field) is written beside, as
  ``<system>_<index>.vtu`` with its quadrilateral or hexahedral cells.
- ``vtkhdf``: the VTKHDF UnstructuredGrid layout (version 1.0 of VTK's HDF format,
  https://docs.vtk.org/en/latest/design_documents/VTKFileFormats.html), written with
  h5py, so it needs no VTK; ParaView ≥ 5.10 and VTK's ``vtkHDFReader`` read it.
- ``csv``: one row per particle, one column per component, the unit in the column name
  (``v_x_m_s``, ``stress_xy_Pa``), 17 significant digits.

Each field keeps its ``units`` (VTKHDF: an attribute; VTU: listed in the .pvd comment;
CSV: in the column names).
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import h5py
import numpy as np

from rockblast.errors import InputError
from rockblast.io.csv import write_history_csv
from rockblast.io.hdf5 import NODE_FIELDS
from rockblast.io.labels import AXES, VOIGT
from rockblast.io.results import Record, RunResults

FORMATS = ("vtu", "vtkhdf", "csv")
VTK_VERTEX = 1
_CELL = {4: "quad", 8: "hexahedron"}


def _points(x: np.ndarray) -> np.ndarray:
    """(N, dim) → (N, 3), zeros beyond the dimension, in the array's own precision."""
    x = np.asarray(x).reshape(len(x), -1)
    out = np.zeros((len(x), 3), dtype=x.dtype)
    out[:, : x.shape[1]] = x
    return out


def _point_data(rec: Record, skip=("x",)) -> dict[str, np.ndarray]:
    """Fields as VTK wants them: vectors of the dimension padded to 3 components."""
    dim = np.asarray(rec["x"]).reshape(len(rec["x"]), -1).shape[1]
    out = {}
    for k, v in rec.items():
        if k in skip:
            continue
        v = np.asarray(v)
        if v.dtype == np.bool_:
            v = v.astype(np.uint8)
        if v.ndim == 2 and v.shape[1] == dim and dim < 3:
            v = _points(v)
        out[k] = v
    return out


def write_vtu(path: Path, rec: Record) -> Path:
    import meshio

    n = len(rec["x"])
    cells = [("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))]
    meshio.write(path, meshio.Mesh(_points(rec["x"]), cells, point_data=_point_data(rec)))
    return path


def write_mesh_vtu(path: Path, rec: Record) -> Path:
    """An element system: node fields as point data, the rest as cell data."""
    import meshio

    conn = np.asarray(rec["conn"], np.int64)
    nn = len(rec["x"])
    data = _point_data(rec, skip=("x", "conn"))
    point = {k: v for k, v in data.items() if len(v) == nn and k in NODE_FIELDS}
    cell = {k: [v] for k, v in data.items() if k not in point}
    mesh = meshio.Mesh(_points(rec["x"]), [(_CELL[conn.shape[1]], conn)], point, cell)
    meshio.write(path, mesh)
    return path


def write_vtkhdf(path: Path, rec: Record) -> Path:
    """VTKHDF 1.0 UnstructuredGrid of vertex cells (one per particle)."""
    n = len(rec["x"])
    with h5py.File(path, "w") as f:
        g = f.create_group("VTKHDF")
        g.attrs["Version"] = np.array([1, 0], np.int64)
        # the reader wants a fixed-length ASCII string here, not a variable-length one
        kind = b"UnstructuredGrid"
        g.attrs.create("Type", kind, dtype=h5py.string_dtype("ascii", len(kind)))
        g["NumberOfPoints"] = np.array([n], np.int64)
        g["NumberOfCells"] = np.array([n], np.int64)
        g["NumberOfConnectivityIds"] = np.array([n], np.int64)
        g["Points"] = _points(rec["x"])
        g["Connectivity"] = np.arange(n, dtype=np.int64)
        g["Offsets"] = np.arange(n + 1, dtype=np.int64)
        g["Types"] = np.full(n, VTK_VERTEX, np.uint8)
        pd = g.create_group("PointData")
        for k, v in _point_data(rec).items():
            ds = pd.create_dataset(k, data=v)
            ds.attrs["units"] = rec.units.get(k, "")
        g.create_group("CellData")
        g.create_group("FieldData")
    return path


def _slug(unit: str) -> str:
    return "" if unit in ("", "1") else "_" + unit.replace("/", "_").replace("^", "")


def csv_columns(rec: Record) -> tuple[list[str], np.ndarray]:
    """Column names (component and unit in the name) and the (N, columns) table."""
    names, cols = [], []
    for k, v in rec.items():
        v = np.asarray(v, float).reshape(len(v), -1)
        labels = VOIGT if v.shape[1] == 6 else AXES[: v.shape[1]] if v.shape[1] > 1 else ("",)
        for j, lab in enumerate(labels):
            names.append(f"{k}{'_' + lab if lab else ''}{_slug(rec.units.get(k, ''))}")
            cols.append(v[:, j])
    return names, np.column_stack(cols) if cols else np.empty((0, 0))


def write_csv(path: Path, rec: Record) -> Path:
    names, table = csv_columns(rec)
    return write_history_csv(path, names, table)


def _pvd(path: Path, entries: list[tuple[float, int, str]], units: dict) -> Path:
    rows = "\n".join(
        f'    <DataSet timestep="{t!r}" part="{part}" file={quoteattr(name)}/>'
        for t, part, name in entries
    )
    legend = ", ".join(f"{k} [{u}]" for k, u in units.items())
    path.write_text(
        '<?xml version="1.0"?>\n'
        f"<!-- rockblast snapshots; units: {legend} -->\n"
        '<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
        f"{rows}\n  </Collection>\n</VTKFile>\n"
    )
    return path


def export_run(folder, fmt: str = "vtu", out=None) -> list[Path]:
    """Write every snapshot of the run ``folder`` as ``fmt`` into ``out`` (default
    ``folder/export-<fmt>``); returns the files written (the .pvd collection last)."""
    if fmt not in FORMATS:
        raise InputError("format", fmt, f"must be one of {list(FORMATS)}")
    run = RunResults(folder)
    if not run.snapshots:
        raise InputError("RUN", str(folder), "the run folder has no snapshots to export")
    out = Path(out) if out is not None else run.path / f"export-{fmt}"
    out.mkdir(parents=True, exist_ok=True)
    write = {"vtu": write_vtu, "vtkhdf": write_vtkhdf, "csv": write_csv}[fmt]
    files, entries, units = [], [], {}
    for k, info in enumerate(run.snapshots):
        rec = run.snapshot(k)
        units = rec.units
        name = f"snapshot_{info.index:06d}.{fmt}"
        files.append(write(out / name, rec))
        entries.append((info.time, 0, name))
        if fmt == "vtu":
            for part, (system, mrec) in enumerate(sorted(run.meshes(k).items()), start=1):
                mname = f"{system}_{info.index:06d}.vtu"
                files.append(write_mesh_vtu(out / mname, mrec))
                entries.append((info.time, part, mname))
    if fmt == "vtu":
        files.append(_pvd(out / "snapshots.pvd", entries, units))
    return files
