"""One material point over one step: the constitutive update every solver calls.

SPH (per particle) and FEM (per element) advance a material point with the same function,
so that a model written once behaves the same in every method. Given the strain rate D
and spin Ω at mid-step, the new and mid-step densities and an extra heating rate (the
solver's artificial viscosity), :func:`material_point_update` does, in order:

1. strength: Jaumann rotation, elastic trial and return, Sⁿ → Sⁿ⁺¹
   (``strength_update``; RHT/JH-2 also advance their damage and internal variables);
2. tensile failure (``failure_update``), which may raise the damage further;
3. energy: eⁿ⁺¹ = eⁿ + dt[S½:D − p½ tr D]/ρ½ + dt·heat, with p½ = ½(pⁿ + p*) and p* from
   a predicted energy (second order for any EOS; Belytschko, Liu & Moran 2000, §6.2);
4. pressure: p = F·p_EOS(ρⁿ⁺¹, eⁿ⁺¹) (F the programmed-burn fraction), tension scaled
   by (1 − D) and floored at p_min; then the damage model's own tensile limit
   (RHT: p_t*·fc, Riedel et al. 1999; JH-2: −T(1 − D), Johnson & Holmquist 1994).

Energy consistency: S½ and p½ are the means of exactly the stresses the forces act with
at tⁿ and tⁿ⁺¹ (pⁿ as stored, p* limited like pⁿ⁺¹), so that Σ m Δe equals the work of
the leapfrog's forces and the total energy is conserved (the SPH identity Σ_a m_a
σ_a:D_a/ρ_a = −Σ_a m_a a_a·v_a, e.g. Monaghan 2005, Rep. Prog. Phys. 68:1703). Before,
the predictor p* skipped the tensile limit: where RHT held p at p_t*·fc (a few MPa) the
energy booked ½(pⁿ + p_EOS) with p_EOS ~ K tr ε (tens of MPa), and a pulse-loaded
cavity of kalatongke_ore showed 19 % of the input work as created heat
(tests/test_energy_conservation_rht.py).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rockblast.materials.eos.compiled import eos_pressure_sound, eos_pressure_sound_numpy
from rockblast.materials.programmed_burn import burn_fraction, burn_fraction_numpy
from rockblast.materials.strength.compiled import (
    failure_update,
    failure_update_numpy,
    strength_update,
    strength_update_numpy,
    tension_limited,
    tension_limited_numpy,
)
from rockblast.materials.tensors import equivalent_rate


@njit(cache=True, inline="always", error_model="numpy")
def point_pressure(
    eos_id,
    eos_par,
    rho,
    e,
    t,
    t_light,
    dx0,
    burn,
    damage,
    p_min,
    burn_beta,
    burn_d,
    burn_1mvcj,
    rho0,
):
    """(p, c, F): p = F·p_EOS(ρ, e), times (1 − D) in tension, floored at p_min.

    F is the programmed-burn fraction (burn_beta < 0: no burn, F = 1; otherwise
    ``burn_fraction`` with detonation speed burn_d, 1 − V_CJ = burn_1mvcj, relative
    volume ρ0/ρ); c is the EOS sound speed."""
    p, c = eos_pressure_sound(eos_id, eos_par, rho, e)
    f = 1.0
    if burn_beta >= 0.0:
        f = burn_fraction(t, t_light, dx0, burn_d, rho0 / rho, burn_1mvcj, int(burn_beta), burn)
        p *= f
    if p < 0.0:
        p *= 1.0 - damage
    return max(p, p_min), c, f


@njit(cache=True, inline="always", error_model="numpy")
def material_point_update(
    dt,
    t_new,
    rate,
    spin,
    rho_new,
    rho_mid,
    heat,
    S,
    sv,
    e,
    p,
    eps_p,
    damage,
    burn,
    t_light,
    dx0,
    eos_id,
    eos_par,
    str_id,
    str_par,
    fail_id,
    fail_par,
    p_min,
    burn_beta,
    burn_d,
    burn_1mvcj,
    rho0,
):
    """Advance one point over dt (module docstring); S and sv are updated in place.

    rate: strain rate D (Voigt, tensor shears), spin: Ω (xy, yz, zx), rho_new/rho_mid:
    density at tⁿ⁺¹ and at mid-step, heat: extra specific heating rate (W/kg), e, p,
    eps_p, damage, burn: the point's values at tⁿ. Returns
    (e_new, p_new, c_new, burn_new, damage_new, deps_p, w_plastic) with deps_p the
    equivalent plastic strain increment and w_plastic the dissipated specific energy."""
    trd = rate[0] + rate[1] + rate[2]
    s0, s1, s2, s3, s4, s5 = S[0], S[1], S[2], S[3], S[4], S[5]
    eqr = equivalent_rate(rate)
    w, dep, dmg = strength_update(
        str_id, str_par, S, p, rate, spin, dt, eqr, eps_p, sv, rho_mid, e, damage
    )
    dmg = failure_update(fail_id, fail_par, S, p, rate, dt, dmg)
    S0 = (s0, s1, s2, s3, s4, s5)
    dev = 0.0
    for i in range(3):
        dev += 0.5 * (S0[i] + S[i]) * rate[i]
    for i in range(3, 6):
        dev += (S0[i] + S[i]) * rate[i]
    e_dev = e + dt * (dev / rho_mid + heat)
    ps, _c, _f = point_pressure(
        eos_id,
        eos_par,
        rho_new,
        e_dev - dt * p * trd / rho_mid,
        t_new,
        t_light,
        dx0,
        burn,
        dmg,
        p_min,
        burn_beta,
        burn_d,
        burn_1mvcj,
        rho0,
    )
    # The predictor takes the damage model's tensile limit as pⁿ⁺¹ does: the pressure work
    # ½(pⁿ + p*) tr D is then that of the pressures the forces act with (the EOS alone
    # goes on to a far larger tension, ~K tr ε, and booked it as phantom heat).
    if ps < 0.0:
        ps = tension_limited(str_id, str_par, dmg, eqr, ps)
    e_new = e_dev - dt * 0.5 * (p + ps) * trd / rho_mid
    pn, cn, f = point_pressure(
        eos_id,
        eos_par,
        rho_new,
        e_new,
        t_new,
        t_light,
        dx0,
        burn,
        dmg,
        p_min,
        burn_beta,
        burn_d,
        burn_1mvcj,
        rho0,
    )
    # Damage models own their tensile pressure limit (RHT: p_t*·fc, JH-2: −T(1−D));
    # the limits are ≤ 0, so only tension needs them (they cost a rate factor and
    # a fixed point per point).
    if pn < 0.0:
        pn = tension_limited(str_id, str_par, dmg, eqr, pn)
    return e_new, pn, cn, f, dmg, dep, w


# ---------------------------------------------------------------------- NumPy twins
def point_pressure_numpy(
    eos_id,
    eos_par,
    rho,
    e,
    t,
    t_light,
    dx0,
    burn,
    damage,
    p_min,
    burn_beta,
    burn_d,
    burn_1mvcj,
    rho0,
):
    """Reference twin of :func:`point_pressure` (scalars)."""
    p, c = eos_pressure_sound_numpy(eos_id, eos_par, rho, e)
    p, c, f = float(p), float(c), 1.0
    if burn_beta >= 0.0:
        f = float(
            burn_fraction_numpy(
                t, t_light, dx0, burn_d, rho0 / rho, burn_1mvcj, int(burn_beta), burn
            )
        )
        p *= f
    if p < 0.0:
        p *= 1.0 - damage
    return max(p, p_min), c, f


def material_point_update_numpy(
    dt,
    t_new,
    rate,
    spin,
    rho_new,
    rho_mid,
    heat,
    S,
    sv,
    e,
    p,
    eps_p,
    damage,
    burn,
    t_light,
    dx0,
    eos_id,
    eos_par,
    str_id,
    str_par,
    fail_id,
    fail_par,
    p_min,
    burn_beta,
    burn_d,
    burn_1mvcj,
    rho0,
):
    """Reference twin of :func:`material_point_update` built on the models' NumPy twins;
    returns (S_new, e_new, p_new, c_new, burn_new, damage_new, deps_p, w_plastic) and
    updates ``sv`` in place."""
    rate = np.asarray(rate, dtype=float)
    trd = rate[:3].sum()
    eqr = float(np.sqrt(2.0 / 3.0 * (np.sum(rate[:3] ** 2) + 2.0 * np.sum(rate[3:] ** 2))))
    S_old = np.array(S, dtype=float)
    S_new, w, dep, dmg = strength_update_numpy(
        str_id, str_par, S_old.copy(), p, rate, spin, dt, eqr, eps_p, sv, rho_mid, e, damage
    )
    S_new, dmg = failure_update_numpy(fail_id, fail_par, S_new, p, rate, dt, dmg)
    weight = np.array([0.5, 0.5, 0.5, 1.0, 1.0, 1.0])
    dev = float(np.sum(weight * (S_old + S_new) * rate))
    e_dev = e + dt * (dev / rho_mid + heat)
    args = (t_new, t_light, dx0, burn, dmg, p_min, burn_beta, burn_d, burn_1mvcj, rho0)

    def limited(pr):
        return tension_limited_numpy(str_id, str_par, dmg, eqr, pr) if pr < 0.0 else pr

    ps = limited(
        point_pressure_numpy(eos_id, eos_par, rho_new, e_dev - dt * p * trd / rho_mid, *args)[0]
    )
    e_new = e_dev - dt * 0.5 * (p + ps) * trd / rho_mid
    pn, cn, f = point_pressure_numpy(eos_id, eos_par, rho_new, e_new, *args)
    if pn < 0.0:
        pn = tension_limited_numpy(str_id, str_par, dmg, eqr, pn)
    return S_new, e_new, pn, cn, f, dmg, dep, w
