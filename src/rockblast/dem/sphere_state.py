"""Particle state of the 3D DEM: rigid spheres (rockblast.dem.state holds the 2D discs).

A uniform sphere of radius r and density ρ has mass m = ρ·(4/3)πr³ and moment of inertia
I = (2/5) m r² about any axis through its centre (any mechanics text, e.g. Meriam &
Kraige, Engineering Mechanics: Dynamics, appendix B). Fixed spheres have infinite mass.
ASSUMED: a sphere's orientation is not tracked (a uniform sphere's contacts do not depend
on it); only its angular velocity ω (n, 3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rockblast.dem.state import Bodies
from rockblast.errors import InputError


def _vectors(name, value, n):
    a = np.asarray(value, float)
    if a.size != 3 * n:
        raise InputError(name, a.shape, f"needs {n} rows of 3 components (one per sphere)")
    a = np.ascontiguousarray(a.reshape(n, 3)).copy()
    if not np.all(np.isfinite(a)):
        raise InputError(name, "non-finite", "must be finite")
    return a


def _scalars(name, value, n):
    a = np.asarray(value, float)
    a = np.full(n, float(a)) if a.ndim == 0 else a.ravel().copy()
    if a.size != n:
        raise InputError(name, a.size, f"needs one value per sphere ({n})")
    if not np.all(np.isfinite(a) & (a > 0)):
        raise InputError(name, a.tolist()[:5], "must be finite and positive")
    return a


@dataclass
class SphereState(Bodies):
    """Spheres: centre ``x`` (n, 3), velocity ``v`` (n, 3), angular velocity ``w`` (n, 3)
    (rad/s, right-handed), radius ``r``, ``mass``, ``inertia`` (n,); ``fixed`` mask;
    ``group`` the contact group of each sphere (an index into the system's contact table,
    as DiscState's)."""

    x: np.ndarray
    v: np.ndarray
    r: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    w: np.ndarray = None
    fixed: np.ndarray = None
    group: np.ndarray = None

    def __post_init__(self):
        n = np.asarray(self.r).size
        if n == 0:
            raise InputError("r", [], "give at least one sphere")
        self.r = _scalars("r", self.r, n)
        self.mass = _scalars("mass", self.mass, n)
        self.inertia = _scalars("inertia", self.inertia, n)
        self.x = _vectors("x", self.x, n)
        self.v = _vectors("v", self.v, n)
        self.w = np.zeros((n, 3)) if self.w is None else _vectors("w", self.w, n)
        self.fixed = np.zeros(n, bool) if self.fixed is None else np.array(self.fixed, bool)
        if self.fixed.shape != (n,):
            raise InputError("fixed", self.fixed.shape, f"needs one flag per sphere ({n})")
        g = np.zeros(n, np.int64) if self.group is None else np.array(self.group, np.int64)
        if g.shape != (n,) or np.any(g < 0):
            raise InputError("group", g.tolist()[:5], "one contact-group index ≥ 0 per sphere")
        self.group = np.ascontiguousarray(g)

    @property
    def inv_inertia(self) -> np.ndarray:
        return np.where(self.fixed, 0.0, 1.0 / self.inertia)


def sphere_mass(r, density):
    """m = ρ·(4/3)πr³ (a uniform sphere)."""
    return density * 4.0 / 3.0 * np.pi * r**3


def sphere_inertia(m, r):
    """I = (2/5) m r² (a uniform sphere about a diameter)."""
    return 0.4 * m * r**2


def spheres(x, r, density, v=None, **kw) -> SphereState:
    """Uniform spheres of radius ``r`` and ``density`` at ``x`` (n, 3) (module docstring)."""
    xa = np.asarray(x, float)
    if xa.size == 0 or xa.size % 3 or xa.shape[-1] != 3:
        raise InputError("x", xa.shape, "needs rows of 3 components (one per sphere)")
    n = xa.size // 3
    if not (np.all(np.isfinite(density)) and np.all(np.asarray(density) > 0)):
        raise InputError("density", density, "must be finite and positive")
    r = _scalars("r", r, n)
    m = sphere_mass(r, np.broadcast_to(np.asarray(density, float), r.shape))
    v = np.zeros((n, 3)) if v is None else v
    return SphereState(xa, v, r, m, sphere_inertia(m, r), **kw)
