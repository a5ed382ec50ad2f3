"""Element-type independent passes of the FEM step: integration, assembly, constitutive
update with artificial bulk viscosity, stable step, guard.

Central differences with a lumped mass (Belytschko, Liu & Moran 2000, §6.2), in the
same kick–drift–kick order as the SPH solver: v½ = vⁿ + ½dt aⁿ, xⁿ⁺¹ = xⁿ + dt v½,
σⁿ⁺¹ from the rates at mid-step, aⁿ⁺¹ = fⁿ⁺¹/m, vⁿ⁺¹ = v½ + ½dt aⁿ⁺¹. Constrained
degrees of freedom hold their prescribed velocity.

The material update is inlined from materials/point_update.py; Numba's cache does not
see a change there, so this file must change (or its cache be cleared) with it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from rockblast.fem.quad import chunk_bounds
from rockblast.materials.point_update import material_point_update, point_pressure
from rockblast.materials.table import BURN_1MVCJ, BURN_BETA, BURN_D, P_MIN, RHO0, SHEAR


@njit(parallel=True, cache=True, error_model="numpy")
def kick_drift(dt, x, v, acc, fixed, v_fixed):
    """v ← v + ½dt a (prescribed components: v ← v_fixed), then x ← x + dt v."""
    hd = 0.5 * dt
    for n in prange(x.shape[0]):
        for k in range(x.shape[1]):
            if fixed[n, k]:
                v[n, k] = v_fixed[n, k]
            else:
                v[n, k] += hd * acc[n, k]
            x[n, k] += dt * v[n, k]


@njit(parallel=True, cache=True, error_model="numpy")
def kick(dt, v, acc, fixed, v_fixed):
    """v ← v + ½dt a (second half-kick; prescribed components held)."""
    hd = 0.5 * dt
    for n in prange(v.shape[0]):
        for k in range(v.shape[1]):
            v[n, k] = v_fixed[n, k] if fixed[n, k] else v[n, k] + hd * acc[n, k]


@njit(parallel=True, cache=True, error_model="numpy")
def gather(fe, node_ptr, node_slot, force):
    """force[n] = Σ of the element nodal forces at node n (fe flattened (nelem·nen, dim),
    slots listed per node in CSR form): race-free and in a fixed order, so the sum does
    not depend on the thread count."""
    d = force.shape[1]
    for n in prange(force.shape[0]):
        for k in range(d):
            force[n, k] = 0.0
        for j in range(node_ptr[n], node_ptr[n + 1]):
            s = node_slot[j]
            for k in range(d):
                force[n, k] += fe[s, k]


@njit(cache=True)
def node_slots(conn, node_ptr, node_slot):
    """node_slot: the flat element-node slots e·nen + a listed node by node (CSR, rows
    node_ptr), each node's in increasing order: a counting sort, the same as a stable
    argsort of conn's entries without its int64 copy and buffers (set-up memory)."""
    nen = conn.shape[1]
    fill = node_ptr[:-1].copy()
    for e in range(conn.shape[0]):
        for a in range(nen):
            n = conn[e, a]
            node_slot[fill[n]] = e * nen + a
            fill[n] += 1


@njit(cache=True, inline="always")
def bulk_viscosity(rho, length, c, trd, c0, c1):
    """q = ρ l (C0 l (tr D)² − C1 c tr D) in compression (tr D < 0), else 0 (von Neumann &
    Richtmyer 1950 quadratic term plus Landshoff's linear term; LS-DYNA defaults C0 = 1.5,
    C1 = 0.06)."""
    if trd >= 0.0:
        return 0.0
    return rho * length * (c0 * length * trd * trd - c1 * c * trd)


