"""Monitors: time histories sampled by the run loop every ``every`` steps.

Particles are followed by their stable id (``fields()["id"]``), so re-sorting inside a
solver does not move a monitor. A monitor's whole state (resolved particles, columns and
history rows) goes into checkpoints, so a resumed run continues the very same histories.

- :class:`PointMonitor`: the particle nearest to a point at the start, or a kernel-weighted
  (Shepard-normalised Wendland C2) average of the particles within a radius of the point.
- :class:`ClusterMonitor`: mass-weighted mean position and velocity of a set of particles.
- :class:`LineMonitor`: a point monitor at each of a list of points.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from rockblast.errors import InputError
from rockblast.io.labels import AXES, VOIGT

UNITS = {
    "x": "m",
    "v": "m_s",
    "rho": "kg_m3",
    "p": "Pa",
    "stress": "Pa",
    "e": "J_kg",
    "mass": "kg",
    "damage": "",
    "material": "",
    "id": "",
}


class Sample:
    """The solver's fields at one instant, with a cached map from particle id to row."""

    def __init__(self, fields: dict[str, np.ndarray]):
        self.fields = fields
        self._lookup = None

    @property
    def x(self) -> np.ndarray:
        x = np.asarray(self.fields["x"])
        return x.reshape(-1, 1) if x.ndim == 1 else x

    def rows(self, ids) -> np.ndarray:
        """Rows of the particles with these ids; -1 where an id no longer exists."""
        ids = np.atleast_1d(np.asarray(ids, dtype=np.int64))
        n = self.x.shape[0]
        if "id" not in self.fields:
            return np.where((ids >= 0) & (ids < n), ids, -1)
        if self._lookup is None:
            pid = np.asarray(self.fields["id"], dtype=np.int64)
            if n and pid.min() >= 0 and pid.max() < 4 * n:
                # dense ids (the usual case): an O(N) inverse table, cheap every sample
                table = np.full(int(pid.max()) + 1, -1, dtype=np.int64)
                table[pid] = np.arange(n, dtype=np.int64)
                self._lookup = ("table", table)
            else:
                order = np.argsort(pid, kind="stable")
                self._lookup = ("sorted", (pid[order], order))
        kind, data = self._lookup
        if kind == "table":
            ok = (ids >= 0) & (ids < data.size)
            return np.where(ok, data[np.where(ok, ids, 0)], -1)
        keys, order = data
        if keys.size == 0:
            return np.full(ids.shape, -1, dtype=np.int64)
        pos = np.clip(np.searchsorted(keys, ids), 0, keys.size - 1)
        return np.where(keys[pos] == ids, order[pos], -1)

    def ids_of(self, rows) -> np.ndarray:
        rows = np.asarray(rows, dtype=np.int64)
        return np.asarray(self.fields["id"], dtype=np.int64)[rows] if "id" in self.fields else rows


def field_columns(name: str, value: np.ndarray) -> list[str]:
    """Column names of one field: ``p_Pa``, ``v_x_m_s``, ``stress_xy_Pa``."""
    unit = UNITS.get(name, "")
    suffix = f"_{unit}" if unit else ""
    value = np.asarray(value)
    if value.ndim == 1:
        return [f"{name}{suffix}"]
    k = value.shape[1]
    labels = VOIGT if (k == 6 and name == "stress") else (AXES[:k] if k <= 3 else range(k))
    return [f"{name}_{c}{suffix}" for c in labels]


def wendland_c2(q: np.ndarray) -> np.ndarray:
    """Wendland C2 kernel shape (1 − q)⁴(1 + 4q) on 0 ≤ q ≤ 1, without its normalisation
    (it cancels in a Shepard average). Wendland (1995), Adv. Comput. Math. 4, 389–396."""
    q = np.clip(q, 0.0, 1.0)
    return (1.0 - q) ** 4 * (1.0 + 4.0 * q)


