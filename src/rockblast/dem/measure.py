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
    i, j, f, p = contact_forces(system)
    inside = np.hypot(*(p - np.asarray(center, float)).T) < radius
    branch = system.state.x[i[inside]] - system.state.x[j[inside]]
    sig = np.einsum("ka,kb->ab", f[inside], branch) / (np.pi * radius**2 * thickness)
    return 0.5 * (sig + sig.T)


def radial_hoop(sigma, center, point):
    """(σ_r, σ_θ) of the tensor ``sigma`` at ``point`` about ``center``."""
    er = np.asarray(point, float) - np.asarray(center, float)
    er /= np.hypot(*er)
    et = np.array([-er[1], er[0]])
    return float(er @ sigma @ er), float(et @ sigma @ et)


__all__ = ["average_stress", "contact_forces", "radial_hoop"]
