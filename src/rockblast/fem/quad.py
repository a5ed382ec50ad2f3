"""4-node plane-strain quadrilateral, one-point (uniform-strain) integration.

Flanagan & Belytschko (1981, IJNME 17:679) for counter-clockwise nodes 0…3:

    A = ½[(x₂ − x₀)(y₃ − y₁) + (x₁ − x₃)(y₂ − y₀)]          (exact area)
    b_xa = ∂A/∂x_a / A = [y₁ − y₃, y₂ − y₀, y₃ − y₁, y₀ − y₂]/(2A)
    b_ya = ∂A/∂y_a / A = [x₃ − x₁, x₀ − x₂, x₁ − x₃, x₂ − x₀]/(2A)

(the mean shape-function gradients, exact for any affine field). Velocity gradient
L_ij = Σ_a v_ia b_ja; internal force f_ia = −A σ_ij b_ja (per unit thickness; σzz acts
only through the constitutive law, plane strain D_zz = 0).

Hourglass: base vector h = (1, −1, 1, −1) (the ξη mode), FB's γ_a = ¼[h_a − (h·x_i) b_ia]
(orthogonal to every affine field, so the patch test is passed), hourglass rate
q̇_i = γ·v_i, nodal force −Q_i γ_a. Viscous form Q_i = 4κ ρ c_p √A q̇_i (LS-DYNA's
a_h = κρc·l/4 scaled to γ = h/4); stiffness form Q̇_i = κ ρc_p² A (b:b) q̇_i integrated in
time (an elastic hourglass resistance of the element's P-wave modulus, scaled by κ).
The hourglass work ½(Qⁿ + Qⁿ⁺¹)·q̇ dt is accumulated (the forces at tⁿ and tⁿ⁺¹ both act
over the step, as for the stress work).
"""

from __future__ import annotations

import math

import numpy as np
from numba import get_num_threads, njit, prange

H_QUAD = np.array([1.0, -1.0, 1.0, -1.0])
HG_NONE, HG_VISCOUS, HG_STIFFNESS = 0, 1, 2


@njit(cache=True, inline="always")
def chunk_bounds(k, nchunk, n):
    """Range of items of chunk k when n items are split into nchunk contiguous chunks."""
    return k * n // nchunk, (k + 1) * n // nchunk


def n_chunks(n: int) -> int:
    """Chunks of a parallel element loop (several per thread, for load balance); the
    results do not depend on it (every element is computed on its own)."""
    return max(1, min(int(n), 8 * get_num_threads()))


@njit(cache=True, inline="always")
def quad_geometry(xe, b):
    """Area A and mean gradients b (4, 2) of the quad with nodes xe (4, 2)."""
    b[0, 0] = xe[1, 1] - xe[3, 1]
    b[1, 0] = xe[2, 1] - xe[0, 1]
    b[2, 0] = xe[3, 1] - xe[1, 1]
    b[3, 0] = xe[0, 1] - xe[2, 1]
    b[0, 1] = xe[3, 0] - xe[1, 0]
    b[1, 1] = xe[0, 0] - xe[2, 0]
    b[2, 1] = xe[1, 0] - xe[3, 0]
    b[3, 1] = xe[2, 0] - xe[0, 0]
    area = 0.5 * (
        (xe[2, 0] - xe[0, 0]) * (xe[3, 1] - xe[1, 1])
        + (xe[1, 0] - xe[3, 0]) * (xe[2, 1] - xe[0, 1])
    )
    f = 0.5 / area
    for a in range(4):
        b[a, 0] *= f
        b[a, 1] *= f
    return area


