"""Many bonded-DEM steps in one compiled call: the same step as BondedDEMSystem.step
(rockblast.dem.bonded: kick–drift, contacts with the drift velocity, bonds, local damping,
kick, damping work booked as the leapfrog does it), without Python's overhead per step.
It returns after the step in which a bond breaks, so that Python records and removes it
(tests/test_dem_bond.py checks it against stepping the system). Numba's cache keys on this
file's own time stamp: touch it when a law it compiles in changes."""

from __future__ import annotations

import numba
import numpy as np
from numba import njit

from rockblast.dem.bond import INTACT
from rockblast.dem.bond_kernels import bond_forces, local_damping_forces
from rockblast.dem.kernels import find_pairs, find_wall_contacts, pair_forces, wall_forces

# advance_bonded calls a parallel kernel (bond_kernels.local_damping_forces) from inside a
# compiled loop; if Numba's thread pool has not been started by then, that call crashes
# the process (a segfault: measured in a fresh process, e.g. a Dask sweep worker, while the
# CLI, which sets the thread count first, ran). Asking for the thread count starts it.
numba.get_num_threads()


@njit(cache=True)
def opened_energy(old_keys, old_xi, keys, par, group, div, wall):
    """½ Σ k_t ξ² of the contacts in the sorted ``old_keys`` that are not in the sorted
    ``keys``; a key is i·div + j (``wall``: j a wall, the disc's own k_t), k_t = par[g_i,
    g_j, 1]. Both sorted: one merge-like pass (a binary search per old contact was a tenth
    of a bonded step of 3,000 discs, measured)."""
    out = 0.0
    s = 0
    for c in range(old_keys.size):
        while s < keys.size and keys[s] < old_keys[c]:
            s += 1
        if s == keys.size or keys[s] != old_keys[c]:
            i = old_keys[c] // div
            j = i if wall else old_keys[c] % div
            out += par[group[i], group[j], 1] * old_xi[c] * old_xi[c]
    return 0.5 * out


@njit(cache=True)
def advance_bonded(
    nsteps, dt, time, st, inv_m, inv_i, mass, t_start, fixed, r, drag, cell, g, par, group,
    walls, hist, bonds, alpha_local, damped, en,
):  # fmt: skip
    """``st`` = (x, v, w, theta, acc, alpha, fd, td), updated in place; ``walls`` = (a, b,
    corner, before, after); ``hist`` = (pairs, ξ, M_k, wall keys, ξ, M_k); ``bonds`` =
    (pair, force, geo, strength), the forces updated in place; ``damped`` the discs local
    damping acts on (when moving); ``en`` = (dashpot and
    damping work, slip work, contact stored, bond stored, released), updated.
    Returns (time, hist, steps done, bond states of the last step)."""
    x, v, w, theta, acc, alpha, fd, td = st
    a, b, corner, before, after = walls
    pk, pxi, pmk, wk, wxi, wmk = hist
    pair, force, geo, strength = bonds
    n = x.shape[0]
    nwall = a.shape[0] + corner.shape[0]
    active = np.zeros(n, np.uint8)
    moving = np.zeros(n, np.bool_)
    rot = inv_i > 0.0
    status = np.zeros(pair.shape[0], np.int64)
    done = 0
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
        f = np.zeros((n, 2))
        tq = np.zeros(n)
        fd[:] = 0.0
        td[:] = 0.0
        e2 = np.zeros(2)
        keys = find_pairs(x, r, active, cell)
        lost = 0.0
        new_xi, pmk = pair_forces(
            x, v, w, r, inv_m, inv_i, keys, pk, pxi, pmk, par, group, dt, f, tq, fd, td, e2
        )
        lost += opened_energy(pk, pxi, keys, par, group, n, False)
        pk, pxi = keys, new_xi
        if nwall:
            keys = find_wall_contacts(x, r, active, a, b, corner, before, after)
            new_xi, wmk = wall_forces(
                x, v, w, r, inv_m, inv_i, (a, b, corner), keys, wk, wxi, wmk, par, group, dt, f,
                tq, fd, td, e2,
            )  # fmt: skip
            lost += opened_energy(wk, wxi, keys, par, group, nwall, True)
            wk, wxi = keys, new_xi
        for i in range(n):
            if moving[i] and drag[i] > 0.0:
                c = -0.5 * drag[i] * np.sqrt(v[i, 0] ** 2 + v[i, 1] ** 2)
                f[i, 0] += c * v[i, 0]
                f[i, 1] += c * v[i, 1]
                fd[i, 0] += c * v[i, 0]
                fd[i, 1] += c * v[i, 1]
        eb = np.zeros(2)
        status = bond_forces(x, v, w, r, pair, force, geo, strength, dt, f, tq, eb)
        if alpha_local > 0.0:
            local_damping_forces(f, tq, v, w, mass, moving & damped, rot, g, alpha_local, fd, td)
        en[1] += e2[0] + lost
        en[2] = e2[1]
        en[3] = eb[0]
        en[4] += eb[1]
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
        done += 1
        broken = False
        for c in range(status.size):
            if status[c] != INTACT:
                broken = True
        if broken:
            break
    return time, (pk, pxi, pmk, wk, wxi, wmk), done, status
