"""The RHT p–α equation of state: porous compaction over a polynomial solid matrix.

Herrmann (1969), J. Appl. Phys. 40, 2490 (the p–α idea); Riedel (2000) and the LS-DYNA
*MAT_RHT card for the form used here:

- porosity α (α0 = ALPHA initially, 1 when fully compacted) follows the crush curve
  α(p) = 1 + (α0 − 1)[(p_co − p)/(p_co − p_el)]^NP for p_el < p < p_co (α0 below p_el,
  1 above p_co), and only ever decreases (compaction is irreversible);
- matrix compression μ = αρ/(α0ρ0) − 1 (ρ0 = RO, the porous bulk density);
- compression (μ > 0): p = (A1 μ + A2 μ² + A3 μ³)/α + (B0 + B1 μ) ρ0 e;
  tension (μ ≤ 0):     p = (T1 μ + T2 μ²)/α + B0 ρ0 e.

The energy term is per unit initial volume (ρ0 e), the convention of the polynomial EOS
(eos/polynomial.py), so that α0 = 1 gives that EOS exactly. The state kept per point is the
compaction α0 − α (``rht.SV_COMPACTION``; zero = virgin). The sound speed is that of the
matrix at fixed α (elastic unloading), the stiffer one, which keeps the time step safe.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rockblast.materials.strength.rht_params import (
    RHT_A1,
    RHT_A2,
    RHT_A3,
    RHT_ALPHA0,
    RHT_B0,
    RHT_B1,
    RHT_NP,
    RHT_PCO,
    RHT_PEL,
    RHT_RHO0,
    RHT_T1,
    RHT_T2,
)


@njit(cache=True, error_model="numpy")
def crush_alpha(par, p):
    """α on the crush curve at pressure p (α0 for p ≤ p_el, 1 for p ≥ p_co)."""
    a0, pel, pco = par[RHT_ALPHA0], par[RHT_PEL], par[RHT_PCO]
    if a0 <= 1.0 or p >= pco:
        return 1.0
    if p <= pel:
        return a0
    return 1.0 + (a0 - 1.0) * ((pco - p) / (pco - pel)) ** par[RHT_NP]


@njit(cache=True, error_model="numpy")
def matrix_pressure(par, rho, e, alpha):
    """(p, ∂p/∂ρ|e,α, ∂p/∂e|ρ,α) of the porous solid at fixed α."""
    rho0 = par[RHT_RHO0]
    dmu = alpha / (par[RHT_ALPHA0] * rho0)
    mu = rho * dmu - 1.0
    if mu > 0.0:
        mech = (par[RHT_A1] + (par[RHT_A2] + par[RHT_A3] * mu) * mu) * mu
        dmech = par[RHT_A1] + (2.0 * par[RHT_A2] + 3.0 * par[RHT_A3] * mu) * mu
        g = par[RHT_B0] + par[RHT_B1] * mu
        return (
            mech / alpha + g * rho0 * e,
            (dmech / alpha + par[RHT_B1] * rho0 * e) * dmu,
            g * rho0,
        )
    mech = (par[RHT_T1] + par[RHT_T2] * mu) * mu
    dmech = par[RHT_T1] + 2.0 * par[RHT_T2] * mu
    return mech / alpha + par[RHT_B0] * rho0 * e, dmech / alpha * dmu, par[RHT_B0] * rho0


@njit(cache=True, error_model="numpy")
def p_alpha_pressure(par, rho, e, compaction):
    """(p, c², compaction_new) at density rho and specific energy e.

    α_new = min(α_old, α_crush(p(α_new))): p(α) rises and α_crush(p) falls with α, so
    the root in [1, α_old] is unique; bisection to 1e-14 in α.
    """
    a_old = par[RHT_ALPHA0] - compaction
    p, dpdr, dpde = matrix_pressure(par, rho, e, a_old)
    if a_old > 1.0 and crush_alpha(par, p) < a_old:
        lo, hi = 1.0, a_old
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            pm, _, _ = matrix_pressure(par, rho, e, mid)
            if crush_alpha(par, pm) < mid:
                hi = mid
            else:
                lo = mid
            if hi - lo < 1e-14:
                break
        a_old = hi
        p, dpdr, dpde = matrix_pressure(par, rho, e, a_old)
    c2 = dpdr + p / (rho * rho) * dpde
    return p, c2, par[RHT_ALPHA0] - a_old


def p_alpha_pressure_np(par, rho, e, compaction):
    """Twin: vectorised; α from scipy's brentq per point on α − α_crush(p(α))."""
    from scipy.optimize import brentq

    rho, e, comp = np.broadcast_arrays(*(np.asarray(x, float) for x in (rho, e, compaction)))
    a0, rho0 = par[RHT_ALPHA0], par[RHT_RHO0]

    def alpha_crush(p):
        x = np.clip((par[RHT_PCO] - p) / (par[RHT_PCO] - par[RHT_PEL]), 0.0, 1.0)
        return 1.0 if a0 <= 1.0 else 1.0 + (a0 - 1.0) * x ** par[RHT_NP]

    def pressure(r, en, a):
        mu = a * r / (a0 * rho0) - 1.0
        if mu > 0.0:
            return (par[RHT_A1] * mu + par[RHT_A2] * mu**2 + par[RHT_A3] * mu**3) / a + (
                par[RHT_B0] + par[RHT_B1] * mu
            ) * rho0 * en
        return (par[RHT_T1] * mu + par[RHT_T2] * mu**2) / a + par[RHT_B0] * rho0 * en

    p_out, c2_out, comp_out = (np.empty(rho.shape) for _ in range(3))
    for i in np.ndindex(rho.shape):
        r, en, a = rho[i], e[i], a0 - comp[i]
        if a > 1.0 and alpha_crush(pressure(r, en, a)) < a:
            a = brentq(
                lambda x, r=r, en=en, a=a: x - min(alpha_crush(pressure(r, en, x)), a),
                1.0,
                a,
                xtol=1e-15,
            )
        h = 1e-7 * r
        dpdr = (pressure(r + h, en, a) - pressure(r - h, en, a)) / (2.0 * h)
        de = 1e-6 * max(abs(en), 1.0)
        dpde = (pressure(r, en + de, a) - pressure(r, en - de, a)) / (2.0 * de)
        p_out[i] = pressure(r, en, a)
        c2_out[i] = dpdr + p_out[i] / r**2 * dpde
        comp_out[i] = a0 - a
    return p_out, c2_out, comp_out
