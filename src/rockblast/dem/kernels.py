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

The pair contacts are computed in parallel (``prange``), each into its own row with its
own history look-up, and added onto the discs serially in key order afterwards, so that
the forces and energies do not depend on the number of threads (bit for bit;
tests/test_dem_kernels.py).

``par`` is a table (G, G, 7) of rows (k_n, k_t, e, c_t/c_n, μ, μ_r, η_r) for the contact of
a disc of contact group g_i with one of group g_j (``group`` (n,) per disc; one group, G =
1, is the plain case; a wall contact takes the disc's own row par[g_i, g_i]; the rows of
two groups are rockblast.dem.state.pair_table's); ``en`` accumulates [0] the work dissipated by
friction and rolling slip (rockblast.dem.contact) and [1] the stored spring energy; ``fd``,
``td`` receive the dashpots' share of the forces and torques (the system books their work,
Σ F_d·v, with the velocities of the time step; rockblast.dem.system).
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
    rolling_torque_nb,
    tangential_force_nb,
)

KN, KT, E, CT, MU, MUR, ETAR = range(7)

# pair_forces calls a parallel kernel (_pair_rows), also from inside the compiled loops of
# rockblast.dem.loop and .bond_loop; there it crashes the process (a segfault) if Numba's
# thread pool has not been started (rockblast.dem.bond_loop's note). Asking for the thread
# count starts it, for every module that imports these kernels.
numba.get_num_threads()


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
def _put(out, m, lim, key):
    """Write ``key`` at out[m] if m < lim; the count goes on beyond ``lim`` (an overflow the
    caller sees and mends)."""
    if m < lim:
        out[m] = key
    return m + 1


@njit(cache=True)
def _cells(sk, start, k0, k1):
    """Range [lo, hi) in the disc order of the cells k0..k1: from the table ``start`` of
    each cell's first disc where the grid has one (start.size = cells + 1), else by binary
    search in the sorted keys ``sk``."""
    if start.size:
        nc = start.size - 1
        if k1 < 0 or k0 >= nc:
            return 0, 0
        return start[max(k0, 0)], start[min(k1, nc - 1) + 1]
    return _lower(sk, k0), _lower(sk, k1 + 1)


@njit(cache=True)
def _disc_pairs(i, x, r, plain, big, bigs, key, ny, cell, order, sk, start, out, m, lim):
    """Disc i's pairs (i < j for a small disc; a big one's with every other big disc j > i
    and every small disc it reaches) written from out[m] (up to ``lim``); returns the new
    count. The cells of one column of the grid have consecutive keys (key = column·ny +
    row), so the rows a disc searches in a column are one range (:func:`_cells`).
    ``plain``: the active discs that are not big (one look-up per neighbour)."""
    n = x.shape[0]
    if big[i]:
        for j in bigs:
            if j <= i:
                continue
            dx, dy = x[i, 0] - x[j, 0], x[i, 1] - x[j, 1]
            rr = r[i] + r[j]
            if dx * dx + dy * dy < rr * rr:
                m = _put(out, m, lim, i * n + j)
        reach = int(np.ceil((r[i] + 0.5 * cell) / cell))
        yi = key[i] % ny
        # the rows within reach, clipped to the grid: a row outside would alias
        y_lo, y_hi = max(yi - reach, 0), min(yi + reach, ny - 1)
        for ddx in range(-reach, reach + 1):
            k0 = key[i] + ddx * ny + (y_lo - yi)
            lo, hi = _cells(sk, start, k0, k0 + (y_hi - y_lo))
            for s in range(lo, hi):
                j = order[s]
                if not plain[j]:
                    continue
                dx, dy = x[i, 0] - x[j, 0], x[i, 1] - x[j, 1]
                rr = r[i] + r[j]
                if dx * dx + dy * dy < rr * rr:
                    m = _put(out, m, lim, min(i, j) * n + max(i, j))
        return m
    for ddx in range(-1, 2):
        k0 = key[i] + ddx * ny - 1  # rows yi − 1 .. yi + 1 (inside the grid: its margin)
        lo, hi = _cells(sk, start, k0, k0 + 2)
        for s in range(lo, hi):
            j = order[s]
            if j <= i or not plain[j]:
                continue
            dx, dy = x[i, 0] - x[j, 0], x[i, 1] - x[j, 1]
            rr = r[i] + r[j]
            if dx * dx + dy * dy < rr * rr:
                m = _put(out, m, lim, i * n + j)
    return m


