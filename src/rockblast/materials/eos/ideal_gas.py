"""Ideal-gas EOS: p = (γ − 1) ρ e, so c² = γ(γ − 1)e = γp/ρ.

Used for air around a bench (Autodyn/LS-DYNA *EOS_IDEAL_GAS form). ``e0`` is the
initial specific internal energy, e.g. c_v·T = 717.3 × 288.2 J/kg for air at 288 K
(published-cases.md §3), which with γ = 1.4 gives p ≈ 0.1 MPa at ρ = 1.225 kg/m³.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from numba import njit

from rockblast.materials.eos.common import EOSMethods
from rockblast.materials.registry import ModelUnit
from rockblast.materials.validation import NONNEGATIVE, POSITIVE, validate_fields

RHO0, GAMMA, E0 = 0, 1, 2

ID = 4
NAME = "ideal_gas"


@dataclass(frozen=True)
class IdealGasEOS(EOSMethods):
    """Reference density (kg/m³), ratio of specific heats γ > 1, initial energy e0 (J/kg)."""

    rho0: float
    gamma: float
    e0: float = 0.0

    MODEL: ClassVar[str] = NAME
    MODEL_ID: ClassVar[int] = ID
    PARAMS: ClassVar[tuple[str, ...]] = ("rho0", "gamma", "e0")
    UNITS: ClassVar[dict[str, str]] = {
        "rho0": "density",
        "gamma": "dimensionless",
        "e0": "specific_energy",
    }

    def __post_init__(self):
        validate_fields(
            self, {"rho0": POSITIVE, "gamma": (1.0, None, False, True), "e0": NONNEGATIVE}
        )

    @property
    def p0(self) -> float:
        """Initial pressure (Pa) at rho0, e0."""
        return (self.gamma - 1.0) * self.rho0 * self.e0


def pressure_c2_numpy(par, rho, e):
    """p = (γ−1)ρe; ∂p/∂ρ = (γ−1)e, ∂p/∂e = (γ−1)ρ."""
    g1 = par[GAMMA] - 1.0
    p = g1 * rho * e
    return p, g1 * e + p / rho * g1


@njit(cache=True, error_model="numpy")
def pressure_c2(par, rho, e):
    """Scalar twin of :func:`pressure_c2_numpy`."""
    g1 = par[GAMMA] - 1.0
    p = g1 * rho * e
    return p, g1 * e + p / rho * g1


UNIT = ModelUnit("eos", IdealGasEOS, pressure_c2, pressure_c2_numpy)
