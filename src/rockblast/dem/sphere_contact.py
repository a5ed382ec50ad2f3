"""Tangential and rolling contact laws of the 3D DEM: a spring vector and a rolling moment
vector carried per contact (the normal law, the restitution → damping rule and the rolling
stiffness and damping are rockblast.dem.contact's, shared with 2D).

Written with NumPy ufuncs on separate components (x, y, z), so the same source serves
scalars in the Numba kernels (the ``*_nb`` twins) and arrays of contacts in the NumPy
reference (rockblast.dem.sphere_reference), as rockblast.dem.contact does.

The incremental tangential spring (Luding 2008, "Cohesive, frictional powders: contact
models for tension", Granular Matter 10:235–246, §2.2): the spring ξ (a vector in the
tangent plane) of the previous step is first brought into the current tangent plane,
ξ ← ξ − (ξ·n)n, rescaled to its old length (the contact's rotation must not change the
spring's energy); then ξ_trial = ξ + Δu_t, f_t = −k_t ξ_trial − c_t v_t, limited by
|f_t| ≤ μ max(f_n, 0); on sliding the force is μ f_n along the trial force and the spring
alone is reset to carry it, ξ' = −f_t/k_t, the dashpot idle (rockblast.dem.contact's rule
in 2D, the same choice against Luding's eq. 11). Friction work of the step:
½k_t(ξ_trial − ξ')·(ξ⁰ + ξ') (ξ⁰ the rotated spring before), the 2D formula with dot
products. For motion in one plane the law is the 2D one (tested).

Δu_t is the tangential displacement of the contact points over the step, v_t½ dt with the
drift velocity of the velocity-Verlet step, and v_t (the dashpot's) the velocity predicted
at the force time (rockblast.dem.sphere_system). ASSUMED from a measurement: the spring
increment taken with the predicted velocity instead (as the 2D DEMSystem does) lost 3 % of
the energy of an elastic sticking impact at dt = t_c/25, first order in dt; with the
displacement it closes to 0.04 %.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rockblast.dem.contact import TINY


def project_history(hx, hy, hz, nx, ny, nz):
    """ξ in the current tangent plane of unit normal n: ξ − (ξ·n)n, rescaled to |ξ|
    (Luding 2008 §2.2). Returns its three components."""
    d = hx * nx + hy * ny + hz * nz
    px, py, pz = hx - d * nx, hy - d * ny, hz - d * nz
    old = np.sqrt(hx * hx + hy * hy + hz * hz)
    new = np.sqrt(px * px + py * py + pz * pz)
    s = old / np.maximum(new, TINY)
    return px * s, py * s, pz * s


def tangential_force3(hx, hy, hz, ux, uy, uz, vx, vy, vz, kt, ct, mu, fn):
    """Coulomb friction with the tangential spring ξ (in the tangent plane, already
    projected), the tangential displacement Δu of the step and velocity v_t (module
    docstring). Returns (f_t (3), new ξ (3), friction work of the step, the dashpot factor
    d: the dashpot part of f_t is d·v_t)."""
    tx, ty, tz = hx + ux, hy + uy, hz + uz
    fx, fy, fz = -kt * tx - ct * vx, -kt * ty - ct * vy, -kt * tz - ct * vz
    limit = mu * np.maximum(fn, 0.0)
    mag = np.sqrt(fx * fx + fy * fy + fz * fz)
    ratio = np.minimum(1.0, limit / np.maximum(mag, TINY))
    slip = (ratio < 1.0) * 1.0  # 0/1 as a number: the same code for scalars and arrays
    fx, fy, fz = fx * ratio, fy * ratio, fz * ratio
    nx_ = slip * (-fx / kt) + (1.0 - slip) * tx
    ny_ = slip * (-fy / kt) + (1.0 - slip) * ty
    nz_ = slip * (-fz / kt) + (1.0 - slip) * tz
    dot = (tx - nx_) * (hx + nx_) + (ty - ny_) * (hy + ny_) + (tz - nz_) * (hz + nz_)
    work = slip * 0.5 * kt * dot
    return fx, fy, fz, nx_, ny_, nz_, work, -(1.0 - slip) * ct


def rolling_torque3(mx, my, mz, dx, dy, dz, wx, wy, wz, kr, cr, mu_r, r_eff, fn):
    """Elastic–plastic rolling resistance in 3D: Ai, Chen, Rotter & Ooi 2011 (Powder
    Technology 206:269–282) model C with the moment a vector in the tangent plane (the old
    one projected as ξ is, :func:`project_history`): M_trial = M − k_r Δθ_r (Δθ_r the
    step's relative rolling rotation, the tangent-plane part of (ω_i − ω_j)½ dt), limited
    by |M| ≤ μ_r R* max(f_n, 0), plus the dashpot M_d = −C_r ω_r while not at the limit.
    Plastic work ½(M_trial − M')·(M⁰ + M')/k_r (the friction formula; 2D's
    rockblast.dem.contact.rolling_torque books |M'|·|M_trial − M'|/k_r, the same in steady
    rolling). Returns (torque on body i (3), new M (3), plastic work, dashpot factor d: the
    dashpot part is d·ω_r). ASSUMED: no twisting resistance (the normal part of ω_i − ω_j
    is free)."""
    tx, ty, tz = mx - kr * dx, my - kr * dy, mz - kr * dz
    limit = mu_r * r_eff * np.maximum(fn, 0.0)
    mag = np.sqrt(tx * tx + ty * ty + tz * tz)
    ratio = np.minimum(1.0, limit / np.maximum(mag, TINY))
    full = (ratio < 1.0) * 1.0
    nx_, ny_, nz_ = tx * ratio, ty * ratio, tz * ratio
    dot = (tx - nx_) * (mx + nx_) + (ty - ny_) * (my + ny_) + (tz - nz_) * (mz + nz_)
    work = full * 0.5 * dot / np.maximum(kr, TINY)
    d = -(1.0 - full) * cr
    return nx_ + d * wx, ny_ + d * wy, nz_ + d * wz, nx_, ny_, nz_, work, d


def cross(ax, ay, az, bx, by, bz):
    """a × b by components."""
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


project_history_nb = njit(cache=True)(project_history)
tangential_force3_nb = njit(cache=True)(tangential_force3)
rolling_torque3_nb = njit(cache=True)(rolling_torque3)
cross_nb = njit(cache=True)(cross)
