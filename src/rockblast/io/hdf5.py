"""HDF5 storage: particle snapshots for ParaView and exact round-trips of nested state.

Snapshot layout (one file, ``snapshots.h5``)::

    /snapshots/000012/            attrs: time, requested_time, step, dim, n
                      x           (N, 3) positions, z = 0 in 2D (padded for ParaView)
                      v           (N, 3) velocities, padded likewise
                      rho, p, ... (N,)   scalars
                      stress      (N, 6) Voigt order xx, yy, zz, xy, yz, zx

A padded dataset carries the attribute ``dim`` (components before padding); use
:func:`read_snapshot` to get the solver's own shapes back. Every dataset carries ``units``
(:mod:`rockblast.io.fields`); the file carries ``material_names`` (material id → name) and
``precision``. Snapshot and mesh datasets of more than :data:`COMPRESS_MIN` values are
stored gzip-compressed with the shuffle filter (lossless, transparent to any HDF5 reader,
ParaView included); ``precision="float32"`` stores floating-point fields in single
precision (checkpoints never: they stay float64, byte for byte).

State trees (checkpoints, monitor histories, flight data) are written and read exactly by
:mod:`rockblast.io.tree` (re-exported here).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from rockblast.errors import InputError
from rockblast.io.fields import field_unit
from rockblast.io.tree import (  # noqa: F401  (re-exported: the trees' old home)
    read_tree,
    read_tree_file,
    write_flight_file,
    write_tree,
    write_tree_file,
)

SNAPSHOTS = "snapshots"
MESHES = "meshes"
NODE_FIELDS = ("x", "v", "acc", "mass")  # per node in a system's fields(); the rest per cell
PRECISIONS = ("float64", "float32")
COMPRESS_MIN = 256  # smaller datasets are stored plain (a chunk's overhead is not worth it)
GZIP_LEVEL = 4  # measured on quick-run snapshots: within 1 % of level 9's size, 1/4 its time


@dataclass(frozen=True)
class StorageOptions:
    """How snapshot and mesh datasets are stored: ``precision`` of floating-point fields
    ("float64" or "float32"), gzip + shuffle ``compress``ion, and the ``material_names`` by
    id that the file records beside the ``material`` field."""

    precision: str = "float64"
    compress: bool = True
    material_names: tuple[str, ...] = ()

    def __post_init__(self):
        if self.precision not in PRECISIONS:
            raise InputError("precision", self.precision, f"must be one of {list(PRECISIONS)}")

    def dataset_kwargs(self, data: np.ndarray) -> dict:
        if not self.compress or data.size < COMPRESS_MIN:
            return {}
        return {"compression": "gzip", "compression_opts": GZIP_LEVEL, "shuffle": True}

    def convert(self, data: np.ndarray) -> np.ndarray:
        if self.precision == "float32" and data.dtype.kind == "f":
            return data.astype(np.float32)
        return data

    def file_attrs(self, f: h5py.File) -> None:
        f.attrs["precision"] = self.precision
        f.attrs["material_names"] = np.array(self.material_names, dtype=h5py.string_dtype())


def _create(g: h5py.Group, key: str, data: np.ndarray, opts: StorageOptions, dim: int):
    """One field's dataset, converted, compressed and labelled with its unit."""
    data = opts.convert(data)
    ds = g.create_dataset(key, data=data, **opts.dataset_kwargs(data))
    ds.attrs["units"] = field_unit(key, dim)
    if key == "material" and opts.material_names:
        ds.attrs["material_names"] = np.array(opts.material_names, dtype=h5py.string_dtype())
    return ds


def snapshot_name(index: int) -> str:
    return f"{index:06d}"


@dataclass
class DatasetInfo:
    shape: tuple[int, ...]
    dtype: str  # NumPy dtype string, e.g. "float64"


@dataclass
class SnapshotInfo:
    """What the XDMF writer needs to know of one snapshot (no array data)."""

    index: int
    time: float
    step: int
    n: int
    dim: int
    datasets: dict[str, DatasetInfo] = field(default_factory=dict)
    meshes: list[MeshInfo] = field(default_factory=list)  # element systems (FEM) at this time

    @property
    def group(self) -> str:
        return f"/{SNAPSHOTS}/{snapshot_name(self.index)}"


