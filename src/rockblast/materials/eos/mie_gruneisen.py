"""Mie–Grüneisen EOS with a linear Us–Up Hugoniot reference (LS-DYNA *EOS_GRUNEISEN, a = 0).

With μ = ρ/ρ0 − 1 and E = ρ0·e (energy per unit initial volume, as in LS-DYNA):

- compression (μ > 0): p = ρ0C²μ[1 + (1 − γ0/2)μ] / [1 − (S − 1)μ]² + γ0 ρ0 e
- tension (μ ≤ 0):     p = ρ0C²μ + γ0 ρ0 e

(Meyers, Dynamic Behavior of Materials, 1994, ch. 5). The compression
branch is singular at the limiting compression μ = 1/(S − 1) (infinite Hugoniot
pressure). Past ``DEN_MIN`` of that denominator the state is unphysical; the
denominator is held at ``DEN_MIN`` so a runaway particle gives a huge but finite
pressure (and the instability guard reports it) instead of NaN.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from rockblast.materials.eos.common import EOSMethods
from rockblast.materials.registry import ModelUnit
from rockblast.materials.validation import ANY, NONNEGATIVE, POSITIVE, validate_fields

RHO0, C0, S, GAMMA0 = range(4)
DEN_MIN = 1.0e-3

ID = 5
NAME = "mie_gruneisen"


@dataclass(frozen=True)
class MieGruneisenEOS(EOSMethods):
    """ρ0 (kg/m³), bulk sound speed C0 (m/s), Hugoniot slope S, Grüneisen γ0."""

    rho0: float
    C0: float
    S: float
    gamma0: float

    MODEL: ClassVar[str] = NAME
    MODEL_ID: ClassVar[int] = ID
    PARAMS: ClassVar[tuple[str, ...]] = ("rho0", "C0", "S", "gamma0")
    UNITS: ClassVar[dict[str, str]] = {
        "rho0": "density",
        "C0": "velocity",
        "S": "dimensionless",
        "gamma0": "dimensionless",
    }

    def __post_init__(self):
        validate_fields(self, {"rho0": POSITIVE, "C0": POSITIVE, "S": NONNEGATIVE, "gamma0": ANY})


def pressure_c2_numpy(par, rho, e):
    """Vectorised p and c²; ∂p/∂e = γ0ρ0 on both branches."""
    rho0, c0, s, g0 = par[RHO0], par[C0], par[S], par[GAMMA0]
    mu = rho / rho0 - 1.0
    k = rho0 * c0 * c0
    b = 1.0 - 0.5 * g0
    raw = 1.0 - (s - 1.0) * mu
    den = np.maximum(raw, DEN_MIN)
    dden = np.where(raw > DEN_MIN, -(s - 1.0), 0.0)  # d(den)/dμ
    comp = mu > 0.0
    p_h = np.where(comp, k * mu * (1.0 + b * mu) / den**2, k * mu)
    dp_h = np.where(
        comp, k * ((1.0 + 2.0 * b * mu) / den**2 - 2.0 * mu * (1.0 + b * mu) * dden / den**3), k
    )
    p = p_h + g0 * rho0 * e
    return p, dp_h / rho0 + p / rho**2 * g0 * rho0


@njit(cache=True, error_model="numpy")
def pressure_c2(par, rho, e):
    """Scalar twin of :func:`pressure_c2_numpy`."""
    rho0 = par[RHO0]
    c0 = par[C0]
    s = par[S]
    g0 = par[GAMMA0]
    mu = rho / rho0 - 1.0
    k = rho0 * c0 * c0
    if mu > 0.0:
        b = 1.0 - 0.5 * g0
        den = 1.0 - (s - 1.0) * mu
        dden = -(s - 1.0)
        if den <= DEN_MIN:
            den = DEN_MIN
            dden = 0.0
        p_h = k * mu * (1.0 + b * mu) / (den * den)
        dp_h = k * (
            (1.0 + 2.0 * b * mu) / (den * den)
            - 2.0 * mu * (1.0 + b * mu) * dden / (den * den * den)
        )
    else:
        p_h = k * mu
        dp_h = k
    p = p_h + g0 * rho0 * e
    return p, dp_h / rho0 + p / (rho * rho) * g0 * rho0


UNIT = ModelUnit("eos", MieGruneisenEOS, pressure_c2, pressure_c2_numpy)