# discs per block of the parallel search, and the room each block starts with per disc;
# a grid of at most _DENSE cells per disc gets a table of each cell's first disc
_BLOCK, _ROOM, _DENSE = 256, 4, 8


@njit(cache=True, parallel=True)
def _search_blocks(x, r, active, plain, big, bigs, key, ny, cell, order, sk, start, buf, cnt,
                   room):  # fmt: skip
    """Each block b of _BLOCK discs, in parallel, writes its pairs into its own part
    buf[b·room : (b + 1)·room] and their number into cnt[b] (which may exceed ``room``)."""
    n = x.shape[0]
    for b in prange(cnt.size):
        m0 = b * room
        m = m0
        for i in range(b * _BLOCK, min(n, (b + 1) * _BLOCK)):
            if active[i]:
                m = _disc_pairs(i, x, r, plain, big, bigs, key, ny, cell, order, sk, start,
                                buf, m, m0 + room)  # fmt: skip
        cnt[b] = m - m0


@njit(cache=True)
def find_pairs(x, r, active, cell):
    """Overlapping pairs (i < j) of active discs (δ > 0), keys i·n + j sorted, by a cell
    list of cell size ``cell``: two discs no larger than ``cell``/2 that touch lie in
    neighbouring cells, so only the 3×3 cells around such a disc are searched. A disc
    larger than that (a few big fragments among many small ones) searches the cells its
    reach r + cell/2 covers for the small discs, and the other big discs directly (testing
    it against all, as before, made the search grow as N² with spread radii).

    The cells are found in a table of each cell's first disc where the grid has at most
    _DENSE cells per disc, else by binary search in the sorted keys (a few discs flung far
    would make the table huge). The discs are searched in blocks in parallel
    (:func:`_search_blocks`), each block into its own part of the buffer (a block that
    found more pairs than its part holds is searched again on its own, its number now
    known); the pairs are then sorted, so the keys do not depend on the blocks or the
    number of threads."""
    n = x.shape[0]
    ix = np.floor(x[:, 0] / cell).astype(np.int64)
    iy = np.floor(x[:, 1] / cell).astype(np.int64)
    ix0, iy0 = ix.min() - 1 if n else 0, iy.min() - 1 if n else 0
    ny = (iy.max() - iy0 + 2) if n else 1
    key = (ix - ix0) * ny + (iy - iy0)
    big = 2.0 * r > cell
    bigs = np.nonzero(big & active)[0]
    plain = (active != 0) & ~big
    order = np.argsort(key)
    sk = key[order]
    nc = ((ix.max() - ix0 + 2) * ny) if n else 0
    # (nc < 0: a non-finite position overflowed the grid; the step's check then stops it)
    start = np.zeros(nc + 1 if 0 <= nc <= _DENSE * n + 64 else 0, np.int64)
    if start.size:
        for i in range(n):
            if 0 <= key[i] < nc:  # always, but for a non-finite position
                start[key[i] + 1] += 1
        for c in range(nc):
            start[c + 1] += start[c]
    nblock = (n + _BLOCK - 1) // _BLOCK
    room = _ROOM * _BLOCK
    buf = np.empty(nblock * room, np.int64)
    cnt = np.zeros(nblock, np.int64)
    _search_blocks(x, r, active, plain, big, bigs, key, ny, cell, order, sk, start, buf, cnt, room)
    out = np.empty(cnt.sum(), np.int64)
    m = 0
    for b in range(nblock):
        if cnt[b] <= room:
            out[m : m + cnt[b]] = buf[b * room : b * room + cnt[b]]
            m += cnt[b]
            continue
        lim = m + cnt[b]
        for i in range(b * _BLOCK, min(n, (b + 1) * _BLOCK)):
            if active[i]:
                m = _disc_pairs(i, x, r, plain, big, bigs, key, ny, cell, order, sk, start, out,
                                m, lim)  # fmt: skip
    return np.sort(out)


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


