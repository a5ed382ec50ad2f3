"""Polynomial EOS in the RHT / LS-DYNA form (solid matrix, no porosity).

With μ = ρ/ρ0 − 1 and E = ρ0·e the internal energy per unit *initial* volume (the
convention of LS-DYNA *EOS_POLYNOMIAL and of the polynomial solid inside *MAT_RHT):

- compression (μ > 0): p = A1 μ + A2 μ² + A3 μ³ + (B0 + B1 μ) ρ0 e
- tension (μ ≤ 0):     p = T1 μ + T2 μ² + B0 ρ0 e

(Riedel, Thoma, Hiermaier & Schmolinske 1999; LS-DYNA Keyword Manual, *MAT_RHT and
*EOS_POLYNOMIAL.) Both branches give B0 ρ0 e at μ = 0, so p is continuous. The
Hugoniot-derived coefficients are A1 = ρ0c², A2 = ρ0c²(2s − 1), A3 = ρ0c²(3s − 1)(s − 1)
and B0 = B1 ≈ 2s − 1 (from the linear U_s–u_p Hugoniot expanded in μ; Meyers,
Dynamic Behavior of Materials, 1994, ch. 5). With the porous p–α part of RHT switched off
(α0 = 1) this is the EOS that RHT uses.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from rockblast.materials.eos.common import EOSMethods
from rockblast.materials.registry import ModelUnit
from rockblast.materials.validation import ANY, POSITIVE, validate_fields

RHO0, A1, A2, A3, B0, B1, T1, T2 = range(8)

ID = 2
NAME = "polynomial"


@dataclass(frozen=True)
class PolynomialEOS(EOSMethods):
    """Coefficients in Pa (A1–A3, T1, T2), B0 and B1 dimensionless, ``rho0`` kg/m³."""

    rho0: float
    A1: float
    A2: float = 0.0
    A3: float = 0.0
    B0: float = 0.0
    B1: float = 0.0
    T1: float | None = None  # LS-DYNA: T1 blank -> T1 = A1
    T2: float = 0.0

    MODEL: ClassVar[str] = NAME
    MODEL_ID: ClassVar[int] = ID
    PARAMS: ClassVar[tuple[str, ...]] = ("rho0", "A1", "A2", "A3", "B0", "B1", "T1", "T2")
    UNITS: ClassVar[dict[str, str]] = {
        "rho0": "density",
        "A1": "pressure",
        "A2": "pressure",
        "A3": "pressure",
        "B0": "dimensionless",
        "B1": "dimensionless",
        "T1": "pressure",
        "T2": "pressure",
    }

    def __post_init__(self):
        if self.T1 is None:
            object.__setattr__(self, "T1", self.A1)
        validate_fields(
            self,
            {
                "rho0": POSITIVE,
                "A1": POSITIVE,
                "A2": ANY,
                "A3": ANY,
                "B0": ANY,
                "B1": ANY,
                "T1": POSITIVE,
                "T2": ANY,
            },
        )

    @classmethod
    def from_hugoniot(cls, rho0: float, c: float, s: float, **kw) -> PolynomialEOS:
        """Coefficients from a linear Us = c + s·up Hugoniot (third-order expansion)."""
        k = rho0 * c * c
        g = 2.0 * s - 1.0
        return cls(
            rho0=rho0,
            A1=k,
            A2=k * g,
            A3=k * (3 * s - 1) * (s - 1),
            B0=kw.pop("B0", g),
            B1=kw.pop("B1", g),
            **kw,
        )


def pressure_c2_numpy(par, rho, e):
    """Vectorised p and c² = ∂p/∂ρ|e + (p/ρ²)∂p/∂e|ρ, with dμ/dρ = 1/ρ0."""
    rho0 = par[RHO0]
    mu = rho / rho0 - 1.0
    comp = mu > 0.0
    p_c = (par[A1] + (par[A2] + par[A3] * mu) * mu) * mu + (par[B0] + par[B1] * mu) * rho0 * e
    p_t = (par[T1] + par[T2] * mu) * mu + par[B0] * rho0 * e
    dpdrho_c = (par[A1] + (2.0 * par[A2] + 3.0 * par[A3] * mu) * mu) / rho0 + par[B1] * e
    dpdrho_t = (par[T1] + 2.0 * par[T2] * mu) / rho0
    dpde_c = (par[B0] + par[B1] * mu) * rho0
    dpde_t = par[B0] * rho0
    p = np.where(comp, p_c, p_t)
    c2 = np.where(comp, dpdrho_c + p / rho**2 * dpde_c, dpdrho_t + p / rho**2 * dpde_t)
    return p, c2


@njit(cache=True, error_model="numpy")
def pressure_c2(par, rho, e):
    """Scalar twin of :func:`pressure_c2_numpy`."""
    rho0 = par[RHO0]
    mu = rho / rho0 - 1.0
    if mu > 0.0:
        p = (par[A1] + (par[A2] + par[A3] * mu) * mu) * mu + (par[B0] + par[B1] * mu) * rho0 * e
        dpdrho = (par[A1] + (2.0 * par[A2] + 3.0 * par[A3] * mu) * mu) / rho0 + par[B1] * e
        dpde = (par[B0] + par[B1] * mu) * rho0
    else:
        p = (par[T1] + par[T2] * mu) * mu + par[B0] * rho0 * e
        dpdrho = (par[T1] + 2.0 * par[T2] * mu) / rho0
        dpde = par[B0] * rho0
    return p, dpdrho + p / (rho * rho) * dpde


UNIT = ModelUnit("eos", PolynomialEOS, pressure_c2, pressure_c2_numpy)