@njit(parallel=True, cache=True, error_model="numpy")
def constitutive(
    lmid,
    dt,
    t_new,
    rate,
    spin,
    vol_new,
    vol_mid,
    emass,
    rho,
    e,
    S,
    p,
    q,
    c,
    eps_p,
    sv,
    damage,
    burn,
    t_light,
    length,
    mat,
    alive,
    eos_id,
    eos_par,
    str_id,
    str_par,
    fail_id,
    fail_par,
    props,
    c0,
    c1,
    w_plastic,
    sig,
):
    """ρⁿ⁺¹ = m_e/Vⁿ⁺¹ (exact), bulk viscosity q from D at mid-step (its heating
    −½(qⁿ + qⁿ⁺¹) tr D/ρ enters the energy equation), the shared material point update,
    σ = S − (p + q)I."""
    for el in prange(rho.shape[0]):
        if not alive[el]:
            continue
        m = mat[el]
        r = rate[el]
        trd = r[0] + r[1] + r[2]
        rho_new = emass[el] / vol_new[el]
        rho_mid = emass[el] / vol_mid[el]
        qv = bulk_viscosity(rho_mid, lmid[el], c[el], trd, c0, c1)
        # q acts in the forces at tⁿ and tⁿ⁺¹ around this step, so its work is that of
        # ½(qⁿ + qⁿ⁺¹) (as the stress work uses ½(σⁿ + σⁿ⁺¹)): energy is then conserved
        heat = -0.5 * (q[el] + qv) * trd / rho_mid
        pr = props[m]
        e_new, pn, cn, f, dmg, dep, w = material_point_update(
            dt,
            t_new,
            r,
            spin[el],
            rho_new,
            rho_mid,
            heat,
            S[el],
            sv[el],
            e[el],
            p[el],
            eps_p[el],
            damage[el],
            burn[el],
            t_light[el],
            length[el],
            eos_id[m],
            eos_par[m],
            str_id[m],
            str_par[m],
            fail_id[m],
            fail_par[m],
            pr[P_MIN],
            pr[BURN_BETA],
            pr[BURN_D],
            pr[BURN_1MVCJ],
            pr[RHO0],
        )
        eps_p[el] += dep
        w_plastic[el] += w
        damage[el] = dmg
        rho[el] = rho_new
        e[el] = e_new
        p[el] = pn
        q[el] = qv
        c[el] = cn
        burn[el] = f
        for i in range(6):
            sig[el, i] = S[el, i]
        for i in range(3):
            sig[el, i] -= pn + qv


@njit(parallel=True, cache=True, error_model="numpy")
def eos_pass(
    t, rho, e, S, p, q, c, damage, burn, t_light, length, mat, eos_id, eos_par, props, sig
):
    """p, c and σ = S − (p + q)I from the element state (start-up, resume)."""
    for el in prange(rho.shape[0]):
        m = mat[el]
        pr = props[m]
        pn, cn, _f = point_pressure(
            eos_id[m],
            eos_par[m],
            rho[el],
            e[el],
            t,
            t_light[el],
            length[el],
            burn[el],
            damage[el],
            pr[P_MIN],
            pr[BURN_BETA],
            pr[BURN_D],
            pr[BURN_1MVCJ],
            pr[RHO0],
        )
        p[el] = pn
        c[el] = cn
        for i in range(6):
            sig[el, i] = S[el, i]
        for i in range(3):
            sig[el, i] -= pn + q[el]


@njit(parallel=True, cache=True, error_model="numpy")
def p_wave_speed(rho, c, damage, mat, props, cp):
    """c_p² = c² + (4/3)G(1 − D)/ρ per element (c the EOS bulk sound speed)."""
    for el in prange(rho.shape[0]):
        g = props[mat[el], SHEAR] * (1.0 - damage[el])
        cp[el] = math.sqrt(c[el] * c[el] + 4.0 / 3.0 * g / rho[el])


@njit(parallel=True, cache=True, error_model="numpy")
def stable_dt(dim, bb, rate, cp, c, alive, c0, c1, nch):
    """min over elements of l/(Q + √(Q² + c_p²)), l = 2/√(2^dim b:b) (the Flanagan–
    Belytschko bound ω² ≤ 2^dim c_p² b:b, i.e. A/diagonal for a rectangle), Q = C1 c +
    C0 l |tr D| in compression (the bulk viscosity's share, LS-DYNA theory manual);
    bb (nelem,) the b:b the force pass left."""
    ne = bb.shape[0]
    best = np.full(nch, np.inf)
    scale = 2.0**dim
    for k in prange(nch):
        lo, hi = chunk_bounds(k, nch, ne)
        for el in range(lo, hi):
            if not alive[el]:
                continue
            length = 2.0 / math.sqrt(scale * bb[el])
            trd = rate[el, 0] + rate[el, 1] + rate[el, 2]
            qv = 0.0
            if trd < 0.0:
                qv = c1 * c[el] + c0 * length * abs(trd)
            best[k] = min(best[k], length / (qv + math.sqrt(qv * qv + cp[el] * cp[el])))
    return best.min()


@njit(parallel=True, cache=True, error_model="numpy")
def bad_elements(x, v, conn, vol, rho, e, p, S, alive):
    """Per-element code: 0 fine, 1 non-finite value (element or its nodes), 2 non-positive
    volume (inverted element)."""
    ne = conn.shape[0]
    out = np.zeros(ne, dtype=np.int8)
    for el in prange(ne):
        if not alive[el]:
            continue
        s = rho[el] + e[el] + p[el] + vol[el]
        for i in range(6):
            s += S[el, i]
        for a in range(conn.shape[1]):
            n = conn[el, a]
            for k in range(x.shape[1]):
                s += x[n, k] + v[n, k]
        if not np.isfinite(s):
            out[el] = 1
        elif vol[el] <= 0.0:
            out[el] = 2
    return out


