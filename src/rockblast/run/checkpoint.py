"""Checkpoints: the solver's state plus the loop's state in one HDF5 file.

Written atomically — to ``checkpoint.h5.tmp``, flushed to disk, then renamed over
``checkpoint.h5`` with :func:`os.replace` — so the last good checkpoint survives a crash
(or SIGKILL) during a write. The loop only checkpoints states that passed
``solver.check()``, so a bad state never replaces a good one.

A checkpoint that cannot be read (truncated, overwritten, empty, not HDF5) or that does not
fit the solver it is loaded into (another preset, another case) raises
:class:`CheckpointError`, an :class:`InputError` naming the file and what does not match;
the CLI turns it into a message and exit status 2.
"""

from __future__ import annotations

import os
from pathlib import Path

import h5py
import numpy as np

from rockblast.errors import InputError
from rockblast.io.hdf5 import read_tree, write_tree

CHECKPOINT = "checkpoint.h5"
FORMAT = "rockblast-checkpoint-1"


class CheckpointError(InputError):
    """A checkpoint that cannot be read or does not belong to this run (``value``: its path)."""

    def __init__(self, path: str | Path, reason: str):
        super().__init__("checkpoint", str(path), reason)


def write_checkpoint(
    path: str | Path, solver_state: dict, loop_state: dict, time: float, step: int
) -> Path:
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    try:
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = FORMAT
            f.attrs["time"] = float(time)
            f.attrs["step"] = int(step)
            write_tree(f.create_group("solver"), solver_state)
            write_tree(f.create_group("loop"), loop_state)
        with open(tmp, "rb+") as fh:  # make the bytes durable before the rename publishes them
            os.fsync(fh.fileno())
    except BaseException:
        tmp.unlink(missing_ok=True)  # the previous checkpoint stays as it was
        raise
    os.replace(tmp, path)
    return path


def _open(path: Path) -> h5py.File:
    """The checkpoint opened for reading, or CheckpointError saying why it cannot be."""
    if not path.is_file():
        raise CheckpointError(path, "no such file")
    if path.stat().st_size == 0:
        raise CheckpointError(path, "is empty (0 bytes): not a checkpoint")
    try:
        f = h5py.File(path, "r", locking=False)
    except OSError as exc:  # h5py reports truncation and foreign bytes as OSError
        raise CheckpointError(path, f"is damaged or not an HDF5 file ({exc})") from exc
    if f.attrs.get("format") != FORMAT:
        f.close()
        raise CheckpointError(
            path, f"is not a rockblast checkpoint (HDF5 without the format attribute {FORMAT!r})"
        )
    return f


def read_checkpoint(path: str | Path) -> tuple[dict, dict]:
    """``(solver_state, loop_state)`` exactly as they were written."""
    path = Path(path)
    f = _open(path)
    try:
        with f:
            for group in ("solver", "loop"):
                if not isinstance(f.get(group), h5py.Group):
                    raise CheckpointError(path, f"has no /{group} group (incomplete write?)")
            return read_tree(f["solver"]), read_tree(f["loop"])
    except CheckpointError:
        raise
    except (OSError, KeyError, ValueError, TypeError) as exc:  # a dataset cut short
        raise CheckpointError(path, f"is damaged: {exc}") from exc


def checkpoint_info(path: str | Path) -> dict:
    """Time, step and path of a checkpoint (CheckpointError if it cannot be read)."""
    path = Path(path)
    with _open(path) as f:
        try:
            return {
                "time_s": float(f.attrs["time"]),
                "step": int(f.attrs["step"]),
                "path": str(path),
            }
        except (KeyError, TypeError, ValueError) as exc:
            raise CheckpointError(path, f"has no time/step attributes ({exc})") from exc


def latest_checkpoint(folder: str | Path) -> Path | None:
    """The run folder's checkpoint, or None. (One file is kept: each write replaces it.)"""
    p = Path(folder) / CHECKPOINT
    return p if p.is_file() else None


def _describe(v) -> str:
    if isinstance(v, np.ndarray):
        return f"array {v.dtype} {v.shape}"
    return f"{type(v).__name__}"


# a solver state's (or a sub-dict's) entry naming its arrays of varying length
VARIABLE_LENGTH = "variable_length"


def state_mismatch(saved: dict, current: dict, prefix: str = "") -> list[str]:
    """What differs in layout between a checkpointed solver state and ``current`` (the
    solver's own ``get_state()``): missing or extra keys, array shapes and dtypes, and
    the strings that name the set-up (e.g. the material names). Numbers are state, not
    layout, and are not compared. Arrays that change length during a run (a DEM's contact
    list, its intact bonds) are named by the state's own ``variable_length`` entry (an
    array of key names at that level): only their dtype and trailing dimensions are
    compared."""
    out = []
    ragged = {str(k) for k in np.atleast_1d(current.get(VARIABLE_LENGTH, np.array([], str)))}
    for key in sorted(set(saved) | set(current)):
        name = prefix + key
        if key not in saved:
            out.append(f"{name}: missing from the checkpoint")
            continue
        if key not in current:
            out.append(f"{name}: in the checkpoint but not in this run's state")
            continue
        a, b = saved[key], current[key]
        if isinstance(a, dict) and isinstance(b, dict):
            out += state_mismatch(a, b, name + "/")
        elif key == VARIABLE_LENGTH:
            continue
        elif isinstance(b, np.ndarray) or isinstance(a, np.ndarray):
            if not (
                isinstance(a, np.ndarray)
                and isinstance(b, np.ndarray)
                and (a.shape[1:] == b.shape[1:] if key in ragged else a.shape == b.shape)
                and a.dtype == b.dtype
            ):
                out.append(f"{name}: checkpoint {_describe(a)}, this run {_describe(b)}")
        elif isinstance(b, str) and a != b:
            out.append(f"{name}: checkpoint {a!r}, this run {b!r}")
    return out
