"""Blast loading of a bonded-particle rock: borehole pressure histories and the two ways
PFC models bring them onto the discs (loads of rockblast.dem.system, evaluated at t_new
in the force phase; docs/dem.md, "Blast loading").

Histories (callables P(t), Pa; t in s, the hole's own clock):

- :class:`CosinePulse`: P(t) = (Pm/2)(1 − cos 2πt/ΔT) = Pm sin²(πt/ΔT) for 0 ≤ t ≤ ΔT,
  0 after (Cui, Liu, Xie & Qian 2023, Front. Earth Sci. 10:1036339: Pm = 4 GPa, ΔT =
  10 ms). The peak is reached at ΔT/2. The peak borehole pressure itself (coupled,
  P = ρ0D²/4 · 2/(1 + ρ0D/(ρr c_p)); decoupled, (1/8)ρ0D²(Vc/Vb)³ n) is
  rockblast.empirical.borehole's (coupled_wall_pressure, decoupled_wall_pressure): the
  DEM takes its number, the layer rules keep empirical out of dem.
- :class:`Ramp`: linear rise to ``peak`` over ``rise``, then held (quasi-static checks).

Loads (a delay Δt shifts the history: the hole sees P(t − Δt), 0 before Δt):

- :class:`HoleExpansion`, particle expansion. The discs whose centres lie inside the hole
  circle are taken out of the rock (:func:`carve`) and become rigid "blast particles";
  all grow by one radius increment δ(t), and each pushes the rock discs it overlaps with
  the rock's linear contact, f = k_n max(δ − g, 0) along the line of centres (g = d −
  r_b − r_j the gap at δ = 0; frictionless, as a gas). ``mode="matched"``: δ is solved
  each step so that the total radial force on the rock, Σ f·e_r (e_r the unit vector from
  the hole centre to the rock disc), is P(t)·2πa·t exactly (F(δ) is piecewise linear in
  δ: the root is found between its breakpoints). ``mode="pfc"``: the published rule
  δ = 2π r_b P t/k_n for each blast particle of radius r_b (Cui et al. 2023 after
  PFC practice), whose total force depends on the packing and is not matched.
- :class:`HolePressure`, the pressure on the hole's boundary discs: ``rays`` rays from
  the centre, each given to the first rock disc it meets, carry the arc a·Δθ of the hole
  wall; a disc gets F = P t a Δθ Σ u_k (u_k its rays' directions), for a contiguous arc
  the pressure P times the chord it exposes times t, along the arc's bisector (the
  midpoint rule of ∫P n ds). The total radial force is P·2πa·t up to the projection of
  each ray onto e_r of its disc (measured in tests/test_dem_expansion.py).

Both are plain NumPy (a few hundred discs near a hole per step): no compiled kernel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rockblast.dem.bonded import Bonds
from rockblast.dem.state import DiscState
from rockblast.errors import InputError


def _positive(name, value):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise InputError(name, value, "must be a positive number")
    return float(value)


@dataclass(frozen=True)
class CosinePulse:
    """P(t) = (Pm/2)(1 − cos 2πt/ΔT) for 0 ≤ t ≤ ΔT, else 0 (Cui et al. 2023); ``peak``
    Pm (Pa), ``period`` ΔT (s)."""

    peak: float
    period: float

    def __post_init__(self):
        _positive("peak", self.peak)
        _positive("period", self.period)

    def __call__(self, t: float) -> float:
        if t < 0.0 or t > self.period:
            return 0.0
        return 0.5 * self.peak * (1.0 - math.cos(2.0 * math.pi * t / self.period))


@dataclass(frozen=True)
class Ramp:
    """P(t) = peak · min(t/rise, 1) for t ≥ 0, else 0."""

    peak: float
    rise: float

    def __post_init__(self):
        _positive("peak", self.peak)
        _positive("rise", self.rise)

    def __call__(self, t: float) -> float:
        return 0.0 if t < 0.0 else self.peak * min(t / self.rise, 1.0)


def pfc_increment(r0, pressure, kn, thickness=1.0):
    """The published expansion rule δ = 2π r0 P t/k_n (k_n N/m for the thickness t)."""
    return 2.0 * np.pi * np.asarray(r0, float) * pressure * thickness / kn


def carve(state: DiscState, bonds: Bonds, center, radius):
    """Take the discs whose centres lie within ``radius`` of ``center`` out of the rock:
    returns (rock state, rock bonds renumbered, blast centres (k, 2), blast radii (k,))."""
    c = np.asarray(center, float)
    inside = np.hypot(*(state.x - c).T) < radius
    keep = ~inside
    new = np.cumsum(keep) - 1
    ok = keep[bonds.pair[:, 0]] & keep[bonds.pair[:, 1]]
    b = Bonds(new[bonds.pair[ok]], bonds.force[ok].copy(), bonds.geo[ok].copy(),
              bonds.strength[ok].copy())  # fmt: skip
    fields = ("x", "v", "r", "mass", "inertia", "w", "theta", "fixed", "rotates", "t_start",
              "group")  # fmt: skip
    rock = DiscState(**{k: getattr(state, k)[keep].copy() for k in fields},
                     drag=state.drag[keep].copy())  # fmt: skip
    return rock, b, state.x[inside].copy(), state.r[inside].copy()


class _Hole:
    """Centre, radius, history, delay and thickness shared by the two hole loads;
    ``first`` the first time the hole pushed the rock (NaN before; a record, resumed)."""

    book = "expansion"  # the energy books' entry of its work (rockblast.simulation.books)

    def __init__(self, center, radius, history, delay=0.0, thickness=1.0):
        self.center = np.asarray(center, float).reshape(2)
        self.radius = _positive("radius", radius)
        if not callable(history):
            raise InputError("history", history, "must be a callable P(t)")
        self.history = history
        if not (math.isfinite(delay) and delay >= 0.0):
            raise InputError("delay", delay, "must be ≥ 0")
        self.delay = float(delay)
        self.thickness = _positive("thickness", thickness)
        self.first = math.nan

    def _pushed(self, t: float) -> None:
        if math.isnan(self.first):
            self.first = float(t)

    def pressure(self, t: float) -> float:
        """P(t − Δt), 0 before the delay."""
        return 0.0 if t < self.delay else float(self.history(t - self.delay))

    def target(self, t: float) -> float:
        """P·2πa·t, the total radial force (N) of the pressure on the hole wall."""
        return self.pressure(t) * 2.0 * math.pi * self.radius * self.thickness

    def _near(self, x, r, reach):
        d = x - self.center
        return np.flatnonzero(np.hypot(d[:, 0], d[:, 1]) < self.radius + reach + r)

    # the hole's geometry is fixed and P(t) a pure function: only the record is state
    def get_state(self) -> dict:
        return {"first": self.first}

    def set_state(self, state: dict) -> None:
        self.first = float(state.get("first", math.nan))


class HoleExpansion(_Hole):
    """Particle expansion (module docstring): ``blast_x``, ``blast_r`` the blast particles
    (from :func:`carve`), ``mode`` "matched" or "pfc"; ``delta`` the last increment (m)."""

    def __init__(self, center, radius, history, blast_x, blast_r, delay=0.0, thickness=1.0,
                 mode="matched"):  # fmt: skip
        super().__init__(center, radius, history, delay, thickness)
        self.blast_x = np.asarray(blast_x, float).reshape(-1, 2)
        self.blast_r = np.asarray(blast_r, float).ravel()
        if self.blast_r.size == 0:
            raise InputError("blast_r", 0, "no blast particle inside the hole")
        if mode not in ("matched", "pfc"):
            raise InputError("mode", mode, 'must be "matched" or "pfc"')
        self.mode = mode
        self.delta = 0.0

    def _pairs(self, x, r, reach):
        j = self._near(x, r, reach + 2.0 * float(self.blast_r.max()))
        dx = x[j][None, :, :] - self.blast_x[:, None, :]  # (blast, rock, 2)
        d = np.hypot(dx[..., 0], dx[..., 1])
        n = dx / d[..., None]
        g = d - self.blast_r[:, None] - r[j][None, :]
        er = x[j] - self.center
        er /= np.hypot(er[:, 0], er[:, 1])[:, None]
        return j, n, g, np.sum(n * er[None, :, :], axis=2)

    def solve(self, g, c, kn, target) -> float:
        """The δ with kn Σ max(δ − g, 0) c = ``target`` (the first root; F is piecewise
        linear, its value at the sorted breakpoints g_k is kn (g_k C_k − S_k), C and S the
        running sums of c and g c). Rock discs of several stiffnesses k_j: c_j k_j/kn for
        c (the blast particle takes the rock disc's own k_n, ASSUMED)."""
        g, c = g.ravel(), c.ravel()
        order = np.argsort(g)
        gs, cs = g[order], c[order]
        csum, ssum = np.cumsum(cs), np.cumsum(gs * cs)
        fk = kn * (np.concatenate([[0.0], gs[1:] * csum[:-1] - ssum[:-1]]))
        above = np.flatnonzero(fk >= target)
        k = (above[0] if above.size else gs.size) - 1  # the segment [g_k, g_k+1) holds it
        slope = kn * csum[k]
        if slope <= 0.0:
            raise InputError("hole", self.center.tolist(), "no rock around the blast discs")
        return float(gs[k] + (target - fk[k]) / slope)

    def apply(self, system, t, v, out) -> None:
        p = self.pressure(t)
        if p <= 0.0:
            self.delta = 0.0
            return
        s, kd = system.state, system.disc_kn()
        near = self._near(s.x, s.r, self.radius)
        if near.size == 0:  # the rock has left the hole's reach: the gas no longer holds it
            self.delta = 0.0
            return
        kn = float(kd[near].mean())  # the rock around the hole
        reach = pfc_increment(self.blast_r.max(), p, kn, self.thickness)
        j, n, g, c = self._pairs(s.x, s.r, float(reach) if self.mode == "pfc" else self.radius)
        kj = kd[j][None, :]  # each rock disc's own k_n (one value in a one-rock model)
        if self.mode == "matched":
            self.delta = self.solve(g, c * kj / kn, kn, self.target(t))
            delta = np.full(self.blast_r.size, self.delta)
        else:
            delta = pfc_increment(self.blast_r, p, kn, self.thickness)
            self.delta = float(delta.max())
        f = kj * np.maximum(delta[:, None] - g, 0.0)  # (blast, rock)
        np.add.at(out, j, np.sum(f[..., None] * n, axis=0))
        if np.any(f > 0.0):
            self._pushed(t)


class HolePressure(_Hole):
    """Pressure on the hole's boundary discs (module docstring); ``rays`` the angular
    resolution of the wall (default 720: 0.5°)."""

    def __init__(self, center, radius, history, delay=0.0, thickness=1.0, rays=720):
        super().__init__(center, radius, history, delay, thickness)
        if not (isinstance(rays, int) and rays >= 16):
            raise InputError("rays", rays, "must be an integer ≥ 16")
        ang = (np.arange(rays) + 0.5) * (2.0 * math.pi / rays)
        self.u = np.column_stack([np.cos(ang), np.sin(ang)])

    def owners(self, x, r) -> np.ndarray:
        """For each ray the rock disc it meets first (−1: none)."""
        j = self._near(x, r, 2.0 * float(r.max()) + self.radius)
        rel = x[j] - self.center  # (m, 2)
        along = self.u @ rel.T  # (rays, m)
        perp2 = np.sum(rel * rel, axis=1)[None, :] - along**2
        hit = (perp2 < r[j][None, :] ** 2) & (along > 0.0)
        entry = np.where(hit, along - np.sqrt(np.maximum(r[j] ** 2 - perp2, 0.0)), np.inf)
        k = np.argmin(entry, axis=1)
        found = np.isfinite(entry[np.arange(self.u.shape[0]), k])
        return np.where(found, j[k], -1)

    def apply(self, system, t, v, out) -> None:
        p = self.pressure(t)
        if p <= 0.0:
            return
        s = system.state
        own = self.owners(s.x, s.r)
        ok = own >= 0
        arc = p * self.thickness * self.radius * (2.0 * math.pi / self.u.shape[0])
        np.add.at(out, own[ok], arc * self.u[ok])
        if ok.any():
            self._pushed(t)


def radial_force(center, x, force) -> float:
    """Σ F_j·e_r(x_j): the total radial force of the forces ``force`` (n, 2) on discs at
    ``x`` about ``center``."""
    er = np.asarray(x, float) - np.asarray(center, float)
    er /= np.hypot(er[:, 0], er[:, 1])[:, None]
    return float(np.sum(force * er))


__all__ = ["CosinePulse", "HoleExpansion", "HolePressure", "Ramp", "carve", "pfc_increment",
           "radial_force"]  # fmt: skip
