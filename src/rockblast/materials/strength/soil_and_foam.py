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

from rockblast.errors import InputError
from rockblast.materials.layout import N_STRENGTH_PAR, STRENGTH_SOIL_AND_FOAM
from rockblast.materials.registry import register_strength
from rockblast.materials.validation import NONNEGATIVE, POSITIVE, validate_fields

SF_G, SF_K_UNLOAD, SF_A0, SF_A1, SF_A2, SF_P_CUT = range(6)


@register_strength
@dataclass(frozen=True)
class SoilAndFoamParams:
    """G and K_unload (Pa), yield coefficients a0 (Pa²), a1 (Pa), a2 (–), cutoff p_cut (Pa)."""

    G: float
    K_unload: float
    a0: float = 0.0
    a1: float = 0.0
    a2: float = 0.0
    p_cut: float = 0.0
    curve: tuple | None = None  # ((eps_v, p), ...) loading curve, not flattened

    MODEL: ClassVar[str] = "soil_and_foam"
    MODEL_ID: ClassVar[int] = STRENGTH_SOIL_AND_FOAM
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

    def to_array(self) -> np.ndarray:
        out = np.zeros(N_STRENGTH_PAR, dtype=np.float64)
        out[:6] = [self.G, self.K_unload, self.a0, self.a1, self.a2, self.p_cut]
        return out
