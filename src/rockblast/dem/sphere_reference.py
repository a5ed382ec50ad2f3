"""NumPy twins of the 3D sphere kernels (rockblast.dem.sphere_kernels): brute-force O(n²)
search and the contact laws applied to all contacts at once. Slow; for the tests that
check the kernels against them (tests/test_dem_spheres.py)."""

from __future__ import annotations

import numpy as np

from rockblast.dem import contact as law
from rockblast.dem.kernels import CT, KN, KT, MU, E
from rockblast.dem.sphere_contact import cross, project_history, tangential_force3


def find_pairs(x, r, active):
    """Sorted keys i·n + j (i < j) of the overlapping active spheres, testing all pairs."""
    n = x.shape[0]
    i, j = np.triu_indices(n, 1)
    d = np.linalg.norm(x[i] - x[j], axis=1)
    ok = (d < r[i] + r[j]) & active[i].astype(bool) & active[j].astype(bool)
    return np.sort(i[ok] * n + j[ok])


def _history(old_keys, old_xi, keys):
    if old_keys.size == 0:
        return np.zeros((keys.size, 3))
    s = np.minimum(np.searchsorted(old_keys, keys), old_keys.size - 1)
    return np.where((old_keys[s] == keys)[:, None], old_xi[s], 0.0)


def _tangent(nn, vrel, s_):
    u = vrel - np.stack(cross(*s_.T, *nn.T), axis=1)
    vn = np.sum(u * nn, axis=1)
    return vn, u - vn[:, None] * nn


def _contacts(nn, delta, vel, half, ai, aj, m_eff, h, p, dt):
    """(F, F_d, τ_i, τ_j, τ_d,i, τ_d,j, new ξ, friction work, stored) of all contacts;
    ``vel``, ``half``: (v_rel, a_i ω_i + a_j ω_j) at the force time and of the drift."""
    vn, vt = _tangent(nn, *vel)
    _, ut = _tangent(nn, *half)
    p = p.T
    cn = law.damping_from_restitution(p[E], m_eff, p[KN])
    fn, dn = law.normal_force(delta, vn, p[KN], cn)
    hp = project_history(*h.T, *nn.T)
    out = tangential_force3(*hp, *(ut * dt).T, *vt.T, p[KT], p[CT] * cn, p[MU], fn)
    ft, xi = np.stack(out[:3], axis=1), np.stack(out[3:6], axis=1)
    fdt = out[7][:, None] * vt
    tq = np.stack(cross(*nn.T, *ft.T), axis=1)
    tqd = np.stack(cross(*nn.T, *fdt.T), axis=1)
    stored = 0.5 * p[KN] * delta**2 + 0.5 * p[KT] * np.sum(xi * xi, axis=1)
    return (
        fn[:, None] * nn + ft,
        dn[:, None] * nn + fdt,
        -ai[:, None] * tq,
        -aj[:, None] * tq,
        -ai[:, None] * tqd,
        -aj[:, None] * tqd,
        xi,
        out[6],
        stored,
    )


def pair_forces(x, v, w, vh, wh, r, inv_m, keys, old_keys, old_xi, par, group, dt):
    """(forces, torques, dashpot forces, dashpot torques (n, 3) each, new ξ (k, 3),
    energy [friction work, stored]) of the pair contacts ``keys``."""
    n = x.shape[0]
    i, j = keys // n, keys % n
    keep = inv_m[i] + inv_m[j] > 0
    out = [np.zeros((n, 3)) for _ in range(4)]
    xi = np.zeros((keys.size, 3))
    i, j, k = i[keep], j[keep], np.flatnonzero(keep)
    d = x[i] - x[j]
    dist = np.linalg.norm(d, axis=1)
    delta = r[i] + r[j] - dist
    ai, aj = r[i] - 0.5 * delta, r[j] - 0.5 * delta
    vel = (v[i] - v[j], ai[:, None] * w[i] + aj[:, None] * w[j])
    half = (vh[i] - vh[j], ai[:, None] * wh[i] + aj[:, None] * wh[j])
    res = _contacts(
        d / dist[:, None],
        delta,
        vel,
        half,
        ai,
        aj,
        1.0 / (inv_m[i] + inv_m[j]),
        _history(old_keys, old_xi, keys[k]),
        par[group[i], group[j]],
        dt,
    )
    f, fd, ti, tj, di, dj, xi[k], slip, stored = res
    for arr, val_i, val_j in (
        (out[0], f, -f),
        (out[1], ti, tj),
        (out[2], fd, -fd),
        (out[3], di, dj),
    ):
        np.add.at(arr, i, val_i)
        np.add.at(arr, j, val_j)
    return (*out, xi, np.array([np.sum(slip), np.sum(stored)]))


def find_plane_contacts(x, r, active, planes):
    """Sorted keys i·n_w + w of the sphere–plane contacts (−r < s < r)."""
    s = np.einsum("iwk,wk->iw", x[:, None, :] - planes.point[None], planes.normal)
    hit = (s > -r[:, None]) & (s < r[:, None]) & active.astype(bool)[:, None]
    ii, ww = np.nonzero(hit)
    return np.sort(ii * planes.n + ww)


def plane_forces(x, v, w, vh, wh, r, inv_m, planes, keys, old_keys, old_xi, par, group, dt):
    """(forces, torques, dashpot forces and torques, ξ, energy) of the plane contacts."""
    n, nw = x.shape[0], planes.n
    i, k = keys // nw, keys % nw
    keep = inv_m[i] > 0
    out = [np.zeros((n, 3)) for _ in range(4)]
    xi = np.zeros((keys.size, 3))
    i, k, c = i[keep], k[keep], np.flatnonzero(keep)
    nn = planes.normal[k]
    delta = r[i] - np.sum(nn * (x[i] - planes.point[k]), axis=1)
    a = r[i] - delta
    vel, half = (v[i], a[:, None] * w[i]), (vh[i], a[:, None] * wh[i])
    res = _contacts(
        nn,
        delta,
        vel,
        half,
        a,
        np.zeros(i.size),
        1.0 / inv_m[i],
        _history(old_keys, old_xi, keys[c]),
        par[group[i], group[i]],
        dt,
    )
    f, fd, ti, _, di, _, xi[c], slip, stored = res
    for arr, val in zip(out, (f, ti, fd, di), strict=True):
        np.add.at(arr, i, val)
    return (*out, xi, np.array([np.sum(slip), np.sum(stored)]))
