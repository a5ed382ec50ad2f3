"""NumPy twins of the DEM kernels (rockblast.dem.kernels): brute-force O(n²) search and
the contact laws applied to all contacts at once. Slow; for the tests that check the
kernels against them (tests/test_dem_kernels.py)."""

from __future__ import annotations

import numpy as np

from rockblast.dem import bond
from rockblast.dem import contact as law
from rockblast.dem.bond_kernels import AREA, COHESION, INERTIA, KN, KS, RBAR, SIGMA_C, TAN_PHI
from rockblast.dem.kernels import CT, ETAR, KT, MU, MUR, E
from rockblast.dem.kernels import KN as KN_C


def find_pairs(x, r, active):
    """Sorted keys i·n + j (i < j) of the overlapping active pairs, by testing all pairs."""
    n = x.shape[0]
    i, j = np.triu_indices(n, 1)
    d = np.hypot(x[i, 0] - x[j, 0], x[i, 1] - x[j, 1])
    ok = (d < r[i] + r[j]) & active[i].astype(bool) & active[j].astype(bool)
    return np.sort(i[ok] * n + j[ok])


def _inertia_term(inv_m, inv_i, r):
    ok = (inv_m > 0) & (inv_i > 0)
    safe = np.where(ok, inv_m + r * r * inv_i, 1.0)
    return np.where(ok, inv_i * inv_m / safe, 0.0)


def _history(old_keys, old_val, keys):
    if old_keys.size == 0:
        return np.zeros(keys.size)
    s = np.minimum(np.searchsorted(old_keys, keys), old_keys.size - 1)
    return np.where(old_keys[s] == keys, old_val[s], 0.0)


def _contacts(n_, t_, delta, vrel, wi, wj, ai, aj, m_eff, i_r, r_eff, xi, mk, par, dt):
    vs = vrel - (ai * wi + aj * wj)[:, None] * t_
    vn, vt = np.sum(vs * n_, axis=1), np.sum(vs * t_, axis=1)
    p = par.T  # par (k, 7): each contact's row of the table
    kn = p[KN_C]
    cn = law.damping_from_restitution(p[E], m_eff, kn)
    fn, dn = law.normal_force(delta, vn, kn, cn)
    ft, xi2, w_t, dtn = law.tangential_force(xi, vt, dt, p[KT], p[CT] * cn, p[MU], fn)
    stored = 0.5 * kn * delta**2 + 0.5 * p[KT] * xi2**2
    mr, mk2 = np.zeros_like(fn), np.zeros_like(fn)
    w_r, dr = np.zeros_like(fn), np.zeros_like(fn)
    roll = (i_r > 0) & (p[MUR] > 0)
    if np.any(roll):
        mur = p[MUR][roll]
        kr = law.rolling_stiffness(kn[roll], mur, r_eff[roll])
        cr = law.rolling_damping(p[ETAR][roll], kr, i_r[roll])
        out = law.rolling_torque(mk[roll], (wi - wj)[roll], dt, kr, cr, mur, r_eff[roll], fn[roll])
        mr[roll], mk2[roll], w_r[roll], dr[roll] = out
        stored[roll] += 0.5 * mk2[roll] ** 2 / kr
    en = np.array([np.sum(w_t + w_r), np.sum(stored)])
    return fn, ft, mr, xi2, mk2, (dn, dtn, dr), en


def _table(par, group, n):
    """The kernels' contact table (G, G, 7) and groups (n,): a plain row (7,) is one group."""
    par = np.asarray(par, float)
    if par.ndim == 1:
        par = par[None, None, :]
    return par, (np.zeros(n, np.int64) if group is None else np.asarray(group, np.int64))


