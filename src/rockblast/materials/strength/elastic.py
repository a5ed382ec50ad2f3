"""Linear-elastic deviatoric response (Hooke's law in rate form, Jaumann-objective).

dS/dt = 2G(ε̇ − ⅓ tr(ε̇) I) + ΩS − SΩ (Libersky & Petschek 1991; Gray, Monaghan &
Swift 2001). The pressure comes from the EOS; the shear modulus G is the only parameter,
degraded to (1 − D)G by damage.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from numba import njit

from rockblast.materials.registry import ModelUnit, StrengthRow
from rockblast.materials.tensors import elastic_trial, jaumann_rotate, trial_deviator_np
from rockblast.materials.validation import POSITIVE, validate_fields

ID = 1
NAME = "elastic"


@njit(cache=True, inline="always", error_model="numpy")
def rotate_and_predict(par, S, rate, spin, dt, damage):
    """Jaumann rotation and elastic trial with G = (1 − D)·par[0]; returns G (the shared
    first half of the elastic, von Mises, Drucker–Prager and soil-and-foam updates)."""
    G = par[0] * (1.0 - damage)
    jaumann_rotate(S, spin, dt)
    elastic_trial(S, rate, G, dt)
    return G


# The models' updates are compiled once and called by the dispatcher, not inlined: inlined,
# each copied the rotation and trial into every solver kernel (~15 % more compile time).
@njit(cache=True, error_model="numpy")
def update_nb(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    """S ← S + (ΩS − SΩ)dt + 2G(1 − D) dev(D)dt; nothing dissipated."""
    rotate_and_predict(par, S, rate, spin, dt, damage)
    return 0.0, 0.0, damage


def update_np(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    """Twin of :func:`update_nb` (3×3 matrices); (S_new, sv, w, Δε_p, D)."""
    return trial_deviator_np(S, rate, spin, dt, par[0] * (1.0 - damage)), sv, 0.0, 0.0, damage


@dataclass(frozen=True)
class Elastic(StrengthRow):
    """Shear modulus ``shear_modulus`` (Pa)."""

    shear_modulus: float

    MODEL: ClassVar[str] = NAME
    MODEL_ID: ClassVar[int] = ID
    PARAMS: ClassVar[tuple[str, ...]] = ("shear_modulus",)
    NSV: ClassVar[int] = 0
    ALIASES: ClassVar[dict[str, str]] = {"G": "shear_modulus", "SHEAR": "shear_modulus"}
    UNITS: ClassVar[dict[str, str]] = {"shear_modulus": "pressure"}

    def __post_init__(self):
        validate_fields(self, {"shear_modulus": POSITIVE})

    @classmethod
    def from_young(cls, E: float, nu: float) -> Elastic:
        """G = E/(2(1 + ν))."""
        return cls(shear_modulus=E / (2.0 * (1.0 + nu)))


UNIT = ModelUnit("strength", Elastic, update_nb, update_np)
