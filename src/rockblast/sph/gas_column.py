"""Quasi-1D gas column of a borehole: finite volumes along the hole axis.

The products in a hole are N cells along its axis z (depth), each holding mass m, axial
momentum P and total energy E in its current volume V (the cavity's local volume, from the
wall faces' positions). Between cells the inviscid quasi-1D Euler equations

    ∂(ρA)/∂t + ∂(ρuA)/∂z = 0,  ∂(ρuA)/∂t + ∂((ρu² + p)A)/∂z = p ∂A/∂z,
    ∂(ρEA)/∂t + ∂(u(ρE + p)A)/∂z = 0

(A the cross-section, E = e + u²/2) are integrated with the Rusanov (local Lax–Friedrichs)
flux F = ½(F_L + F_R) − ½ s (U_R − U_L), s = max(|u| + c) of the two sides (Toro, Riemann
Solvers and Numerical Methods for Fluid Dynamics, 3rd ed. 2009, §10.5.1), first order in
space and time (forward Euler). Interface areas are the means of the neighbouring cells'
cross-sections V/Δz; the source p_k (A_{k+½} − A_{k−½}) makes a gas at rest stay at rest
in a column of any shape (the flux of a uniform state is (0, pA, 0)). A closed interface
(the column's ends, the boundary between lit and unlit cells) is a reflecting wall: the
Rusanov flux against the mirror state (ρ, −u, p), i.e. mass and energy flux 0 and the
momentum flux p + ρu² ± sρu. Pressure and sound speed are those of the JWL EOS
(:func:`rockblast.materials.eos.jwl.pressure_c2`); a JWL row with A = B = 0 is the ideal
gas p = ωρe with γ = 1 + ω, which the shock-tube test uses.

Each kernel has a NumPy twin (``*_numpy``) that tests compare with.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rockblast.materials.eos.jwl import pressure_c2, pressure_c2_numpy

#: CFL number of the column's subcycles (on V_k / (A_max (|u| + c))).
CFL = 0.5


def primitives_numpy(par, m, P, E, V):
    """(ρ, u, e, p, c) of the cells; c² floored at a tiny positive value (a gas blown down
    to nearly nothing must not give NaNs)."""
    rho = m / V
    u = np.divide(P, m, out=np.zeros_like(P), where=m > 0)
    e = np.divide(E, m, out=np.zeros_like(E), where=m > 0) - 0.5 * u * u
    with np.errstate(divide="ignore", invalid="ignore"):  # empty (unlit) cells
        p, c2 = pressure_c2_numpy(par, rho, e)
    p = np.where(m > 0, p, 0.0)
    return rho, u, e, p, np.sqrt(np.maximum(c2, 1e-12))


def substep_numpy(par, m, P, E, V, area, link, active, dt):
    """One forward-Euler Rusanov step of the cells (in place). ``area`` (N + 1): the
    interfaces' cross-sections, interface k above cell k; ``link`` (N + 1): interface open
    to flow (both neighbours active; the ends are never linked); ``active`` (N): cells
    holding products (others are left alone)."""
    n = m.size
    rho, u, e, p, c = primitives_numpy(par, m, P, E, V)
    en = rho * (e + 0.5 * u * u)  # total energy per unit volume
    fm = np.zeros(n + 1)
    fp_up = np.zeros(n + 1)  # momentum flux seen by the cell below the interface
    fp_dn = np.zeros(n + 1)  # ... and by the cell above it (differ at closed interfaces)
    fe = np.zeros(n + 1)
    i = np.nonzero(link)[0]
    L, R = i - 1, i
    s = np.maximum(np.abs(u[L]) + c[L], np.abs(u[R]) + c[R])
    fm[i] = 0.5 * (rho[L] * u[L] + rho[R] * u[R]) - 0.5 * s * (rho[R] - rho[L])
    mom = 0.5 * (rho[L] * u[L] ** 2 + p[L] + rho[R] * u[R] ** 2 + p[R])
    mom = mom - 0.5 * s * (rho[R] * u[R] - rho[L] * u[L])
    fp_up[i] = mom
    fp_dn[i] = mom
    fe[i] = 0.5 * (u[L] * (en[L] + p[L]) + u[R] * (en[R] + p[R])) - 0.5 * s * (en[R] - en[L])
    # closed interfaces: the wall on the cell's top side (k) or bottom side (k + 1)
    k = np.arange(n)
    sk = np.abs(u) + c
    top = active & ~link[:-1]
    fp_up[k[top]] = (rho * u * u + p - sk * rho * u)[top]
    bot = active & ~link[1:]
    fp_dn[k[bot] + 1] = (rho * u * u + p + sk * rho * u)[bot]
    a_up, a_dn = area[:-1], area[1:]
    dm = dt * (a_up * fm[:-1] - a_dn * fm[1:])
    dP = dt * (a_up * fp_up[:-1] - a_dn * fp_dn[1:] + p * (a_dn - a_up))
    dE = dt * (a_up * fe[:-1] - a_dn * fe[1:])
    m += np.where(active, dm, 0.0)
    P += np.where(active, dP, 0.0)
    E += np.where(active, dE, 0.0)


@njit(cache=True, error_model="numpy")
def substep(par, m, P, E, V, area, link, active, dt):
    """Scalar twin of :func:`substep_numpy` (in place)."""
    n = m.size
    rho = np.empty(n)
    u = np.empty(n)
    p = np.empty(n)
    c = np.empty(n)
    en = np.empty(n)
    for k in range(n):
        rho[k] = m[k] / V[k]
        u[k] = P[k] / m[k] if m[k] > 0.0 else 0.0
        ek = (E[k] / m[k] if m[k] > 0.0 else 0.0) - 0.5 * u[k] * u[k]
        pk, c2 = pressure_c2(par, rho[k], ek)
        p[k] = pk
        c[k] = np.sqrt(max(c2, 1e-12))
        en[k] = rho[k] * (ek + 0.5 * u[k] * u[k])
    fm = np.zeros(n + 1)
    fp_up = np.zeros(n + 1)
    fp_dn = np.zeros(n + 1)
    fe = np.zeros(n + 1)
    for i in range(1, n):
        if link[i]:
            L, R = i - 1, i
            s = max(abs(u[L]) + c[L], abs(u[R]) + c[R])
            fm[i] = 0.5 * (rho[L] * u[L] + rho[R] * u[R]) - 0.5 * s * (rho[R] - rho[L])
            mom = 0.5 * (rho[L] * u[L] ** 2 + p[L] + rho[R] * u[R] ** 2 + p[R])
            mom = mom - 0.5 * s * (rho[R] * u[R] - rho[L] * u[L])
            fp_up[i] = mom
            fp_dn[i] = mom
            fe[i] = 0.5 * (u[L] * (en[L] + p[L]) + u[R] * (en[R] + p[R]))
            fe[i] -= 0.5 * s * (en[R] - en[L])
    for k in range(n):
        if not active[k]:
            continue
        sk = abs(u[k]) + c[k]
        if not link[k]:
            fp_up[k] = rho[k] * u[k] * u[k] + p[k] - sk * rho[k] * u[k]
        if not link[k + 1]:
            fp_dn[k + 1] = rho[k] * u[k] * u[k] + p[k] + sk * rho[k] * u[k]
    for k in range(n):
        if active[k]:
            a_up, a_dn = area[k], area[k + 1]
            m[k] += dt * (a_up * fm[k] - a_dn * fm[k + 1])
            P[k] += dt * (a_up * fp_up[k] - a_dn * fp_dn[k + 1] + p[k] * (a_dn - a_up))
            E[k] += dt * (a_up * fe[k] - a_dn * fe[k + 1])


def stable_dt(par, m, P, E, V, area, active, cfl=CFL) -> float:
    """Largest stable substep: cfl · min over active cells of V_k / (A_max (|u| + c))."""
    if not active.any():
        return np.inf
    rho, u, e, p, c = primitives_numpy(par, m[active], P[active], E[active], V[active])
    a = np.maximum(area[:-1], area[1:])[active]
    return float(cfl * np.min(V[active] / (a * (np.abs(u) + c))))


def work_update(par, m, E, P, dW, V_old, V_new):
    """Energies after the walls did work: each cell (volume V_old → V_new) gives up p̄ dW
    (dW the volume swept by its lit walls; dW = V_new − V_old once all are lit),
    p̄ = (p_old + p_new)/2 the trapezoidal mean, second order along an isentrope. JWL is
    linear in e, p(ρ, e) = p(ρ, 0) + ωρe, so p_new solves in closed form:
    e_new = (e_old − ½ Δv (p_old + p(ρ_new, 0))) / (1 + ½ ω ρ_new Δv), Δv = dW/m.
    Returns (E_new, the work p̄ dW per cell); momentum is untouched (the walls are lateral)."""
    w = par[5]
    u = np.divide(P, m, out=np.zeros_like(P), where=m > 0)
    ke = 0.5 * m * u * u
    e_old = np.divide(E - ke, m, out=np.zeros_like(E), where=m > 0)
    rho_new = m / V_new
    with np.errstate(divide="ignore", invalid="ignore"):  # empty (unlit) cells
        p_old = pressure_c2_numpy(par, m / V_old, e_old)[0]
        cold = pressure_c2_numpy(par, rho_new, np.zeros_like(rho_new))[0]
    dv = np.divide(dW, m, out=np.zeros_like(dW), where=m > 0)
    e_new = (e_old - 0.5 * dv * (p_old + cold)) / (1.0 + 0.5 * w * rho_new * dv)
    work = np.where(m > 0, m * (e_old - e_new), 0.0)
    return E - work, work


def plug_acceleration(p, area, mass, lateral, remaining, mu, k_lat, moving):
    """Acceleration of a rigid stemming plug of ``mass`` and section ``area`` pushed by the
    gas pressure p, against Coulomb wall friction F = μ σ_r (perimeter × remaining length)
    with σ_r = K p/2: K the lateral pressure coefficient times the mean axial stress of a
    plug loaded by p at its base and free at its top (the axial stress of a rigid
    accelerating plug falls linearly from p to 0). ASSUMED: μ, K constant; no cohesion, no
    gas leaking through the plug. ``lateral``: the plug's wall perimeter (2D slot: 2 per
    unit thickness; 3D: πd). A plug at rest stays while the friction can hold it."""
    drive = p * area
    fric = mu * k_lat * 0.5 * p * lateral * remaining
    if not moving and fric >= drive:
        return 0.0
    return (drive - fric) / mass


def plug_step(s, u, p, dt, area, mass, lateral, length, mu, k_lat):
    """One semi-implicit Euler step of the plug (u += a dt, s += u dt; it never moves
    back): returns (s, u, the travel inside the hole this step)."""
    left = max(length - s, 0.0)
    a = plug_acceleration(p, area, mass, lateral, left, mu, k_lat, u > 0.0)
    u = max(u + dt * a, 0.0)
    return s + dt * u, u, min(dt * u, left)
