"""Parameters of the soil-and-foam model (LS-DYNA *MAT_SOIL_AND_FOAM, Krieg 1972).

Yield in the deviatoric plane: J2 ≤ a0 + a1 p + a2 p² (p compression positive), i.e.
√J2 ≤ √(a0 + a1 p + a2 p²); below the pressure cutoff ``p_cut`` (≤ 0, tension) the
material cannot carry load (LS-DYNA PC). ``K_unload`` is the bulk modulus for
unloading (LS-DYNA BULK). Units: a0 Pa², a1 Pa, a2 dimensionless, moduli Pa.

Matching a cohesive-frictional Drucker–Prager cone √J2 = q (p + c cotφ) with
q = 6 sinφ/(√3(3 − sinφ)) (compression meridian of Mohr–Coulomb; Chen & Mizuno 1990) gives
a2 = q², a1 = 2q²·c cotφ, a0 = (q c cotφ)²; :meth:`from_friction` does that.
The loading curve (volumetric strain vs pressure, EPS1..10/P1..10) is kept in
``curve`` for information; the flattened layout (materials/layout.py) has no room for it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from rockblast.errors import InputError
from rockblast.materials.registry import ModelUnit, StrengthRow
from rockblast.materials.strength.elastic import rotate_and_predict
from rockblast.materials.tensors import radial_return, radial_return_np, trial_deviator_np
from rockblast.materials.validation import NONNEGATIVE, POSITIVE, validate_fields

ID = 6
NAME = "soil_and_foam"
SF_G, SF_K_UNLOAD, SF_A0, SF_A1, SF_A2, SF_P_CUT = range(6)


@njit(cache=True, error_model="numpy")
def update_nb(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    """Elastic trial, then the radial return to (1 − D)√(a0 + a1 p + a2 p²) (0 below
    p_cut or where the quadratic is ≤ 0)."""
    G = rotate_and_predict(par, S, rate, spin, dt, damage)
    a0, a1, a2, p_cut = par[SF_A0], par[SF_A1], par[SF_A2], par[SF_P_CUT]
    f = a0 + a1 * p + a2 * p * p
    lim = math.sqrt(f) * (1.0 - damage) if (p >= p_cut and f > 0.0) else 0.0
    w, dep = radial_return(S, G, lim, rho)
    return w, dep, damage


def update_np(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    """Twin of :func:`update_nb` (3×3 matrices); (S_new, sv, w, Δε_p, D)."""
    G = par[SF_G] * (1.0 - damage)
    s = trial_deviator_np(S, rate, spin, dt, G)
    f = par[SF_A0] + par[SF_A1] * p + par[SF_A2] * p * p
    lim = np.sqrt(f) * (1.0 - damage) if (p >= par[SF_P_CUT] and f > 0) else 0.0
    s, w, dep = radial_return_np(s, G, lim, rho)
    return s, sv, w, dep, damage


def cutoff_floor(row) -> float:
    """The material table's pressure floor: p ≥ p_cut (LS-DYNA PC, slot 5)."""
    return float(row[SF_P_CUT])


@dataclass(frozen=True)
class SoilAndFoamParams(StrengthRow):
    """G and K_unload (Pa), yield coefficients a0 (Pa²), a1 (Pa), a2 (–), cutoff p_cut (Pa)."""

    G: float
    K_unload: float
    a0: float = 0.0
    a1: float = 0.0
    a2: float = 0.0
    p_cut: float = 0.0
    curve: tuple | None = None  # ((eps_v, p), ...) loading curve, not flattened

    MODEL: ClassVar[str] = NAME
    MODEL_ID: ClassVar[int] = ID
    PARAMS: ClassVar[tuple[str, ...]] = ("G", "K_unload", "a0", "a1", "a2", "p_cut")
    NSV: ClassVar[int] = 0
    ALIASES: ClassVar[dict[str, str]] = {
        "G": "G",
        "BULK": "K_unload",
        "A0": "a0",
        "A1": "a1",
        "A2": "a2",
        "PC": "p_cut",
    }
    UNITS: ClassVar[dict[str, str]] = {
        "G": "pressure",
        "K_unload": "pressure",
        "a0": "pressure2",
        "a1": "pressure",
        "a2": "dimensionless",
        "p_cut": "pressure",
    }

    def __post_init__(self):
        validate_fields(
            self,
            {
                "G": POSITIVE,
                "K_unload": POSITIVE,
                "a0": NONNEGATIVE,
                "a1": NONNEGATIVE,
                "a2": NONNEGATIVE,
                "p_cut": (None, 0.0, True, True),
            },
        )
        if self.a0 == 0.0 and self.a1 == 0.0 and self.a2 == 0.0:
            raise InputError("a0", self.a0, "a0, a1, a2 all zero leave no strength at all")

    @classmethod
    def from_friction(
        cls,
        G: float,
        K_unload: float,
        friction_angle_deg: float,
        cohesion: float = 0.0,
        p_cut: float = 0.0,
    ) -> SoilAndFoamParams:
        """Coefficients from Mohr–Coulomb φ and c (compression-meridian match)."""
        s = math.sin(math.radians(friction_angle_deg))
        q = 6.0 * s / (math.sqrt(3.0) * (3.0 - s))
        shift = cohesion / math.tan(math.radians(friction_angle_deg))  # c cotφ
        return cls(
            G=G,
            K_unload=K_unload,
            a0=(q * shift) ** 2,
            a1=2.0 * q * q * shift,
            a2=q * q,
            p_cut=p_cut,
        )

    def yield_sqrt_j2(self, p):
        """√J2 on the yield surface at pressure p (0 below the cutoff)."""
        p = np.asarray(p, dtype=float)
        f = self.a0 + self.a1 * p + self.a2 * p * p
        return np.where(p >= self.p_cut, np.sqrt(np.maximum(f, 0.0)), 0.0)


UNIT = ModelUnit("strength", SoilAndFoamParams, update_nb, update_np, pressure_floor=cutoff_floor)