# the columns of a pair contact's row (_pair_rows): force on i, torques on i and j, the
# dashpot parts of them, slip work and stored energy
_FX, _FY, _TI, _TJ, _GX, _GY, _DI, _DJ, _SLIP, _STORED = range(10)


@njit(cache=True, parallel=True)
def _pair_rows(
    x, v, w, r, inv_m, inv_i, keys, old_keys, old_xi, old_mk, par, group, dt, row, live, xi_new,
    mk_new,
):  # fmt: skip
    """Per pair contact c, in parallel: its row (the _FX.. columns), new ξ and M_k, and
    ``live`` = 0 for a contact of two fixed bodies (no force, no history). Each contact
    writes only its own row: nothing is shared between the threads."""
    n = x.shape[0]
    for c in prange(keys.size):
        i, j = keys[c] // n, keys[c] % n
        im = inv_m[i] + inv_m[j]
        if im == 0.0:
            live[c] = 0
            xi_new[c], mk_new[c] = 0.0, 0.0
            continue
        live[c] = 1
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
        row[c, _FX] = fn * nx - ft * ny
        row[c, _FY] = fn * ny + ft * nx
        row[c, _TI] = -ai * ft + mr
        row[c, _TJ] = -aj * ft - mr
        row[c, _GX] = dn * nx - dtn * ny
        row[c, _GY] = dn * ny + dtn * nx
        row[c, _DI] = -ai * dtn + dr
        row[c, _DJ] = -aj * dtn - dr
        row[c, _SLIP] = out[8]
        row[c, _STORED] = out[9]


@njit(cache=True)
def pair_forces(
    x, v, w, r, inv_m, inv_i, keys, old_keys, old_xi, old_mk, par, group, dt, f, tq, fd, td, en
):
    """Add the forces ``f`` (n, 2) and torques ``tq`` (n,) of the pair contacts ``keys``;
    returns their new (ξ, M_k). The contacts are computed in parallel, each into its own
    row (:func:`_pair_rows`), and added onto the discs and ``en`` serially in key order
    afterwards (as rockblast.dem.bond_kernels does the bonds): two contacts of one disc
    would race on its force, and the sums are the same, bit for bit, for any number of
    threads."""
    n = x.shape[0]
    nk = keys.size
    row = np.empty((nk, 10))
    live = np.empty(nk, np.uint8)
    xi_new = np.empty(nk)
    mk_new = np.empty(nk)
    _pair_rows(
        x, v, w, r, inv_m, inv_i, keys, old_keys, old_xi, old_mk, par, group, dt, row, live,
        xi_new, mk_new,
    )  # fmt: skip
    for c in range(nk):
        if not live[c]:
            continue
        i, j = keys[c] // n, keys[c] % n
        en[0] += row[c, _SLIP]
        en[1] += row[c, _STORED]
        f[i, 0] += row[c, _FX]
        f[i, 1] += row[c, _FY]
        f[j, 0] -= row[c, _FX]
        f[j, 1] -= row[c, _FY]
        tq[i] += row[c, _TI]
        tq[j] += row[c, _TJ]
        fd[i, 0] += row[c, _GX]
        fd[i, 1] += row[c, _GY]
        fd[j, 0] -= row[c, _GX]
        fd[j, 1] -= row[c, _GY]
        td[i] += row[c, _DI]
        td[j] += row[c, _DJ]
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
