"""Exact round-trips of nested state (checkpoints, monitor histories, flight data).

State trees are nested dicts of arrays and scalars; each leaf is a dataset with an
``rb_kind`` attribute so that :func:`read_tree` returns the very same Python/NumPy types
(``float`` stays ``float``, arrays keep dtype and bytes).
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from rockblast.io.fields import FLIGHT_UNITS


def write_tree(group: h5py.Group, data: dict) -> None:
    """Write a nested dict of arrays/scalars/strings so :func:`read_tree` returns equal values
    of the same types. Arrays are stored uncompressed, byte for byte."""
    for key, value in data.items():
        key = str(key)
        if "/" in key or key in (".", ""):
            raise ValueError(f"key {key!r} cannot name an HDF5 object")
        if isinstance(value, dict):
            write_tree(group.create_group(key), value)
            continue
        if value is None:
            ds, kind = group.create_dataset(key, data=np.int8(0)), "none"
        elif isinstance(value, bool | np.bool_):
            ds, kind = group.create_dataset(key, data=np.int8(bool(value))), "bool"
        elif isinstance(value, int) and not isinstance(value, np.integer):
            if -(2**63) <= value < 2**63:
                ds, kind = group.create_dataset(key, data=np.int64(value)), "int"
            else:  # e.g. a PCG64 generator's 128-bit state
                ds = group.create_dataset(key, data=str(value), dtype=h5py.string_dtype())
                kind = "bigint"
        elif isinstance(value, float) and not isinstance(value, np.floating):
            ds, kind = group.create_dataset(key, data=np.float64(value)), "float"
        elif isinstance(value, str):
            ds, kind = group.create_dataset(key, data=value, dtype=h5py.string_dtype()), "str"
        elif isinstance(value, np.generic):
            ds, kind = group.create_dataset(key, data=value), "npscalar"
        elif isinstance(value, np.ndarray):
            if value.dtype.kind == "O":
                raise TypeError(f"{key!r}: object arrays cannot be stored")
            if value.dtype.kind == "U":
                ds = group.create_dataset(key, data=value.astype(object), dtype=h5py.string_dtype())
                kind = "strarray"
            else:
                ds, kind = group.create_dataset(key, data=value), "array"
        elif isinstance(value, list | tuple):
            arr = np.asarray(value)
            if arr.dtype.kind not in "biuf":
                raise TypeError(f"{key!r}: only numeric lists can be stored")
            ds, kind = group.create_dataset(key, data=arr), "list"
        else:
            raise TypeError(f"{key!r}: cannot store a {type(value).__name__}")
        ds.attrs["rb_kind"] = kind


def read_tree(group: h5py.Group) -> dict:
    out: dict = {}
    for key, obj in group.items():
        if isinstance(obj, h5py.Group):
            out[key] = read_tree(obj)
            continue
        kind = obj.attrs.get("rb_kind", "array")
        raw = obj[()]
        if kind == "none":
            out[key] = None
        elif kind == "bool":
            out[key] = bool(raw)
        elif kind == "int":
            out[key] = int(raw)
        elif kind == "bigint":
            out[key] = int(raw.decode() if isinstance(raw, bytes) else raw)
        elif kind == "float":
            out[key] = float(raw)
        elif kind == "str":
            out[key] = raw.decode() if isinstance(raw, bytes) else str(raw)
        elif kind == "strarray":
            out[key] = np.array(
                [s.decode() if isinstance(s, bytes) else s for s in raw.ravel()]
            ).reshape(raw.shape)
        elif kind == "npscalar":
            out[key] = raw  # h5py returns the NumPy scalar with its dtype
        elif kind == "list":
            out[key] = raw.tolist()
        else:
            out[key] = np.asarray(raw)
    return out


def write_tree_file(
    path: str | Path, data: dict, attrs: dict | None = None, units: dict | None = None
) -> None:
    """:func:`write_tree` into a new file; ``units`` (top-level key → unit) become each
    dataset's ``units`` attribute."""
    with h5py.File(path, "w") as f:
        for k, v in (attrs or {}).items():
            f.attrs[k] = v
        write_tree(f, data)
        for key, unit in (units or {}).items():  # a key may be a path: "probe/history"
            if key in f:
                if not isinstance(unit, str):  # one unit per column
                    unit = np.array([str(u) for u in unit], dtype=h5py.string_dtype())
                f[key].attrs["units"] = unit


def write_flight_file(path: str | Path, data: dict) -> None:
    """``flight.h5``: the hand-off and flight arrays with their units (io.fields)."""
    write_tree_file(path, data, attrs={"format": "rockblast-flight-1"}, units=FLIGHT_UNITS)


def read_tree_file(path: str | Path) -> dict:
    with h5py.File(path, "r") as f:
        return read_tree(f)
