"""Particle state and contact parameters of the DEM (2D: discs per unit thickness).

A disc of radius r and density ρ has, per unit thickness, mass m = ρπr² and moment of
inertia I = ½ m r² about its axis (a uniform disc; any mechanics text, e.g. Meriam &
Kraige, Engineering Mechanics: Dynamics, appendix B). Fixed discs (obstacles, e.g. the
unbroken rock) have infinite mass; non-rotating discs infinite inertia; a disc enters
the simulation at its ``t_start`` (a fragment landing from its flight).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rockblast.errors import InputError


@dataclass(frozen=True)
class ContactParams:
    """Contact law parameters (SI; rockblast.dem.contact for the laws).

    ``kn``: normal stiffness (N/m, per metre of thickness in 2D); ``kt_ratio``: k_t/k_n
    (ASSUMED 1/3: for a disc on a wall, the tangential period √(m_t/k_t) with the
    tangential effective mass m_t = m/3 of a disc (I = ½mr²) then equals the normal one,
    the rule of Schäfer, Dippel & Wolf 1996, J. Phys. I France 6:5–20, applied to discs);
    ``restitution`` e; ``ct_ratio``: c_t/c_n (ASSUMED 1/3, the tangential dashpot with the
    same ratio to its spring as the normal one); ``friction`` μ; ``rolling`` μ_r (a
    length ratio, Ai et al. 2011); ``rolling_damping`` η_r (Ai et al. 2011 use 0.3)."""

    kn: float
    restitution: float = 0.5
    friction: float = 0.5
    rolling: float = 0.0
    kt_ratio: float = 1.0 / 3.0
    ct_ratio: float = 1.0 / 3.0
    rolling_damping: float = 0.3

    def __post_init__(self):
        checks = (
            ("kn", self.kn, self.kn > 0),
            ("restitution", self.restitution, 0 < self.restitution <= 1),
            ("friction", self.friction, self.friction >= 0),
            ("rolling", self.rolling, self.rolling >= 0),
            ("kt_ratio", self.kt_ratio, self.kt_ratio > 0),
            ("ct_ratio", self.ct_ratio, self.ct_ratio >= 0),
            ("rolling_damping", self.rolling_damping, self.rolling_damping >= 0),
        )
        for name, value, ok in checks:
            if not (np.isfinite(value) and ok):
                raise InputError(name, value, "out of range for a DEM contact")

    def array(self) -> np.ndarray:
        """(k_n, k_t, e, c_t/c_n, μ, μ_r, η_r), the kernels' ``par``."""
        p = (self.kn, self.kn * self.kt_ratio, self.restitution, self.ct_ratio)
        return np.array(p + (self.friction, self.rolling, self.rolling_damping), float)


class Bodies:
    """What discs and spheres share: their count, inverse masses (0 for fixed bodies) and
    the rows whose position or velocity is not finite (for the systems' check)."""

    @property
    def n(self) -> int:
        return int(self.r.size)

    @property
    def inv_mass(self) -> np.ndarray:
        return np.where(self.fixed, 0.0, 1.0 / self.mass)

    def non_finite(self) -> list[int]:
        ok = np.all(np.isfinite(self.x), axis=1) & np.all(np.isfinite(self.v), axis=1)
        return np.flatnonzero(~ok).tolist()


