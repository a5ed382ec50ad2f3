"""Numba kernels of the 2D disc DEM: cell-list contact search and contact forces.

Each kernel has a NumPy twin in rockblast.dem.reference (tests/test_dem_kernels.py checks
that they agree). Geometry of a disc–disc contact (i, j): n = (x_i − x_j)/|x_i − x_j| from j
to i, t = (−n_y, n_x), overlap δ = r_i + r_j − |x_i − x_j|; the contact point is the middle
of the overlap, at the branch lengths a_i = r_i − δ/2 and a_j = r_j − δ/2 from the centres,
so the points of the two discs there move with v_i − a_i ω_i t and v_j + a_j ω_j t and the
relative velocity is v_rel = v_i − v_j − (a_i ω_i + a_j ω_j) t, v_n = v_rel·n, v_t =
v_rel·t. The force on i is F = f_n n + f_t t (−F on j), the torques −a_i f_t and −a_j f_t
(both forces act at the same point, so angular momentum is conserved exactly); the rolling
torque is +M on i, −M on j (rockblast.dem.contact for the laws). A wall contact is the same
with body j fixed and the contact point on the wall, a_i = r_i − δ (rockblast.dem.walls for
the wall geometry).

Contacts carry history (tangential spring ξ, rolling spring M_k) under a key: i·n + j for
pairs (i < j), i·n_w + w for walls; keys are kept sorted, so the previous step's history of
a contact is found by binary search, and a contact that opened loses it.

``par`` is a table (G, G, 7) of rows (k_n, k_t, e, c_t/c_n, μ, μ_r, η_r) for the contact of
a disc of contact group g_i with one of group g_j (``group`` (n,) per disc; one group, G =
1, is the plain case; a wall contact takes the disc's own row par[g_i, g_i]; the rows of
two groups are rockblast.dem.state.pair_table's); ``en`` accumulates [0] the work dissipated by
friction and rolling slip (rockblast.dem.contact) and [1] the stored spring energy; ``fd``,
``td`` receive the dashpots' share of the forces and torques (the system books their work,
Σ F_d·v, with the velocities of the time step; rockblast.dem.system).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rockblast.dem.contact import (
    damping_from_restitution_nb,
    normal_force_nb,
    rolling_damping_nb,
    rolling_stiffness_nb,
    rolling_torque_nb,
    tangential_force_nb,
)

KN, KT, E, CT, MU, MUR, ETAR = range(7)


@njit(cache=True)
def _lower(a, v):
    """First index with a[k] >= v in the sorted ``a`` (binary search)."""
    lo, hi = 0, a.size
    while lo < hi:
        mid = (lo + hi) >> 1
        if a[mid] < v:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True)
def _push(out, m, key):
    if m == out.size:
        grown = np.empty(2 * out.size, np.int64)
        grown[:m] = out[:m]
        out = grown
    out[m] = key
    return out, m + 1


@njit(cache=True)
def find_pairs(x, r, active, cell):
    """Overlapping pairs (i < j) of active discs (δ > 0), keys i·n + j sorted, by a cell
    list of cell size ``cell``: two discs no larger than ``cell``/2 that touch lie in
    neighbouring cells, so only the 3×3 cells around such a disc are searched. A disc
    larger than that (a few big fragments among many small ones) searches the cells its
    reach r + cell/2 covers for the small discs, and the other big discs directly (testing
    it against all, as before, made the search grow as N² with spread radii)."""
    n = x.shape[0]
    ix = np.floor(x[:, 0] / cell).astype(np.int64)
    iy = np.floor(x[:, 1] / cell).astype(np.int64)
    ix0, iy0 = ix.min() - 1 if n else 0, iy.min() - 1 if n else 0
    ny = (iy.max() - iy0 + 2) if n else 1
    key = (ix - ix0) * ny + (iy - iy0)
    big = 2.0 * r > cell
    bigs = np.nonzero(big & active)[0]
    order = np.argsort(key)
    sk = key[order]
    out = np.empty(max(16, 4 * n), np.int64)
    m = 0
    for i in range(n):
        if not active[i]:
            continue
        if big[i]:
            for j in bigs:
                if j <= i:
                    continue
                dx, dy = x[i, 0] - x[j, 0], x[i, 1] - x[j, 1]
                rr = r[i] + r[j]
                if dx * dx + dy * dy < rr * rr:
                    out, m = _push(out, m, i * n + j)
            reach = int(np.ceil((r[i] + 0.5 * cell) / cell))
            yi = iy[i] - iy0
            for ddx in range(-reach, reach + 1):
                for ddy in range(-reach, reach + 1):
                    if yi + ddy < 0 or yi + ddy >= ny:  # a key outside the column aliases
                        continue
                    k = key[i] + ddx * ny + ddy
                    lo = _lower(sk, k)
                    hi = _lower(sk, k + 1)
                    for s in range(lo, hi):
                        j = order[s]
                        if big[j] or not active[j]:
                            continue
                        dx, dy = x[i, 0] - x[j, 0], x[i, 1] - x[j, 1]
                        rr = r[i] + r[j]
                        if dx * dx + dy * dy < rr * rr:
                            out, m = _push(out, m, min(i, j) * n + max(i, j))
            continue
        for ddx in range(-1, 2):
            for ddy in range(-1, 2):
                k = key[i] + ddx * ny + ddy
                lo = _lower(sk, k)
                hi = _lower(sk, k + 1)
                for s in range(lo, hi):
                    j = order[s]
                    if j <= i or not active[j] or big[j]:
                        continue
                    dx, dy = x[i, 0] - x[j, 0], x[i, 1] - x[j, 1]
                    rr = r[i] + r[j]
                    if dx * dx + dy * dy < rr * rr:
                        out, m = _push(out, m, i * n + j)
    return np.sort(out[:m])


def cell_size(r) -> float:
    """Cell of the search: twice the largest radius when the sizes are close (at most 2× the
    90th-percentile radius: no disc is 'big', the plain 3×3 search), else twice the
    90th-percentile radius (the bigger discs search the cells they reach and each other,
    :func:`find_pairs`; a cell of the largest size would put hundreds of small fragments in
    a cell). The pairs found do not depend on the cell, only the search time."""
    if not len(r):
        return 1.0
    r90, rmax = float(np.percentile(r, 90)), float(np.max(r))
    return 2.0 * (rmax if rmax <= 2.0 * r90 else r90) * (1 + 1e-9)


@njit(cache=True)
def _inertia_term(inv_m, inv_i, r):
    """1/(I + m r²) from the inverse mass and inertia (0 for a fixed or non-rotating body)."""
    if inv_m == 0.0 or inv_i == 0.0:
        return 0.0
    return inv_i * inv_m / (inv_m + r * r * inv_i)


@njit(cache=True)
def _history(old_keys, old_val, key):
    s = _lower(old_keys, key)
    if s < old_keys.size and old_keys[s] == key:
        return old_val[s]
    return 0.0


@njit(cache=True)
def _one_contact(nx, ny, delta, vx, vy, wi, wj, ai, aj, m_eff, i_r, r_eff, xi, mk, par, dt):
    """Force (f_n, f_t), rolling torque M, new ξ and M_k, the dashpot parts of f_n, f_t
    and M, the slip work and the stored energy of one contact (module docstring)."""
    tx, ty = -ny, nx
    vt_x = vx - (ai * wi + aj * wj) * tx
    vt_y = vy - (ai * wi + aj * wj) * ty
    vn = vt_x * nx + vt_y * ny
    vt = vt_x * tx + vt_y * ty
    kn = par[KN]
    cn = damping_from_restitution_nb(par[E], m_eff, kn)
    fn, dn = normal_force_nb(delta, vn, kn, cn)
    ft, xi2, w_t, dtn = tangential_force_nb(xi, vt, dt, par[KT], par[CT] * cn, par[MU], fn)
    mr, mk2, w_r, dr = 0.0, 0.0, 0.0, 0.0
    stored = 0.5 * kn * delta * delta + 0.5 * par[KT] * xi2 * xi2
    if par[MUR] > 0.0 and i_r > 0.0:
        kr = rolling_stiffness_nb(kn, par[MUR], r_eff)
        cr = rolling_damping_nb(par[ETAR], kr, i_r)
        mr, mk2, w_r, dr = rolling_torque_nb(mk, wi - wj, dt, kr, cr, par[MUR], r_eff, fn)
        stored += 0.5 * mk2 * mk2 / kr
    return fn, ft, mr, xi2, mk2, dn, dtn, dr, w_t + w_r, stored


@njit(cache=True)
def pair_forces(
    x, v, w, r, inv_m, inv_i, keys, old_keys, old_xi, old_mk, par, group, dt, f, tq, fd, td, en
):
    """Add the forces ``f`` (n, 2) and torques ``tq`` (n,) of the pair contacts ``keys``;
    returns their new (ξ, M_k)."""
    n = x.shape[0]
    xi_new = np.zeros(keys.size)
    mk_new = np.zeros(keys.size)
    for c in range(keys.size):
        i, j = keys[c] // n, keys[c] % n
        im = inv_m[i] + inv_m[j]
        if im == 0.0:
            continue
        dx, dy = x[i, 0] - x[j, 0], x[i, 1] - x[j, 1]
        dist = np.sqrt(dx * dx + dy * dy)
        nx, ny = dx / dist, dy / dist
        delta = r[i] + r[j] - dist
        ai, aj = r[i] - 0.5 * delta, r[j] - 0.5 * delta
        ti = _inertia_term(inv_m[i], inv_i[i], r[i]) + _inertia_term(inv_m[j], inv_i[j], r[j])
        out = _one_contact(
            nx,
            ny,
            delta,
            v[i, 0] - v[j, 0],
            v[i, 1] - v[j, 1],
            w[i],
            w[j],
            ai,
            aj,
            1.0 / im,
            1.0 / ti if ti > 0.0 else 0.0,
            r[i] * r[j] / (r[i] + r[j]),
            _history(old_keys, old_xi, keys[c]),
            _history(old_keys, old_mk, keys[c]),
            par[group[i], group[j]],
            dt,
        )
        fn, ft, mr = out[0], out[1], out[2]
        xi_new[c], mk_new[c] = out[3], out[4]
        dn, dtn, dr = out[5], out[6], out[7]
        en[0] += out[8]
        en[1] += out[9]
        fx, fy = fn * nx - ft * ny, fn * ny + ft * nx
        f[i, 0] += fx
        f[i, 1] += fy
        f[j, 0] -= fx
        f[j, 1] -= fy
        tq[i] += -ai * ft + mr
        tq[j] += -aj * ft - mr
        gx, gy = dn * nx - dtn * ny, dn * ny + dtn * nx
        fd[i, 0] += gx
        fd[i, 1] += gy
        fd[j, 0] -= gx
        fd[j, 1] -= gy
        td[i] += -ai * dtn + dr
        td[j] += -aj * dtn - dr
    return xi_new, mk_new


@njit(cache=True)
def find_wall_contacts(x, r, active, a, b, corner, before, after):
    """Keys i·n_w + w of the disc–wall contacts (segments 0..m−1, corners m..): segment w
    when the centre projects onto it and s < r (down to s > −r); corner c when the centre is
    beyond the end of the segment before it and the start of the one after it."""
    n, m, nc = x.shape[0], a.shape[0], corner.shape[0]
    nw = m + nc
    out = np.empty(max(16, 2 * n), np.int64)
    cnt = 0
    for i in range(n):
        if not active[i]:
            continue
        for w in range(nw):
            if w < m:
                hit = _segment(x[i, 0], x[i, 1], a[w], b[w])
                ok = 0.0 <= hit[0] < 1.0 and -r[i] < hit[1] < r[i]
            else:
                c = w - m
                u0 = _segment(x[i, 0], x[i, 1], a[before[c]], b[before[c]])[0]
                u1 = _segment(x[i, 0], x[i, 1], a[after[c]], b[after[c]])[0]
                dx, dy = x[i, 0] - corner[c, 0], x[i, 1] - corner[c, 1]
                ok = u0 > 1.0 and u1 < 0.0 and dx * dx + dy * dy < r[i] * r[i]
            if ok:
                if cnt == out.size:
                    grown = np.empty(2 * out.size, np.int64)
                    grown[:cnt] = out[:cnt]
                    out = grown
                out[cnt] = i * nw + w
                cnt += 1
    return np.sort(out[:cnt])


@njit(cache=True)
def _segment(px, py, a, b):
    """(u, s, n_x, n_y): position of the foot along a→b (0..1 on it), signed distance on
    the left normal n."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    ll = dx * dx + dy * dy
    qx, qy = px - a[0], py - a[1]
    inv = 1.0 / np.sqrt(ll)
    nx, ny = -dy * inv, dx * inv
    return (qx * dx + qy * dy) / ll, qx * nx + qy * ny, nx, ny