@njit(parallel=True, cache=True, error_model="numpy")
def quad_kinematics(x, v, conn, dt, rate, spin, vol_new, vol_mid, lmid, nch, axi):
    """Strain rate D and spin Ω (Voigt rows) from v½ at the mid-step geometry
    x − ½dt·v; volume at mid-step and at xⁿ⁺¹ (area, or r_c·area per radian if axi) and
    the length √A at mid-step. Axisymmetric (x = r, y = z): D_θθ = v̄_r/r_c in the zz
    slot, r_c and v̄_r the nodal means. b at xⁿ⁺¹ is not kept: the force pass computes it
    again from the same positions (bit for bit the same numbers), which saves 8·nen·dim
    bytes per element for the cost of one more geometry evaluation."""
    ne = conn.shape[0]
    for k in prange(nch):
        xe = np.empty((4, 2))
        bm = np.empty((4, 2))
        lo, hi = chunk_bounds(k, nch, ne)
        for e in range(lo, hi):
            for a in range(4):
                n = conn[e, a]
                for i in range(2):
                    xe[a, i] = x[n, i] - 0.5 * dt * v[n, i]
            am = quad_geometry(xe, bm)
            lmid[e] = math.sqrt(am)
            rc = 0.25 * (xe[0, 0] + xe[1, 0] + xe[2, 0] + xe[3, 0])
            vol_mid[e] = rc * am if axi else am
            l00 = 0.0
            l01 = 0.0
            l10 = 0.0
            l11 = 0.0
            for a in range(4):
                n = conn[e, a]
                l00 += v[n, 0] * bm[a, 0]
                l01 += v[n, 0] * bm[a, 1]
                l10 += v[n, 1] * bm[a, 0]
                l11 += v[n, 1] * bm[a, 1]
                xe[a, 0] = x[n, 0]
                xe[a, 1] = x[n, 1]
            rate[e, 0] = l00
            rate[e, 1] = l11
            rate[e, 2] = 0.0
            if axi:
                vr = 0.0
                for a in range(4):
                    vr += 0.25 * v[conn[e, a], 0]
                rate[e, 2] = vr / rc
            rate[e, 3] = 0.5 * (l01 + l10)
            rate[e, 4] = 0.0
            rate[e, 5] = 0.0
            spin[e, 0] = 0.5 * (l01 - l10)
            spin[e, 1] = 0.0
            spin[e, 2] = 0.0
            an = quad_geometry(xe, bm)
            rn = 0.25 * (xe[0, 0] + xe[1, 0] + xe[2, 0] + xe[3, 0])
            vol_new[e] = rn * an if axi else an


@njit(parallel=True, cache=True, error_model="numpy")
def quad_forces(
    x, v, conn, sig, vol, rho, cp, alive, hg_mode, hg_coef, dt, q_hg, e_hg, fe, bb_out, nch, axi
):
    """Element nodal forces fe (nelem, 4, 2): −V σ·b plus FB hourglass forces (module
    docstring), and if axi the hoop term −σ_θθ A/4 on each node's r component;
    q_hg (nelem, 2, 1) the hourglass generalised forces, e_hg their work; bb_out the
    b:b of each live element at xⁿ⁺¹ (the stable step's element length)."""
    ne = conn.shape[0]
    for k in prange(nch):
        gam = np.empty(4)
        xe = np.empty((4, 2))
        b = np.empty((4, 2))
        lo, hi = chunk_bounds(k, nch, ne)
        for e in range(lo, hi):
            if not alive[e]:
                for a in range(4):
                    fe[e, a, 0] = 0.0
                    fe[e, a, 1] = 0.0
                continue
            V = vol[e]
            A = V
            for a in range(4):
                n = conn[e, a]
                xe[a, 0] = x[n, 0]
                xe[a, 1] = x[n, 1]
            quad_geometry(xe, b)
            s2 = 0.0
            for a in range(4):
                s2 += b[a, 0] * b[a, 0]
                s2 += b[a, 1] * b[a, 1]
            bb_out[e] = s2
            s = sig[e]
            if axi:
                A = V / (
                    0.25
                    * (x[conn[e, 0], 0] + x[conn[e, 1], 0] + x[conn[e, 2], 0] + x[conn[e, 3], 0])
                )
            for a in range(4):
                fe[e, a, 0] = -V * (s[0] * b[a, 0] + s[3] * b[a, 1])
                fe[e, a, 1] = -V * (s[3] * b[a, 0] + s[1] * b[a, 1])
                if axi:
                    fe[e, a, 0] -= 0.25 * s[2] * A
            if hg_mode == HG_NONE:
                continue
            hx = 0.0
            hy = 0.0
            for a in range(4):
                n = conn[e, a]
                hx += H_QUAD[a] * x[n, 0]
                hy += H_QUAD[a] * x[n, 1]
            bb = 0.0
            for a in range(4):
                gam[a] = 0.25 * (H_QUAD[a] - hx * b[a, 0] - hy * b[a, 1])
                bb += b[a, 0] * b[a, 0] + b[a, 1] * b[a, 1]
            for i in range(2):
                qd = 0.0
                for a in range(4):
                    qd += gam[a] * v[conn[e, a], i]
                q_old = q_hg[e, i, 0]
                if hg_mode == HG_VISCOUS:
                    q_new = 4.0 * hg_coef * rho[e] * cp[e] * V / math.sqrt(A) * qd
                else:
                    q_new = q_old + dt * hg_coef * rho[e] * cp[e] * cp[e] * V * bb * qd
                e_hg[e] += dt * 0.5 * (q_old + q_new) * qd
                q_hg[e, i, 0] = q_new
                for a in range(4):
                    fe[e, a, i] -= q_new * gam[a]


