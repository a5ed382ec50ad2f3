"""Linear-elastic deviatoric response (Hooke's law in rate form, Jaumann-objective).

dS/dt = 2G(ε̇ − ⅓ tr(ε̇) I) + ΩS − SΩ (Libersky & Petschek 1991; Gray, Monaghan &
Swift 2001). The pressure comes from the EOS; the shear modulus G is the only parameter.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from rockblast.materials.layout import N_STRENGTH_PAR, STRENGTH_ELASTIC
from rockblast.materials.registry import register_strength
from rockblast.materials.validation import POSITIVE, validate_fields


def padded(values) -> np.ndarray:
    """A zero-padded float64 row of length ``N_STRENGTH_PAR``."""
    out = np.zeros(N_STRENGTH_PAR, dtype=np.float64)
    vals = np.asarray(values, dtype=np.float64)
    out[: vals.size] = vals
    return out


@register_strength
@dataclass(frozen=True)
class Elastic:
    """Shear modulus ``shear_modulus`` (Pa)."""

    shear_modulus: float

    MODEL: ClassVar[str] = "elastic"
    MODEL_ID: ClassVar[int] = STRENGTH_ELASTIC
    NSV: ClassVar[int] = 0
    ALIASES: ClassVar[dict[str, str]] = {"G": "shear_modulus", "SHEAR": "shear_modulus"}
    UNITS: ClassVar[dict[str, str]] = {"shear_modulus": "pressure"}

    def __post_init__(self):
        validate_fields(self, {"shear_modulus": POSITIVE})

    @classmethod
    def from_young(cls, E: float, nu: float) -> Elastic:
        """G = E/(2(1 + ν))."""
        return cls(shear_modulus=E / (2.0 * (1.0 + nu)))

    def to_array(self) -> np.ndarray:
        return padded([self.shear_modulus])
