"""Empirical flyrock ranges: Lundborg, Richards & Moore, McKenzie.

Arguments in SI (m, kg/m, kg, kg/m³); ranges in m. Formulas:
* Lundborg, Persson, Ladegaard-Pedersen & Holmberg, "Keeping the lid on flyrock in open-pit
  blasting", Eng. Min. J. 176 (1975) 95–100: L_max = 260 d^(2/3), d in inches.
* Richards & Moore, "Flyrock control – by chance or design", Proc. 30th ISEE Annual Conf.
  2004: face burst L = (k²/g)(√m/B)^2.6, cratering (k²/g)(√m/SH)^2.6, rifling (stem eject)
  (k²/g)(√m/SH)^2.6 sin2θ; m charge per metre (kg/m), B burden, SH stemming height (m),
  θ the drill-hole angle from the horizontal; k ≈ 13.5 typical, up to 27 worst case.
* McKenzie, "Flyrock range and fragment size prediction", Proc. 35th ISEE Annual Conf. 2009,
  and its 2022 restatement: SDoB = St/W_m^(1/3), R_max = 9.74 (d_mm/SDoB^2.167)^(2/3).
"""

from __future__ import annotations

import numpy as np

G = 9.81
INCH = 0.0254


def lundborg_max_range(hole_diameter):
    """L_max = 260 d^(2/3) (m), d the hole diameter in inches (argument in m)."""
    return 260.0 * (np.asarray(hole_diameter, float) / INCH) ** (2.0 / 3.0)


def _richards_moore(k, m, length, g):
    return k**2 / g * (np.sqrt(np.asarray(m, float)) / np.asarray(length, float)) ** 2.6


def richards_moore_face_burst(charge_per_metre, burden, k=13.5, g=G):
    """Face-burst range (k²/g)(√m/B)^2.6 (Richards & Moore 2004)."""
    return _richards_moore(k, charge_per_metre, burden, g)


def richards_moore_cratering(charge_per_metre, stemming, k=13.5, g=G):
    """Cratering range (k²/g)(√m/SH)^2.6 (Richards & Moore 2004)."""
    return _richards_moore(k, charge_per_metre, stemming, g)


def richards_moore_rifling(charge_per_metre, stemming, hole_angle_deg, k=13.5, g=G):
    """Rifling (stem-eject) range (k²/g)(√m/SH)^2.6 sin2θ, θ the hole angle from the
    horizontal in degrees (Richards & Moore 2004)."""
    return _richards_moore(k, charge_per_metre, stemming, g) * np.sin(
        2 * np.radians(hole_angle_deg)
    )


def scaled_depth_of_burial(depth, charge_mass):
    """SDoB = St / W_m^(1/3) (m/kg^(1/3)) (McKenzie 2009/2022)."""
    return np.asarray(depth, float) / np.cbrt(np.asarray(charge_mass, float))


def mckenzie_contributing_charge(
    stemming, hole_diameter, explosive_density, charge_length, diameters=10.0
):
    """Depth to the centre and mass of the charge that drives cratering (unverified: as
    recalled from McKenzie 2009, the top ``diameters`` = 10 hole diameters of the column, or
    the whole column when shorter). Returns (St + l/2, ρ π d²/4 · l), l the contributing
    length; pass the result to :func:`scaled_depth_of_burial`."""
    length = np.minimum(diameters * np.asarray(hole_diameter, float), charge_length)
    mass = explosive_density * np.pi * np.asarray(hole_diameter, float) ** 2 / 4.0 * length
    return np.asarray(stemming, float) + 0.5 * length, mass


def mckenzie_max_range(hole_diameter, sdob):
    """R_max = 9.74 (d_mm / SDoB^2.167)^(2/3) (m), d in mm (argument in m) (McKenzie)."""
    d_mm = np.asarray(hole_diameter, float) * 1000.0
    return 9.74 * (d_mm / np.asarray(sdob, float) ** 2.167) ** (2.0 / 3.0)
