"""Borehole (explosion) pressure for coupled and decoupled charges.

SI throughout: densities kg/m³, speeds m/s, pressures Pa. The forms are the textbook
estimates used to load blasthole walls in engineering models (Persson, Holmberg & Lee,
Rock Blasting and Explosives Engineering, 1994; published-cases.md §4, Cui, Liu, Xie &
Qian, Front. Earth Sci. 2023, 10:1036339):

* detonation pressure with γ ≈ 3 products: P_CJ ≈ ρ0 D²/4;
* explosion state (products at constant volume, coupled charge): P_b ≈ ρ0 D²/8 = P_CJ/2;
* decoupled charge: P_b (d_c/d_h)^2.6, or with the volume ratio P_b (V_c/V_h)^γ;
* Cui et al.'s coupled wall pressure, P_CJ times the transmission coefficient of a normally
  incident wave, 2/(1 + ρ0D/(ρ_r c_p));
* Cui et al.'s decoupled wall pressure (1/8) ρ0 D² (V_c/V_b)³ n, n = 8–11 the pressure
  increase on impact of the products on the wall.
"""

from __future__ import annotations

import numpy as np


def detonation_pressure(rho0, vod):
    """P_CJ ≈ ρ0 D²/4 (γ = 3 products; Persson, Holmberg & Lee, Rock Blasting and Explosives
    Engineering, CRC 1994, ch. 4)."""
    return np.asarray(rho0, float) * np.asarray(vod, float) ** 2 / 4.0


def explosion_pressure(rho0, vod):
    """Coupled borehole (explosion-state) pressure P_b ≈ ρ0 D²/8, half of P_CJ (Persson et
    al. 1994)."""
    return np.asarray(rho0, float) * np.asarray(vod, float) ** 2 / 8.0


def decoupled_pressure_diameter(pb, charge_diameter, hole_diameter, exponent=2.6):
    """Decoupled borehole pressure P_b (d_c/d_h)^2.6 (empirical exponent; Persson et al. 1994)."""
    return (
        np.asarray(pb, float)
        * (np.asarray(charge_diameter, float) / np.asarray(hole_diameter, float)) ** exponent
    )


def decoupled_pressure_volume(pb, charge_volume, hole_volume, gamma=3.0):
    """Decoupled borehole pressure P_b (V_c/V_h)^γ: isentropic expansion of the products
    from the charge volume into the hole volume (Persson et al. 1994)."""
    return (
        np.asarray(pb, float)
        * (np.asarray(charge_volume, float) / np.asarray(hole_volume, float)) ** gamma
    )


def coupled_wall_pressure(rho0, vod, rock_density, rock_p_wave_speed):
    """P = P_c · 2/(1 + ρ0D/(ρ_r c_p)), P_c = ρ0D²/4 (Cui et al. 2023, published-cases.md §4): the
    detonation pressure times the acoustic transmission coefficient explosive → rock."""
    z_ratio = np.asarray(rho0, float) * vod / (np.asarray(rock_density, float) * rock_p_wave_speed)
    return detonation_pressure(rho0, vod) * 2.0 / (1.0 + z_ratio)


def decoupled_wall_pressure(rho0, vod, charge_volume, hole_volume, n):
    """P = (1/8) ρ0 D² (V_c/V_b)³ n (Cui et al. 2023, published-cases.md §4); n = 8–11 is the
    pressure increase when the products strike the hole wall."""
    ratio = np.asarray(charge_volume, float) / np.asarray(hole_volume, float)
    return explosion_pressure(rho0, vod) * ratio**3 * n
