"""Plane walls of the 3D DEM: infinite planes, each a point p and a unit normal n pointing
into the free space. A sphere of centre x touches plane w when its signed distance
s = n·(x − p) is below its radius (down to s > −r: a centre that crossed the plane is
still pushed out); overlap δ = r − s, contact normal n (rockblast.dem.sphere_kernels).
ASSUMED: the planes are unbounded (a box's walls meet at their lines; no edges or
corners are modelled).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rockblast.errors import InputError


@dataclass(frozen=True, eq=False)
class Planes:
    """``point`` (m, 3) on each plane and its ``normal`` (m, 3), normalised at
    construction (a zero or non-finite normal is an InputError)."""

    point: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    normal: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    def __post_init__(self):
        p = np.asarray(self.point, float)
        q = np.asarray(self.normal, float)
        if p.size % 3 or p.size != q.size:
            raise InputError("planes", (p.shape, q.shape), "a point and a normal of 3 each")
        p, q = p.reshape(-1, 3), q.reshape(-1, 3)
        size = np.linalg.norm(q, axis=1)
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(size)) and np.all(size > 0)):
            raise InputError("planes.normal", q.tolist(), "points and normals finite, normals ≠ 0")
        object.__setattr__(self, "point", np.ascontiguousarray(p))
        object.__setattr__(self, "normal", np.ascontiguousarray(q / size[:, None]))

    @property
    def n(self) -> int:
        return int(self.point.shape[0])

    def __add__(self, other: Planes) -> Planes:
        return Planes(np.vstack([self.point, other.point]), np.vstack([self.normal, other.normal]))


def floor(z: float = 0.0) -> Planes:
    """The horizontal plane z = ``z``, free space above."""
    return Planes([[0.0, 0.0, float(z)]], [[0.0, 0.0, 1.0]])


def box(lo, hi) -> Planes:
    """The six inward-facing planes of the box [lo, hi] (3 each)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    if lo.shape != (3,) or hi.shape != (3,) or not np.all(hi > lo):
        raise InputError("box", (lo.tolist(), hi.tolist()), "needs lo < hi in x, y and z")
    eye = np.eye(3)
    return Planes(np.vstack([np.tile(lo, (3, 1)), np.tile(hi, (3, 1))]), np.vstack([eye, -eye]))