def pair_forces(x, v, w, r, inv_m, inv_i, keys, old_keys, old_xi, old_mk, par, dt, group=None):
    """(forces (n, 2), torques (n,), dashpot forces and torques, ξ, M_k, energy (2,)) of
    the pair contacts ``keys``; ``par`` a row (7,) or the table (G, G, 7) with the discs'
    ``group``."""
    par, group = _table(par, group, x.shape[0])
    n = x.shape[0]
    i, j = keys // n, keys % n
    keep = inv_m[i] + inv_m[j] > 0
    f, tq, fd, td = np.zeros((n, 2)), np.zeros(n), np.zeros((n, 2)), np.zeros(n)
    xi2, mk2 = np.zeros(keys.size), np.zeros(keys.size)
    i, j, k = i[keep], j[keep], np.flatnonzero(keep)
    d = x[i] - x[j]
    dist = np.hypot(d[:, 0], d[:, 1])
    nn = d / dist[:, None]
    tt = np.stack([-nn[:, 1], nn[:, 0]], axis=1)
    delta = r[i] + r[j] - dist
    ai, aj = r[i] - 0.5 * delta, r[j] - 0.5 * delta
    ti = _inertia_term(inv_m[i], inv_i[i], r[i]) + _inertia_term(inv_m[j], inv_i[j], r[j])
    fn, ft, mr, xi2[k], mk2[k], (dn, dtn, dr), en = _contacts(
        nn,
        tt,
        delta,
        v[i] - v[j],
        w[i],
        w[j],
        ai,
        aj,
        1.0 / (inv_m[i] + inv_m[j]),
        np.where(ti > 0, 1.0 / np.where(ti > 0, ti, 1.0), 0.0),
        r[i] * r[j] / (r[i] + r[j]),
        _history(old_keys, old_xi, keys[k]),
        _history(old_keys, old_mk, keys[k]),
        par[group[i], group[j]],
        dt,
    )
    force = fn[:, None] * nn + ft[:, None] * tt
    np.add.at(f, i, force)
    np.add.at(f, j, -force)
    np.add.at(tq, i, -ai * ft + mr)
    np.add.at(tq, j, -aj * ft - mr)
    damp = dn[:, None] * nn + dtn[:, None] * tt
    np.add.at(fd, i, damp)
    np.add.at(fd, j, -damp)
    np.add.at(td, i, -ai * dtn + dr)
    np.add.at(td, j, -aj * dtn - dr)
    return f, tq, fd, td, xi2, mk2, en


def _segments(x, a, b):
    d = b - a
    ll = np.sum(d * d, axis=1)
    q = x[:, None, :] - a[None]
    nrm = np.stack([-d[:, 1], d[:, 0]], axis=1) / np.sqrt(ll)[:, None]
    u = np.sum(q * d[None], axis=2) / ll
    s = np.sum(q * nrm[None], axis=2)
    return u, s, nrm


def find_wall_contacts(x, r, active, walls):
    """Sorted keys i·n_w + w of the disc–wall contacts (kernels.find_wall_contacts)."""
    u, s, _ = _segments(x, walls.a, walls.b)
    seg = (u >= 0) & (u < 1) & (s > -r[:, None]) & (s < r[:, None])
    dc = x[:, None, :] - walls.corner[None]
    near = np.sum(dc * dc, axis=2) < (r**2)[:, None]
    cor = near & (u[:, walls.before] > 1) & (u[:, walls.after] < 0)
    hit = np.hstack([seg, cor]) & active.astype(bool)[:, None]
    ii, ww = np.nonzero(hit)
    return np.sort(ii * walls.n + ww)


