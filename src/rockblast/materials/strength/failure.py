"""Tensile failure with damage, so that cracks open in SPH.

While the largest principal stress is at or above the current (softened) tensile
strength (1 − D)σ_t, damage grows with the largest principal strain increment,
ΔD = max(0, Δε_1)/ε_crack, D ≤ 1 — a linear-softening crack band
(Hillerborg et al. 1976 cohesive-crack idea; ε_crack is the crack-opening strain over
which tension falls to zero). Damaged particles carry (1 − D) of the deviatoric stress
and of any tension (negative pressure), and nothing in tension at D = 1
(Benz & Asphaug 1995 use the same (1 − D) scaling).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from rockblast.materials.layout import FAILURE_TENSILE, N_FAILURE_PAR
from rockblast.materials.registry import register_failure
from rockblast.materials.validation import POSITIVE, validate_fields


@register_failure
@dataclass(frozen=True)
class TensileFailure:
    """``tensile_strength`` σ_t (Pa) and ``crack_strain`` ε_crack (–)."""

    tensile_strength: float
    crack_strain: float = 1e-3

    MODEL: ClassVar[str] = "tensile"
    MODEL_ID: ClassVar[int] = FAILURE_TENSILE
    ALIASES: ClassVar[dict[str, str]] = {"sigma_t": "tensile_strength", "eps_crack": "crack_strain"}
    UNITS: ClassVar[dict[str, str]] = {
        "tensile_strength": "pressure",
        "crack_strain": "dimensionless",
    }

    def __post_init__(self):
        validate_fields(self, {"tensile_strength": POSITIVE, "crack_strain": POSITIVE})

    def to_array(self) -> np.ndarray:
        out = np.zeros(N_FAILURE_PAR, dtype=np.float64)
        out[:2] = [self.tensile_strength, self.crack_strain]
        return out
