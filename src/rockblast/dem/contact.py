"""Contact laws of the soft-contact DEM, each a small function of one contact's numbers.

Every law is written with NumPy ufuncs only, so the same function serves a scalar inside
a Numba kernel (the compiled ``*_nb`` twins below) and whole arrays of contacts in the
NumPy reference (rockblast.dem.reference). Sign convention: overlap δ > 0 in contact,
``vn`` the normal relative velocity (positive separating, so δ̇ = −vn), ``vt`` the
tangential relative velocity of the contact points.

Normal: linear spring–dashpot, f_n = k_n δ + c_n δ̇ (Cundall & Strack 1979, "A discrete
numerical model for granular assemblies", Géotechnique 29:47–65). For a contact of reduced
mass m* = m_i m_j/(m_i + m_j) (m* = m_i on a wall) the equation m* δ̈ + c_n δ̇ + k_n δ = 0
gives a damped oscillation whose velocity ratio over one contact (δ from 0 back to 0) is

    e = exp(−π η/ω),  η = c_n/(2 m*),  ω = √(k_n/m* − η²),
    ⇔  c_n = −2 ln e √(m* k_n) / √(π² + ln² e),  contact time t_c = π/ω

(Luding 2008, "Cohesive, frictional powders: contact models for tension", Granular Matter
10:235–246, eqs. 4–5). ASSUMED: the contact ends when δ returns to 0, and f_n is not clipped
at 0 in between (the brief attraction at the end of a damped contact is what makes e exact;
Luding 2008 §2.1 discusses it); the Coulomb limit uses max(f_n, 0).

Tangential: an elastic spring on the accumulated tangential displacement ξ with a dashpot,
f_t = −k_t ξ − c_t v_t, limited by Coulomb friction |f_t| ≤ μ f_n; when the limit is reached
the force is μ f_n along the trial force and the spring alone is reset to carry it,
ξ = −f_t/k_t, the dashpot being idle while the contact slides (Cundall & Strack 1979;
Luding 2008 eq. 11 keeps the dashpot inside the reset, ξ = −(f_t + c_t v_t)/k_t, which
would leave a spring energy the force does not have). The friction work of
the step is what the leapfrog's mean force ½(f_t⁰ + f_t) does on the slip less the change
of the spring energy, ½k_t(ξ_trial − ξ')(ξ⁰ + ξ') (ξ⁰ the spring before, ξ' after the
reset): the sliding force times the slip, |f_t|·|ξ_trial − ξ'|, in steady sliding, but it
also books the spring energy released where f_n drops within a step (a bonded specimen's
barely touching contacts lost a quarter of their energy unbooked with that product alone;
tests/test_dem_bond.py).

Rolling resistance: the elastic–plastic spring–dashpot model, Ai, Chen, Rotter & Ooi 2011,
"Assessment of rolling resistance models in discrete element simulations", Powder
Technology 206:269–282, model C: M_k ← M_k − k_r ω_r dt with k_r = 2.25 k_n μ_r² R*²,
|M_k| ≤ μ_r R* f_n, plus M_d = −η_r 2√(I_r k_r) ω_r while the spring is not at its limit;
R* = r_i r_j/(r_i + r_j) (r_i on a wall), ω_r = ω_i − ω_j, and
I_r = 1/(1/(I_i + m_i r_i²) + 1/(I_j + m_j r_j²)) (Ai et al. 2011, eqs. 13–22).
"""

from __future__ import annotations

import numpy as np
from numba import njit

TINY = 1.0e-300


def damping_from_restitution(e, m_eff, kn):
    """Normal dashpot c_n (N s/m) that gives the restitution ``e`` to a contact of
    reduced mass ``m_eff`` and stiffness ``kn`` (Luding 2008, module docstring)."""
    le = np.log(np.maximum(e, 1.0e-12))
    return -2.0 * le * np.sqrt(m_eff * kn) / np.sqrt(np.pi**2 + le * le)


def contact_time(m_eff, kn, cn):
    """Duration π/ω of a linear spring–dashpot contact (Luding 2008)."""
    eta = cn / (2.0 * m_eff)
    return np.pi / np.sqrt(np.maximum(kn / m_eff - eta * eta, TINY))


def normal_force(delta, vn, kn, cn):
    """f_n = k_n δ + c_n δ̇ with δ̇ = −v_n (positive: repulsive). Returns (f_n, its dashpot
    part −c_n v_n)."""
    return kn * delta - cn * vn, -cn * vn


def tangential_force(xi, vt, dt, kt, ct, mu, fn):
    """Coulomb friction with a tangential spring of history ``xi`` (m), module docstring.
    Returns (f_t, new ξ, friction work of the step, the dashpot part of f_t)."""
    trial_xi = xi + vt * dt
    ft = -kt * trial_xi - ct * vt
    limit = mu * np.maximum(fn, 0.0)
    mag = np.abs(ft)
    ratio = np.minimum(1.0, limit / np.maximum(mag, TINY))
    slip = (ratio < 1.0) * 1.0  # 0/1 as a number: the same code for scalars and arrays
    ft = ft * ratio
    new_xi = slip * (-ft / kt) + (1.0 - slip) * trial_xi
    work = slip * 0.5 * kt * (trial_xi - new_xi) * (xi + new_xi)
    # the dashpot acts only while sticking (in a sliding contact its part is in μ f_n)
    return ft, new_xi, work, -(1.0 - slip) * ct * vt


def rolling_torque(mk, wr, dt, kr, cr, mu_r, r_eff, fn):
    """Elastic–plastic rolling resistance (Ai et al. 2011 model C), module docstring.
    Returns (torque on body i, new spring moment M_k, plastic work of the step ≥ 0, the
    dashpot part of the torque)."""
    trial = mk - kr * wr * dt
    limit = mu_r * r_eff * np.maximum(fn, 0.0)
    mag = np.abs(trial)
    ratio = np.minimum(1.0, limit / np.maximum(mag, TINY))
    full = (ratio < 1.0) * 1.0
    new_mk = trial * ratio
    work = full * np.abs(new_mk) * np.abs(trial - new_mk) / np.maximum(kr, TINY)
    md = -(1.0 - full) * cr * wr
    return new_mk + md, new_mk, work, md


def rolling_stiffness(kn, mu_r, r_eff):
    """k_r = 2.25 k_n μ_r² R*² (Ai et al. 2011, eq. 19)."""
    return 2.25 * kn * mu_r * mu_r * r_eff * r_eff


def rolling_damping(eta_r, kr, i_r):
    """C_r = η_r · 2√(I_r k_r) (Ai et al. 2011, eqs. 20–22)."""
    return eta_r * 2.0 * np.sqrt(i_r * kr)


# Compiled twins for the kernels (same source, scalar arguments).
damping_from_restitution_nb = njit(cache=True)(damping_from_restitution)
normal_force_nb = njit(cache=True)(normal_force)
tangential_force_nb = njit(cache=True)(tangential_force)
rolling_torque_nb = njit(cache=True)(rolling_torque)
rolling_stiffness_nb = njit(cache=True)(rolling_stiffness)
rolling_damping_nb = njit(cache=True)(rolling_damping)
