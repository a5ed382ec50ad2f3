"""Numba kernels of the parallel bonds and of local damping (laws: rockblast.dem.bond).

Bonds are a persistent list, independent of the contact search: ``pair`` (n_b, 2) with
i < j, ``force`` (n_b, 3) = (F̄n, F̄s, M̄) updated in place, ``geo`` (n_b, 5) = (k̄n, k̄s,
A, I, R̄) and ``strength`` (n_b, 3) = (σ̄c, c̄, tan φ̄). Geometry as for a contact
(rockblast.dem.kernels): n = (x_i − x_j)/|x_i − x_j|, t = (−n_y, n_x), the bond's centre at
the middle of the overlap or gap, branch lengths a = r − δ/2 (δ = r_i + r_j − |x_i − x_j|,
negative across a gap); the force on i is −F̄n n + F̄s t (−that on j), the torques
−a_i F̄s + M̄ on i and −a_j F̄s − M̄ on j.

The bonds are computed in parallel (``prange``), each into its own row, and scattered onto
the discs serially afterwards: two bonds of one disc would otherwise race on its force.
A bond found broken in a step applies no force in it; its strain energy at that instant is
returned as released (``en[1]``), that of the intact bonds as stored (``en[0]``).
The increments use the velocities over the step (the drift velocity v½, which moved the
discs), so F̄ stays the spring force of the displacement the discs really made.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from rockblast.dem.bond import (
    INTACT,
    bond_energy_nb,
    bond_state_nb,
    bond_stresses_nb,
    bond_update_nb,
    local_damping_nb,
)

KN, KS, AREA, INERTIA, RBAR = range(5)
SIGMA_C, COHESION, TAN_PHI = range(3)


@njit(cache=True, parallel=True)
def _bond_rows(x, v, w, r, pair, force, geo, strength, dt, row, status):
    """Per bond: new (F̄n, F̄s, M̄) into ``force``, its state, and the row (f_x, f_y on i,
    torque on i, torque on j, strain energy)."""
    for c in prange(pair.shape[0]):
        i, j = pair[c, 0], pair[c, 1]
        dx, dy = x[i, 0] - x[j, 0], x[i, 1] - x[j, 1]
        dist = np.sqrt(dx * dx + dy * dy)
        nx, ny = dx / dist, dy / dist
        tx, ty = -ny, nx
        delta = r[i] + r[j] - dist
        ai, aj = r[i] - 0.5 * delta, r[j] - 0.5 * delta
        spin = ai * w[i] + aj * w[j]
        rx, ry = v[i, 0] - v[j, 0] - spin * tx, v[i, 1] - v[j, 1] - spin * ty
        g = geo[c]
        fn, fs, mb = bond_update_nb(
            force[c, 0], force[c, 1], force[c, 2], rx * nx + ry * ny, rx * tx + ry * ty,
            w[i] - w[j], dt, g[KN], g[KS], g[AREA], g[INERTIA],
        )  # fmt: skip
        smax, tmax, sig = bond_stresses_nb(fn, fs, mb, g[RBAR], g[AREA], g[INERTIA])
        s = strength[c]
        status[c] = bond_state_nb(smax, tmax, sig, s[SIGMA_C], s[COHESION], s[TAN_PHI])
        force[c, 0], force[c, 1], force[c, 2] = fn, fs, mb
        row[c, 0] = -fn * nx + fs * tx
        row[c, 1] = -fn * ny + fs * ty
        row[c, 2] = -ai * fs + mb
        row[c, 3] = -aj * fs - mb
        row[c, 4] = bond_energy_nb(fn, fs, mb, g[KN], g[KS], g[AREA], g[INERTIA])


@njit(cache=True)
def bond_forces(x, v, w, r, pair, force, geo, strength, dt, f, tq, en):
    """Update the bonds and add the intact ones' forces ``f`` (n, 2) and torques ``tq``;
    ``en`` += (stored, released). Returns the state of each bond (bond.INTACT, ...)."""
    nb = pair.shape[0]
    row = np.empty((nb, 5))
    status = np.empty(nb, np.int64)
    _bond_rows(x, v, w, r, pair, force, geo, strength, dt, row, status)
    for c in range(nb):
        if status[c] != INTACT:
            en[1] += row[c, 4]
            continue
        i, j = pair[c, 0], pair[c, 1]
        f[i, 0] += row[c, 0]
        f[i, 1] += row[c, 1]
        f[j, 0] -= row[c, 0]
        f[j, 1] -= row[c, 1]
        tq[i] += row[c, 2]
        tq[j] += row[c, 3]
        en[0] += row[c, 4]
    return status


@njit(cache=True)
def local_damping_forces(f, tq, v, w, mass, moving, rotating, g, alpha, fd, td):
    """Add the local damping −α|F| sign(v) of each moving disc to ``f``, ``tq`` and to the
    damping shares ``fd``, ``td`` (F the unbalanced force, gravity m g included; the moment
    likewise for a rotating disc)."""
    for i in range(f.shape[0]):
        if not moving[i]:
            continue
        for k in range(2):
            d = local_damping_nb(f[i, k] + mass[i] * g[k], v[i, k], alpha)
            f[i, k] += d
            fd[i, k] += d
        if rotating[i]:
            d = local_damping_nb(tq[i], w[i], alpha)
            tq[i] += d
            td[i] += d
