"""8-node hexahedron, one-point (uniform-strain) integration.

Flanagan & Belytschko (1981, IJNME 17:679): the mean gradients are the derivatives of
the exact volume of the trilinear element, b_ia = (∂V/∂x_ia)/V, with the closed form
(1-based nodes, node 1)

    12 ∂V/∂x₁ = y₂[(z₆ − z₃) − (z₄ − z₅)] + y₃(z₂ − z₄) + y₄[(z₃ − z₈) − (z₅ − z₂)]
               + y₅[(z₈ − z₆) − (z₂ − z₄)] + y₆(z₅ − z₂) + y₈(z₄ − z₅)

and the other nodes by relabelling with a rotation of the cube that takes node 1 to
them (``PERM``); y and z components by cycling (x, y, z). V is linear in each coordinate
set, so V = Σ_a x_a ∂V/∂x_a. L_ij = Σ_a v_ia b_ja, f_ia = −V σ_ij b_ja.

Hourglass: the four base vectors Γ_α = (ηζ, ζξ, ξη, ξηζ) at the nodes,
γ_αa = ⅛[Γ_αa − (Γ_α·x_i) b_ia], q̇_iα = γ_α·v_i, nodal force −Σ_α Q_iα γ_αa; viscous
Q = 16κ ρ c_p V^⅔ q̇ (LS-DYNA's a_h = κρcV^⅔/4 with Γ = 8γ), stiffness
Q̇ = κ ρc_p² V (b:b) q̇, as for the quad (rockblast.fem.quad).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from rockblast.fem.mesh import HEX_NAT
from rockblast.fem.quad import HG_NONE, HG_VISCOUS, chunk_bounds

PERM = np.array(
    [
        [0, 1, 2, 3, 4, 5, 6, 7],
        [1, 0, 4, 5, 2, 3, 7, 6],
        [2, 3, 0, 1, 6, 7, 4, 5],
        [3, 2, 6, 7, 0, 1, 5, 4],
        [4, 5, 1, 0, 7, 6, 2, 3],
        [5, 4, 7, 6, 1, 0, 3, 2],
        [6, 7, 3, 2, 5, 4, 0, 1],
        [7, 6, 5, 4, 3, 2, 1, 0],
    ],
    dtype=np.int64,
)
GAMMA_HEX = np.ascontiguousarray(
    np.stack(
        [
            HEX_NAT[:, 1] * HEX_NAT[:, 2],
            HEX_NAT[:, 2] * HEX_NAT[:, 0],
            HEX_NAT[:, 0] * HEX_NAT[:, 1],
            HEX_NAT[:, 0] * HEX_NAT[:, 1] * HEX_NAT[:, 2],
        ]
    )
)


@njit(cache=True, inline="always")
def _dvdx(y, z, p):
    """12 ∂V/∂x at the node p[0] (module docstring), from the y and z coordinates."""
    return (
        y[p[1]] * ((z[p[5]] - z[p[2]]) - (z[p[3]] - z[p[4]]))
        + y[p[2]] * (z[p[1]] - z[p[3]])
        + y[p[3]] * ((z[p[2]] - z[p[7]]) - (z[p[4]] - z[p[1]]))
        + y[p[4]] * ((z[p[7]] - z[p[5]]) - (z[p[1]] - z[p[3]]))
        + y[p[5]] * (z[p[4]] - z[p[1]])
        + y[p[7]] * (z[p[3]] - z[p[4]])
    )


@njit(cache=True, inline="always")
def hex_geometry(xe, b):
    """Volume V and mean gradients b (8, 3) of the hex with nodes xe (8, 3)."""
    X = xe[:, 0]
    Y = xe[:, 1]
    Z = xe[:, 2]
    vol = 0.0
    for a in range(8):
        p = PERM[a]
        b[a, 0] = _dvdx(Y, Z, p) / 12.0
        b[a, 1] = _dvdx(Z, X, p) / 12.0
        b[a, 2] = _dvdx(X, Y, p) / 12.0
        vol += X[a] * b[a, 0]
    f = 1.0 / vol
    for a in range(8):
        for i in range(3):
            b[a, i] *= f
    return vol


@njit(parallel=True, cache=True, error_model="numpy")
def hex_kinematics(x, v, conn, dt, rate, spin, vol_new, vol_mid, lmid, nch, axi):
    """D, Ω from v½ at the mid-step geometry; volumes at mid-step and xⁿ⁺¹, the length
    V^⅓ at mid-step (``axi`` unused: the signature of quad_kinematics). b at xⁿ⁺¹ is not
    kept: the force pass computes it again from the same positions (192 bytes an element
    saved, quad_kinematics says why)."""
    ne = conn.shape[0]
    for k in prange(nch):
        xe = np.empty((8, 3))
        bm = np.empty((8, 3))
        L = np.empty((3, 3))
        lo, hi = chunk_bounds(k, nch, ne)
        for e in range(lo, hi):
            for a in range(8):
                n = conn[e, a]
                for i in range(3):
                    xe[a, i] = x[n, i] - 0.5 * dt * v[n, i]
            vol_mid[e] = hex_geometry(xe, bm)
            lmid[e] = vol_mid[e] ** (1.0 / 3.0)
            L[:] = 0.0
            for a in range(8):
                n = conn[e, a]
                for i in range(3):
                    for j in range(3):
                        L[i, j] += v[n, i] * bm[a, j]
                    xe[a, i] = x[n, i]
            rate[e, 0] = L[0, 0]
            rate[e, 1] = L[1, 1]
            rate[e, 2] = L[2, 2]
            rate[e, 3] = 0.5 * (L[0, 1] + L[1, 0])
            rate[e, 4] = 0.5 * (L[1, 2] + L[2, 1])
            rate[e, 5] = 0.5 * (L[2, 0] + L[0, 2])
            spin[e, 0] = 0.5 * (L[0, 1] - L[1, 0])
            spin[e, 1] = 0.5 * (L[1, 2] - L[2, 1])
            spin[e, 2] = 0.5 * (L[2, 0] - L[0, 2])
            vol_new[e] = hex_geometry(xe, bm)


@njit(parallel=True, cache=True, error_model="numpy")
def hex_forces(
    x, v, conn, sig, vol, rho, cp, alive, hg_mode, hg_coef, dt, q_hg, e_hg, fe, bb_out, nch, axi
):
    """Element nodal forces fe (nelem, 8, 3): −V σ·b plus the FB hourglass forces;
    q_hg (nelem, 3, 4) the hourglass generalised forces, e_hg their work; bb_out the b:b
    of each live element at xⁿ⁺¹ (the stable step's element length)."""
    ne = conn.shape[0]
    for k in prange(nch):
        gam = np.empty((4, 8))
        hxi = np.empty((4, 3))
        xe = np.empty((8, 3))
        b = np.empty((8, 3))
        lo, hi = chunk_bounds(k, nch, ne)
        for e in range(lo, hi):
            if not alive[e]:
                fe[e] = 0.0
                continue
            V = vol[e]
            for a in range(8):
                n = conn[e, a]
                for i in range(3):
                    xe[a, i] = x[n, i]
            hex_geometry(xe, b)
            s2 = 0.0
            for a in range(8):
                for i in range(3):
                    s2 += b[a, i] * b[a, i]
            bb_out[e] = s2
            s = sig[e]
            for a in range(8):
                fe[e, a, 0] = -V * (s[0] * b[a, 0] + s[3] * b[a, 1] + s[5] * b[a, 2])
                fe[e, a, 1] = -V * (s[3] * b[a, 0] + s[1] * b[a, 1] + s[4] * b[a, 2])
                fe[e, a, 2] = -V * (s[5] * b[a, 0] + s[4] * b[a, 1] + s[2] * b[a, 2])
            if hg_mode == HG_NONE:
                continue
            hxi[:] = 0.0
            for a in range(8):
                n = conn[e, a]
                for m in range(4):
                    for i in range(3):
                        hxi[m, i] += GAMMA_HEX[m, a] * x[n, i]
            bb = 0.0
            for a in range(8):
                for i in range(3):
                    bb += b[a, i] * b[a, i]
                for m in range(4):
                    gam[m, a] = 0.125 * (
                        GAMMA_HEX[m, a]
                        - hxi[m, 0] * b[a, 0]
                        - hxi[m, 1] * b[a, 1]
                        - hxi[m, 2] * b[a, 2]
                    )
            if hg_mode == HG_VISCOUS:
                coef = 16.0 * hg_coef * rho[e] * cp[e] * V ** (2.0 / 3.0)
            else:
                coef = dt * hg_coef * rho[e] * cp[e] * cp[e] * V * bb
            for i in range(3):
                for m in range(4):
                    qd = 0.0
                    for a in range(8):
                        qd += gam[m, a] * v[conn[e, a], i]
                    q_old = q_hg[e, i, m]
                    q_new = coef * qd if hg_mode == HG_VISCOUS else q_old + coef * qd
                    e_hg[e] += dt * 0.5 * (q_old + q_new) * qd
                    q_hg[e, i, m] = q_new
                    for a in range(8):
                        fe[e, a, i] -= q_new * gam[m, a]


# ---------------------------------------------------------------------- NumPy twins
def hex_geometry_numpy(xe):
    """Twin of :func:`hex_geometry` by 2×2×2 Gauss quadrature (exact for the trilinear
    element): V = ∫det J, b = (1/V)∫∂N/∂x dV. xe (nelem, 8, 3) → (V, b)."""
    g = 1.0 / math.sqrt(3.0)
    vol = np.zeros(xe.shape[0])
    acc = np.zeros(xe.shape)
    for q in HEX_NAT * g:
        dn = (
            0.125
            * HEX_NAT
            * np.stack(
                [
                    (1 + HEX_NAT[:, 1] * q[1]) * (1 + HEX_NAT[:, 2] * q[2]),
                    (1 + HEX_NAT[:, 0] * q[0]) * (1 + HEX_NAT[:, 2] * q[2]),
                    (1 + HEX_NAT[:, 0] * q[0]) * (1 + HEX_NAT[:, 1] * q[1]),
                ],
                axis=1,
            )
        )
        J = np.einsum("eai,aj->eij", xe, dn)
        det = np.linalg.det(J)
        dndx = np.einsum("aj,eji->eai", dn, np.linalg.inv(J))
        vol += det
        acc += det[:, None, None] * dndx
    return vol, acc / vol[:, None, None]


def hex_kinematics_numpy(x, v, conn, dt, axi=False):
    """Twin of :func:`hex_kinematics`: (rate, spin, vol_new, vol_mid, lmid, bmat), with b
    at xⁿ⁺¹ (bmat) for :func:`hex_forces_numpy` (the compiled force pass computes it)."""
    xe, ve = x[conn], v[conn]
    vol_mid, bm = hex_geometry_numpy(xe - 0.5 * dt * ve)
    L = np.einsum("eai,eaj->eij", ve, bm)
    D = 0.5 * (L + L.transpose(0, 2, 1))
    rate = np.stack(
        [D[:, 0, 0], D[:, 1, 1], D[:, 2, 2], D[:, 0, 1], D[:, 1, 2], D[:, 2, 0]], axis=1
    )
    spin = 0.5 * np.stack(
        [L[:, 0, 1] - L[:, 1, 0], L[:, 1, 2] - L[:, 2, 1], L[:, 2, 0] - L[:, 0, 2]], axis=1
    )
    vol_new, bmat = hex_geometry_numpy(xe)
    return rate, spin, vol_new, vol_mid, vol_mid ** (1.0 / 3.0), bmat


def hex_forces_numpy(
    x, v, conn, sig, vol, bmat, rho, cp, alive, hg_mode, hg_coef, dt, q_hg, e_hg, axi=False
):
    """Twin of :func:`hex_forces`: (fe, q_hg_new, e_hg_new)."""
    s = np.empty((sig.shape[0], 3, 3))
    for k, (i, j) in enumerate(((0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0))):
        s[:, i, j] = s[:, j, i] = sig[:, k]
    fe = -vol[:, None, None] * np.einsum("eij,eaj->eai", s, bmat)
    q_new, e_new = q_hg.copy(), e_hg.copy()
    if hg_mode != HG_NONE:
        hxi = np.einsum("ma,eai->emi", GAMMA_HEX, x[conn])
        gam = 0.125 * (GAMMA_HEX[None] - np.einsum("emi,eai->ema", hxi, bmat))
        qd = np.einsum("ema,eai->eim", gam, v[conn])
        if hg_mode == HG_VISCOUS:
            q_new = (16.0 * hg_coef * rho * cp * vol ** (2.0 / 3.0))[:, None, None] * qd
        else:
            bb = np.einsum("eai,eai->e", bmat, bmat)
            q_new = q_hg + (dt * hg_coef * rho * cp**2 * vol * bb)[:, None, None] * qd
        e_new = e_hg + dt * np.sum(0.5 * (q_hg + q_new) * qd, axis=(1, 2))
        fe -= np.einsum("eim,ema->eai", q_new, gam)
    dead = ~np.asarray(alive, dtype=bool)
    fe[dead] = 0.0
    q_new[dead] = q_hg[dead]
    e_new[dead] = e_hg[dead]
    return fe, q_new, e_new
