"""Many DEM steps in one compiled call: the same step as DEMSystem.step (kick–drift, search,
contact forces, kick, dashpot work booked as the leapfrog does it; rockblast.dem.system),
without Python's overhead per step. tests/test_dem.py checks it against stepping the
system one step at a time, the NumPy-level path. The search and the contact forces it
calls are parallel kernels (rockblast.dem.kernels, which starts Numba's thread pool at
import). (Numba's cache keys on this file's own time stamp: touch it, and kernels.py, when
a law they compile in changes; a change to this file makes a checkout recompile it.)"""

from __future__ import annotations

import numpy as np
from numba import njit

from rockblast.dem.kernels import find_pairs, find_wall_contacts, pair_forces, wall_forces


@njit(cache=True)
def advance(
    nsteps, dt, time, st, inv_m, inv_i, t_start, fixed, r, drag, cell, g, par, group, walls, hist,
    en,
):  # fmt: skip
    """``st`` = (x, v, w, theta, acc, alpha, fd, td), updated in place; ``walls`` = (a, b,
    corner, before, after); ``hist`` = (pairs, pair ξ, pair M_k, wall keys, wall ξ, wall
    M_k); ``par``, ``group`` the contact table and groups (rockblast.dem.kernels);
    ``en`` = (dashpot work, slip work, stored), updated; ``drag`` = k·m per disc
    (the air drag force −½ k m |v| v). Returns (time, hist)."""
    x, v, w, theta, acc, alpha, fd, td = st
    a, b, corner, before, after = walls
    pk, pxi, pmk, wk, wxi, wmk = hist
    n = x.shape[0]
    nwall = a.shape[0] + corner.shape[0]
    active = np.zeros(n, np.uint8)
    moving = np.zeros(n, np.bool_)
    vp = np.empty((n, 2))
    wp = np.empty(n)
    for _ in range(nsteps):
        for i in range(n):
            active[i] = 1 if t_start[i] <= time else 0
            moving[i] = active[i] == 1 and not fixed[i]
        v0, w0, fd0, td0 = v.copy(), w.copy(), fd.copy(), td.copy()
        for i in range(n):
            if moving[i]:
                v[i, 0] += 0.5 * dt * acc[i, 0]
                v[i, 1] += 0.5 * dt * acc[i, 1]
                w[i] += 0.5 * dt * alpha[i]
                x[i, 0] += dt * v[i, 0]
                x[i, 1] += dt * v[i, 1]
                theta[i] += dt * w[i]
        for i in range(n):
            s = 1.0 if moving[i] else 0.0
            vp[i, 0] = v[i, 0] + 0.5 * dt * acc[i, 0] * s
            vp[i, 1] = v[i, 1] + 0.5 * dt * acc[i, 1] * s
            wp[i] = w[i] + 0.5 * dt * alpha[i] * s
        f = np.zeros((n, 2))
        tq = np.zeros(n)
        fd[:] = 0.0
        td[:] = 0.0
        e2 = np.zeros(2)
        keys = find_pairs(x, r, active, cell)
        pxi, pmk = pair_forces(
            x, vp, wp, r, inv_m, inv_i, keys, pk, pxi, pmk, par, group, dt, f, tq, fd, td, e2
        )
        pk = keys
        if nwall:
            keys = find_wall_contacts(x, r, active, a, b, corner, before, after)
            wxi, wmk = wall_forces(
                x, vp, wp, r, inv_m, inv_i, (a, b, corner), keys, wk, wxi, wmk, par, group, dt, f,
                tq, fd, td, e2,
            )  # fmt: skip
            wk = keys
        for i in range(n):
            if moving[i] and drag[i] > 0.0:
                c = -0.5 * drag[i] * np.sqrt(vp[i, 0] ** 2 + vp[i, 1] ** 2)
                f[i, 0] += c * vp[i, 0]
                f[i, 1] += c * vp[i, 1]
                fd[i, 0] += c * vp[i, 0]
                fd[i, 1] += c * vp[i, 1]
        en[1] += e2[0]
        en[2] = e2[1]
        work = 0.0
        for i in range(n):
            if fixed[i]:
                acc[i, 0] = acc[i, 1] = alpha[i] = 0.0
                continue
            acc[i, 0] = f[i, 0] * inv_m[i] + g[0]
            acc[i, 1] = f[i, 1] * inv_m[i] + g[1]
            alpha[i] = tq[i] * inv_i[i]
            if moving[i]:
                v[i, 0] += 0.5 * dt * acc[i, 0]
                v[i, 1] += 0.5 * dt * acc[i, 1]
                w[i] += 0.5 * dt * alpha[i]
                work += (fd0[i, 0] + fd[i, 0]) * (v0[i, 0] + v[i, 0])
                work += (fd0[i, 1] + fd[i, 1]) * (v0[i, 1] + v[i, 1])
                work += (td0[i] + td[i]) * (w0[i] + w[i])
        en[0] -= 0.25 * dt * work
        time += dt
    return time, (pk, pxi, pmk, wk, wxi, wmk)