@dataclass
class MeshInfo:
    """One element system's snapshot in ``meshes.h5``: group ``/meshes/<name>/<index>``
    holding ``x`` (nodes, padded to 3 components), ``conn`` and the node and cell fields."""

    name: str
    index: int
    nnode: int
    nelem: int
    nen: int  # nodes per element (4: quadrilateral, 8: hexahedron)
    node: dict[str, DatasetInfo] = field(default_factory=dict)
    cell: dict[str, DatasetInfo] = field(default_factory=dict)

    @property
    def group(self) -> str:
        return f"/{MESHES}/{self.name}/{snapshot_name(self.index)}"


def _as_storable(name: str, arr: np.ndarray, n: int, dim: int) -> np.ndarray:
    arr = np.asarray(arr)
    if arr.dtype == np.bool_:
        arr = arr.astype(np.uint8)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"field {name!r}: dtype {arr.dtype} cannot be written to a snapshot")
    if arr.ndim == 0 or arr.shape[0] != n:
        raise ValueError(f"field {name!r}: first axis must be N = {n}, got shape {arr.shape}")
    if arr.ndim == 2 and arr.shape[1] == dim and dim < 3:
        # ParaView treats only 3-component arrays as vectors (and XYZ as geometry).
        padded = np.zeros((n, 3), dtype=arr.dtype)
        padded[:, :dim] = arr
        return padded
    return np.ascontiguousarray(arr)


class SnapshotWriter:
    """Appends snapshots to one HDF5 file; opens and closes the file per write so that a
    crash between writes never leaves it open, and ParaView can read it during a run.

    The writer opens without HDF5 file locking: a viewer holding the file open must not make
    a long run fail ("unable to lock file"). A viewer may then see a snapshot being written;
    it re-reads on File → Reload.
    """

    def __init__(self, path: str | Path, fresh: bool = True, options: StorageOptions | None = None):
        self.path = Path(path)
        self.options = options or StorageOptions()
        if fresh or not self.path.exists():
            with h5py.File(self.path, "w", locking=False) as f:
                f.create_group(SNAPSHOTS)
                f.attrs["format"] = "rockblast-snapshots-1"
                self.options.file_attrs(f)

    def write(
        self,
        index: int,
        time: float,
        step: int,
        fields: dict[str, np.ndarray],
        requested_time: float | None = None,
    ) -> SnapshotInfo:
        x = np.asarray(fields["x"])
        n, dim = x.shape[0], (x.shape[1] if x.ndim == 2 else 1)
        if x.ndim == 1:
            fields = {**fields, "x": x.reshape(n, 1)}
        info = SnapshotInfo(index=index, time=float(time), step=int(step), n=n, dim=dim)
        with h5py.File(self.path, "a", locking=False) as f:
            root = f[SNAPSHOTS]
            name = snapshot_name(index)
            if name in root:
                del root[name]
            g = root.create_group(name)
            g.attrs["time"] = float(time)
            g.attrs["requested_time"] = float(time if requested_time is None else requested_time)
            g.attrs["step"] = int(step)
            g.attrs["dim"] = dim
            g.attrs["n"] = n
            g.attrs["fields"] = " ".join(fields)  # HDF5 lists members by name; keep our order
            for key, value in fields.items():
                data = _as_storable(key, value, n, dim)
                ds = _create(g, key, data, self.options, dim)
                if data.ndim == 2 and np.asarray(value).ndim == 2:
                    ds.attrs["dim"] = int(np.asarray(value).shape[1])
                info.datasets[key] = DatasetInfo(tuple(ds.shape), str(ds.dtype))
            f.flush()
        return info

    def truncate(self, count: int) -> None:
        """Drop snapshots with index >= ``count`` (written after the checkpoint resumed from)."""
        with h5py.File(self.path, "a", locking=False) as f:
            root = f[SNAPSHOTS]
            for name in list(root.keys()):
                if int(name) >= count:
                    del root[name]

    def infos(self) -> list[SnapshotInfo]:
        return list_snapshots(self.path)


