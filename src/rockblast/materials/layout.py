"""How materials are flattened into arrays before they enter compiled code.

This is the contract between ``materials`` (physics) and the solvers (numerics): every
model has an integer id and a fixed parameter layout in a float64 row. Solvers keep one
row per material (``eos_par[nmat, N_EOS_PAR]`` etc.) and dispatch on the id inside their
compiled loops, so no Python object ever enters a Numba function.

Units are SI throughout: Pa, kg/m³, m/s, J/kg (specific internal energy).
"""

from __future__ import annotations

N_EOS_PAR = 16
N_STRENGTH_PAR = 48
N_FAILURE_PAR = 8

# --- equations of state -------------------------------------------------------------
EOS_NONE = 0
EOS_LINEAR = 1  # [rho0, K]                         p = K (rho/rho0 - 1)
EOS_POLYNOMIAL = 2  # [rho0, A1, A2, A3, B0, B1, T1, T2]   RHT/LS-DYNA polynomial form
EOS_JWL = 3  # [rho0, A, B, R1, R2, omega, E0, D, PCJ]   E0 per unit initial volume (Pa)
EOS_IDEAL_GAS = 4  # [rho0, gamma, e0]              e0 initial specific energy (J/kg)
EOS_MIE_GRUNEISEN = 5  # [rho0, C0, S, gamma0]      Us-Up Hugoniot reference

# --- deviatoric strength -------------------------------------------------------------
STRENGTH_NONE = 0  # fluid: no deviatoric stress
STRENGTH_ELASTIC = 1  # [G]
STRENGTH_VON_MISES = 2  # [G, Y0, H]                 H: linear hardening modulus
# [G, alpha, k, t_cut]  sqrt(J2) + alpha I1 = k; t_cut: tension cap on p
STRENGTH_DRUCKER_PRAGER = 3
STRENGTH_RHT = 4  # layout owned by materials/strength/rht.py
STRENGTH_JH2 = 5
STRENGTH_SOIL_AND_FOAM = 6  # [G, K_unload, a0, a1, a2, p_cut]  sqrt(J2) <= sqrt(a0 + a1 p + a2 p^2)

# --- tensile failure / damage ---------------------------------------------------------
FAILURE_NONE = 0
FAILURE_TENSILE = 1  # [sigma_t, eps_crack]  damage grows once max principal stress > sigma_t
FAILURE_GRADY_KIPP = 2  # [k, m, cg_factor]   Benz-Asphaug flaw activation

EOS_NAMES = {
    EOS_NONE: "none",
    EOS_LINEAR: "linear",
    EOS_POLYNOMIAL: "polynomial",
    EOS_JWL: "jwl",
    EOS_IDEAL_GAS: "ideal_gas",
    EOS_MIE_GRUNEISEN: "mie_gruneisen",
}
STRENGTH_NAMES = {
    STRENGTH_NONE: "none",
    STRENGTH_ELASTIC: "elastic",
    STRENGTH_VON_MISES: "von_mises",
    STRENGTH_DRUCKER_PRAGER: "drucker_prager",
    STRENGTH_RHT: "rht",
    STRENGTH_JH2: "jh2",
    STRENGTH_SOIL_AND_FOAM: "soil_and_foam",
}
FAILURE_NAMES = {FAILURE_NONE: "none", FAILURE_TENSILE: "tensile", FAILURE_GRADY_KIPP: "grady_kipp"}
