"""Average stress in a measuring circle of a bonded DEM model (docs/dem.md, "Blast
loading").

The average stress of the contacts and bonds whose contact point lies in a circle of
radius R (area A = πR², thickness t):

    σ̄ = (1/(A t)) Σ_c F_c ⊗ l_c,   l_c = x_i − x_j,

F_c the force on disc i from disc j (contact: k_n δ n − k_t ξ t; parallel bond:
−F̄n n + F̄s t, F̄n tension-positive; rockblast.dem.kernels and bond_kernels for the
geometry), compression positive (Christoffersen, Mehrabadi & Nemat-Nasser 1981, J. Appl.
Mech. 48:339–344; PFC's measurement circle, Itasca PFC 5.0 documentation, counts the
discs whose centres lie inside and scales by the solid fraction instead: ASSUMED
equivalent for a circle several discs wide). Returned symmetrised. Uses the system's last
force phase (its contact list and springs) and the current positions.
"""

from __future__ import annotations

import numpy as np


def _branch(x, i, j):
    d = x[i] - x[j]
    dist = np.hypot(d[:, 0], d[:, 1])
    return d, d / dist[:, None], dist


def contact_forces(system):
    """(i, j, F on i (k, 2), contact point (k, 2)) of the contacts and bonds."""
    s, n = system.state, system.state.n
    x, r = s.x, s.r
    keys = system.pairs
    i, j = keys // n, keys % n
    _, nv, dist = _branch(x, i, j)
    delta = r[i] + r[j] - dist
    tv = np.column_stack([-nv[:, 1], nv[:, 0]])
    if len(getattr(system, "groups", ())) > 1:  # a layered rock: each pair's own row
        row = system._par[s.group[i], s.group[j]]
        kn, kt = row[:, 0], row[:, 1]
    else:
        kn, kt = system.params.kn, system.params.kn * system.params.kt_ratio
    f = (kn * delta)[:, None] * nv - (kt * system.pair_xi)[:, None] * tv
    point = x[j] + (r[j] - 0.5 * delta)[:, None] * nv
    out_i, out_j, out_f, out_p = [i], [j], [f], [point]
    b = getattr(system, "bonds", None)
    if b is not None and b.n:
        bi, bj = b.pair[:, 0], b.pair[:, 1]
        _, bn, bd = _branch(x, bi, bj)
        bt = np.column_stack([-bn[:, 1], bn[:, 0]])
        bf = -b.force[:, 0:1] * bn + b.force[:, 1:2] * bt
        bdelta = r[bi] + r[bj] - bd
        out_i.append(bi)
        out_j.append(bj)
        out_f.append(bf)
        out_p.append(x[bj] + (r[bj] - 0.5 * bdelta)[:, None] * bn)
    return (np.concatenate(out_i), np.concatenate(out_j), np.vstack(out_f), np.vstack(out_p))


def average_stress(system, center, radius, thickness=1.0) -> np.ndarray:
    """σ̄ (2, 2), compression positive, in the circle (module docstring)."""
    return average_stresses(system, [center], radius, thickness)[0]


def average_stresses(system, centers, radius, thickness=1.0) -> np.ndarray:
    """σ̄ (k, 2, 2) in circles of one ``radius`` at ``centers`` (k, 2), the forces
    gathered once."""
    i, j, f, p = contact_forces(system)
    fl = f[:, :, None] * (system.state.x[i] - system.state.x[j])[:, None, :]  # (c, 2, 2)
    out = []
    for c in np.asarray(centers, float).reshape(-1, 2):
        inside = np.hypot(*(p - c).T) < radius
        sig = fl[inside].sum(axis=0) / (np.pi * radius**2 * thickness)
        out.append(0.5 * (sig + sig.T))
    return np.array(out)


def ring_stress(system, center, r_in, r_out, thickness=1.0):
    """Ring averages (σ_r, σ_θ) of the contacts and bonds whose contact point lies at
    r_in ≤ |p − c| < r_out: Σ (F·e)(l·e)/(A t) with e = e_r, e_θ at each contact point,
    A = π(r_out² − r_in²) (the measuring circle's formula, each contact in its own polar
    frame: the axisymmetric field of one hole averaged over every angle)."""
    i, j, f, p = contact_forces(system)
    rel = p - np.asarray(center, float)
    dist = np.hypot(rel[:, 0], rel[:, 1])
    ok = (dist >= r_in) & (dist < r_out)
    er = rel[ok] / dist[ok, None]
    et = np.column_stack([-er[:, 1], er[:, 0]])
    fk, lk = f[ok], system.state.x[i[ok]] - system.state.x[j[ok]]
    area = np.pi * (r_out**2 - r_in**2) * thickness
    sr = np.sum(np.sum(fk * er, 1) * np.sum(lk * er, 1)) / area
    st = np.sum(np.sum(fk * et, 1) * np.sum(lk * et, 1)) / area
    return float(sr), float(st)


def radial_hoop(sigma, center, point):
    """(σ_r, σ_θ) of the tensor ``sigma`` at ``point`` about ``center``."""
    er = np.asarray(point, float) - np.asarray(center, float)
    er /= np.hypot(*er)
    et = np.array([-er[1], er[0]])
    return float(er @ sigma @ er), float(et @ sigma @ et)


__all__ = ["average_stress", "average_stresses", "contact_forces", "radial_hoop", "ring_stress"]
