"""Linear (bulk-modulus) EOS: p = K (ρ/ρ0 − 1).

The simplest barotropic solid/liquid law (e.g. LS-DYNA *EOS_LINEAR_POLYNOMIAL with only
C1 = K); energy plays no role, so c² = K/ρ0 everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from rockblast.materials.eos.common import EOSMethods
from rockblast.materials.registry import ModelUnit
from rockblast.materials.validation import POSITIVE, validate_fields

RHO0, K = 0, 1

ID = 1
NAME = "linear"


@dataclass(frozen=True)
class LinearEOS(EOSMethods):
    """Reference density ``rho0`` (kg/m³) and bulk modulus ``K`` (Pa)."""

    rho0: float
    K: float

    MODEL: ClassVar[str] = NAME
    MODEL_ID: ClassVar[int] = ID
    PARAMS: ClassVar[tuple[str, ...]] = ("rho0", "K")
    UNITS: ClassVar[dict[str, str]] = {"rho0": "density", "K": "pressure"}

    def __post_init__(self):
        validate_fields(self, {"rho0": POSITIVE, "K": POSITIVE})


def pressure_c2_numpy(par, rho, e):
    """p = K(ρ/ρ0 − 1); ∂p/∂ρ = K/ρ0, ∂p/∂e = 0 so c² = K/ρ0."""
    rho0, k = par[RHO0], par[K]
    p = k * (rho / rho0 - 1.0)
    return p, np.full_like(p, k / rho0)


@njit(cache=True, error_model="numpy")
def pressure_c2(par, rho, e):
    """Scalar twin of :func:`pressure_c2_numpy`."""
    rho0 = par[RHO0]
    k = par[K]
    return k * (rho / rho0 - 1.0), k / rho0


UNIT = ModelUnit("eos", LinearEOS, pressure_c2, pressure_c2_numpy)
