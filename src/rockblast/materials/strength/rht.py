"""The RHT laws at one material point: one small function each, Numba scalar + NumPy twin.

Riedel, Thoma, Hiermaier & Schmolinske (1999), 9th ISIEMS, and Riedel (2000), PhD thesis,
are the primary sources (not read); the formulas are those of the RHT model as
documented by Grunwald et al. 2017 (the Kratos implementation) and the OpenRadioss
and LS-DYNA (*MAT_RHT) manuals. Conventions: p* = p/fc
with p compression positive; stresses are equivalent (von Mises) stresses q = √(3 J2);
θ ∈ [0, π/3] is the Lode angle with θ = 0 on the tensile meridian. Choices where the
implementations disagree are listed in docs/rht.md. The parameter row is
``RHTParams.to_array()`` (indices ``RHT_*`` of rht_params.py).

Every ``name`` (Numba, scalar) has a ``name_np`` twin (NumPy, broadcasting over arrays)
written independently with ``np.where``/eigenvalues; tests check that they agree.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rockblast.materials.strength.rht_params import (
    N_RHT_PAR,
    RHT_A,
    RHT_AF,
    RHT_ALPHA0,
    RHT_B,
    RHT_BETAC,
    RHT_BETAT,
    RHT_D1,
    RHT_D2,
    RHT_E0C,
    RHT_E0T,
    RHT_EC,
    RHT_EPM,
    RHT_ET,
    RHT_FC,
    RHT_FS,
    RHT_FT,
    RHT_G,
    RHT_GAMMA_C,
    RHT_GAMMA_T,
    RHT_GC,
    RHT_GT,
    RHT_N,
    RHT_NF,
    RHT_NP,
    RHT_PCO,
    RHT_PEL,
    RHT_Q0,
    RHT_XI,
)

# Extra slot after RHTParams' layout: shear-modulus degradation d_G, G(D) = G(1 − d_G D).
# Zero (the padding) switches it off; not an LS-DYNA parameter (docs/rht.md, unverified).
RHT_SHEAR_DEGRADATION = N_RHT_PAR

# Internal-variable row of an RHT point (zero-initialised state = virgin material):
SV_KAPPA = 0  # hardening ratio κ ∈ [0, 1]: 1 once the failure surface has been reached
SV_COMPACTION = 1  # α0 − α ≥ 0 (porosity crushed so far; p–α EOS, rht_eos.py)
SV_EPS_BEYOND = 2  # plastic strain accumulated beyond the failure surface
NSV_RHT = 3

PI6 = math.pi / 6.0
PI3 = math.pi / 3.0


@njit(cache=True, error_model="numpy")
def q_lode(par, ps):
    """Q(p*) = Q0 + B p*, the tensile/compressive meridian ratio, clipped to [0.5, 1]."""
    return min(1.0, max(0.5, par[RHT_Q0] + par[RHT_B] * ps))


def q_lode_np(par, ps):
    return np.clip(par[RHT_Q0] + par[RHT_B] * np.asarray(ps, float), 0.5, 1.0)


@njit(cache=True, error_model="numpy")
def lode_angle(S):
    """θ from cos 3θ = (3√3/2) J3/J2^(3/2) of the deviator S (Voigt); π/3 when S = 0."""
    sxx, syy, szz, sxy, syz, szx = S[0], S[1], S[2], S[3], S[4], S[5]
    j2 = 0.5 * (sxx * sxx + syy * syy + szz * szz) + sxy * sxy + syz * syz + szx * szx
    if j2 <= 0.0:
        return PI3
    j3 = (
        sxx * (syy * szz - syz * syz)
        - sxy * (sxy * szz - syz * szx)
        + szx * (sxy * syz - syy * szx)
    )
    c = 1.5 * math.sqrt(3.0) * j3 / j2**1.5
    return math.acos(min(1.0, max(-1.0, c))) / 3.0


def lode_angle_np(S):
    """Twin from the principal deviators: s_max = 2√(J2/3) cos θ (θ = 0: s_max largest)."""
    S = np.atleast_2d(np.asarray(S, float))
    m = np.zeros((S.shape[0], 3, 3))
    for i, (a, b) in enumerate(((0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0))):
        m[:, a, b] = m[:, b, a] = S[:, i]
    s = np.linalg.eigvalsh(m)
    j2 = 0.5 * np.sum(s * s, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        c = s[:, 2] / (2.0 * np.sqrt(j2 / 3.0))
    return np.where(j2 > 0.0, np.arccos(np.clip(c, -1.0, 1.0)), PI3)


@njit(cache=True, error_model="numpy")
def r3(theta, Q):
    """Willam–Warnke deviatoric shape: R3(0) = Q (tensile), R3(π/3) = 1 (compressive)."""
    c = math.cos(theta)
    a = 1.0 - Q * Q
    num = 2.0 * a * c + (2.0 * Q - 1.0) * math.sqrt(4.0 * a * c * c + 5.0 * Q * Q - 4.0 * Q)
    return num / (4.0 * a * c * c + (1.0 - 2.0 * Q) ** 2)


def r3_np(theta, Q):
    c, Q = np.cos(theta), np.asarray(Q, float)
    a = 1.0 - Q**2
    root = np.sqrt(4.0 * a * c**2 + 5.0 * Q**2 - 4.0 * Q)
    return (2.0 * a * c + (2.0 * Q - 1.0) * root) / (4.0 * a * c**2 + (1.0 - 2.0 * Q) ** 2)


@njit(cache=True, error_model="numpy")
def rate_factor(rate, eps0, eps_break, beta, gamma):
    """1 below ε̇0; (ε̇/ε̇0)^β up to the break rate; γ ε̇^(1/3) above (Riedel 2000)."""
    if rate <= eps0:
        return 1.0
    if rate <= eps_break:
        return (rate / eps0) ** beta
    return gamma * rate ** (1.0 / 3.0)


@njit(cache=True, error_model="numpy")
def rate_factors(par, rate):
    """(F_c, F_t) for the equivalent strain rate ``rate`` (1/s)."""
    fc = rate_factor(rate, par[RHT_E0C], par[RHT_EC], par[RHT_BETAC], par[RHT_GAMMA_C])
    ft = rate_factor(rate, par[RHT_E0T], par[RHT_ET], par[RHT_BETAT], par[RHT_GAMMA_T])
    return fc, ft


def rate_factors_np(par, rate):
    """Twin; γ recomputed from continuity at the break rate, not read from the row."""
    rate = np.asarray(rate, float)
    out = []
    for e0, eb, beta in ((RHT_E0C, RHT_EC, RHT_BETAC), (RHT_E0T, RHT_ET, RHT_BETAT)):
        gamma = (par[eb] / par[e0]) ** par[beta] / np.cbrt(par[eb])
        with np.errstate(divide="ignore", over="ignore"):
            power = (np.maximum(rate, par[e0]) / par[e0]) ** par[beta]
        out.append(
            np.where(rate <= par[e0], 1.0, np.where(rate <= par[eb], power, gamma * np.cbrt(rate)))
        )
    return out[0], out[1]


@njit(cache=True, error_model="numpy")
def interp_pressure(ps, fc_val, ft_val, xc, xt, ftstar):
    """xc for 3p* ≥ F_c·xc, xt for 3p* ≤ −F_t·xt·ft*, linear in p* between.

    Used for F_r (xc = F_c, xt = F_t, with unit scales) and for F_e (gc*, gt*).
    """
    hi = fc_val * xc
    lo = -ft_val * xt * ftstar
    s = 3.0 * ps
    if s >= hi:
        return xc
    if s <= lo:
        return xt
    return xc - (s - hi) * (xt - xc) / (hi - lo)


def interp_pressure_np(ps, fc_val, ft_val, xc, xt, ftstar):
    hi, lo = fc_val * xc, -ft_val * xt * ftstar
    w = np.clip((hi - 3.0 * np.asarray(ps, float)) / (hi - lo), 0.0, 1.0)
    return xc + w * (xt - xc)


@njit(cache=True, error_model="numpy")
def f_rate(par, ps, fc_val, ft_val):
    """F_r(p*): F_c in compression (3p* ≥ F_c), F_t in tension (3p* ≤ −F_t ft*)."""
    return interp_pressure(ps, 1.0, 1.0, fc_val, ft_val, par[RHT_FT])


def f_rate_np(par, ps, fc_val, ft_val):
    return interp_pressure_np(ps, 1.0, 1.0, fc_val, ft_val, par[RHT_FT])


@njit(cache=True, error_model="numpy")
def f_elastic(par, ps, fc_val, ft_val):
    """F_e(p*): gc* for 3p* ≥ F_c gc*, gt* for 3p* ≤ −F_t gt* ft*, linear between."""
    return interp_pressure(ps, fc_val, ft_val, par[RHT_GC], par[RHT_GT], par[RHT_FT])


def f_elastic_np(par, ps, fc_val, ft_val):
    return interp_pressure_np(ps, fc_val, ft_val, par[RHT_GC], par[RHT_GT], par[RHT_FT])


@njit(cache=True, error_model="numpy")
def ystar(par, ps, fr):
    """Normalised failure surface Y*(p*, F_r) on the compressive meridian (R3 = 1).

    Compression (3p* ≥ F_r): A(p* − F_r/3 + (A/F_r)^(−1/N))^N; shear (0 ≤ 3p* < F_r):
    F_r fs*/Q1 + 3p*(1 − fs*/Q1); tension: F_r fs*/Q1 − 3p*(1/Q2 − fs*/(Q1 ft*)),
    floored at 0 (its zero is the tensile cutoff p_t*). Q2 = Q(p*), Q1 = R3(π/6, Q(p*)).
    """
    a, n = par[RHT_A], par[RHT_N]
    if 3.0 * ps >= fr:
        return a * (ps - fr / 3.0 + (a / fr) ** (-1.0 / n)) ** n
    q2 = q_lode(par, ps)
    q1 = r3(PI6, q2)
    fs, ft = par[RHT_FS], par[RHT_FT]
    if ps >= 0.0:
        return fr * fs / q1 + 3.0 * ps * (1.0 - fs / q1)
    return max(0.0, fr * fs / q1 - 3.0 * ps * (1.0 / q2 - fs / (q1 * ft)))


def ystar_np(par, ps, fr):
    ps = np.asarray(ps, float)
    a, n, fs, ft = par[RHT_A], par[RHT_N], par[RHT_FS], par[RHT_FT]
    q2 = q_lode_np(par, ps)
    q1 = r3_np(PI6, q2)
    with np.errstate(invalid="ignore"):
        comp = a * np.maximum(ps - fr / 3.0 + (a / fr) ** (-1.0 / n), 0.0) ** n
    shear = fr * fs / q1 + 3.0 * ps * (1.0 - fs / q1)
    tens = np.maximum(0.0, fr * fs / q1 - 3.0 * ps * (1.0 / q2 - fs / (q1 * ft)))
    return np.where(3.0 * ps >= fr, comp, np.where(ps >= 0.0, shear, tens))


@njit(cache=True, error_model="numpy")
def tensile_cutoff(par, fc_val, ft_val):
    """p_t* (< 0) where the tension branch reaches zero.

    p_t* = F_r Q2 fs* ft*/(3(Q1 ft* − Q2 fs*)) with Q and F_r taken at p_t* itself
    (fixed point; Q varies with p* by B ~ 0.01, so a few passes converge to round-off).
    Returns −1e30 when Q1 ft* ≥ Q2 fs* (no cutoff: such a set has unbounded tension).
    """
    fs, ft = par[RHT_FS], par[RHT_FT]
    pt = 0.0
    for _ in range(8):
        q2 = q_lode(par, pt)
        q1 = r3(PI6, q2)
        den = q1 * ft - q2 * fs
        if den >= 0.0:
            return -1e30
        new = f_rate(par, pt, fc_val, ft_val) * q2 * fs * ft / (3.0 * den)
        done = abs(new - pt) <= 1e-15 * abs(new)
        pt = new
        if done:  # the contraction is ~|B|, so this is reached in 3 to 4 passes
            break
    return pt


def tensile_cutoff_np(par, fc_val, ft_val):
    """Twin: the zero of ystar_np on the tension side, by bisection (independent route)."""
    lo, hi = -10.0, 0.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        fr = f_rate_np(par, mid, fc_val, ft_val)
        lo, hi = (mid, hi) if ystar_np(par, mid, fr) <= 0.0 else (lo, mid)
    return hi


@njit(cache=True, error_model="numpy")
def crush_pressure_star(par, alpha):
    """p_c* = [p_co − (p_co − p_el)((α − 1)/(α0 − 1))^(1/NP)]/fc; p_co/fc when α0 = 1.

    A non-porous rock (α0 = 1) is taken as fully compacted, so its cap sits at p_co.
    """
    a0 = par[RHT_ALPHA0]
    ratio = 0.0 if a0 <= 1.0 else min(1.0, max(0.0, (alpha - 1.0) / (a0 - 1.0)))
    pco, pel = par[RHT_PCO], par[RHT_PEL]
    return (pco - (pco - pel) * ratio ** (1.0 / par[RHT_NP])) / par[RHT_FC]


def crush_pressure_star_np(par, alpha):
    a0 = par[RHT_ALPHA0]
    ratio = 0.0 if a0 <= 1.0 else np.clip((np.asarray(alpha) - 1.0) / (a0 - 1.0), 0.0, 1.0)
    return (par[RHT_PCO] - (par[RHT_PCO] - par[RHT_PEL]) * ratio ** (1.0 / par[RHT_NP])) / par[
        RHT_FC
    ]


@njit(cache=True, error_model="numpy")
def f_cap(ps, pu, pc):
    """Elliptic cap: 1 for p* ≤ p_u*, √(1 − ((p* − p_u*)/(p_c* − p_u*))²) between, 0 above."""
    if ps >= pc:
        return 0.0
    if ps <= pu:
        return 1.0
    x = (ps - pu) / (pc - pu)
    return math.sqrt(max(0.0, 1.0 - x * x))


def f_cap_np(ps, pu, pc):
    ps = np.asarray(ps, float)
    with np.errstate(invalid="ignore", divide="ignore"):
        x = (ps - pu) / (pc - pu)
        mid = np.sqrt(np.maximum(0.0, 1.0 - x * x))
    return np.where(ps >= pc, 0.0, np.where(ps <= pu, 1.0, mid))


@njit(cache=True, error_model="numpy")
def y_fail(par, p, theta, fc_val, ft_val):
    """Failure surface Y_fail = fc Y*(p*, F_r) R3(θ, Q(p*)) (Pa)."""
    ps = p / par[RHT_FC]
    fr = f_rate(par, ps, fc_val, ft_val)
    return par[RHT_FC] * ystar(par, ps, fr) * r3(theta, q_lode(par, ps))


def y_fail_np(par, p, theta, fc_val, ft_val):
    ps = np.asarray(p, float) / par[RHT_FC]
    fr = f_rate_np(par, ps, fc_val, ft_val)
    return par[RHT_FC] * ystar_np(par, ps, fr) * r3_np(theta, q_lode_np(par, ps))


@njit(cache=True, error_model="numpy")
def y_elastic(par, p, theta, fc_val, ft_val, eps_p, alpha):
    """Elastic limit Y_el = fc Y*(p*/F_e, F_r) R3 F_e F_cap (Kratos form, docs/rht.md).

    Cap from p_u* = F_c gc*/3 + G ξ ε_p/fc to the current crush pressure p_c*(α).
    """
    fcs = par[RHT_FC]
    ps = p / fcs
    fe = f_elastic(par, ps, fc_val, ft_val)
    pu = fc_val * par[RHT_GC] / 3.0 + par[RHT_G] * par[RHT_XI] * eps_p / fcs
    cap = f_cap(ps, pu, crush_pressure_star(par, alpha))
    fr = f_rate(par, ps, fc_val, ft_val)
    return fcs * ystar(par, ps / fe, fr) * r3(theta, q_lode(par, ps)) * fe * cap


def y_elastic_np(par, p, theta, fc_val, ft_val, eps_p, alpha):
    fcs = par[RHT_FC]
    ps = np.asarray(p, float) / fcs
    fe = f_elastic_np(par, ps, fc_val, ft_val)
    pu = fc_val * par[RHT_GC] / 3.0 + par[RHT_G] * par[RHT_XI] * np.asarray(eps_p) / fcs
    cap = f_cap_np(ps, pu, crush_pressure_star_np(par, alpha))
    fr = f_rate_np(par, ps, fc_val, ft_val)
    return fcs * ystar_np(par, ps / fe, fr) * r3_np(theta, q_lode_np(par, ps)) * fe * cap


@njit(cache=True, error_model="numpy")
def y_residual(par, p):
    """Residual surface Y_res = fc AF p*^NF for p* > 0, else 0 (no R3, no rate factor)."""
    ps = p / par[RHT_FC]
    return par[RHT_FC] * par[RHT_AF] * ps ** par[RHT_NF] if ps > 0.0 else 0.0


def y_residual_np(par, p):
    ps = np.maximum(np.asarray(p, float) / par[RHT_FC], 0.0)
    return np.where(ps > 0.0, par[RHT_FC] * par[RHT_AF] * ps ** par[RHT_NF], 0.0)


@njit(cache=True, error_model="numpy")
def eps_hardening(par, yf, ye):
    """ε_p^h = (Y_fail − Y_el)/(3 G ξ): plastic strain of linear hardening (Nyström)."""
    gx = 3.0 * par[RHT_G] * par[RHT_XI]
    return (yf - ye) / gx if gx > 0.0 and yf > ye else 0.0


def eps_hardening_np(par, yf, ye):
    gx = 3.0 * par[RHT_G] * par[RHT_XI]
    return np.where((yf > ye) & (gx > 0.0), (yf - ye) / max(gx, 1e-300), 0.0)


@njit(cache=True, error_model="numpy")
def eps_failure(par, ps, damage, pt):
    """ε_f = D1 (p* − (1 − D) p_t*)^D2, floored at EPM (Riedel 2000)."""
    x = max(0.0, ps - (1.0 - damage) * pt)
    return max(par[RHT_EPM], par[RHT_D1] * x ** par[RHT_D2])


def eps_failure_np(par, ps, damage, pt):
    x = np.maximum(0.0, np.asarray(ps, float) - (1.0 - np.asarray(damage)) * pt)
    return np.maximum(par[RHT_EPM], par[RHT_D1] * x ** par[RHT_D2])


@njit(cache=True, error_model="numpy")
def damage_after(par, ps, pt, d0, beyond):
    """D after a plastic strain ``beyond`` past the failure surface at fixed p*.

    dD/dε_p = 1/ε_f(D) integrated exactly: with x = p* − (1 − D)p_t* (linear in D, slope
    p_t* < 0) the power part has ∫ε_f dD = D1 x^(D2+1)/(p_t*(D2+1)), and the EPM floor is
    linear; both invert in closed form, so the update does not depend on the step size.
    """
    epm, d1, d2 = par[RHT_EPM], par[RHT_D1], par[RHT_D2]
    if beyond <= 0.0 or d0 >= 1.0:
        return d0
    x0 = max(0.0, ps - (1.0 - d0) * pt)
    if pt >= 0.0 or d2 == 0.0 or d1 * x0**d2 <= epm:  # ε_f constant from here on
        return min(1.0, d0 + beyond / eps_failure(par, ps, d0, pt))
    xc = (epm / d1) ** (1.0 / d2)  # where the power law meets the floor
    k = d2 + 1.0
    budget = d1 * (x0**k - xc**k) / (-pt * k)  # strain to reach the floor
    x1 = max(ps, xc)  # ... or D = 1 first
    full = d1 * (x0**k - x1**k) / (-pt * k)
    if beyond < min(budget, full):
        xn = (x0**k - beyond * (-pt) * k / d1) ** (1.0 / k)
        return min(1.0, 1.0 - (ps - xn) / pt)
    if x1 > xc:  # D = 1 reached on the power branch
        return 1.0
    dc = 1.0 - (ps - xc) / pt
    return min(1.0, dc + (beyond - budget) / epm)


def damage_after_np(par, ps, pt, d0, beyond, n=20001):
    """Twin: cumulative trapezoid of ε_f(D) on a fine grid, inverted by interpolation."""
    if beyond <= 0.0 or d0 >= 1.0:
        return d0
    d = np.linspace(d0, 1.0, n)
    ef = eps_failure_np(par, ps, d, pt)
    cum = np.r_[0.0, np.cumsum(0.5 * (ef[1:] + ef[:-1]) * np.diff(d))]
    return 1.0 if beyond >= cum[-1] else float(np.interp(beyond, cum, d))


@njit(cache=True, error_model="numpy")
def shear_modulus(par, damage):
    """G(D) = G (1 − d_G D); d_G = 0 (default) leaves G undamaged. Unverified option."""
    return par[RHT_G] * (1.0 - par[RHT_SHEAR_DEGRADATION] * damage)


def shear_modulus_np(par, damage):
    return par[RHT_G] - par[RHT_G] * par[RHT_SHEAR_DEGRADATION] * np.asarray(damage)


@njit(cache=True, error_model="numpy")
def tensile_pressure_limit(par, damage, rate):
    """Most negative pressure on the current surface (Pa): p_t* fc while D < 1, 0 at D = 1.

    (1 − D)Y_fail + D Y_res keeps the apex of Y_fail, p_t*, until the residual surface
    (apex at p = 0) takes over alone; the solver caps the EOS pressure there (hydrostatic
    tension cutoff, docs/rht.md).
    """
    if damage >= 1.0:
        return 0.0
    fc_val, ft_val = rate_factors(par, rate)
    return tensile_cutoff(par, fc_val, ft_val) * par[RHT_FC]


def tensile_pressure_limit_np(par, damage, rate):
    fc_val, ft_val = rate_factors_np(par, rate)
    pt = tensile_cutoff_np(par, float(fc_val), float(ft_val)) * par[RHT_FC]
    return np.where(np.asarray(damage) >= 1.0, 0.0, pt)