# ---------------------------------------------------------------------- NumPy twins
def gather_numpy(fe, conn, nnode):
    """Twin of :func:`gather` by np.add.at over the connectivity."""
    out = np.zeros((nnode, fe.shape[-1]))
    np.add.at(out, conn.ravel(), fe.reshape(-1, fe.shape[-1]))
    return out


def node_slots_numpy(conn):
    """Twin of :func:`node_slots`: (node_ptr, node_slot) by a stable argsort."""
    flat = conn.ravel()
    ptr = np.concatenate([[0], np.cumsum(np.bincount(flat))])
    return ptr, np.argsort(flat, kind="stable")


def bulk_viscosity_numpy(rho, length, c, trd, c0, c1):
    """Twin of :func:`bulk_viscosity` (arrays)."""
    return np.where(trd < 0.0, rho * length * (c0 * length * trd**2 - c1 * c * trd), 0.0)


def stable_dt_numpy(dim, bmat, rate, cp, c, alive, c0, c1):
    """Twin of :func:`stable_dt`, from the gradients b themselves (bmat (nelem, nen, dim))."""
    length = 2.0 / np.sqrt(2.0**dim * np.einsum("eai,eai->e", bmat, bmat))
    trd = rate[:, :3].sum(axis=1)
    qv = np.where(trd < 0.0, c1 * c + c0 * length * np.abs(trd), 0.0)
    dt = length / (qv + np.sqrt(qv**2 + cp**2))
    return float(dt[np.asarray(alive, dtype=bool)].min())


def kick_drift_numpy(dt, x, v, acc, fixed, v_fixed):
    """Twin of :func:`kick_drift` (returns new x, v)."""
    v = np.where(fixed, v_fixed, v + 0.5 * dt * acc)
    return x + dt * v, v


def kick_numpy(dt, v, acc, fixed, v_fixed):
    """Twin of :func:`kick`."""
    return np.where(fixed, v_fixed, v + 0.5 * dt * acc)


def p_wave_speed_numpy(rho, c, damage, mat, props):
    """Twin of :func:`p_wave_speed`."""
    return np.sqrt(c**2 + 4.0 / 3.0 * props[mat, SHEAR] * (1.0 - damage) / rho)


def constitutive_numpy(
    lmid, dt, t_new, rate, spin, vol_new, vol_mid, emass, state, mat, alive, table, c0, c1
):
    """Twin of :func:`constitutive` on the models' NumPy twins: ``state`` a dict of the
    element arrays rho, e, S, p, q, c, eps_p, sv, damage, burn, t_light, length,
    w_plastic; returns the updated copies and sig."""
    from rockblast.materials.point_update import material_point_update_numpy

    out = {k: np.array(v, dtype=float, copy=True) for k, v in state.items()}
    sig = np.zeros((len(mat), 6))
    t = table
    for el in np.nonzero(alive)[0]:
        m = mat[el]
        trd = rate[el, :3].sum()
        rho_new, rho_mid = emass[el] / vol_new[el], emass[el] / vol_mid[el]
        qv = float(bulk_viscosity_numpy(rho_mid, lmid[el], out["c"][el], trd, c0, c1))
        heat = -0.5 * (out["q"][el] + qv) * trd / rho_mid
        pr = t.props[m]
        S_new, e_new, pn, cn, f, dmg, dep, w = material_point_update_numpy(
            dt,
            t_new,
            rate[el],
            spin[el],
            rho_new,
            rho_mid,
            heat,
            out["S"][el],
            out["sv"][el],
            out["e"][el],
            out["p"][el],
            out["eps_p"][el],
            out["damage"][el],
            out["burn"][el],
            out["t_light"][el],
            out["length"][el],
            t.eos_id[m],
            t.eos_par[m],
            t.strength_id[m],
            t.strength_par[m],
            t.failure_id[m],
            t.failure_par[m],
            pr[P_MIN],
            pr[BURN_BETA],
            pr[BURN_D],
            pr[BURN_1MVCJ],
            pr[RHO0],
        )
        out["S"][el] = S_new
        out["eps_p"][el] += dep
        out["w_plastic"][el] += w
        for k, val in (
            ("damage", dmg),
            ("rho", rho_new),
            ("e", e_new),
            ("p", pn),
            ("q", qv),
            ("c", cn),
            ("burn", f),
        ):
            out[k][el] = val
        sig[el] = S_new
        sig[el, :3] -= pn + qv
    return out, sig


def bad_elements_numpy(x, v, conn, vol, rho, e, p, S, alive):
    """Twin of :func:`bad_elements`."""
    finite = (
        np.isfinite(x[conn]).all(axis=(1, 2))
        & np.isfinite(v[conn]).all(axis=(1, 2))
        & np.isfinite(np.column_stack([vol, rho, e, p, S])).all(axis=1)
    )
    code = np.where(~finite, 1, np.where(vol <= 0.0, 2, 0)).astype(np.int8)
    return np.where(alive, code, 0).astype(np.int8)