@njit(cache=True)
def wall_forces(
    x, v, w, r, inv_m, inv_i, walls, keys, old_keys, old_xi, old_mk, par, group, dt, f, tq, fd,
    td, en,
):  # fmt: skip
    """Add the forces and torques of the wall contacts ``keys``; returns new (ξ, M_k).
    ``walls`` = (a, b, corner) arrays of rockblast.dem.walls.Walls."""
    a, b, corner = walls
    m = a.shape[0]
    nw = m + corner.shape[0]
    xi_new = np.zeros(keys.size)
    mk_new = np.zeros(keys.size)
    for c in range(keys.size):
        i, k = keys[c] // nw, keys[c] % nw
        if inv_m[i] == 0.0:
            continue
        if k < m:
            _, s, nx, ny = _segment(x[i, 0], x[i, 1], a[k], b[k])
            delta = r[i] - s
        else:
            dx, dy = x[i, 0] - corner[k - m, 0], x[i, 1] - corner[k - m, 1]
            dist = np.sqrt(dx * dx + dy * dy)
            nx, ny = dx / dist, dy / dist
            delta = r[i] - dist
        ti = _inertia_term(inv_m[i], inv_i[i], r[i])
        out = _one_contact(
            nx,
            ny,
            delta,
            v[i, 0],
            v[i, 1],
            w[i],
            0.0,
            r[i] - delta,
            0.0,
            1.0 / inv_m[i],
            1.0 / ti if ti > 0.0 else 0.0,
            r[i],
            _history(old_keys, old_xi, keys[c]),
            _history(old_keys, old_mk, keys[c]),
            par[group[i], group[i]],
            dt,
        )
        fn, ft, mr = out[0], out[1], out[2]
        xi_new[c], mk_new[c] = out[3], out[4]
        dn, dtn, dr = out[5], out[6], out[7]
        en[0] += out[8]
        en[1] += out[9]
        f[i, 0] += fn * nx - ft * ny
        f[i, 1] += fn * ny + ft * nx
        tq[i] += -(r[i] - delta) * ft + mr
        fd[i, 0] += dn * nx - dtn * ny
        fd[i, 1] += dn * ny + dtn * nx
        td[i] += -(r[i] - delta) * dtn + dr
    return xi_new, mk_new
