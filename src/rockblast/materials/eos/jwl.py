"""Jones–Wilkins–Lee EOS of detonation products.

With V = ρ0/ρ (relative volume) and E = ρ0·e (energy per unit initial volume)
(Lee, Hornig & Kury 1968, UCRL-50422; LLNL Explosives Handbook, Dobratz & Crawford 1985):

    p = A(1 − ω/(R1 V)) e^(−R1 V) + B(1 − ω/(R2 V)) e^(−R2 V) + ω E / V,

and ωE/V = ωρe. The principal isentrope through the CJ point is
p_s(V) = A e^(−R1 V) + B e^(−R2 V) + C V^(−(1+ω)), whose energy (the integral of p_s
from V to ∞) is E_s(V) = (A/R1)e^(−R1 V) + (B/R2)e^(−R2 V) + C/(ω V^ω).
``E0`` is the initial (detonation) energy per unit volume; ``D`` and ``PCJ`` are the
stated detonation velocity and CJ pressure used by programmed burn.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from rockblast.materials.eos.common import EOSMethods
from rockblast.materials.registry import ModelUnit
from rockblast.materials.validation import ANY, NONNEGATIVE, POSITIVE, validate_fields

RHO0, A, B, R1, R2, OMEGA, E0, D, PCJ = range(9)

ID = 3
NAME = "jwl"


@dataclass(frozen=True)
class JWLEOS(EOSMethods):
    """JWL set: A, B, E0 (and C) in Pa, R1, R2, ω dimensionless, D m/s, PCJ Pa.

    ``C`` (the isentrope constant) is optional: when omitted it is derived from the CJ
    state solved from this set (:func:`rockblast.materials.detonation.isentrope_constant`).
    ``D``/``PCJ`` may be left out when a burn model supplies them (see ``Material``).
    """

    rho0: float
    A: float
    B: float
    R1: float
    R2: float
    omega: float
    E0: float
    D: float | None = None
    PCJ: float | None = None
    C: float | None = None

    MODEL: ClassVar[str] = NAME
    MODEL_ID: ClassVar[int] = ID
    PARAMS: ClassVar[tuple[str, ...]] = ("rho0", "A", "B", "R1", "R2", "omega", "E0", "D", "PCJ")
    UNITS: ClassVar[dict[str, str]] = {
        "rho0": "density",
        "A": "pressure",
        "B": "pressure",
        "R1": "dimensionless",
        "R2": "dimensionless",
        "omega": "dimensionless",
        "E0": "energy_density",
        "D": "velocity",
        "PCJ": "pressure",
        "C": "pressure",
    }

    def __post_init__(self):
        rules = {
            "rho0": POSITIVE,
            "A": NONNEGATIVE,
            "B": ANY,
            "R1": POSITIVE,
            "R2": POSITIVE,
            "omega": (0.0, 2.0, False, True),
            "E0": NONNEGATIVE,
        }
        rules.update({k: POSITIVE for k in ("D", "PCJ") if getattr(self, k) is not None})
        if self.C is not None:
            rules["C"] = ANY
        validate_fields(self, rules)


def explosion_isentrope_C(par) -> float:
    """C of the isentrope through the constant-volume explosion state (V = 1, E = E0),
    from E_s(1) = E0: C = ω (E0 − (A/R1)e^(−R1) − (B/R2)e^(−R2)); ``par`` the JWL row."""
    return float(
        par[OMEGA]
        * (par[E0] - par[A] / par[R1] * np.exp(-par[R1]) - par[B] / par[R2] * np.exp(-par[R2]))
    )


def isentrope_pressure(par, C, V):
    """p_s(V) = A e^(−R1 V) + B e^(−R2 V) + C V^(−(1+ω)) (Pa), V = ρ0/ρ."""
    V = np.asarray(V, float)
    return (
        par[A] * np.exp(-par[R1] * V)
        + par[B] * np.exp(-par[R2] * V)
        + C * V ** (-(1.0 + par[OMEGA]))
    )


def isentrope_exponent(par, C, V):
    """Local isentropic exponent γ = −d ln p_s/d ln V:
    γ = V (A R1 e^(−R1 V) + B R2 e^(−R2 V) + (1 + ω) C V^(−(2+ω))) / p_s(V); γ → 1 + ω at
    large expansion, where the products behave as an ideal gas."""
    V = np.asarray(V, float)
    dp = (
        par[A] * par[R1] * np.exp(-par[R1] * V)
        + par[B] * par[R2] * np.exp(-par[R2] * V)
        + (1.0 + par[OMEGA]) * C * V ** (-(2.0 + par[OMEGA]))
    )
    return V * dp / isentrope_pressure(par, C, V)


def isentrope_energy(par, C, V):
    """E_s(V) = ∫_V^∞ p_s dV = (A/R1)e^(−R1 V) + (B/R2)e^(−R2 V) + C/(ω V^ω)."""
    w = par[OMEGA]
    return (
        par[A] / par[R1] * np.exp(-par[R1] * V)
        + par[B] / par[R2] * np.exp(-par[R2] * V)
        + C / (w * V**w)
    )


def cold_terms(par, V):
    """f(V) = Σ A_i(1 − ω/(R_i V))e^(−R_i V) and df/dV (the energy-free part of p)."""
    w = par[OMEGA]
    f = 0.0
    df = 0.0
    for amp, r in ((par[A], par[R1]), (par[B], par[R2])):
        x = np.exp(-r * V)
        f = f + amp * (1.0 - w / (r * V)) * x
        df = df + amp * x * (w / (r * V * V) - r + w / V)
    return f, df


def pressure_c2_numpy(par, rho, e):
    """p from JWL; ∂p/∂ρ|e = −(V/ρ) df/dV + ωe, ∂p/∂e|ρ = ωρ."""
    w = par[OMEGA]
    V = par[RHO0] / rho
    f, df = cold_terms(par, V)
    p = f + w * rho * e
    c2 = -V / rho * df + w * e + p * w / rho
    return p, c2


@njit(cache=True, error_model="numpy")
def pressure_c2(par, rho, e):
    """Scalar twin of :func:`pressure_c2_numpy`."""
    w = par[OMEGA]
    V = par[RHO0] / rho
    f = 0.0
    df = 0.0
    for i in range(2):
        amp = par[A] if i == 0 else par[B]
        r = par[R1] if i == 0 else par[R2]
        x = np.exp(-r * V)
        f += amp * (1.0 - w / (r * V)) * x
        df += amp * x * (w / (r * V * V) - r + w / V)
    p = f + w * rho * e
    return p, -V / rho * df + w * e + p * w / rho


def no_tension(row) -> float:
    """Pressure floor of detonation products: they carry no tension (p ≥ 0)."""
    return 0.0


UNIT = ModelUnit("eos", JWLEOS, pressure_c2, pressure_c2_numpy, pressure_floor=no_tension)
