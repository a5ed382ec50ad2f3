"""Programmed burn of an explosive (LS-DYNA *MAT_HIGH_EXPLOSIVE_BURN; OpenRadioss law 5).

Products pressure p = F·p_JWL, F = min(1, max(F1, F2)) held at 1 once reached, with
F1 = 2(t − t_l)D/(3Δx) (lighting time t_l) and F2 = (1 − V)/(1 − V_CJ),
1 − V_CJ = P_CJ/(ρ0 D²) (LS-DYNA *MAT_HIGH_EXPLOSIVE_BURN; Hallquist, LS-DYNA Theory
Manual). BETA = 0 uses both,
1 only F2 (volumetric), 2 only F1 (lighting time). The burn factor itself belongs to
the solver; this is its parameter set.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from rockblast.errors import InputError
from rockblast.materials.validation import POSITIVE, validate_fields


@dataclass(frozen=True)
class ProgrammedBurn:
    """Detonation velocity D (m/s), CJ pressure P_CJ (Pa), LS-DYNA BETA option (0, 1, 2)."""

    D: float
    P_CJ: float
    beta: int = 0

    UNITS: ClassVar[dict[str, str]] = {"D": "velocity", "P_CJ": "pressure", "beta": "dimensionless"}

    def __post_init__(self):
        validate_fields(self, {"D": POSITIVE, "P_CJ": POSITIVE})
        if self.beta not in (0, 1, 2):
            raise InputError(
                "beta",
                self.beta,
                "must be 0 (both), 1 (volumetric) or 2 (lighting time), as LS-DYNA BETA",
            )
        object.__setattr__(self, "beta", int(self.beta))

    def one_minus_v_cj(self, rho0: float) -> float:
        """1 − V_CJ = P_CJ/(ρ0 D²), the compression at which F2 reaches 1."""
        v = self.P_CJ / (rho0 * self.D * self.D)
        if not 0.0 < v < 1.0:
            raise InputError("P_CJ", self.P_CJ, f"P_CJ/(rho0 D^2) = {v:.3g} must lie in (0, 1)")
        return v

    def to_array(self) -> np.ndarray:
        return np.array([self.D, self.P_CJ, float(self.beta)])
