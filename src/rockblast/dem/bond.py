"""Parallel-bond laws of the bonded-particle model, each a small function of one bond.

Potyondy & Cundall (2004), "A bonded-particle model for rock", IJRMMS 41:1329–1364 (P&C
below), in 2D: discs of unit thickness t, a bond a beam of rectangular section 2R̄ × t
glued across the contact, in parallel with the linear contact. Written with NumPy ufuncs
only, like rockblast.dem.contact, so the same function serves a scalar in the Numba
kernels (the ``*_nb`` twins) and arrays of bonds in the NumPy reference.

Sign convention (ASSUMED, PFC 5's, stated because P&C 2004 count the other way): the bond
normal force F̄n is positive in *tension*; σ = F̄n/A is then the tensile normal stress.
P&C write F̄n positive in compression, hence their −F̄n/A in σ̄max; the physics is the same.
The normal n points from disc j to disc i, the relative motion is that of i's contact point
against j's (rockblast.dem.kernels for the geometry), v_n > 0 separating.
"""

from __future__ import annotations

import numpy as np
from numba import njit

INTACT, TENSION, SHEAR = 0, 1, 2


def bond_geometry(ra, rb, lam, thickness):
    """Bond radius R̄ = λ̄ min(r_A, r_B), area A = 2R̄t and second moment I = (2/3)R̄³t of
    the rectangular section 2R̄ × t (P&C eqs. 6–7 in their 2D form). Returns (R̄, A, I)."""
    rbar = lam * np.minimum(ra, rb)
    return rbar, 2.0 * rbar * thickness, (2.0 / 3.0) * rbar**3 * thickness


def bond_stiffness(modulus, ra, rb, kratio):
    """Normal and shear stiffness per area k̄n = Ē/(r_A + r_B), k̄s = k̄n/k̄* (Pa/m;
    P&C eq. 9, Ē the bond modulus, k̄* its normal-to-shear stiffness ratio)."""
    kn = modulus / (ra + rb)
    return kn, kn / kratio


def contact_stiffness(modulus, kratio, thickness):
    """Linear contact stiffness k_n = E* t, k_s = k_n/k* (N/m). P&C §2.2.1: each disc has
    k_n = 2tE_c in PFC2D and the contact takes the two in series, k_n = tE_c, for any pair
    of radii (PFC 5's 'deformability method' k_n = AE*/L, A = 2 min(r)t, L = r_A + r_B,
    agrees for equal radii; for r_max/r_min = 1.66 it would differ by up to 25 %)."""
    kn = modulus * thickness
    return kn, kn / kratio


def bond_update(fn, fs, mb, vn, vt, wrel, dt, kn, ks, area, inertia):
    """Incremental force–displacement law (P&C eq. 8): ΔF̄n = k̄n A ΔU_n (ΔU_n = v_n dt the
    opening, so F̄n grows in tension), ΔF̄s = −k̄s A ΔU_s (ΔU_s = v_t dt), ΔM̄ = −k̄n I Δθ
    (Δθ = (ω_i − ω_j) dt). In 2D the shear force is a scalar along the tangent t, so the
    rotation of the contact plane P&C correct for is implicit. Returns (F̄n, F̄s, M̄)."""
    return (
        fn + kn * area * vn * dt,
        fs - ks * area * vt * dt,
        mb - kn * inertia * wrel * dt,
    )


def bond_stresses(fn, fs, mb, rbar, area, inertia):
    """Largest tensile and shear stresses on the bond's periphery, σ̄max = F̄n/A + |M̄|R̄/I
    and τ̄max = |F̄s|/A (P&C eq. 10 with F̄n tension-positive), and σ = F̄n/A.
    Returns (σ̄max, τ̄max, σ)."""
    sigma = fn / area
    return sigma + np.abs(mb) * rbar / inertia, np.abs(fs) / area, sigma


def bond_state(smax, tmax, sigma, tensile, cohesion, tan_phi):
    """INTACT, TENSION (σ̄max ≥ σ̄c) or SHEAR (τ̄max ≥ c̄ − σ tan φ̄, σ tension-positive so
    compression raises the shear strength) — tension tested first. The Coulomb shear
    strength is PFC 5's linear parallel bond (Itasca, PFC 5.0 documentation, 'Linear
    Parallel Bond Model'; Potyondy 2015, Geosystem Eng. 18:1–28); P&C 2004 use c̄ alone,
    the case φ̄ = 0."""
    tens = (smax >= tensile) * 1
    shear = (tmax >= cohesion - sigma * tan_phi) * 1
    return tens * TENSION + (1 - tens) * shear * SHEAR


def bond_energy(fn, fs, mb, kn, ks, area, inertia):
    """Strain energy ½(F̄n²/(k̄n A) + F̄s²/(k̄s A) + M̄²/(k̄n I)) of a linear bond (J per
    metre of thickness; P&C's springs, the energy of issue 13)."""
    return 0.5 * (fn * fn / (kn * area) + fs * fs / (ks * area) + mb * mb / (kn * inertia))


def local_damping(force, velocity, alpha):
    """Local (non-viscous) damping F_d = −α |F| sign(v), per component and for the moment
    (Cundall 1987, in P&C §2.1; PFC's default α = 0.7), F the unbalanced force."""
    return -alpha * np.abs(force) * np.sign(velocity)


# Compiled twins for the kernels (same source, scalar arguments).
bond_update_nb = njit(cache=True)(bond_update)
bond_stresses_nb = njit(cache=True)(bond_stresses)
bond_state_nb = njit(cache=True)(bond_state)
bond_energy_nb = njit(cache=True)(bond_energy)
local_damping_nb = njit(cache=True)(local_damping)