# ---------------------------------------------------------------------- NumPy twins
def quad_geometry_numpy(xe):
    """Twin of :func:`quad_geometry` for (nelem, 4, 2) nodes: (A, b)."""
    x, y = xe[..., 0], xe[..., 1]
    area = 0.5 * (
        (x[:, 2] - x[:, 0]) * (y[:, 3] - y[:, 1]) + (x[:, 1] - x[:, 3]) * (y[:, 2] - y[:, 0])
    )
    bx = np.stack(
        [y[:, 1] - y[:, 3], y[:, 2] - y[:, 0], y[:, 3] - y[:, 1], y[:, 0] - y[:, 2]], axis=1
    )
    by = np.stack(
        [x[:, 3] - x[:, 1], x[:, 0] - x[:, 2], x[:, 1] - x[:, 3], x[:, 2] - x[:, 0]], axis=1
    )
    return area, np.stack([bx, by], axis=2) / (2.0 * area[:, None, None])


def quad_kinematics_numpy(x, v, conn, dt, axi=False):
    """Twin of :func:`quad_kinematics`: (rate, spin, vol_new, vol_mid, lmid, bmat), with b
    at xⁿ⁺¹ (bmat) for :func:`quad_forces_numpy` (the compiled force pass computes it)."""
    xe, ve = x[conn], v[conn]
    xm = xe - 0.5 * dt * ve
    a_mid, bm = quad_geometry_numpy(xm)
    L = np.einsum("eai,eaj->eij", ve, bm)
    rate = np.zeros((conn.shape[0], 6))
    spin = np.zeros((conn.shape[0], 3))
    rate[:, 0], rate[:, 1] = L[:, 0, 0], L[:, 1, 1]
    rate[:, 3] = 0.5 * (L[:, 0, 1] + L[:, 1, 0])
    spin[:, 0] = 0.5 * (L[:, 0, 1] - L[:, 1, 0])
    a_new, bmat = quad_geometry_numpy(xe)
    rc_mid, rc_new = xm[..., 0].mean(axis=1), xe[..., 0].mean(axis=1)
    if axi:
        rate[:, 2] = ve[..., 0].mean(axis=1) / rc_mid
        return rate, spin, rc_new * a_new, rc_mid * a_mid, np.sqrt(a_mid), bmat
    return rate, spin, a_new, a_mid, np.sqrt(a_mid), bmat


def quad_forces_numpy(
    x, v, conn, sig, vol, bmat, rho, cp, alive, hg_mode, hg_coef, dt, q_hg, e_hg, axi=False
):
    """Twin of :func:`quad_forces`: (fe, q_hg_new, e_hg_new), given b at xⁿ⁺¹ (the compiled
    pass's bb_out is Σ b²)."""
    s = np.zeros((conn.shape[0], 2, 2))
    s[:, 0, 0], s[:, 1, 1], s[:, 0, 1], s[:, 1, 0] = sig[:, 0], sig[:, 1], sig[:, 3], sig[:, 3]
    fe = -vol[:, None, None] * np.einsum("eij,eaj->eai", s, bmat)
    area = vol / x[conn][..., 0].mean(axis=1) if axi else vol
    if axi:
        fe[:, :, 0] -= 0.25 * (sig[:, 2] * area)[:, None]
    q_new, e_new = q_hg.copy(), e_hg.copy()
    if hg_mode != HG_NONE:
        hxi = np.einsum("a,eai->ei", H_QUAD, x[conn])
        gam = 0.25 * (H_QUAD[None, :] - np.einsum("ei,eai->ea", hxi, bmat))
        qd = np.einsum("ea,eai->ei", gam, v[conn])
        bb = np.einsum("eai,eai->e", bmat, bmat)
        if hg_mode == HG_VISCOUS:
            q_new[:, :, 0] = (4.0 * hg_coef * rho * cp * vol / np.sqrt(area))[:, None] * qd
        else:
            q_new[:, :, 0] = q_hg[:, :, 0] + (dt * hg_coef * rho * cp**2 * vol * bb)[:, None] * qd
        e_new += dt * np.sum(0.5 * (q_hg[:, :, 0] + q_new[:, :, 0]) * qd, axis=1)
        fe -= np.einsum("ei,ea->eai", q_new[:, :, 0], gam)
    dead = ~np.asarray(alive, dtype=bool)
    fe[dead] = 0.0
    q_new[dead] = q_hg[dead]
    e_new[dead] = e_hg[dead]
    return fe, q_new, e_new
