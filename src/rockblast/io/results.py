"""A run folder as NumPy arrays with their units: ``rockblast.open_run(folder)``.

    run = rockblast.open_run("runs/kalatongke_section-quick")
    run.summary["energy"]["relative_error"]
    run.times                                  # snapshot times (s)
    s = run.snapshot(time=0.02)                # the snapshot nearest 20 ms
    s["v"], s.units["v"]                       # (N, 2) array, "m/s"
    run.monitors["line_4.00_0"]["p_Pa"]        # a monitor's pressure history
    run.energy["kinetic_J"], run.flight["end"], run.fragments["fragment_size"]

Every table is a :class:`Record`: a read-only mapping of name → array, with ``units``
(name → unit string, from the files' ``units`` attributes or the column names) and
``attrs`` (time, step … of a snapshot). Nothing is read until asked for, and each read
opens and closes its file, so a run being written can be looked at.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from rockblast.errors import InputError
from rockblast.io.csv import read_history_csv
from rockblast.io.fields import column_unit, field_unit
from rockblast.io.hdf5 import MESHES, SNAPSHOTS, SnapshotInfo, list_snapshots, snapshot_name
from rockblast.io.tree import read_tree


@dataclass(frozen=True)
class Record(Mapping):
    """Arrays by name with their ``units``; ``attrs`` holds scalars (time, step …)."""

    arrays: dict[str, np.ndarray]
    units: dict[str, str] = field(default_factory=dict)
    attrs: dict = field(default_factory=dict)

    def __getitem__(self, key: str) -> np.ndarray:
        return self.arrays[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.arrays)

    def __len__(self) -> int:
        return len(self.arrays)


def _str(v) -> str:
    return v.decode() if isinstance(v, bytes) else str(v)


def _names(attr) -> tuple[str, ...]:
    return () if attr is None else tuple(_str(v) for v in np.atleast_1d(attr))


def _group_record(g: h5py.Group, dim: int) -> Record:
    """A snapshot group's datasets in the order written (its ``fields`` attribute)."""
    arrays, units = {}, {}
    order = _str(g.attrs.get("fields", "")).split()
    for key in order + sorted(k for k in g if k not in order):
        ds = g[key]
        data = ds[()]
        if "dim" in ds.attrs:
            data = data[:, : int(ds.attrs["dim"])]
        arrays[key] = data
        units[key] = _str(ds.attrs.get("units", field_unit(key, dim)))
    return Record(arrays, units)


def _table(columns, data) -> Record:
    data = np.asarray(data, float).reshape(-1, len(columns))
    return Record(
        {c: data[:, j] for j, c in enumerate(columns)}, {c: column_unit(c) for c in columns}
    )


