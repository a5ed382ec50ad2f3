"""Running a DEM to rest, and placing discs without initial overlaps.

Rest: the discs have all entered and the kinetic energy has stayed below
½ M v_rest² (M the mass of the moving discs: a mean speed v_rest) over ``hold`` s, or the
time cap ``t_max`` is reached (then ``settled`` is False and the state is what it is).

Placement (:func:`separate`): the equivalent discs of fragments that were touching at the
hand-off overlap; started as they are, the springs would release that overlap as kinetic
energy the rock never had. Before the dynamics, overlaps are removed geometrically (each
overlapping pair pushed apart along its normal by its overlap, shared in inverse proportion
to the masses; discs pushed out of the walls), a few tens of sweeps — a position
projection that adds no energy (the approach of position-based contact resolution, e.g.
Jakobsen 2001, "Advanced character physics", GDC).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass

import numpy as np

from rockblast.dem import kernels
from rockblast.errors import InputError


@dataclass(frozen=True)
class SettleResult:
    settled: bool
    time: float  # simulated DEM time, s
    steps: int
    wall_s: float
    kinetic: float  # J (per m in 2D) at the end


def settle(system, v_rest=0.01, t_max=30.0, hold=0.2, check_every=50) -> SettleResult:
    """Step ``system`` (a DEMSystem) to rest (module docstring)."""
    if not v_rest > 0:
        raise InputError("v_rest", v_rest, "must be positive")
    if not t_max > 0:
        raise InputError("t_max", t_max, "must be positive")
    s = system.state
    entered = float(np.max(s.t_start[np.isfinite(s.t_start)], initial=system.time))
    dt = system.stable_dt()
    t0, w0, n0 = system.time, _time.perf_counter(), system.step_count
    quiet_since = None
    settled = False
    while system.time - t0 < t_max:
        system.advance(check_every, dt)
        moving = ~s.fixed
        m = float(np.sum(s.mass[moving]))
        calm = system.kinetic_energy() < 0.5 * m * v_rest**2 and system.time >= entered
        if not calm:
            quiet_since = None
        elif quiet_since is None:
            quiet_since = system.time
        elif system.time - quiet_since >= hold:
            settled = True
            break
    system.check()
    return SettleResult(
        settled,
        system.time - t0,
        system.step_count - n0,
        _time.perf_counter() - w0,
        system.kinetic_energy(),
    )


def separate(state, walls=None, sweeps=50, tol=1e-3) -> int:
    """Remove overlaps of ``state`` (a DiscState) in place (module docstring); returns the
    sweeps used. Stops when no overlap exceeds ``tol`` × the smaller radius."""
    x, r = state.x, state.r
    inv = state.inv_mass
    act = np.ones(state.n, np.uint8)
    cell = kernels.cell_size(r)
    for sweep in range(sweeps):
        worst = 0.0
        keys = kernels.find_pairs(x, r, act, cell)
        i, j = keys // state.n, keys % state.n
        d = x[i] - x[j]
        dist = np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-12)
        over = r[i] + r[j] - dist
        wsum = inv[i] + inv[j]
        ok = wsum > 0
        if ok.any():
            worst = max(worst, float(np.max(over[ok] / np.minimum(r[i], r[j])[ok])))
            n_ = d[ok] / dist[ok, None]
            push = (over[ok] / wsum[ok])[:, None] * n_
            np.add.at(x, i[ok], push * inv[i[ok], None])
            np.add.at(x, j[ok], -push * inv[j[ok], None])
        if walls is not None and walls.n:
            worst = max(worst, _out_of_walls(x, r, inv, act, walls))
        if worst <= tol:
            return sweep
    return sweeps


def _out_of_walls(x, r, inv, act, walls) -> float:
    keys = kernels.find_wall_contacts(
        x, r, act, walls.a, walls.b, walls.corner, walls.before, walls.after
    )
    worst = 0.0
    m = walls.a.shape[0]
    for key in keys:
        i, k = divmod(int(key), walls.n)
        if inv[i] == 0:
            continue
        if k < m:
            _, s, nx, ny = kernels._segment(x[i, 0], x[i, 1], walls.a[k], walls.b[k])
            over = r[i] - s
        else:
            d = x[i] - walls.corner[k - m]
            dist = max(float(np.hypot(*d)), 1e-12)
            nx, ny, over = d[0] / dist, d[1] / dist, r[i] - dist
        x[i, 0] += over * nx
        x[i, 1] += over * ny
        worst = max(worst, over / r[i])
    return worst
