"""Everything a run writes into its folder: snapshots + XDMF, monitor files, checkpoints.

Run-folder layout (see docs/output.md): ``snapshots.h5`` + ``snapshots.xdmf``,
``meshes.h5``, ``monitors/<name>.csv`` + ``monitors.h5``, ``energy.csv``,
``checkpoint.h5``, ``instability.json``.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from rockblast.errors import InputError
from rockblast.io.csv import write_history_csv
from rockblast.io.fields import column_unit
from rockblast.io.hdf5 import (
    SnapshotWriter,
    StorageOptions,
    list_meshes,
    truncate_meshes,
    write_mesh_snapshot,
    write_tree_file,
)
from rockblast.io.runfolder import RunFolder
from rockblast.io.xdmf import write_xdmf
from rockblast.run.checkpoint import (
    CHECKPOINT,
    CheckpointError,
    checkpoint_info,
    latest_checkpoint,
    read_checkpoint,
    state_mismatch,
    write_checkpoint,
)
from rockblast.run.diagnostics import INSTABILITY
from rockblast.run.monitors import Monitor

SNAPSHOTS_H5 = "snapshots.h5"
SNAPSHOTS_XDMF = "snapshots.xdmf"
MONITORS_H5 = "monitors.h5"
MESHES_H5 = "meshes.h5"  # element systems' snapshots (an FEM far field), beside the particles
MONITOR_DIR = "monitors"
ENERGY_CSV = "energy.csv"


class RunOutputs:
    """Snapshots + XDMF, monitor files, the energy record and checkpoints of one run folder.

    ``storage``: precision and compression of the snapshot and mesh files;
    ``material_names``: names by material id, ``""`` → the particles', system name → an
    element system's (recorded beside the ``material`` datasets)."""

    def __init__(
        self,
        folder: RunFolder,
        monitors: list[Monitor],
        output_fields,
        storage: StorageOptions | None = None,
        material_names: dict | None = None,
    ):
        self.folder, self.monitors, self.output_fields = folder, monitors, output_fields
        self.storage = storage or StorageOptions()
        self.material_names = material_names or {}
        self.h5 = folder.file(SNAPSHOTS_H5)
        self.mesh_h5 = folder.file(MESHES_H5)
        self.xdmf = folder.file(SNAPSHOTS_XDMF)
        self.ckpt = folder.file(CHECKPOINT)
        self.writer: SnapshotWriter | None = None
        self.infos = []
        self.last_ckpt: dict | None = None

    def open(self, fresh: bool, count: int) -> None:
        names = self.material_names.get("", self.storage.material_names)
        self.writer = SnapshotWriter(
            self.h5, fresh=fresh, options=replace(self.storage, material_names=names)
        )
        if fresh:
            self.mesh_h5.unlink(missing_ok=True)
        else:
            self.writer.truncate(count)  # drop snapshots written after the checkpoint
            truncate_meshes(self.mesh_h5, count)
        self.infos = self.writer.infos()
        meshes = list_meshes(self.mesh_h5)
        for info in self.infos:
            info.meshes = meshes.get(info.index, [])
        self._xdmf()

    def _xdmf(self) -> None:
        has_mesh = any(info.meshes for info in self.infos)
        write_xdmf(self.xdmf, self.h5, self.infos, self.mesh_h5 if has_mesh else None)

    def snapshot(
        self, fields: dict, time: float, step: int, requested: float, meshes: dict | None = None
    ) -> int:
        """Write the particles' ``fields`` and, in ``meshes`` (system name → fields with
        ``conn``), every element system at the same time; then the XDMF of them all."""
        if self.output_fields is not None:
            fields = {k: fields[k] for k in ("x", *self.output_fields) if k in fields}
        index = len(self.infos)
        info = self.writer.write(index, time, step, fields, requested)
        info.meshes = [
            write_mesh_snapshot(self.mesh_h5, index, name, mf, self._mesh_storage(name))
            for name, mf in (meshes or {}).items()
        ]
        self.infos.append(info)
        self._xdmf()
        return index

    def _mesh_storage(self, name: str) -> StorageOptions:
        names = self.material_names.get(name, ())
        return replace(self.storage, material_names=names)

    def write_energy(self, columns, rows: np.ndarray) -> Path:
        """``energy.csv``: the energy balance at every output so far (rewritten whole, so a
        resume that dropped later outputs drops their rows too)."""
        return write_history_csv(self.folder.path / ENERGY_CSV, list(columns), rows)

    def flush_monitors(self) -> dict[str, Path]:
        if not self.monitors:
            return {}
        (self.folder.path / MONITOR_DIR).mkdir(exist_ok=True)
        paths, tree = {}, {}
        for m in self.monitors:
            p = self.folder.path / MONITOR_DIR / f"{m.name}.csv"
            paths[m.name] = write_history_csv(p, m.header(), m.history())
            tree[m.name] = {
                "history": m.history(),
                "columns": np.array(m.header(), dtype=str),
                "units": np.array([column_unit(c) for c in m.header()], dtype=str),
                "every": m.every,
            }
        units = {f"{name}/history": list(t["units"]) for name, t in tree.items()}
        units.update({f"{name}/every": "1" for name in tree})
        tmp = self.folder.path / (MONITORS_H5 + ".tmp")
        write_tree_file(tmp, tree, attrs={"format": "rockblast-monitors-1"}, units=units)
        tmp.replace(self.folder.path / MONITORS_H5)
        return paths

    def checkpoint(self, solver, loop_state: dict) -> None:
        write_checkpoint(self.ckpt, solver.get_state(), loop_state, solver.time, solver.step_count)
        self.last_ckpt = checkpoint_info(self.ckpt)
        self.flush_monitors()

    def monitor_csv(self) -> dict[str, Path]:
        return {m.name: self.folder.path / MONITOR_DIR / f"{m.name}.csv" for m in self.monitors}

    def monitors_h5(self) -> Path | None:
        return self.folder.path / MONITORS_H5 if self.monitors else None

    def clear(self) -> None:
        """Remove what a previous run left in the folder (a fresh run replaces it all)."""
        for stale in (
            CHECKPOINT,
            CHECKPOINT + ".tmp",
            INSTABILITY,
            "previous_" + INSTABILITY,
            MONITORS_H5,
            MONITORS_H5 + ".tmp",
            ENERGY_CSV,
        ):
            (self.folder.path / stale).unlink(missing_ok=True)
        self.mesh_h5.unlink(missing_ok=True)
        for old in (self.folder.path / MONITOR_DIR).glob("*.csv"):
            old.unlink()

    def restore(self, solver, monitors: list[Monitor], interval: float) -> dict:
        """Load the checkpoint into the solver and monitors; returns the loop state.

        Everything is checked before anything is loaded: the file (CheckpointError if it
        cannot be read), the loop's interval and monitors (InputError naming them), and the
        solver state's layout against this solver's own (CheckpointError listing what
        differs, e.g. the particle count of another preset)."""
        ckpt = latest_checkpoint(self.folder.path)
        if ckpt is None:
            raise InputError("resume", str(self.folder.path), f"no {CHECKPOINT} in the run folder")
        solver_state, loop = read_checkpoint(ckpt)
        for key in ("t0", "output_interval", "output_times"):
            if key not in loop:
                raise CheckpointError(ckpt, f"its loop state has no {key!r}")
        if loop["output_interval"] != float(interval):
            raise InputError(
                "output_interval",
                interval,
                f"must equal the checkpoint's {loop['output_interval']!r} to resume",
            )
        saved = loop.get("monitors", {})
        if sorted(saved) != sorted(m.name for m in monitors):
            raise InputError(
                "monitors",
                [m.name for m in monitors],
                f"must be the checkpointed monitors {sorted(saved)} to resume",
            )
        diff = state_mismatch(solver_state, solver.get_state())
        if diff:
            more = f" (+{len(diff) - 5} more)" if len(diff) > 5 else ""
            raise CheckpointError(
                ckpt,
                "does not fit this run (another case or preset?): " + "; ".join(diff[:5]) + more,
            )
        try:
            solver.set_state(solver_state)
            for m in monitors:
                m.set_state(saved[m.name])
        except (KeyError, ValueError, TypeError) as exc:
            raise CheckpointError(ckpt, f"does not fit this run: {exc}") from exc
        self.last_ckpt = checkpoint_info(ckpt)
        return loop

    def retire_instability(self) -> None:
        """On resume: ``instability.json`` is kept for the record as
        ``previous_instability.json``; it no longer describes this run."""
        diag = self.folder.path / INSTABILITY
        if diag.exists():
            diag.replace(self.folder.path / ("previous_" + INSTABILITY))


def material_names(solver) -> dict:
    """Material names by id of the particles (the first system) and of each element
    system, for the snapshot files ({} for a solver without a material table)."""
    systems = list(getattr(solver, "systems", [solver]))
    out = {}
    for k, s in enumerate(systems):
        names = getattr(getattr(s, "table", None), "names", None)
        if names is not None:
            out["" if k == 0 else getattr(s, "name", str(k))] = tuple(str(n) for n in names)
    return out
