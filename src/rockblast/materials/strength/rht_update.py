"""RHT stress update at one point: elastic predictor and a return mapping exact for large steps.

``rht_strength_update(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage)
-> (w_dis, deps_p, damage)`` has the signature of the strength dispatcher
(:func:`rockblast.materials.strength.compiled.strength_update` without ``model_id``):
S the deviatoric stress (Voigt xx, yy, zz, xy, yz, zx; updated in place), p the EOS
pressure (compression positive, held fixed during the return as in every hydrocode),
``rate`` the strain-rate tensor (Voigt tensor components), ``spin`` (Ω_xy, Ω_yz, Ω_zx),
``eps_rate`` the equivalent strain rate that drives the rate factors, ``eps_p`` the
equivalent plastic strain so far, ``sv`` the RHT internal-variable row (rht.SV_*),
``rho`` the density. Returns the dissipated specific energy q Δε_p/ρ (J/kg, ≥ 0), the
plastic strain increment and the new damage. Plane strain (rate zz = yz = zx = 0, S_zz
kept), axisymmetric (zz = θθ) and 3D use the same six-component code.

Return mapping. The flow is deviatoric (J2 radial return), so at fixed p the Lode angle of
the trial stress is kept and the update reduces to one scalar consistency condition in the
plastic-strain increment Δλ,
    g(Δλ) = q_trial − 3G Δλ − Y(p, θ, state(Δλ)) = 0,
where state(Δλ) advances the hardening ratio κ by Δλ/ε_p^h up to 1 and then the damage by
the rest over ε_f. g(0) > 0 and g(q_trial/3G) = −Y ≤ 0 bracket the root, which the
Illinois (modified regula falsi) iteration finds to round-off whatever the step size; the
result lies on the current surface of the final state (Simo & Hughes 1998, §3.3, for
radial return; the surface is evaluated at the end of the step: backward Euler). At fixed p
the hardening and damage laws are integrated exactly in Δλ, so one large step and many small
ones end in the same state (only the cap's dependence on ε_p is taken at the step's end).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rockblast.materials.registry import ModelUnit
from rockblast.materials.strength import rht
from rockblast.materials.strength.rht import (
    SV_COMPACTION,
    SV_EPS_BEYOND,
    SV_KAPPA,
    damage_after,
    eps_hardening,
    lode_angle,
    rate_factors,
    shear_modulus,
    tensile_cutoff,
    tensile_pressure_limit,
    tensile_pressure_limit_np,
    y_elastic,
    y_fail,
    y_residual,
)
from rockblast.materials.strength.rht_eos import p_alpha_pressure
from rockblast.materials.strength.rht_params import RHT_ALPHA0, RHT_FC, RHTParams
from rockblast.materials.tensors import (
    equivalent_stress,
    rotate_and_trial,
    trial_deviator_np,
    voigt_to_matrix,
)


@njit(cache=True, error_model="numpy")
def current_surface(par, p, theta, fcv, ftv, eps_p, alpha, kappa0, d0, dlam, yf, pt):
    """(Y, κ, D, Δε beyond failure) after a plastic increment ``dlam`` from (ε_p, κ0, D0).

    Before failure Y = Y_el + κ(Y_fail − Y_el) with dκ = dλ/ε_p^h (linear hardening);
    after it Y = (1 − D)Y_fail + D Y_res with dD = dλ/ε_f(D) integrated exactly at fixed p.
    ``yf`` = Y_fail and ``pt`` = p_t* do not depend on dλ: the caller evaluates them
    once rather than at every iteration of the return (p_t* only matters for dλ > 0).
    """
    beyond = dlam
    if kappa0 < 1.0:
        ye = y_elastic(par, p, theta, fcv, ftv, eps_p + dlam, alpha)
        eh = eps_hardening(par, yf, ye)
        need = (1.0 - kappa0) * eh
        if dlam < need:
            k = kappa0 + dlam / eh
            return ye + k * (yf - ye), k, d0, 0.0
        beyond = dlam - need
    d = damage_after(par, p / par[RHT_FC], pt, d0, beyond)
    return (1.0 - d) * yf + d * y_residual(par, p), 1.0, d, beyond


@njit(cache=True, error_model="numpy")
def rht_yield(par, S, p, eps_rate, eps_p, sv, damage):
    """(q, Y): equivalent stress of S and the current surface of the stored state."""
    fcv, ftv = rate_factors(par, eps_rate)
    theta = lode_angle(S)
    y, _, _, _ = current_surface(
        par,
        p,
        theta,
        fcv,
        ftv,
        eps_p,
        par[RHT_ALPHA0] - sv[SV_COMPACTION],
        sv[SV_KAPPA],
        damage,
        0.0,
        y_fail(par, p, theta, fcv, ftv),
        0.0,
    )
    return equivalent_stress(S), y


@njit(cache=True, error_model="numpy")
def rht_strength_update(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    """One RHT point update; see the module docstring."""
    G = shear_modulus(par, damage)
    rotate_and_trial(S, rate, spin, dt, G)
    q_tr = equivalent_stress(S)
    if q_tr == 0.0:  # no deviator: nothing to return, whatever the surface (may be ≤ 0)
        return 0.0, 0.0, damage
    theta = lode_angle(S)
    fcv, ftv = rate_factors(par, eps_rate)
    alpha = par[RHT_ALPHA0] - sv[SV_COMPACTION]
    k0 = sv[SV_KAPPA]
    yf = y_fail(par, p, theta, fcv, ftv)
    # dλ = 0 never reaches the damage law, so p_t* waits until the step is plastic
    y0, _, _, _ = current_surface(par, p, theta, fcv, ftv, eps_p, alpha, k0, damage, 0.0, yf, 0.0)
    if q_tr <= y0:
        return 0.0, 0.0, damage
    if G <= 0.0:  # fully degraded shear modulus: a fluid
        for i in range(6):
            S[i] = 0.0
        return 0.0, 0.0, damage
    pt = tensile_cutoff(par, fcv, ftv)
    a, fa = 0.0, q_tr - y0
    b = q_tr / (3.0 * G)
    yb, _, _, _ = current_surface(par, p, theta, fcv, ftv, eps_p, alpha, k0, damage, b, yf, pt)
    fb = -yb
    if fb < 0.0:
        tol = 1e-15 * q_tr
        for _ in range(200):
            c = b - fb * (b - a) / (fb - fa)
            yc, _, _, _ = current_surface(
                par, p, theta, fcv, ftv, eps_p, alpha, k0, damage, c, yf, pt
            )
            fc_ = q_tr - 3.0 * G * c - yc
            if fc_ * fb < 0.0:
                a, fa = b, fb
            else:
                fa *= 0.5
            b, fb = c, fc_
            if abs(fb) <= tol or abs(b - a) <= 1e-15 * q_tr / G:
                break
    dl = b
    _, k, d, beyond = current_surface(par, p, theta, fcv, ftv, eps_p, alpha, k0, damage, dl, yf, pt)
    q_new = max(0.0, q_tr - 3.0 * G * dl)
    f = q_new / q_tr
    for i in range(6):
        S[i] *= f
    sv[SV_KAPPA] = k
    sv[SV_EPS_BEYOND] += beyond
    return q_new * dl / rho, dl, d


# --------------------------------------------------------------------- NumPy twin


def current_surface_np(par, p, theta, fcv, ftv, eps_p, alpha, kappa0, d0, dlam):
    """Twin of :func:`current_surface` built on the NumPy laws of rht.py."""
    yf = float(rht.y_fail_np(par, p, theta, fcv, ftv))
    beyond = dlam
    if kappa0 < 1.0:
        ye = float(rht.y_elastic_np(par, p, theta, fcv, ftv, eps_p + dlam, alpha))
        eh = float(rht.eps_hardening_np(par, yf, ye))
        if dlam < (1.0 - kappa0) * eh:
            k = kappa0 + dlam / eh
            return ye + k * (yf - ye), k, d0, 0.0
        beyond = dlam - (1.0 - kappa0) * eh
    pt = rht.tensile_cutoff_np(par, fcv, ftv)
    d = rht.damage_after_np(par, p / par[RHT_FC], pt, d0, beyond)
    return (1.0 - d) * yf + d * float(rht.y_residual_np(par, p)), 1.0, d, beyond


def rht_strength_update_numpy(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    """Reference twin with 3×3 matrices and scipy's brentq; returns
    (S_new, sv_new, w_dis, deps_p, damage)."""
    from scipy.optimize import brentq

    sv = np.array(sv, dtype=float)
    G = float(rht.shear_modulus_np(par, damage))
    s_v = trial_deviator_np(S, rate, spin, dt, G)
    s = voigt_to_matrix(s_v)
    q_tr = np.sqrt(1.5 * np.sum(s * s))
    if q_tr == 0.0:
        return s_v, sv, 0.0, 0.0, damage
    theta = float(rht.lode_angle_np(s_v)[0])
    fcv, ftv = (float(x) for x in rht.rate_factors_np(par, eps_rate))
    alpha = par[RHT_ALPHA0] - sv[SV_COMPACTION]
    args = (par, p, theta, fcv, ftv, eps_p, alpha, sv[SV_KAPPA], damage)
    if q_tr <= current_surface_np(*args, 0.0)[0]:
        return s_v, sv, 0.0, 0.0, damage
    g = lambda dl: q_tr - 3.0 * G * dl - current_surface_np(*args, dl)[0]
    hi = q_tr / (3.0 * G)
    dl = hi if g(hi) >= 0.0 else brentq(g, 0.0, hi, xtol=1e-300, rtol=1e-15, maxiter=500)
    _, k, d, beyond = current_surface_np(*args, dl)
    q_new = max(0.0, q_tr - 3.0 * G * dl)
    sv[SV_KAPPA] = k
    sv[SV_EPS_BEYOND] += beyond
    return s_v * (q_new / q_tr), sv, q_new * dl / rho, dl, d


def _own_pressure(par, rho, e, sv):
    """RHT's p–α pressure (rht_eos.py), the compaction advanced in ``sv``."""
    p, _, sv[SV_COMPACTION] = p_alpha_pressure(par, rho, e, sv[SV_COMPACTION])
    return p


UNIT = ModelUnit(
    "strength",
    RHTParams,
    rht_strength_update,
    rht_strength_update_numpy,
    state=("kappa", "compaction", "eps_beyond"),  # rht.SV_KAPPA, SV_COMPACTION, SV_EPS_BEYOND
    tension_limit_nb=tensile_pressure_limit,
    tension_limit_np=tensile_pressure_limit_np,
    own_pressure=_own_pressure,
)