def write_mesh_snapshot(
    path: str | Path,
    index: int,
    name: str,
    fields: dict[str, np.ndarray],
    options: StorageOptions | None = None,
) -> MeshInfo:
    """Append one element system's fields (``conn``, nodal ``x`` …, cell fields) to the
    mesh file (created if missing), replacing an older snapshot of that index."""
    path = Path(path)
    opts = options or StorageOptions()
    conn = np.asarray(fields["conn"], dtype=np.int64)
    x = np.asarray(fields["x"])
    nn, ne = x.shape[0], conn.shape[0]
    dim = x.shape[1]
    info = MeshInfo(name, index, nn, ne, conn.shape[1])
    with h5py.File(path, "a", locking=False) as f:
        if "format" not in f.attrs:
            f.attrs["format"] = "rockblast-meshes-1"
            opts.file_attrs(f)
        g = f.require_group(MESHES).require_group(name)
        key = snapshot_name(index)
        if key in g:
            del g[key]
        g = g.create_group(key)
        _create(g, "conn", conn, opts, dim)
        for k, v in fields.items():
            if k == "conn":
                continue
            node = k in NODE_FIELDS
            data = _as_storable(k, v, nn if node else ne, dim)
            ds = _create(g, k, data, opts, dim)
            ds.attrs["center"] = "node" if node else "cell"
            if data.ndim == 2 and np.asarray(v).ndim == 2 and data.shape[1] != np.shape(v)[1]:
                ds.attrs["dim"] = int(np.shape(v)[1])  # padded, as the snapshots' vectors
            (info.node if node else info.cell)[k] = DatasetInfo(tuple(ds.shape), str(ds.dtype))
    return info


def list_meshes(path: str | Path) -> dict[int, list[MeshInfo]]:
    """Every mesh snapshot in the file by snapshot index ({} when there is no file)."""
    path = Path(path)
    out: dict[int, list[MeshInfo]] = {}
    if not path.is_file():
        return out
    with h5py.File(path, "r") as f:
        for name, sys_group in f.get(MESHES, {}).items():
            for key in sorted(sys_group.keys()):
                g = sys_group[key]
                info = MeshInfo(
                    name,
                    int(key),
                    int(g["x"].shape[0]),
                    int(g["conn"].shape[0]),
                    int(g["conn"].shape[1]),
                )
                for k, ds in g.items():
                    if k == "conn":
                        continue
                    target = info.node if ds.attrs.get("center") == "node" else info.cell
                    target[k] = DatasetInfo(tuple(ds.shape), str(ds.dtype))
                out.setdefault(int(key), []).append(info)
    return out


def truncate_meshes(path: str | Path, count: int) -> None:
    """Drop mesh snapshots with index >= ``count`` (as SnapshotWriter.truncate)."""
    path = Path(path)
    if not path.is_file():
        return
    with h5py.File(path, "a", locking=False) as f:
        for sys_group in f.get(MESHES, {}).values():
            for key in list(sys_group.keys()):
                if int(key) >= count:
                    del sys_group[key]


def list_snapshots(path: str | Path) -> list[SnapshotInfo]:
    """Descriptions of every snapshot in the file, in index order."""
    out = []
    with h5py.File(path, "r") as f:
        for name in sorted(f[SNAPSHOTS].keys()):
            g = f[SNAPSHOTS][name]
            info = SnapshotInfo(
                index=int(name),
                time=float(g.attrs["time"]),
                step=int(g.attrs["step"]),
                n=int(g.attrs["n"]),
                dim=int(g.attrs["dim"]),
            )
            names = str(g.attrs.get("fields", "")).split() or sorted(g.keys())
            for key in names:
                ds = g[key]
                info.datasets[key] = DatasetInfo(tuple(ds.shape), str(ds.dtype))
            out.append(info)
    return out


def read_snapshot(path: str | Path, index: int) -> dict:
    """Fields of one snapshot with the solver's shapes (padding removed); ``time``, ``step``
    and ``requested_time`` are included as floats/ints."""
    with h5py.File(path, "r") as f:
        g = f[SNAPSHOTS][snapshot_name(index)]
        out: dict = {k: g.attrs[k].item() for k in ("time", "requested_time", "step")}
        for key, ds in g.items():
            data = ds[()]
            if "dim" in ds.attrs:
                data = data[:, : int(ds.attrs["dim"])]
            out[key] = data
    return out
