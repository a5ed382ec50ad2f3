"""NumPy twins of the 3D sphere kernels (rockblast.dem.sphere_kernels): brute-force O(n²)
search and the contact laws applied to all contacts at once. Slow; for the tests that
check the kernels against them (tests/test_dem_spheres.py)."""

from __future__ import annotations

import numpy as np

from rockblast.dem import contact as law
from rockblast.dem.kernels import CT, ETAR, KN, KT, MU, MUR, E
from rockblast.dem.reference import _inertia_term
from rockblast.dem.sphere_contact import cross, project_history, rolling_torque3, tangential_force3


def find_pairs(x, r, active):
    """Sorted keys i·n + j (i < j) of the overlapping active spheres, testing all pairs."""
    n = x.shape[0]
    i, j = np.triu_indices(n, 1)
    d = np.linalg.norm(x[i] - x[j], axis=1)
    ok = (d < r[i] + r[j]) & active[i].astype(bool) & active[j].astype(bool)
    return np.sort(i[ok] * n + j[ok])


def _history(old_keys, old_h, keys):
    if old_keys.size == 0:
        return np.zeros((keys.size, 6))
    s = np.minimum(np.searchsorted(old_keys, keys), old_keys.size - 1)
    return np.where((old_keys[s] == keys)[:, None], old_h[s], 0.0)


def _in_plane(nn, a):
    return a - np.sum(a * nn, axis=1)[:, None] * nn


def _rolling(nn, fn, wr, whr, i_r, r_eff, mk, p, dt):
    """(torque on i, its dashpot part, new M_k, work, stored) of the rolling resistance."""
    k = fn.size
    m, md, mk2 = np.zeros((k, 3)), np.zeros((k, 3)), np.zeros((k, 3))
    work, stored = np.zeros(k), np.zeros(k)
    on = (p[MUR] > 0) & (i_r > 0)
    if np.any(on):
        n_ = nn[on]
        kr = law.rolling_stiffness(p[KN][on], p[MUR][on], r_eff[on])
        cr = law.rolling_damping(p[ETAR][on], kr, i_r[on])
        m0 = project_history(*mk[on].T, *n_.T)
        w_ = _in_plane(n_, wr[on])
        dth = _in_plane(n_, whr[on]) * dt
        out = rolling_torque3(*m0, *dth.T, *w_.T, kr, cr, p[MUR][on], r_eff[on], fn[on])
        m[on] = np.stack(out[:3], axis=1)
        mk2[on] = np.stack(out[3:6], axis=1)
        md[on] = out[7][:, None] * w_
        work[on] = out[6]
        stored[on] = 0.5 * np.sum(mk2[on] ** 2, axis=1) / kr
    return m, md, mk2, work, stored


def _tangent(nn, vrel, s_):
    u = vrel - np.stack(cross(*s_.T, *nn.T), axis=1)
    vn = np.sum(u * nn, axis=1)
    return vn, u - vn[:, None] * nn


def _contacts(nn, delta, vel, half, ai, aj, m_eff, i_r, r_eff, h, p, dt):
    """(F, F_d, τ_i, τ_j, τ_d,i, τ_d,j, new history (k, 6), work, stored) of all contacts;
    ``vel``, ``half``: (v_rel, a_i ω_i + a_j ω_j, ω_i − ω_j) at the force time and of the
    drift."""
    vn, vt = _tangent(nn, *vel[:2])
    _, ut = _tangent(nn, *half[:2])
    p = p.T
    cn = law.damping_from_restitution(p[E], m_eff, p[KN])
    fn, dn = law.normal_force(delta, vn, p[KN], cn)
    hp = project_history(*h[:, :3].T, *nn.T)
    out = tangential_force3(*hp, *(ut * dt).T, *vt.T, p[KT], p[CT] * cn, p[MU], fn)
    ft, xi = np.stack(out[:3], axis=1), np.stack(out[3:6], axis=1)
    fdt = out[7][:, None] * vt
    tq = np.stack(cross(*nn.T, *ft.T), axis=1)
    tqd = np.stack(cross(*nn.T, *fdt.T), axis=1)
    stored = 0.5 * p[KN] * delta**2 + 0.5 * p[KT] * np.sum(xi * xi, axis=1)
    m, md, mk2, w_r, s_r = _rolling(nn, fn, vel[2], half[2], i_r, r_eff, h[:, 3:], p, dt)
    return (
        fn[:, None] * nn + ft,
        dn[:, None] * nn + fdt,
        -ai[:, None] * tq + m,
        -aj[:, None] * tq - m,
        -ai[:, None] * tqd + md,
        -aj[:, None] * tqd - md,
        np.hstack([xi, mk2]),
        out[6] + w_r,
        stored + s_r,
    )


