"""Data the report reads from a run folder besides ``summary.json``.

- ``monitors.csv``: cluster histories, columns ``time_s`` then ``NAME.vx``, ``NAME.vy``
  (``NAME.vz`` in 3D) per cluster; also accepted: ``monitors/NAME.csv`` of the run loop
  with columns ``time_s``, ``v_x_m_s``, ``v_y_m_s`` (docs/output.md).
- ``snapshots.h5``: particle snapshots (:mod:`rockblast.io.hdf5`).
- ``flight.h5`` (written by :func:`save_flight` after the hand-off): launch states, drag
  factors, landing times of the flown fragments, the pile profile, the ground profile and
  the sizes and masses of all fragments at hand-off.
"""

from __future__ import annotations

import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from rockblast.io.csv import read_history_csv
from rockblast.io.hdf5 import read_tree_file, write_flight_file

FLIGHT = "flight.h5"
MONITORS = "monitors.csv"
_COMPONENT = re.compile(r"^(.+)\.v([xyz])$")


def read_clusters(folder) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Cluster velocity histories ``name -> (t (n,), v (n, dim))`` from a run folder."""
    folder = Path(folder)
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    if (folder / MONITORS).is_file():
        cols, data = read_history_csv(folder / MONITORS)
        t = data[:, cols.index("time_s")]
        names: dict[str, dict[str, int]] = {}
        for j, c in enumerate(cols):
            m = _COMPONENT.match(c)
            if m:
                names.setdefault(m.group(1), {})[m.group(2)] = j
        for name, comp in names.items():
            out[name] = (t, data[:, [comp[a] for a in "xyz" if a in comp]])
    for path in (
        sorted((folder / "monitors").glob("*.csv")) if (folder / "monitors").is_dir() else []
    ):
        if path.stem in out:
            continue
        cols, data = read_history_csv(path)
        vel = [cols.index(f"v_{a}_m_s") for a in "xyz" if f"v_{a}_m_s" in cols]
        if "time_s" in cols and vel:
            out[path.stem] = (data[:, cols.index("time_s")], data[:, vel])
    return out


def _drag_factors(flight, cd, air_density, shape, thickness):
    """k = ρ_air C_D S/m of the flown fragments, with the drag body of
    :func:`rockblast.analysis.handoff.drag_body` (the same rule as the flight itself)."""
    from rockblast.analysis.handoff import drag_body

    n = flight.index.size
    if n == 0:
        return np.zeros(0)
    frag = SimpleNamespace(size=flight.size, mass=flight.mass, volume=flight.volume)
    m, s = drag_body(frag, np.arange(n), shape, thickness)
    return air_density * cd * s / m


def save_flight(
    folder,
    handoff,
    fragments=None,
    *,
    ground=None,
    t_handoff=0.0,
    cd=0.8,
    air_density=1.2,
    shape="sphere",
    thickness=1.0,
    roof=None,
    in_situ=None,
) -> Path:
    """Write ``flight.h5`` from a :class:`rockblast.analysis.HandOff` (pass the same
    ``cd``, ``air_density``, ``shape`` as to :func:`hand_off`, so that the trajectories the
    report redraws land where the hand-off's did). ``fragments``: the
    :class:`~rockblast.analysis.Fragments` at hand-off (for the size distribution).
    ``roof``: height of a heading's roof, which stopped rising fragments (drawn).
    ``in_situ``: bool per fragment, the in-situ rock (analysis.fragments.in_situ)."""
    f = handoff.flight
    ok = f.landing is not None
    n = f.index.size
    data = {
        "t_handoff": float(t_handoff),
        "start": np.asarray(f.start, float).reshape(n, 2),
        "velocity": np.asarray(f.velocity, float).reshape(n, 2),
        "k": _drag_factors(f, cd, air_density, shape, thickness),
        "time_of_flight": np.asarray(f.landing.t, float) if ok else np.zeros(0),
        "landed": np.asarray(f.landing.landed, bool).astype(np.int8) if ok else np.zeros(0),
        "end": np.asarray(f.end, float).reshape(n, 2) if ok else np.zeros((0, 2)),
        "mass": np.asarray(f.mass, float),
        "size": np.asarray(f.size, float),
        "pile_x": np.asarray(handoff.pile.x, float),
        "pile_height": np.asarray(handoff.pile.height, float),
        "pile_ground": np.asarray(handoff.pile.ground, float),
    }
    if ground is not None:
        data["ground"] = np.asarray(ground.points, float)
    if roof is not None:
        data["roof"] = float(roof)
    data["index"] = np.asarray(f.index, np.int64)
    if f.lateral is not None:  # 3D: the launch states in full and where along the row it lands
        data["start_3d"] = np.asarray(f.lateral.start, float).reshape(n, 3)
        data["velocity_3d"] = np.asarray(f.lateral.velocity, float).reshape(n, 3)
        data["end_z"] = np.asarray(f.lateral.z, float) if ok else np.zeros(0)
    if fragments is not None:
        data["fragment_size"] = np.asarray(fragments.size, float)
        data["fragment_mass"] = np.asarray(fragments.mass, float)
        # fragment of every particle at hand-off (snapshot order; −1: none), so the flown
        # mass can be traced back to the SPH particles
        data["fragment_label"] = np.asarray(fragments.label, np.int64)
    if in_situ is not None:  # per fragment: in-situ rock, left out of the size curve
        data["fragment_in_situ"] = np.asarray(in_situ, bool).astype(np.int8)
    path = Path(folder) / FLIGHT
    write_flight_file(path, data)  # with each dataset's units
    return path


def load_flight(folder) -> dict | None:
    """Contents of ``flight.h5`` (None when the run has none); ``landed`` as bool."""
    path = Path(folder) / FLIGHT
    if not path.is_file():
        return None
    data = read_tree_file(path)
    if "landed" in data:
        data["landed"] = np.asarray(data["landed"]).astype(bool)
    if "fragment_in_situ" in data:
        data["fragment_in_situ"] = np.asarray(data["fragment_in_situ"]).astype(bool)
    return data


def pile_from(summary: dict, folder=None, flight=None):
    """Pile profile ``(x, height)`` of a run: ``summary["pile"]["profile"]`` (``x_m``,
    ``height_m``) if present, else ``flight`` (already loaded) or the run folder's
    ``flight.h5``; None if neither."""
    prof = (summary.get("pile") or {}).get("profile")
    if prof and prof.get("x_m") is not None:
        return np.asarray(prof["x_m"], float), np.asarray(prof["height_m"], float)
    if flight is None and folder is not None:
        flight = load_flight(folder)
    if flight is not None and "pile_x" in flight:
        return flight["pile_x"], flight["pile_height"]
    return None