def wall_forces(x, v, w, r, inv_m, inv_i, walls, keys, old_keys, old_xi, old_mk, par, dt,
                group=None):  # fmt: skip
    """(forces, torques, dashpot forces and torques, ξ, M_k, energy) of the wall contacts
    (each disc's own row of the table, par[g_i, g_i])."""
    par, group = _table(par, group, x.shape[0])
    n, m = x.shape[0], walls.a.shape[0]
    i, k = keys // walls.n, keys % walls.n
    keep = inv_m[i] > 0
    f, tq, fd, td = np.zeros((n, 2)), np.zeros(n), np.zeros((n, 2)), np.zeros(n)
    xi2, mk2 = np.zeros(keys.size), np.zeros(keys.size)
    i, k, c = i[keep], k[keep], np.flatnonzero(keep)
    nn, delta = np.zeros((i.size, 2)), np.zeros(i.size)
    sg = k < m
    if np.any(sg):
        _, s, nrm = _segments(x[i[sg]], walls.a, walls.b)
        s_own = s[np.arange(sg.sum()), k[sg]]
        nn[sg], delta[sg] = nrm[k[sg]], r[i[sg]] - s_own
    if np.any(~sg):
        d = x[i[~sg]] - walls.corner[k[~sg] - m]
        dist = np.hypot(d[:, 0], d[:, 1])
        nn[~sg], delta[~sg] = d / dist[:, None], r[i[~sg]] - dist
    tt = np.stack([-nn[:, 1], nn[:, 0]], axis=1)
    ti = _inertia_term(inv_m[i], inv_i[i], r[i])
    zero = np.zeros(i.size)
    fn, ft, mr, xi2[c], mk2[c], (dn, dtn, dr), en = _contacts(
        nn,
        tt,
        delta,
        v[i],
        w[i],
        zero,
        r[i] - delta,
        zero,
        1.0 / inv_m[i],
        np.where(ti > 0, 1.0 / np.where(ti > 0, ti, 1.0), 0.0),
        r[i],
        _history(old_keys, old_xi, keys[c]),
        _history(old_keys, old_mk, keys[c]),
        par[group[i], group[i]],
        dt,
    )
    np.add.at(f, i, fn[:, None] * nn + ft[:, None] * tt)
    np.add.at(tq, i, -(r[i] - delta) * ft + mr)
    np.add.at(fd, i, dn[:, None] * nn + dtn[:, None] * tt)
    np.add.at(td, i, -(r[i] - delta) * dtn + dr)
    return f, tq, fd, td, xi2, mk2, en


def bond_forces(x, v, w, r, pair, force, geo, strength, dt):
    """NumPy twin of rockblast.dem.bond_kernels.bond_forces: (forces, torques, new bond
    forces (n_b, 3), states, energy (stored, released))."""
    n = x.shape[0]
    i, j = pair[:, 0], pair[:, 1]
    d = x[i] - x[j]
    dist = np.hypot(d[:, 0], d[:, 1])
    nn = d / dist[:, None]
    tt = np.stack([-nn[:, 1], nn[:, 0]], axis=1)
    delta = r[i] + r[j] - dist
    ai, aj = r[i] - 0.5 * delta, r[j] - 0.5 * delta
    rel = v[i] - v[j] - (ai * w[i] + aj * w[j])[:, None] * tt
    g = geo.T
    fn, fs, mb = bond.bond_update(
        force[:, 0], force[:, 1], force[:, 2], np.sum(rel * nn, axis=1),
        np.sum(rel * tt, axis=1), w[i] - w[j], dt, g[KN], g[KS], g[AREA], g[INERTIA],
    )  # fmt: skip
    smax, tmax, sig = bond.bond_stresses(fn, fs, mb, g[RBAR], g[AREA], g[INERTIA])
    s = strength.T
    state = bond.bond_state(smax, tmax, sig, s[SIGMA_C], s[COHESION], s[TAN_PHI])
    energy = bond.bond_energy(fn, fs, mb, g[KN], g[KS], g[AREA], g[INERTIA])
    ok = state == bond.INTACT
    force_i = (-fn[:, None] * nn + fs[:, None] * tt)[ok]
    f, tq = np.zeros((n, 2)), np.zeros(n)
    np.add.at(f, i[ok], force_i)
    np.add.at(f, j[ok], -force_i)
    np.add.at(tq, i[ok], (-ai * fs + mb)[ok])
    np.add.at(tq, j[ok], (-aj * fs - mb)[ok])
    en = np.array([np.sum(energy[ok]), np.sum(energy[~ok])])
    return f, tq, np.column_stack([fn, fs, mb]), state, en


def local_damping_forces(f, tq, v, w, mass, moving, rotating, g, alpha):
    """NumPy twin of bond_kernels.local_damping_forces: the damping forces and torques."""
    fd = bond.local_damping(f + mass[:, None] * g[None, :], v, alpha) * moving[:, None]
    td = bond.local_damping(tq, w, alpha) * (moving & rotating)
    return fd, td


def opened_energy(old_keys, old_xi, keys, par, group, div, wall):
    """NumPy twin of bond_loop.opened_energy: ½ Σ k_t ξ² of the old contacts not in
    ``keys``."""
    gone = ~np.isin(old_keys, keys)
    i = old_keys[gone] // div
    j = i if wall else old_keys[gone] % div
    kt = par[group[i], group[j], 1]
    return 0.5 * float(np.sum(kt * old_xi[gone] ** 2))