@dataclass
class DiscState(Bodies):
    """Discs: centre ``x`` (n, 2), velocity ``v`` (n, 2), angular velocity ``w`` (n,)
        (counter-clockwise), rotation ``theta``, radius ``r``, ``mass``, ``inertia``; ``fixed``
        and ``rotates`` masks; ``t_start`` when each disc enters (s); ``drag`` the factor
        k = ρ_air C_D S/m (1/m) of the air drag a = −½ k |v| v (rockblast.ballistics.fly's
        model; 0: none); ``group`` the contact group of each disc (an index into the system's
    contact parameters: a layered rock, rockblast.dem.kernels; 0 by default)."""

    x: np.ndarray
    v: np.ndarray
    r: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    w: np.ndarray = None
    theta: np.ndarray = None
    fixed: np.ndarray = None
    rotates: np.ndarray = None
    t_start: np.ndarray = None
    drag: np.ndarray = None
    group: np.ndarray = None

    def __post_init__(self):
        n = np.asarray(self.r).size
        self.x = np.ascontiguousarray(np.asarray(self.x, float).reshape(n, 2))
        self.v = np.ascontiguousarray(np.asarray(self.v, float).reshape(n, 2))
        for name, default in (("w", 0.0), ("theta", 0.0), ("t_start", -np.inf), ("drag", 0.0)):
            val = getattr(self, name)
            setattr(self, name, np.full(n, default) if val is None else np.array(val, float))
        g = np.zeros(n, np.int64) if self.group is None else np.array(self.group, np.int64)
        self.group = np.ascontiguousarray(g.reshape(n))
        if np.any(self.group < 0):
            raise InputError("group", int(self.group.min()), "contact groups are indices ≥ 0")
        self.fixed = np.zeros(n, bool) if self.fixed is None else np.array(self.fixed, bool)
        self.rotates = np.ones(n, bool) if self.rotates is None else np.array(self.rotates, bool)
        self.r, self.mass, self.inertia = (
            np.asarray(a, float).ravel().copy() for a in (self.r, self.mass, self.inertia)
        )
        if np.any(~(self.r > 0)) or np.any(~(self.mass > 0)) or np.any(~(self.inertia > 0)):
            raise InputError("discs", n, "radius, mass and inertia must be positive")

    @property
    def inv_inertia(self) -> np.ndarray:
        return np.where(self.fixed | ~self.rotates, 0.0, 1.0 / self.inertia)


def pair_row(a: ContactParams, b: ContactParams) -> np.ndarray:
    """The kernel row (k_n, k_t, e, c_t/c_n, μ, μ_r, η_r) of a contact between discs of
    two contact groups: each disc a spring of 2k_n (P&C's PFC2D discs, k_n = 2tE_c each,
    rockblast.dem.bond.contact_stiffness) and the two in series, k = 2k_a k_b/(k_a + k_b)
    for k_n and for k_t (the same law within a group: k_a); the smaller friction of the
    two (PFC's rule for μ, Itasca PFC 5.0 documentation, "Linear Model": min(μ_a, μ_b));
    e, c_t/c_n, μ_r, η_r of the first (ASSUMED: a layered rock's groups share them)."""
    ra, rb = a.array(), b.array()
    out = ra.copy()
    for k in (0, 1):
        out[k] = 2.0 * ra[k] * rb[k] / (ra[k] + rb[k])
    out[4] = min(ra[4], rb[4])
    return out


def pair_table(params) -> np.ndarray:
    """The kernels' contact table (G, G, 7) of the groups ``params`` (a ContactParams or
    a sequence of them, one per group): the row of the group itself on the diagonal
    (the same numbers as ``ContactParams.array()``), :func:`pair_row` off it."""
    ps = [params] if isinstance(params, ContactParams) else list(params)
    if not ps:
        raise InputError("params", ps, "give at least one contact group")
    g = len(ps)
    out = np.zeros((g, g, 7))
    for i in range(g):
        out[i, i] = ps[i].array()
        for j in range(g):
            if j != i:
                out[i, j] = pair_row(ps[i], ps[j])
    return out


def discs(x, r, density, v=None, **kw) -> DiscState:
    """Uniform discs of radius ``r`` and ``density`` at ``x`` (module docstring)."""
    r = np.broadcast_to(np.asarray(r, float), (np.asarray(x).reshape(-1, 2).shape[0],))
    if not np.all(np.asarray(density) > 0):
        raise InputError("density", density, "must be positive")
    m = np.broadcast_to(np.asarray(density, float), r.shape) * np.pi * r**2
    v = np.zeros((r.size, 2)) if v is None else v
    return DiscState(x, v, r, m, 0.5 * m * r**2, **kw)
