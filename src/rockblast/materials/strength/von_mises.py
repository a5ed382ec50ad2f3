"""Von Mises (J2) elastic–plastic strength with linear isotropic hardening.

Yield: q = √(3 J2) ≤ Y0 + H ε_p. The radial return (Wilkins 1964; Simo & Hughes 1998,
Computational Inelasticity, box 3.2) is exact for this model whatever the step size:
Δε_p = (q_trial − Y(ε_p))/(3G + H), S = S_trial (1 − 3GΔε_p/q_trial). Damage D scales
G, Y and H by (1 − D).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from rockblast.materials.registry import ModelUnit, StrengthRow
from rockblast.materials.strength.elastic import rotate_and_predict
from rockblast.materials.tensors import sqrt_j2, sqrt_j2_np, trial_deviator_np
from rockblast.materials.validation import NONNEGATIVE, POSITIVE, validate_fields

ID = 2
NAME = "von_mises"


@njit(cache=True, error_model="numpy")
def update_nb(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    """Elastic trial, then the exact radial return; (w_dis J/kg, Δε_p, D)."""
    keep = 1.0 - damage
    G = rotate_and_predict(par, S, rate, spin, dt, damage)
    y0, hard = par[1], par[2]
    q_tr = math.sqrt(3.0) * sqrt_j2(S)
    y = (y0 + hard * eps_p) * keep
    if q_tr <= y or G <= 0.0:
        return 0.0, 0.0, damage
    dep = (q_tr - y) / (3.0 * G + hard * keep)
    f = 1.0 - 3.0 * G * dep / q_tr
    for i in range(6):
        S[i] *= f
    return (y + 0.5 * hard * keep * dep) * dep / rho, dep, damage


def update_np(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    """Twin of :func:`update_nb` (3×3 matrices); (S_new, sv, w, Δε_p, D)."""
    keep = 1.0 - damage
    G = par[0] * keep
    s = trial_deviator_np(S, rate, spin, dt, G)
    q, y, hard = np.sqrt(3.0) * sqrt_j2_np(s), (par[1] + par[2] * eps_p) * keep, par[2] * keep
    if q <= y:
        return s, sv, 0.0, 0.0, damage
    dep = (q - y) / (3.0 * G + hard)
    return s * (1 - 3 * G * dep / q), sv, (y + 0.5 * hard * dep) * dep / rho, dep, damage


@dataclass(frozen=True)
class VonMises(StrengthRow):
    """``shear_modulus`` G, ``yield_stress`` Y0 (Pa), ``hardening_modulus`` H (Pa)."""

    shear_modulus: float
    yield_stress: float
    hardening_modulus: float = 0.0

    MODEL: ClassVar[str] = NAME
    MODEL_ID: ClassVar[int] = ID
    PARAMS: ClassVar[tuple[str, ...]] = ("shear_modulus", "yield_stress", "hardening_modulus")
    NSV: ClassVar[int] = 0
    ALIASES: ClassVar[dict[str, str]] = {
        "G": "shear_modulus",
        "SHEAR": "shear_modulus",
        "Y0": "yield_stress",
        "H": "hardening_modulus",
    }
    UNITS: ClassVar[dict[str, str]] = {
        "shear_modulus": "pressure",
        "yield_stress": "pressure",
        "hardening_modulus": "pressure",
    }

    def __post_init__(self):
        validate_fields(
            self,
            {"shear_modulus": POSITIVE, "yield_stress": POSITIVE, "hardening_modulus": NONNEGATIVE},
        )


UNIT = ModelUnit("strength", VonMises, update_nb, update_np)