def kernel_average(sample: Sample, point: np.ndarray, radius: float, names) -> np.ndarray:
    """Shepard-normalised kernel average f̄ = Σ V_j W_j f_j / Σ V_j W_j over particles with
    |x_j − point| < radius, V_j = m_j/ρ_j (Shepard 1968; as the SPH interpolant corrected to
    reproduce constants, Monaghan 2005, Rep. Prog. Phys. 68, 1703). NaN if none is inside."""
    x = sample.x
    d = x - point
    r2 = np.einsum("ij,ij->i", d, d)
    sel = np.nonzero(r2 < radius * radius)[0]
    f = sample.fields
    cols = [np.asarray(f[n]) for n in names]
    width = sum(1 if c.ndim == 1 else c.shape[1] for c in cols)
    if sel.size == 0:
        return np.full(width, np.nan)
    w = wendland_c2(np.sqrt(r2[sel]) / radius)
    if "mass" in f and "rho" in f:
        w = w * np.asarray(f["mass"])[sel] / np.asarray(f["rho"])[sel]
    w = w / np.sum(w)
    out = [np.atleast_1d(w @ c[sel].reshape(sel.size, -1).astype(np.float64)) for c in cols]
    return np.concatenate(out)


def particle_values(sample: Sample, rows: np.ndarray, names) -> np.ndarray:
    """Field values of the given rows, flattened per row in column order (NaN for row −1)."""
    f = sample.fields
    parts = []
    for n in names:
        c = np.asarray(f[n]).reshape(sample.x.shape[0], -1)
        v = c[np.maximum(rows, 0)].astype(np.float64)  # pick rows first: no full-array copy
        v[rows < 0] = np.nan
        parts.append(v)
    return np.concatenate(parts, axis=1)


class Monitor:
    """A time history; subclasses define :meth:`start`, :meth:`_columns`, :meth:`values`."""

    def __init__(self, name: str, every: int = 1):
        if not name or any(ch in name for ch in "/\\,\n") or name.startswith("."):
            raise InputError("monitor.name", name, "must be a plain non-empty name")
        if not isinstance(every, int | np.integer) or every < 1:
            raise InputError(f"monitor {name}.every", every, "must be a whole number >= 1")
        self.name, self.every = name, int(every)
        self.columns: list[str] = []
        self._rows = np.empty((0, 0))
        self._n = 0

    def due(self, step: int) -> bool:
        return step % self.every == 0

    def header(self) -> list[str]:
        return ["time_s", "step", *self.columns]

    def record(self, time: float, step: int, sample: Sample) -> None:
        row = np.concatenate([[time, float(step)], self.values(sample)])
        if self._n == self._rows.shape[0]:  # grow by doubling: amortised O(1) per sample
            grown = np.empty((max(16, 2 * self._n), row.size))
            if self._n:
                grown[: self._n] = self._rows[: self._n]
            self._rows = grown
        self._rows[self._n] = row
        self._n += 1

    def history(self) -> np.ndarray:
        """All samples so far: (n_samples, 2 + n_columns), columns as :meth:`header`."""
        return self._rows[: self._n].copy() if self._n else np.empty((0, len(self.header())))

    def get_state(self) -> dict:
        return {
            "rows": self.history(),
            "columns": np.array(self.columns, dtype=str),
            "resolved": self._resolved(),
        }

    def set_state(self, state: dict) -> None:
        self.columns = [str(c) for c in state["columns"]]
        rows = np.asarray(state["rows"], dtype=np.float64)
        self._rows, self._n = rows.copy(), rows.shape[0]
        self._restore(state["resolved"])

    # subclass hooks
    def start(self, sample: Sample) -> None:
        raise NotImplementedError

    def values(self, sample: Sample) -> np.ndarray:
        raise NotImplementedError

    def _resolved(self) -> dict:
        return {}

    def _restore(self, resolved: dict) -> None:
        pass


def _point(name: str, point, dim: int) -> np.ndarray:
    p = np.asarray(point, dtype=np.float64).ravel()
    if p.size != dim or not np.all(np.isfinite(p)):
        raise InputError(f"monitor {name}.point", point, f"must be {dim} finite coordinates")
    return p


def _check_fields(name: str, names, sample: Sample) -> None:
    for n in names:
        if n not in sample.fields:
            raise InputError(
                f"monitor {name}.fields", n, f"not a solver field (have {sorted(sample.fields)})"
            )