class RunResults:
    """The results of one run folder (:func:`open_run`)."""

    def __init__(self, folder: str | Path):
        self.path = Path(folder)
        if not self.path.is_dir():
            raise InputError("folder", str(folder), "no such run folder")
        self._infos: list[SnapshotInfo] | None = None

    def __repr__(self) -> str:
        return f"RunResults({str(self.path)!r}: {len(self.snapshots)} snapshots)"

    def _file(self, name: str) -> Path:
        return self.path / name

    # --- JSON ------------------------------------------------------------------------
    def _json(self, name: str) -> dict:
        p = self._file(name)
        return json.loads(p.read_text()) if p.is_file() else {}

    @property
    def summary(self) -> dict:
        """``summary.json`` ({} when the run has not finished)."""
        return self._json("summary.json")

    @property
    def manifest(self) -> dict:
        return self._json("manifest.json")

    # --- snapshots -------------------------------------------------------------------
    @property
    def snapshots(self) -> list[SnapshotInfo]:
        """Every snapshot's index, time, step, particle count and datasets."""
        if self._infos is None:
            h5 = self._file("snapshots.h5")
            self._infos = list_snapshots(h5) if h5.is_file() else []
        return self._infos

    @property
    def times(self) -> np.ndarray:
        return np.array([s.time for s in self.snapshots])

    @property
    def material_names(self) -> tuple[str, ...]:
        """Material names by id (the ``material`` field's values)."""
        with h5py.File(self._file("snapshots.h5"), "r", locking=False) as f:
            return _names(f.attrs.get("material_names"))

    def _pick(self, index: int | None, time: float | None) -> SnapshotInfo:
        infos = self.snapshots
        if not infos:
            raise InputError("snapshot", str(self.path), "the run folder has no snapshots")
        if time is not None:
            return infos[int(np.argmin(np.abs(self.times - float(time))))]
        k = -1 if index is None else int(index)
        if not -len(infos) <= k < len(infos):
            raise InputError("index", index, f"the run has {len(infos)} snapshots")
        return infos[k]

    def snapshot(self, index: int | None = None, time: float | None = None) -> Record:
        """Snapshot ``index`` (position in :attr:`snapshots`; negative counts from the end,
        default the last) or the one nearest ``time`` (s): fields with the solver's shapes
        (padding removed), attrs time, requested_time, step."""
        info = self._pick(index, time)
        with h5py.File(self._file("snapshots.h5"), "r", locking=False) as f:
            g = f[SNAPSHOTS][snapshot_name(info.index)]
            rec = _group_record(g, info.dim)
            attrs = {k: g.attrs[k].item() for k in ("time", "requested_time", "step")}
        return Record(rec.arrays, rec.units, attrs)

    def meshes(self, index: int | None = None, time: float | None = None) -> dict[str, Record]:
        """The element systems (an FEM far field) at a snapshot: system name → its node and
        cell fields ({} without ``meshes.h5``)."""
        path = self._file("meshes.h5")
        if not path.is_file():
            return {}
        info = self._pick(index, time)
        out = {}
        with h5py.File(path, "r", locking=False) as f:
            for name, sys_group in f.get(MESHES, {}).items():
                key = snapshot_name(info.index)
                if key in sys_group:
                    out[name] = _group_record(sys_group[key], info.dim)
        return out

    # --- histories -------------------------------------------------------------------
    @property
    def monitors(self) -> dict[str, Record]:
        """Monitor name → its history columns (``time_s``, ``v_x_m_s`` …)."""
        path = self._file("monitors.h5")
        if not path.is_file():
            return {}
        with h5py.File(path, "r", locking=False) as f:
            tree = read_tree(f)
        return {n: _table([_str(c) for c in t["columns"]], t["history"]) for n, t in tree.items()}

    @property
    def energy(self) -> Record | None:
        """The energy balance at every output (``energy.csv``), None if not recorded."""
        path = self._file("energy.csv")
        if not path.is_file():
            return None
        return _table(*read_history_csv(path))

    # --- flight and fragments --------------------------------------------------------
    def _flight_file(self) -> Record | None:
        path = self._file("flight.h5")
        if not path.is_file():
            return None
        with h5py.File(path, "r", locking=False) as f:
            tree = read_tree(f)
            units = {k: _str(ds.attrs.get("units", "")) for k, ds in f.items()}
        return Record({k: np.asarray(v) for k, v in tree.items()}, units)

    @property
    def flight(self) -> Record | None:
        """The flown fragments: launch ``start``, ``velocity``, ``end``, ``time_of_flight``,
        ``mass``, ``size`` …, the pile and ground profiles (``flight.h5``)."""
        return self._flight_file()

    @property
    def fragments(self) -> Record | None:
        """All fragments at hand-off: ``fragment_size`` (m), ``fragment_mass`` and the
        ``fragment_label`` of every particle (−1: none)."""
        fl = self._flight_file()
        if fl is None:
            return None
        keys = [k for k in ("fragment_size", "fragment_mass", "fragment_label") if k in fl]
        return Record({k: fl[k] for k in keys}, {k: fl.units.get(k, "") for k in keys})


def open_run(folder: str | Path) -> RunResults:
    """The run folder ``folder`` as arrays with units (:class:`RunResults`)."""
    return RunResults(folder)
