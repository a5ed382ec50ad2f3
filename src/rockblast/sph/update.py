"""Per-particle passes of the leapfrog step, the constitutive update and the time step.

The step is the central-difference (kick–drift–kick leapfrog) scheme of explicit
solid mechanics (e.g. Belytschko, Liu & Moran 2000, Nonlinear Finite Elements, §6.2),
with one stress-force evaluation per step:

    v½ = vⁿ + ½dt aⁿ,  xⁿ⁺¹ = xⁿ + dt (v½ + δv_xsph)
    D, Ω, viscous terms from v½ at the mid-step geometry x½ = xⁿ⁺¹ − ½dt v½
    ρⁿ⁺¹ = ρⁿ exp(−dt tr D),  Sⁿ⁺¹ = strength model(Sⁿ, D, Ω, dt)   (one call per step)
    eⁿ⁺¹ = eⁿ + dt [S½:D − p½ tr D]/ρ½ + dt (viscous + artificial-stress heating)
    aⁿ⁺¹ from σⁿ⁺¹ at xⁿ⁺¹,  vⁿ⁺¹ = v½ + ½dt aⁿ⁺¹.

Stress plays the role of a position, so the elastic part is symplectic: energy
oscillates at O(dt²) without drift (a predictor–corrector with one evaluation is not:
Heun's method amplifies every oscillation by (ωdt)⁴/4 per step). The pressure work
uses p½ = ½(pⁿ + p*) with p* from a predicted energy (second order for any EOS).
Pressure is p = F·p_EOS (F the burn fraction of programmed-burn materials), tension
scaled by (1 − D) and floored at the material's p_min; the RHT/JH-2 tensile limit holds
p* as it holds pⁿ⁺¹, so that the energy books the work of the forces' own stresses.

The constitutive body is inlined from materials/point_update.py. Numba's cache checks
only the file that defines a cached function, so after a change there the compiled
``constitutive`` of this file is stale until this file changes or its cache is cleared.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from rockblast.materials.point_update import material_point_update, point_pressure
from rockblast.materials.table import (
    ADAPT_H,
    AS_EPS,
    BURN_1MVCJ,
    BURN_BETA,
    BURN_D,
    P_MIN,
    RHO0,
    SHEAR,
)
from rockblast.materials.tensors import positive_part_scaled
from rockblast.sph.state import FIXED, GHOST


@njit(cache=True, inline="always", error_model="numpy")
def effective_pressure(eos_id, eos_par, props, rho, e, t, t_light, dx0, burn, damage):
    """(p, c, F): EOS pressure times burn fraction, tension scaled and floored
    (:func:`rockblast.materials.point_update.point_pressure` with this table's props)."""
    return point_pressure(
        eos_id,
        eos_par,
        rho,
        e,
        t,
        t_light,
        dx0,
        burn,
        damage,
        props[P_MIN],
        props[BURN_BETA],
        props[BURN_D],
        props[BURN_1MVCJ],
        props[RHO0],
    )


@njit(cache=True, inline="always", error_model="numpy")
def total_and_artificial_stress(S, p, eps, as_on, sig, rstress):
    """σ = S − pI for the force pass and, where the material uses it, the Gray–Monaghan
    artificial stress R from σ's tensile principal values (zero otherwise)."""
    for i in range(6):
        sig[i] = S[i]
    for i in range(3):
        sig[i] -= p
    if as_on and eps > 0.0:
        positive_part_scaled(sig, eps, rstress)
    else:
        for i in range(6):
            rstress[i] = 0.0


@njit(parallel=True, cache=True, error_model="numpy")
def kick_drift(dimtag, dt, x, v, acc, xsph, flags):
    """v ← v + ½dt a, then x ← x + dt (v + δv_xsph); FIXED particles stay at rest, GHOST
    particles are moved by their coupling."""
    D = dimtag.ndim
    hd = 0.5 * dt
    for a in prange(x.shape[0]):
        if flags[a] & GHOST:
            continue
        fixed = flags[a] & FIXED
        for k in range(D):
            if fixed:
                v[a, k] = 0.0
            else:
                v[a, k] += hd * acc[a, k]
                x[a, k] += dt * (v[a, k] + xsph[a, k])


@njit(parallel=True, cache=True, error_model="numpy")
def kick(dimtag, dt, v, acc, flags):
    """v ← v + ½dt a (second half-kick); GHOST particles are left to their coupling."""
    D = dimtag.ndim
    hd = 0.5 * dt
    for a in prange(v.shape[0]):
        if flags[a] & GHOST:
            continue
        fixed = flags[a] & FIXED
        for k in range(D):
            v[a, k] = 0.0 if fixed else v[a, k] + hd * acc[a, k]


@njit(parallel=True, cache=True, error_model="numpy")
def constitutive(
    dimtag,
    dt,
    t_new,
    rho,
    e,
    S,
    p,
    c,
    strain_rate,
    spin,
    de_av,
    de_as,
    mat,
    damage,
    eps_p,
    sv,
    w_plastic,
    burn,
    t_light,
    dx0,
    eos_id,
    eos_par,
    str_id,
    str_par,
    fail_id,
    fail_par,
    props,
    as_on,
    sig,
    rstress,
    h,
    h0,
    mass,
    h_lo,
    h_hi,
    vol,
):
    """Density, stress, energy, pressure over one step; σ and R for the force pass;
    adaptive h = h0 (m/ρ)^(1/D)/dx0 clipped to [h_lo, h_hi]·h0."""
    D = dimtag.ndim
    for a in prange(rho.shape[0]):
        m = mat[a]
        rate = strain_rate[a]
        trd = rate[0] + rate[1] + rate[2]
        rho_old = rho[a]
        rho_new = rho_old * math.exp(-dt * trd)
        rho_mid = 0.5 * (rho_old + rho_new)
        pr = props[m]
        e_new, pn, cn, f, dmg, dep, w = material_point_update(
            dt,
            t_new,
            rate,
            spin[a],
            rho_new,
            rho_mid,
            de_av[a] + de_as[a],
            S[a],
            sv[a],
            e[a],
            p[a],
            eps_p[a],
            damage[a],
            burn[a],
            t_light[a],
            dx0[a],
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
        eps_p[a] += dep
        w_plastic[a] += w
        damage[a] = dmg
        rho[a] = rho_new
        vol[a] = mass[a] / rho_new
        e[a] = e_new
        p[a] = pn
        c[a] = cn
        burn[a] = f
        total_and_artificial_stress(S[a], pn, props[m, AS_EPS], as_on, sig[a], rstress[a])
        if props[m, ADAPT_H] > 0.0:
            ha = h0[a] * (mass[a] / rho_new) ** (1.0 / D) / dx0[a]
            h[a] = min(max(ha, h_lo * h0[a]), h_hi * h0[a])


@njit(parallel=True, cache=True, error_model="numpy")
def eos_pass(
    t,
    rho,
    e,
    S,
    p,
    c,
    mat,
    damage,
    burn,
    t_light,
    dx0,
    eos_id,
    eos_par,
    props,
    as_on,
    sig,
    rstress,
    mass,
    vol,
):
    """p, c, σ = S − pI, R and V = m/ρ for every particle (start-up, after set_state)."""
    for a in prange(rho.shape[0]):
        m = mat[a]
        vol[a] = mass[a] / rho[a]
        pa, ca, _f = effective_pressure(
            eos_id[m], eos_par[m], props[m], rho[a], e[a], t, t_light[a], dx0[a], burn[a], damage[a]
        )
        p[a] = pa
        c[a] = ca
        total_and_artificial_stress(S[a], pa, props[m, AS_EPS], as_on, sig[a], rstress[a])


@njit(parallel=True, cache=True, error_model="numpy")
def stable_dt(x, v, acc, rho, c, h, mat, damage, flags, props, cfl, acc_factor):
    """min(C·h/(c_p + |v|), f·√(h/|a|)); c_p² = c² + (4/3)G(1 − D)/ρ (P-wave speed)."""
    n, d = x.shape
    dt = np.inf
    for a in prange(n):
        g = props[mat[a], SHEAR] * (1.0 - damage[a])
        cpw = math.sqrt(c[a] * c[a] + 4.0 / 3.0 * g / rho[a])
        v2 = 0.0
        a2 = 0.0
        for k in range(d):
            v2 += v[a, k] * v[a, k]
            a2 += acc[a, k] * acc[a, k]
        dta = cfl * h[a] / (cpw + math.sqrt(v2))
        if a2 > 0.0 and not flags[a] & (FIXED | GHOST):  # a ghost's acc is its reaction
            dta = min(dta, acc_factor * math.sqrt(h[a] / math.sqrt(a2)))
        dt = min(dt, dta)
    return dt


@njit(parallel=True, cache=True, error_model="numpy")
def bad_particles(x, v, rho, e, p, S, vmax):
    """Per-particle code: 0 fine, 1 non-finite, 2 non-positive density, 3 runaway speed."""
    n, d = x.shape
    out = np.zeros(n, dtype=np.int8)
    for a in prange(n):
        s = rho[a] + e[a] + p[a]
        v2 = 0.0
        for k in range(d):
            s += x[a, k]
            v2 += v[a, k] * v[a, k]
        for i in range(6):
            s += S[a, i]
        if not np.isfinite(s + v2):
            out[a] = 1
        elif rho[a] <= 0.0:
            out[a] = 2
        elif v2 > vmax * vmax:
            out[a] = 3
    return out