class LineMonitor(Monitor):
    """Fields at each of a list of points: the nearest particle to each point at the start
    (followed by id), or a kernel average within ``radius`` of each point at every sample."""

    def __init__(
        self,
        name: str,
        points,
        fields: Sequence[str] = ("p",),
        radius: float | None = None,
        every: int = 1,
    ):
        super().__init__(name, every)
        self.points_in = points
        self.names = tuple(fields)
        if radius is not None and not (np.isfinite(radius) and radius > 0):
            raise InputError(f"monitor {name}.radius", radius, "must be a positive length")
        self.radius = None if radius is None else float(radius)
        self.points = np.empty((0, 0))
        self.ids = np.empty(0, dtype=np.int64)

    def _labels(self, sample: Sample) -> list[str]:
        return [c for n in self.names for c in field_columns(n, sample.fields[n])]

    def start(self, sample: Sample) -> None:
        _check_fields(self.name, self.names, sample)
        dim = sample.x.shape[1]
        pts = np.atleast_2d(np.asarray(self.points_in, dtype=np.float64))
        self.points = np.stack([_point(self.name, p, dim) for p in pts])
        if self.radius is None:
            rows = [
                int(np.argmin(np.einsum("ij,ij->i", sample.x - p, sample.x - p)))
                for p in self.points
            ]
            self.ids = sample.ids_of(np.array(rows, dtype=np.int64))
        labels = self._labels(sample)
        many = len(self.points) > 1
        self.columns = [f"{c}[{j}]" if many else c for j in range(len(self.points)) for c in labels]

    def values(self, sample: Sample) -> np.ndarray:
        if self.radius is None:
            return particle_values(sample, sample.rows(self.ids), self.names).ravel()
        return np.concatenate(
            [kernel_average(sample, p, self.radius, self.names) for p in self.points]
        )

    def _resolved(self) -> dict:
        return {"points": self.points, "ids": self.ids}

    def _restore(self, resolved: dict) -> None:
        self.points = np.asarray(resolved["points"])
        self.ids = np.asarray(resolved["ids"], dtype=np.int64)


class PointMonitor(LineMonitor):
    """Fields at one point (nearest particle at the start, or kernel average in ``radius``)."""

    def __init__(
        self,
        name: str,
        point,
        fields: Sequence[str] = ("v", "p"),
        radius: float | None = None,
        every: int = 1,
    ):
        super().__init__(name, [point], fields, radius, every)


class ClusterMonitor(Monitor):
    """Mass-weighted mean position x̄ = Σ m x / Σ m and velocity v̄ = Σ m v / Σ m of a set of
    particles (their centre of mass and its velocity), plus their total mass."""

    def __init__(self, name: str, ids, every: int = 1):
        super().__init__(name, every)
        self.ids = np.unique(np.asarray(ids, dtype=np.int64).ravel())
        if self.ids.size == 0:
            raise InputError(f"monitor {name}.ids", ids, "must name at least one particle")

    def start(self, sample: Sample) -> None:
        rows = sample.rows(self.ids)
        if np.any(rows < 0):
            raise InputError(
                f"monitor {self.name}.ids",
                self.ids[rows < 0][:10].tolist(),
                "no particle with these ids",
            )
        dim = sample.x.shape[1]
        self.columns = (
            [f"x_{a}_m" for a in AXES[:dim]] + [f"v_{a}_m_s" for a in AXES[:dim]] + ["mass_kg"]
        )

    def values(self, sample: Sample) -> np.ndarray:
        rows = sample.rows(self.ids)
        rows = rows[rows >= 0]
        f = sample.fields
        m = np.asarray(f["mass"], dtype=np.float64)[rows] if "mass" in f else np.ones(rows.size)
        total = np.sum(m)
        x = sample.x[rows].astype(np.float64)
        v = np.asarray(f["v"], dtype=np.float64).reshape(sample.x.shape)[rows]
        return np.concatenate([m @ x / total, m @ v / total, [total]])

    def _resolved(self) -> dict:
        return {"ids": self.ids}

    def _restore(self, resolved: dict) -> None:
        self.ids = np.asarray(resolved["ids"], dtype=np.int64)