def pair_forces(x, v, w, vh, wh, r, inv_m, inv_i, keys, old_keys, old_h, par, group, dt):
    """(forces, torques, dashpot forces, dashpot torques (n, 3) each, new history (k, 6),
    energy [friction and rolling work, stored]) of the pair contacts ``keys``."""
    n = x.shape[0]
    i, j = keys // n, keys % n
    keep = inv_m[i] + inv_m[j] > 0
    out = [np.zeros((n, 3)) for _ in range(4)]
    hist = np.zeros((keys.size, 6))
    i, j, k = i[keep], j[keep], np.flatnonzero(keep)
    d = x[i] - x[j]
    dist = np.linalg.norm(d, axis=1)
    delta = r[i] + r[j] - dist
    ai, aj = r[i] - 0.5 * delta, r[j] - 0.5 * delta
    vel = (v[i] - v[j], ai[:, None] * w[i] + aj[:, None] * w[j], w[i] - w[j])
    half = (vh[i] - vh[j], ai[:, None] * wh[i] + aj[:, None] * wh[j], wh[i] - wh[j])
    ti = _inertia_term(inv_m[i], inv_i[i], r[i]) + _inertia_term(inv_m[j], inv_i[j], r[j])
    i_r = np.where(ti > 0, 1.0 / np.where(ti > 0, ti, 1.0), 0.0)
    m_eff, r_eff = 1.0 / (inv_m[i] + inv_m[j]), r[i] * r[j] / (r[i] + r[j])
    h = _history(old_keys, old_h, keys[k])
    res = _contacts(d / dist[:, None], delta, vel, half, ai, aj, m_eff, i_r, r_eff, h,
                    par[group[i], group[j]], dt)  # fmt: skip
    f, fd, ti, tj, di, dj, hist[k], work, stored = res
    for arr, val_i, val_j in ((out[0], f, -f), (out[1], ti, tj), (out[2], fd, -fd),
                              (out[3], di, dj)):  # fmt: skip
        np.add.at(arr, i, val_i)
        np.add.at(arr, j, val_j)
    return (*out, hist, np.array([np.sum(work), np.sum(stored)]))


def find_plane_contacts(x, r, active, planes):
    """Sorted keys i·n_w + w of the sphere–plane contacts (−r < s < r)."""
    s = np.einsum("iwk,wk->iw", x[:, None, :] - planes.point[None], planes.normal)
    hit = (s > -r[:, None]) & (s < r[:, None]) & active.astype(bool)[:, None]
    ii, ww = np.nonzero(hit)
    return np.sort(ii * planes.n + ww)


def plane_forces(x, v, w, vh, wh, r, inv_m, inv_i, planes, keys, old_keys, old_h, par, group,
                 dt):  # fmt: skip
    """(forces, torques, dashpot forces and torques, history, energy) of the plane
    contacts."""
    n, nw = x.shape[0], planes.n
    i, k = keys // nw, keys % nw
    keep = inv_m[i] > 0
    out = [np.zeros((n, 3)) for _ in range(4)]
    hist = np.zeros((keys.size, 6))
    i, k, c = i[keep], k[keep], np.flatnonzero(keep)
    nn = planes.normal[k]
    delta = r[i] - np.sum(nn * (x[i] - planes.point[k]), axis=1)
    a = r[i] - delta
    vel, half = (v[i], a[:, None] * w[i], w[i]), (vh[i], a[:, None] * wh[i], wh[i])
    ti = _inertia_term(inv_m[i], inv_i[i], r[i])
    i_r = np.where(ti > 0, 1.0 / np.where(ti > 0, ti, 1.0), 0.0)
    h = _history(old_keys, old_h, keys[c])
    res = _contacts(nn, delta, vel, half, a, np.zeros(i.size), 1.0 / inv_m[i], i_r, r[i], h,
                    par[group[i], group[i]], dt)  # fmt: skip
    f, fd, ti, _, di, _, hist[c], work, stored = res
    for arr, val in zip(out, (f, ti, fd, di), strict=True):
        np.add.at(arr, i, val)
    return (*out, hist, np.array([np.sum(work), np.sum(stored)]))
