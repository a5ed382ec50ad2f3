"""Numba kernels of the 3D sphere DEM: cell-list contact search, pair and plane forces.

Each kernel has a NumPy twin in rockblast.dem.sphere_reference (tests/test_dem_spheres.py
checks that they agree). Geometry of a pair (i, j), as the 2D kernels (rockblast.dem.
kernels): n = (x_i − x_j)/|x_i − x_j| from j to i, overlap δ = r_i + r_j − |x_i − x_j|,
the contact point in the middle of the overlap at the branch lengths a_i = r_i − δ/2,
a_j = r_j − δ/2, so the points of the two spheres there move with v_i − a_i ω_i × n and
v_j + a_j ω_j × n and the relative velocity is v_rel = v_i − v_j − (a_i ω_i + a_j ω_j) × n,
v_n = v_rel·n, v_t = v_rel − v_n n. The force on i is F = f_n n + f_t (−F on j), the
torques the moments of the forces about the centres, τ_i = (−a_i n) × F = −a_i n × f_t and
τ_j = (a_j n) × (−F) = −a_j n × f_t: both act at one point, so linear and angular momentum
are conserved exactly. A plane contact is the same with body j fixed, the contact point on
the plane, a_i = r_i − δ.

Contacts carry their history, the tangential spring ξ and the rolling moment M_k (a row of
6: ξ, M_k), under a key: i·n + j for pairs (i < j), i·n_w + w
for planes; keys are sorted, the previous step's spring found by binary search; a contact
that opened loses it. The pair contacts are computed in parallel (``prange``), each into
its own row, and added onto the spheres serially in key order, so that the results do not
depend on the number of threads (bit for bit; tested). ``par`` is the (G, G, 7) contact
table of rockblast.dem.state.pair_table (k_n, k_t, e, c_t/c_n, μ, μ_r, η_r); the rolling
resistance (rockblast.dem.sphere_contact.rolling_torque3) uses R* = r_i r_j/(r_i + r_j)
(r_i on a plane) and I_r = 1/(1/(I_i + m_i r_i²) + 1/(I_j + m_j r_j²)) as the 2D kernels;
``en`` accumulates [0] the friction and rolling work and [1] the stored spring energy;
``fd``, ``td`` receive the dashpots' share of forces and torques.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange

from rockblast.dem.contact import (
    damping_from_restitution_nb,
    normal_force_nb,
    rolling_damping_nb,
    rolling_stiffness_nb,
)
from rockblast.dem.kernels import CT, ETAR, KN, KT, MU, MUR, E, _inertia_term, _lower
from rockblast.dem.sphere_contact import (
    cross_nb,
    project_history_nb,
    rolling_torque3_nb,
    tangential_force3_nb,
)

numba.get_num_threads()  # start the thread pool (rockblast.dem.kernels' note)

# columns of a contact's row: force on i (3), torques on i and j (3 each), their dashpot
# parts (3 each), friction work, stored energy
_F, _TI, _TJ, _FD, _DI, _DJ, _SLIP, _STORED = 0, 3, 6, 9, 12, 15, 18, 19
_NCOL = 20


@njit(cache=True)
def _neighbours(i, x, r, active, key, ny, nz, order, sk, out, m):
    """Sphere i's partners j > i that overlap it, among the 3×3×3 cells around its own (the
    three cells of one (x, y) column have consecutive keys: one range); written from out[m]
    when ``out`` has room (a counting pass gives it none). Returns the new count."""
    for ddx in range(-1, 2):
        for ddy in range(-1, 2):
            k0 = key[i] + (ddx * ny + ddy) * nz - 1
            lo, hi = _lower(sk, k0), _lower(sk, k0 + 3)
            for s in range(lo, hi):
                j = order[s]
                if j <= i or not active[j]:
                    continue
                dx, dy, dz = x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], x[i, 2] - x[j, 2]
                rr = r[i] + r[j]
                if dx * dx + dy * dy + dz * dz < rr * rr:
                    if m < out.size:
                        out[m] = i * x.shape[0] + j
                    m += 1
    return m


@njit(cache=True, parallel=True)
def _search(x, r, active, key, ny, nz, order, sk, off, out, fill):
    """Each sphere, in parallel: without ``fill`` its number of partners into off[i + 1],
    with it its partners written from out[off[i]] (its own part: no race)."""
    for i in prange(x.shape[0]):
        if not active[i]:
            continue
        if fill:
            part = out[off[i] : off[i + 1]]
            _neighbours(i, x, r, active, key, ny, nz, order, sk, part, 0)
        else:
            off[i + 1] = _neighbours(i, x, r, active, key, ny, nz, order, sk, out, 0)


@njit(cache=True)
def _find_pairs(x, r, active, cell):
    n = x.shape[0]
    c = np.floor(x / cell).astype(np.int64)
    lo = np.empty(3, np.int64)
    span = np.empty(3, np.int64)
    for d in range(3):
        lo[d] = c[:, d].min() - 1
        span[d] = c[:, d].max() - lo[d] + 2  # a margin of one cell on each side
    ny, nz = span[1], span[2]
    key = ((c[:, 0] - lo[0]) * ny + (c[:, 1] - lo[1])) * nz + (c[:, 2] - lo[2])
    order = np.argsort(key)
    sk = key[order]
    off = np.zeros(n + 1, np.int64)
    _search(x, r, active, key, ny, nz, order, sk, off, np.empty(0, np.int64), False)
    for i in range(n):
        off[i + 1] += off[i]
    out = np.empty(off[n], np.int64)
    _search(x, r, active, key, ny, nz, order, sk, off, out, True)
    return np.sort(out)


# beyond this many cells from the origin a position is treated as blown up (its integer
# cell would overflow); the system's check stops a non-finite run
_FAR = 2.0**40


def find_pairs(x, r, active, cell):
    """Sorted keys i·n + j (i < j) of the overlapping active spheres (δ > 0), by a cell list
    of cell size ``cell`` ≥ the largest diameter (two touching spheres then lie in
    neighbouring cells: 27 cells searched). Two passes over the spheres in parallel (count,
    then fill each sphere's own part), then a sort: the keys do not depend on the threads.
    Spheres with a non-finite or absurdly far position are left out (ASSUMED: such a run
    is stopped by the system's check)."""
    n = x.shape[0]
    ok = np.asarray(active, bool) & np.all(np.abs(x) < _FAR * cell, axis=1)
    sel = np.flatnonzero(ok)
    if sel.size < 2:
        return np.zeros(0, np.int64)
    xs = np.ascontiguousarray(x[sel])
    keys = _find_pairs(xs, r[sel], np.ones(sel.size, np.uint8), float(cell))
    # sel is increasing, so the mapped keys stay sorted
    return sel[keys // sel.size] * n + sel[keys % sel.size]


def cell_size(r) -> float:
    """Cell of the search: the largest diameter (with a hair of margin)."""
    return 2.0 * float(np.max(r)) * (1 + 1e-9)


@njit(cache=True)
def _history(old_keys, old_h, key):
    """The old history row (6,) of ``key``, zeros for a new contact."""
    s = _lower(old_keys, key)
    if s < old_keys.size and old_keys[s] == key:
        return old_h[s].copy()
    return np.zeros(6)


@njit(cache=True)
def _tangent(n_, vrel, s_):
    """(v_n, v_t (3)) of the relative velocity vrel − s × n at the contact point."""
    cx, cy, cz = cross_nb(s_[0], s_[1], s_[2], n_[0], n_[1], n_[2])
    ux, uy, uz = vrel[0] - cx, vrel[1] - cy, vrel[2] - cz
    vn = ux * n_[0] + uy * n_[1] + uz * n_[2]
    return vn, ux - vn * n_[0], uy - vn * n_[1], uz - vn * n_[2]


@njit(cache=True)
def _in_plane(n_, a):
    """The tangent-plane part a − (a·n)n (3 components)."""
    d = a[0] * n_[0] + a[1] * n_[1] + a[2] * n_[2]
    return a[0] - d * n_[0], a[1] - d * n_[1], a[2] - d * n_[2]


@njit(cache=True)
def _rolling(n_, fn, wr, whr, i_r, r_eff, h, p, dt, row, hist):
    """Rolling resistance of one contact, added to its row (torque +M on i, −M on j)."""
    if p[MUR] <= 0.0 or i_r <= 0.0:
        return
    kr = rolling_stiffness_nb(p[KN], p[MUR], r_eff)
    cr = rolling_damping_nb(p[ETAR], kr, i_r)
    mx, my, mz = project_history_nb(h[3], h[4], h[5], n_[0], n_[1], n_[2])
    wx, wy, wz = _in_plane(n_, wr)
    dx, dy, dz = _in_plane(n_, whr)
    out = rolling_torque3_nb(mx, my, mz, dx * dt, dy * dt, dz * dt, wx, wy, wz, kr, cr,
                             p[MUR], r_eff, fn)  # fmt: skip
    d = out[7]
    wv = (wx, wy, wz)
    for k in range(3):
        row[_TI + k] += out[k]
        row[_TJ + k] -= out[k]
        row[_DI + k] += d * wv[k]
        row[_DJ + k] -= d * wv[k]
        hist[3 + k] = out[3 + k]
    row[_SLIP] += out[6]
    row[_STORED] += 0.5 * (out[3] * out[3] + out[4] * out[4] + out[5] * out[5]) / kr


@njit(cache=True)
def _contact(n_, delta, vel, half, ai, aj, m_eff, i_r, r_eff, h, p, dt, row, hist):
    """One contact (module docstring): its row and new history ``hist`` (6,). ``vel``,
    ``half``: (v_i − v_j, a_i ω_i + a_j ω_j, ω_i − ω_j) with the velocities at the force
    time (the dashpots) and with the step's drift velocities (the springs' increments,
    rockblast.dem.sphere_contact); ``h`` the old history, ``p`` the contact's table row."""
    nx, ny, nz = n_[0], n_[1], n_[2]
    vn, vtx, vty, vtz = _tangent(n_, vel[0], vel[1])
    _, ux, uy, uz = _tangent(n_, half[0], half[1])
    cn = damping_from_restitution_nb(p[E], m_eff, p[KN])
    fn, dn = normal_force_nb(delta, vn, p[KN], cn)
    hx, hy, hz = project_history_nb(h[0], h[1], h[2], nx, ny, nz)
    out = tangential_force3_nb(
        hx, hy, hz, ux * dt, uy * dt, uz * dt, vtx, vty, vtz, p[KT], p[CT] * cn, p[MU], fn
    )
    ft = (out[0], out[1], out[2])
    d = out[7]
    fdt = (d * vtx, d * vty, d * vtz)
    tq = cross_nb(nx, ny, nz, ft[0], ft[1], ft[2])
    tqd = cross_nb(nx, ny, nz, fdt[0], fdt[1], fdt[2])
    for k in range(3):
        row[_F + k] = fn * n_[k] + ft[k]
        row[_FD + k] = dn * n_[k] + fdt[k]
        row[_TI + k] = -ai * tq[k]
        row[_TJ + k] = -aj * tq[k]
        row[_DI + k] = -ai * tqd[k]
        row[_DJ + k] = -aj * tqd[k]
        hist[k] = out[3 + k]
        hist[3 + k] = 0.0
    row[_SLIP] = out[6]
    row[_STORED] = 0.5 * p[KN] * delta * delta + 0.5 * p[KT] * (
        out[3] * out[3] + out[4] * out[4] + out[5] * out[5]
    )
    _rolling(n_, fn, vel[2], half[2], i_r, r_eff, h, p, dt, row, hist)


@njit(cache=True, parallel=True)
def _pair_rows(x, v, w, vh, wh, r, inv_m, inv_i, keys, old_keys, old_h, par, group, dt, rows,
               live, hist):  # fmt: skip
    """Per pair contact, in parallel: its row and new history; ``live`` 0 for two fixed
    spheres (no force, no history). Each contact writes only its own row."""
    n = x.shape[0]
    for c in prange(keys.size):
        i, j = keys[c] // n, keys[c] % n
        im = inv_m[i] + inv_m[j]
        rows[c, :] = 0.0
        hist[c, :] = 0.0
        if im == 0.0:
            live[c] = 0
            continue
        live[c] = 1
        d = x[i] - x[j]
        dist = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        delta = r[i] + r[j] - dist
        ai, aj = r[i] - 0.5 * delta, r[j] - 0.5 * delta
        ti = _inertia_term(inv_m[i], inv_i[i], r[i]) + _inertia_term(inv_m[j], inv_i[j], r[j])
        vel = (v[i] - v[j], ai * w[i] + aj * w[j], w[i] - w[j])
        half = (vh[i] - vh[j], ai * wh[i] + aj * wh[j], wh[i] - wh[j])
        _contact(d / dist, delta, vel, half, ai, aj, 1.0 / im, 1.0 / ti if ti > 0.0 else 0.0,
                 r[i] * r[j] / (r[i] + r[j]), _history(old_keys, old_h, keys[c]),
                 par[group[i], group[j]], dt, rows[c], hist[c])  # fmt: skip


@njit(cache=True)
def pair_forces(x, v, w, vh, wh, r, inv_m, inv_i, keys, old_keys, old_h, par, group, dt, f, tq,
                fd, td, en):  # fmt: skip
    """Add the forces ``f`` (n, 3), torques ``tq`` (n, 3) and their dashpot shares of the
    pair contacts ``keys``; returns their new history (k, 6). ``v``, ``w``: velocities at
    the force time; ``vh``, ``wh``: the step's drift velocities (the springs' increments).
    Rows in parallel, added serially in key order (bit-identical for any thread count)."""
    n, nk = x.shape[0], keys.size
    rows = np.empty((nk, _NCOL))
    live = np.empty(nk, np.uint8)
    hist = np.empty((nk, 6))
    _pair_rows(x, v, w, vh, wh, r, inv_m, inv_i, keys, old_keys, old_h, par, group, dt, rows,
               live, hist)  # fmt: skip
    for c in range(nk):
        if not live[c]:
            continue
        i, j = keys[c] // n, keys[c] % n
        en[0] += rows[c, _SLIP]
        en[1] += rows[c, _STORED]
        for k in range(3):
            f[i, k] += rows[c, _F + k]
            f[j, k] -= rows[c, _F + k]
            fd[i, k] += rows[c, _FD + k]
            fd[j, k] -= rows[c, _FD + k]
            tq[i, k] += rows[c, _TI + k]
            tq[j, k] += rows[c, _TJ + k]
            td[i, k] += rows[c, _DI + k]
            td[j, k] += rows[c, _DJ + k]
    return hist


@njit(cache=True)
def find_plane_contacts(x, r, active, point, normal):
    """Sorted keys i·n_w + w of the sphere–plane contacts: −r < s < r with the signed
    distance s = n_w·(x_i − p_w) (rockblast.dem.sphere_walls)."""
    n, nw = x.shape[0], point.shape[0]
    out = np.empty(n * nw, np.int64)
    m = 0
    for i in range(n):
        if not active[i]:
            continue
        for k in range(nw):
            s = 0.0
            for d in range(3):
                s += normal[k, d] * (x[i, d] - point[k, d])
            if -r[i] < s < r[i]:
                out[m] = i * nw + k
                m += 1
    return out[:m]


@njit(cache=True)
def plane_forces(x, v, w, vh, wh, r, inv_m, inv_i, point, normal, keys, old_keys, old_h, par,
                 group, dt, f, tq, fd, td, en):  # fmt: skip
    """Add the forces and torques of the plane contacts ``keys`` (serially, in key order);
    returns the new history (k, 6). Each sphere's own row of the table, par[g_i, g_i]."""
    nw = point.shape[0]
    hist = np.zeros((keys.size, 6))
    row = np.empty(_NCOL)
    zero = np.zeros(3)
    for c in range(keys.size):
        i, k = keys[c] // nw, keys[c] % nw
        if inv_m[i] == 0.0:
            continue
        s = 0.0
        for d in range(3):
            s += normal[k, d] * (x[i, d] - point[k, d])
        delta = r[i] - s
        a = r[i] - delta
        ti = _inertia_term(inv_m[i], inv_i[i], r[i])
        vel = (v[i], a * w[i], w[i] + zero)
        half = (vh[i], a * wh[i], wh[i] + zero)
        _contact(normal[k], delta, vel, half, a, 0.0, 1.0 / inv_m[i],
                 1.0 / ti if ti > 0.0 else 0.0, r[i], _history(old_keys, old_h, keys[c]),
                 par[group[i], group[i]], dt, row, hist[c])  # fmt: skip
        en[0] += row[_SLIP]
        en[1] += row[_STORED]
        for d in range(3):
            f[i, d] += row[_F + d]
            fd[i, d] += row[_FD + d]
            tq[i, d] += row[_TI + d]
            td[i, d] += row[_DI + d]
    return hist
